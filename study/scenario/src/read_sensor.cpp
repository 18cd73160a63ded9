// The sensor section: acquisition, deterministic defects (one misalignment form), noise and
// temperature.
#include <cmath>

#include "accelbench/model/misalignment.hpp"
#include "sections.hpp"

namespace accelbench::study::sections {

using namespace schema;
namespace {

constexpr double g0 = units::kStandardGravity_mps2;

void read_noise(const LoadContext& ctx, const YAML::Node& node, json& out, model::Stochastic& n,
                double sample_rate_hz) {
  MapReader r(ctx, node, "sensor.noise", out);
  n.noise_density_mps2_rthz = r.per_axis("noise_density_ug_rthz", 0.0, Range::nonneg()) * units::kMicroG_mps2;
  n.bias_instability_mps2 = r.per_axis("bias_instability_ug", 0.0, Range::nonneg()) * units::kMicroG_mps2;
  n.bias_instability_tau_s = r.per_axis("bias_instability_tau_s", 0.0, Range::nonneg());
  for (int i = 0; i < 3; ++i)
    if (n.bias_instability_mps2(i) > 0 && !(n.bias_instability_tau_s(i) > 0))
      r.fail(r.has("bias_instability_tau_s") ? "bias_instability_tau_s" : "bias_instability_ug",
             "bias_instability_ug[" + std::to_string(i) + "] > 0 needs bias_instability_tau_s[" +
                 std::to_string(i) + "] > 0 (the Gauss-Markov correlation time, s)");
  for (int i = 0; i < 3; ++i)
    if (n.bias_instability_tau_s(i) > 0 && n.bias_instability_tau_s(i) < 1.0 / sample_rate_hz)
      r.fail("bias_instability_tau_s", "correlation time " + fmt_num(n.bias_instability_tau_s(i)) +
                                           " s is shorter than a sample period (" +
                                           fmt_num(1.0 / sample_rate_hz) + " s)");
  n.random_walk_mps3_rthz =
      r.per_axis("random_walk_ug_per_s_rthz", 0.0, Range::nonneg()) * units::kMicroG_mps2;
  n.turn_on_bias_sd_mps2 = r.per_axis("turn_on_bias_mg", 0.0, Range::nonneg()) * units::kMilliG_mps2;
  n.noise_orientation_coeff = r.per_axis("orientation_coeff", 0.0, Range::closed(-0.99, 100.0));
  n.noise_temperature_coeff_per_K = r.per_axis("temperature_coeff_per_c", 0.0, Range::any());
  n.spike_rate_hz = r.number("spike_rate_hz", 0.0, Range::nonneg());
  n.spike_size_mps2 = r.number("spike_size_mg", 0.0, Range::nonneg()) * units::kMilliG_mps2;
  if (n.spike_rate_hz > 0 && !(n.spike_size_mps2 > 0))
    r.fail("spike_rate_hz", "spikes need spike_size_mg > 0");
  r.finish();
}

void read_temperature(const LoadContext& ctx, const YAML::Node& node, json& out,
                      model::TemperatureProfile& t) {
  MapReader r(ctx, node, "sensor.temperature", out);
  const std::string prof = r.string("profile", "constant", {"constant", "ramp", "table", "steps"});
  t.start_c = r.number("start_c", 25.0, Range::closed(-273.15, 1000.0));
  r.declare({"ramp_c_per_s", "table", "steps", "settle_tau_s"});
  if (prof != "steps") {
    if (r.has("steps")) r.fail("steps", "steps needs profile: steps");
    if (r.has("settle_tau_s")) r.fail("settle_tau_s", "settle_tau_s needs profile: steps");
  }
  if (prof == "steps") {
    t.kind = model::TemperatureProfile::Kind::steps;
    if (r.has("ramp_c_per_s")) r.fail("ramp_c_per_s", "ramp_c_per_s needs profile: ramp");
    if (r.has("table")) r.fail("table", "table needs profile: table");
    t.settle_tau_s = r.number("settle_tau_s", 0.0, Range::nonneg());
    const YAML::Node st = r.node("steps");
    if (!st.IsSequence() || st.size() < 1)
      r.fail("profile",
             "profile: steps needs steps: [[t_s, setpoint_c], ...] (set points and when each is commanded)");
    json js = json::array();
    for (std::size_t i = 0; i < st.size(); ++i) {
      const std::string p = "sensor.temperature.steps[" + std::to_string(i) + "]";
      const auto row = r.parse_list(p, st[i], 2, Range::any(), "a pair [t_s, setpoint_c]");
      if (!(row[0] >= 0.0)) ctx.fail(p, st[i], "a step time must be >= 0 s, got " + fmt_num(row[0]));
      if (!(row[1] >= -273.15 && row[1] <= 1000.0))
        ctx.fail(p, st[i], "a set point must be in [-273.15, 1000] C, got " + fmt_num(row[1]));
      if (!t.table_t_s.empty() && !(row[0] > t.table_t_s.back()))
        ctx.fail(p, st[i],
                 "step times must increase: " + fmt_num(row[0]) + " after " + fmt_num(t.table_t_s.back()));
      t.table_t_s.push_back(row[0]);
      t.table_c.push_back(row[1]);
      js.push_back(row);
    }
    r.out()["steps"] = js;
  } else if (prof == "constant") {
    t.kind = model::TemperatureProfile::Kind::constant;
    if (r.has("ramp_c_per_s")) r.fail("ramp_c_per_s", "ramp_c_per_s needs profile: ramp");
    if (r.has("table")) r.fail("table", "table needs profile: table");
  } else if (prof == "ramp") {
    t.kind = model::TemperatureProfile::Kind::ramp;
    if (!r.has("ramp_c_per_s")) r.fail("profile", "profile: ramp needs ramp_c_per_s");
    t.ramp_c_per_s = r.number("ramp_c_per_s", 0.0);
    if (r.has("table")) r.fail("table", "table needs profile: table");
  } else {
    t.kind = model::TemperatureProfile::Kind::table;
    if (r.has("ramp_c_per_s")) r.fail("ramp_c_per_s", "ramp_c_per_s needs profile: ramp");
    const YAML::Node tab = r.node("table");
    if (!tab.IsSequence() || tab.size() < 1)
      r.fail("profile", "profile: table needs table: [[t_s, temperature_c], ...]");
    json jt = json::array();
    for (std::size_t i = 0; i < tab.size(); ++i) {
      const std::string p = "sensor.temperature.table[" + std::to_string(i) + "]";
      const auto row = r.parse_list(p, tab[i], 2, Range::any(), "a pair [t_s, temperature_c]");
      if (!t.table_t_s.empty() && !(row[0] > t.table_t_s.back()))
        ctx.fail(p, tab[i],
                 "table times must increase: " + fmt_num(row[0]) + " after " + fmt_num(t.table_t_s.back()));
      t.table_t_s.push_back(row[0]);
      t.table_c.push_back(row[1]);
      jt.push_back(row);
    }
    r.out()["table"] = jt;
  }
  r.finish();
}

}  // namespace

void read_sensor(const LoadContext& ctx, const YAML::Node& node, json& out, model::SensorParams& sp,
                 const sim::RigConfig& rig) {
  MapReader r(ctx, node, "sensor", out);
  auto& acq = sp.acq;
  auto& det = sp.det;
  acq.sample_rate_hz = r.number("sample_rate_hz", 100.0, Range::positive());
  {
    const double ratio = rig.physics_rate_hz / acq.sample_rate_hz;
    if (ratio < 1.0 - 1e-9 || std::abs(ratio - std::round(ratio)) > 1e-9 * ratio)
      r.fail("sample_rate_hz", "sample rate " + fmt_num(acq.sample_rate_hz) +
                                   " Hz must divide rig.physics_rate_hz (" + fmt_num(rig.physics_rate_hz) +
                                   " Hz) into a whole number of physics steps");
  }
  if (r.has("range_g"))
    acq.range_mps2 = r.number("range_g", kInf, Range::positive()) * g0;
  else
    r.out()["range_g"] = nullptr;
  if (r.has("resolution_mg") && r.has("resolution_ug"))
    r.fail("resolution_ug", "give the resolution once: resolution_mg or resolution_ug");
  if (r.has("resolution_ug"))
    acq.resolution_mps2 = r.number("resolution_ug", 0.0, Range::nonneg()) * units::kMicroG_mps2;
  else
    acq.resolution_mps2 = r.number("resolution_mg", 0.0, Range::nonneg()) * units::kMilliG_mps2;
  {
    MapReader a(ctx, r.node("antialias"), "sensor.antialias", r.out()["antialias"]);
    acq.antialias_order = static_cast<int>(a.integer("order", 0, 0, 2));
    acq.antialias_bandwidth_hz = a.number("bandwidth_hz", 0.0, Range::nonneg());
    if (acq.antialias_order > 0 && !(acq.antialias_bandwidth_hz > 0))
      a.fail("bandwidth_hz", "an anti-alias filter (order > 0) needs bandwidth_hz > 0");
    if (acq.antialias_order > 0 && acq.antialias_bandwidth_hz >= rig.physics_rate_hz / 2)
      a.fail("bandwidth_hz", "bandwidth " + fmt_num(acq.antialias_bandwidth_hz) +
                                 " Hz must be below half the physics rate (" +
                                 fmt_num(rig.physics_rate_hz / 2) + " Hz)");
    a.finish();
  }
  acq.timestamp_jitter_s = r.number("timestamp_jitter_us", 0.0, Range::nonneg()) * 1e-6;
  if (acq.timestamp_jitter_s >= 0.5 / acq.sample_rate_hz)
    r.fail("timestamp_jitter_us",
           "jitter must stay below half a sample period (" + fmt_num(0.5e6 / acq.sample_rate_hz) + " us)");
  acq.drop_probability = r.number("drop_probability", 0.0, Range::half_open(0.0, 0.5));

  det.K0_mps2 = r.per_axis("bias_mg", 0.0) * units::kMilliG_mps2;
  // Scale and misalignment: the angle form (scale_ppm + misalignment_deg), or one matrix form.
  const std::vector<std::string> forms = {"misalignment_deg", "M", "misalignment_matlab_pct", "imutk",
                                          "kalibr_M"};
  std::vector<std::string> given;
  for (const auto& f : forms)
    if (r.has(f)) given.push_back(f);
  const bool has_scale = r.has("scale_ppm");
  r.declare({"scale_ppm"});
  if (given.size() > 1)
    r.fail(given[1], "two misalignment forms at once (" + given[0] + " and " + given[1] +
                         "): give exactly one of misalignment_deg "
                         "(with scale_ppm), M, misalignment_matlab_pct, imutk, kalibr_M");
  const std::string form = given.empty() ? "misalignment_deg" : given[0];
  if (form != "misalignment_deg" && has_scale)
    r.fail(form, form + " already holds the scale factors: give scale_ppm only with misalignment_deg");
  if (form == "M") {
    det.M_dev = r.mat3("M", Mat3::Identity()) - Mat3::Identity();
    r.out()["misalignment_form"] =
        "M: full matrix M_S = I + M_dev in sensor axes (rows = axes); M = M_S C_SB";
  } else if (form == "misalignment_matlab_pct") {
    det.M_dev = model::matrix_of_matlab_percent(r.mat3("misalignment_matlab_pct", 100.0 * Mat3::Identity())) -
                Mat3::Identity();
    r.out()["misalignment_form"] =
        "misalignment_matlab_pct: MATLAB accelparams AxesMisalignment, M_S = P/100";
  } else if (form == "kalibr_M") {
    const Mat3 Mk = r.mat3("kalibr_M", Mat3::Identity());
    if (Mk(0, 1) != 0 || Mk(0, 2) != 0 || Mk(1, 2) != 0)
      r.fail("kalibr_M",
             "Kalibr's scale-misalignment matrix is lower-triangular: entries above the diagonal must be 0");
    det.M_dev = Mk - Mat3::Identity();
    r.out()["misalignment_form"] = "kalibr_M: Kalibr lower-triangular M_k, M_S = M_k (C_i_b from mounting)";
  } else if (form == "imutk") {
    MapReader t(ctx, r.node("imutk"), "sensor.imutk", r.out()["imutk"]);
    model::ImuTkForm f;
    f.mis_yz = t.number("mis_yz", 0.0, Range::closed(-1.0, 1.0));
    f.mis_zy = t.number("mis_zy", 0.0, Range::closed(-1.0, 1.0));
    f.mis_zx = t.number("mis_zx", 0.0, Range::closed(-1.0, 1.0));
    f.scale = t.per_axis("scale", 1.0, Range::positive());
    t.finish();
    f.R_CB = Mat3::Identity();
    det.M_dev = model::matrix_of(f) - Mat3::Identity();
    r.out()["misalignment_form"] = "imutk: imu_tk T K (body case), M_S = (T K)^-1 (R_CB from mounting)";
  } else {
    const Vec3 scale = r.per_axis("scale_ppm", 0.0, Range::closed(-5e5, 5e5)) * 1e-6;
    model::AngleVector ang = model::AngleVector::Zero();
    if (r.has("misalignment_deg")) {
      const auto l = r.list("misalignment_deg", 6, Range::closed(-45.0, 45.0),
                            "a list of 6 angles [xy, xz, yx, yz, zx, zy] (deg)");
      for (int i = 0; i < 6; ++i) ang(i) = l[static_cast<std::size_t>(i)] * units::kDegToRad;
    }
    r.out()["misalignment_deg"] =
        std::vector<double>{ang(0) * units::kRadToDeg, ang(1) * units::kRadToDeg, ang(2) * units::kRadToDeg,
                            ang(3) * units::kRadToDeg, ang(4) * units::kRadToDeg, ang(5) * units::kRadToDeg};
    det.M_dev = model::M_dev_from_angles(scale, ang);
    r.out()["misalignment_form"] =
        "misalignment_deg: axis angles [xy, xz, yx, yz, zx, zy], tilt of axis i toward body axis j; gains 1 "
        "+ scale_ppm";
  }
  det.dK1_asym = r.per_axis("asymmetry_ppm", 0.0) * 1e-6;
  det.K2_per_mps2 = r.per_axis("k2_ug_per_g2", 0.0) * (1e-6 / g0);
  det.K3_per_mps2sq = r.per_axis("k3_ug_per_g3", 0.0) * (1e-6 / (g0 * g0));
  det.Kip_per_mps2 = r.per_axis("kip_ug_per_g2", 0.0) * (1e-6 / g0);
  det.Kio_per_mps2 = r.per_axis("kio_ug_per_g2", 0.0) * (1e-6 / g0);
  det.TB_mps2_per_K = r.per_axis("tb_mg_per_c", 0.0) * units::kMilliG_mps2;
  det.TSF_per_K = r.per_axis("tsf_ppm_per_c", 0.0) * 1e-6;
  det.theta0_c = r.number("theta0_c", 25.0, Range::closed(-273.15, 1000.0));
  {
    const Mat3 se = r.mat3("size_effect_m", Mat3::Zero());
    for (int i = 0; i < 3; ++i) det.size_effect_r_B_m[static_cast<std::size_t>(i)] = se.row(i).transpose();
  }
  read_noise(ctx, r.node("noise"), r.out()["noise"], sp.noise, acq.sample_rate_hz);
  read_temperature(ctx, r.node("temperature"), r.out()["temperature"], sp.temperature);
  r.finish();
}

}  // namespace accelbench::study::sections
