# tactical_grade.yaml — a tactical-grade accelerometer triad (quartz pendulous or high-end MEMS).
#
# Datasheet-like figures (typical of tactical IMUs such as Honeywell HG1120/HG4930-class or
# quartz-flexure accelerometers):
#   range               ±30 g            -> range_g: 30
#   noise density       20-50 µg/√Hz     -> noise_density_ug_rthz: 30
#   bias instability    10-50 µg         -> bias_instability_ug: 20, correlation 300 s
#   velocity random walk ~0.03 m/s/√h    (= the white noise above: 30 µg/√Hz ≈ 0.018 m/s/√h)
#   bias repeatability  ~1 mg            -> bias_mg up to 1.2, turn-on 0.1 mg
#   scale factor error  ~300 ppm         -> scale_ppm
#   misalignment        ~0.1 mrad        -> misalignment_deg ~0.006°
#   bias random walk    ~1 µg/s/√Hz      -> random_walk_ug_per_s_rthz: 1
#   resolution          1 µg             -> resolution_ug: 1
name: tactical_grade
description: "Tactical grade: ±30 g, 30 µg/√Hz, 20 µg bias instability, ~1 mg bias, 300 ppm scale, 0.1 mrad misalignment"
seed: 3030
schedule:
  preset: dodecahedron_20
  dwell_s: 6.0
  transition_s: 2.0
sensor:
  sample_rate_hz: 200
  range_g: 30
  resolution_ug: 1
  antialias: {order: 2, bandwidth_hz: 80}
  bias_mg: [1.2, -0.8, 0.9]
  scale_ppm: [300, -250, 200]
  misalignment_deg: [0.006, -0.004, 0.005, 0.003, -0.006, 0.004]
  noise:
    noise_density_ug_rthz: 30
    bias_instability_ug: 20
    bias_instability_tau_s: 300
    random_walk_ug_per_s_rthz: 1
    turn_on_bias_mg: 0.1
calibration:
  methods: [known_pose, orientation_free, known_pose_gls, orientation_free_gls]
  detector: {window_s: 0.5, min_interval_s: 1.0, trim_s: 0.2}
montecarlo:
  trials: 200
