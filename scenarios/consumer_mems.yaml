# consumer_mems.yaml — a consumer MEMS accelerometer (smartphone / wearable class).
#
# Datasheet-like figures (typical of parts such as ST LSM6DSx / Bosch BMI2xx / InvenSense ICM-4x):
#   full scale          ±16 g           -> range_g: 16
#   sensitivity (LSB)   0.488 mg/LSB at ±16 g (16 bit) -> resolution_mg: 0.488
#   noise density       150-300 µg/√Hz  -> noise_density_ug_rthz: 220
#   zero-g offset       ±40 mg          -> bias_mg up to 40, turn-on repeatability 5 mg
#   sensitivity error   ±1 %            -> scale_ppm up to 10000
#   cross-axis          ±1 %            -> misalignment ~0.5°
#   offset tempco       ±0.2 mg/°C      (constant temperature here)
#   bias instability    ~40 µg (Allan floor), correlation ~100 s
#   ODR                 104 Hz, a 2nd-order anti-alias filter at ~40 Hz; here 100 Hz output from
#                       a 1 kHz physics rate
# The 20-position schedule with both calibrators; the turn-on bias makes b vary per trial.
name: consumer_mems
description: "Consumer MEMS: ±16 g, 0.488 mg LSB, 220 µg/√Hz, ±40 mg bias, 1 % scale, 40 µg bias instability"
seed: 16
schedule:
  preset: dodecahedron_20
  dwell_s: 5.0
  transition_s: 2.0
sensor:
  sample_rate_hz: 100
  range_g: 16
  resolution_mg: 0.488
  antialias: {order: 2, bandwidth_hz: 40}
  bias_mg: [38, -25, 31]
  scale_ppm: [9000, -7000, 6000]
  misalignment_deg: [0.5, -0.4, 0.6, 0.3, -0.5, 0.4]
  noise:
    noise_density_ug_rthz: 220
    bias_instability_ug: 40
    bias_instability_tau_s: 100
    turn_on_bias_mg: 5
calibration:
  methods: [known_pose, orientation_free, known_pose_gls, orientation_free_gls]
  detector: {window_s: 0.5, min_interval_s: 1.0, trim_s: 0.2}
montecarlo:
  trials: 200
