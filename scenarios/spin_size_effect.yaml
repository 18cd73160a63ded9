# spin_size_effect.yaml — lever arm and size effect from spins about three face diagonals.
#
# A triad 9 cm off the rotation point of a free (ball-joint) rig, its y and z axes a few mm from
# its x axis (Kalibr's size effect). Six faces and three face diagonals; after each diagonal pose
# the body spins about that (vertical) diagonal at 180 °/s for 6 s. A spin about n shows axis i
# its point along n_i n − e_i only, so the principal axes alone would leave every component off
# the axis's own unseen; the three diagonals see all nine (docs/calibration.md, spin segments).
# Gravity stays constant in the body while spinning about the vertical.
name: spin_size_effect
description: "Lever arm and per-axis size effect from spins about three face diagonals"
seed: 91
rig:
  type: free
mounting:
  lever_arm_m: [0.09, -0.03, 0.05]
schedule:
  poses:
    - {up: [1, 0, 0]}
    - {up: [-1, 0, 0]}
    - {up: [0, 1, 0]}
    - {up: [0, -1, 0]}
    - {up: [0, 0, 1]}
    - {up: [0, 0, -1]}
    - {up: [0.7071067811865476, 0.7071067811865476, 0]}
    - {up: [0, 0.7071067811865476, 0.7071067811865476]}
    - {up: [0.7071067811865476, 0, 0.7071067811865476]}
  dwell_s: 4.0
  transition_s: 2.0
  spins:
    - {after_pose: 6, axis: [0.7071067811865476, 0.7071067811865476, 0], rate_dps: 180, duration_s: 6.0}
    - {after_pose: 7, axis: [0, 0.7071067811865476, 0.7071067811865476], rate_dps: -180, duration_s: 6.0}
    - {after_pose: 8, axis: [0.7071067811865476, 0, 0.7071067811865476], rate_dps: 180, duration_s: 6.0}
sensor:
  sample_rate_hz: 100
  bias_mg: [10, -12, 8]
  scale_ppm: [2000, -1500, 2500]
  misalignment_deg: [0.3, -0.2, 0.25, 0.1, -0.15, 0.2]
  size_effect_m: [[0, 0, 0], [0.004, 0.010, -0.003], [-0.006, 0.002, 0.008]]
  noise:
    noise_density_ug_rthz: 150
calibration:
  methods: [known_pose, spin_size_effect]
  detector: {window_s: 0.5, min_interval_s: 1.0, trim_s: 0.2}
montecarlo:
  trials: 200
