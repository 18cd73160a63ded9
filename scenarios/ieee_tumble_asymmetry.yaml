# ieee_tumble_asymmetry.yaml — the 12-point tumble of ieee_tumble_12 with a scale asymmetry.
#
# The same part and schedule, plus a scale asymmetry of 500 and -300 ppm on the in-plane axes
# (x, z): the scale is K1 (1 + dK1) for positive input and K1 (1 - dK1) for negative. On the
# tumble it is K1 dK1 g |cos θ|, which the harmonics absorb only in part (into K0 and K2), so
# ieee1293_tumble fits it as a column of its own (calibration.tumble_asymmetry). Twelve
# positions separate it from K2 by the cos 4θ and cos 6θ parts of |cos θ| (six or fewer
# equally spaced cannot, nor seven with one at θ = 0: the estimator refuses dK1 by name). Its
# bound here is 52 ppm (a 500 ppm asymmetry is ten of it), and more positions at the same dwell
# lower it little (by the design alone, about 50 ppm at 16, 46 ppm at 24), so twelve are kept; the price of the column is the K2 bound,
# about 3.5 times wider than without it.
name: ieee_tumble_asymmetry
description: "12-point tumble about y with a 500/-300 ppm scale asymmetry: dK1 with K0..K3, cross-coupling"
seed: 1294
schedule:
  preset: tumble_12
  tumble_axis: [0, 1, 0]
  dwell_s: 8.0
  transition_s: 2.0
sensor:
  sample_rate_hz: 100
  bias_mg: [2.0, -1.5, 3.0]
  scale_ppm: [300, -200, 500]
  misalignment_deg: [0.02, 0.05, -0.03, 0.01, 0.04, -0.02]
  asymmetry_ppm: [500, 0, -300]
  k2_ug_per_g2: [40, 0, -30]
  k3_ug_per_g3: [8, 0, 5]
  kip_ug_per_g2: [15, 0, -10]
  noise:
    noise_density_ug_rthz: 50
calibration:
  methods: [ieee1293_tumble]
  tumble_asymmetry: true
  detector: {window_s: 0.5, min_interval_s: 1.0, trim_s: 0.2}
montecarlo:
  trials: 200
