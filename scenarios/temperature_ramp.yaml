# temperature_ramp.yaml — the sensor warms up by 0.05 °C/s during the calibration.
#
# Over the ~150 s of the 20-position schedule the temperature rises from 20 °C to ~27.5 °C; with
# a temperature bias coefficient of 0.1 mg/°C and a scale coefficient of 50 ppm/°C the biases
# drift by ~0.75 mg. The linear calibrators do not model temperature: their residuals and any
# bias against the truth show what an uncompensated warm-up costs (the reference temperature
# theta0 is 25 °C, near the middle of the run); known_pose_thermal fits TB and TSF about it.
name: temperature_ramp
description: "20-position schedule while the sensor warms 20 -> 27.5 C (TB 0.1 mg/C, TSF 50 ppm/C)"
seed: 4242
schedule:
  preset: dodecahedron_20
  dwell_s: 5.0
  transition_s: 2.0
sensor:
  sample_rate_hz: 100
  bias_mg: [15, -10, 20]
  scale_ppm: [3000, -2000, 4000]
  misalignment_deg: [0.4, -0.3, 0.5, 0.2, -0.4, 0.3]
  tb_mg_per_c: [0.1, -0.08, 0.12]
  tsf_ppm_per_c: [50, 40, -30]
  theta0_c: 25.0
  temperature: {profile: ramp, start_c: 20.0, ramp_c_per_s: 0.05}
  noise:
    noise_density_ug_rthz: 200
calibration:
  methods: [known_pose, orientation_free, known_pose_thermal]
  detector: {window_s: 0.5, min_interval_s: 1.0, trim_s: 0.2}
montecarlo:
  trials: 200
