# thermal_chamber.yaml — the six-position test repeated at four thermal-chamber set points.
#
# The chamber starts at 25 C and steps to 45, 5 and 35 C; the sensor follows each step to first
# order (time constant 8 s). Between the sets the gimbal spins the body about its x axis (18 deg/s
# for 60 s with the 0.5 s ramps, three whole turns) while the temperature settles: the soak gives
# no static interval, so every interval is at a settled temperature. Each pose takes 7 s (2 s
# move, 5 s dwell) after the 2 s initial rest and each spin 60.5 s, so the spins start at 44,
# 146.5 and 249 s; each set point is commanded 0.5 s into its spin. With a temperature bias coefficient of 0.1 mg/C and a scale coefficient of
# 50 ppm/C the 40 K span moves the biases by ~4 mg and the scales by 2000 ppm; known_pose absorbs
# that as error, known_pose_thermal recovers TB and TSF about theta0 = 25 C.
name: thermal_chamber
description: "Six positions at 25, 45, 5 and 35 C with a soak between (TB 0.1 mg/C, TSF 50 ppm/C)"
seed: 5151
schedule:
  dwell_s: 5.0
  transition_s: 2.0
  poses:
    - {up: [1, 0, 0]}
    - {up: [-1, 0, 0]}
    - {up: [0, 1, 0]}
    - {up: [0, -1, 0]}
    - {up: [0, 0, -1]}
    - {up: [0, 0, 1]}
    - {up: [1, 0, 0]}
    - {up: [-1, 0, 0]}
    - {up: [0, 1, 0]}
    - {up: [0, -1, 0]}
    - {up: [0, 0, -1]}
    - {up: [0, 0, 1]}
    - {up: [1, 0, 0]}
    - {up: [-1, 0, 0]}
    - {up: [0, 1, 0]}
    - {up: [0, -1, 0]}
    - {up: [0, 0, -1]}
    - {up: [0, 0, 1]}
    - {up: [1, 0, 0]}
    - {up: [-1, 0, 0]}
    - {up: [0, 1, 0]}
    - {up: [0, -1, 0]}
    - {up: [0, 0, -1]}
    - {up: [0, 0, 1]}
  spins:
    - {after_pose: 5, axis: [1, 0, 0], rate_dps: 18, duration_s: 59.5}
    - {after_pose: 11, axis: [1, 0, 0], rate_dps: 18, duration_s: 59.5}
    - {after_pose: 17, axis: [1, 0, 0], rate_dps: 18, duration_s: 59.5}
sensor:
  sample_rate_hz: 100
  bias_mg: [15, -10, 20]
  scale_ppm: [3000, -2000, 4000]
  misalignment_deg: [0.4, -0.3, 0.5, 0.2, -0.4, 0.3]
  tb_mg_per_c: [0.1, -0.08, 0.12]
  tsf_ppm_per_c: [50, 40, -30]
  theta0_c: 25.0
  temperature:
    profile: steps
    start_c: 25.0
    settle_tau_s: 8.0
    steps: [[44.5, 45.0], [147.0, 5.0], [249.5, 35.0]]
  noise:
    noise_density_ug_rthz: 200
calibration:
  methods: [known_pose, known_pose_thermal]
  detector: {window_s: 0.5, min_interval_s: 1.0, trim_s: 0.2}
montecarlo:
  trials: 200
