#include "accelbench/study/io/result.hpp"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <regex>

#include "accelbench/calib/calibrate.hpp"
#include "accelbench/calib/parameters.hpp"
#include "accelbench/model/misalignment.hpp"
#include "accelbench/study/io/calibration_check.hpp"
#include "accelbench/study/sys/atomic_write.hpp"
#include "accelbench/study/sys/quote.hpp"
#include "accelbench/study/sys/version.hpp"
#include "text_input.hpp"

namespace accelbench::study {
using nlohmann::json;

namespace {

json mat_json(const Mat3& M) {
  json j = json::array();
  for (int r = 0; r < 3; ++r) j.push_back({M(r, 0), M(r, 1), M(r, 2)});
  return j;
}
json vec_json(const Vec3& v) { return {v(0), v(1), v(2)}; }

/// NaN-safe number for JSON (nlohmann writes NaN as null, which is what we want for "unknown").
double val(const Eigen::VectorXd& v, int i) { return i >= 0 && i < v.size() ? v(i) : std::nan(""); }

bool has_all(const calib::Estimate& e, const std::vector<std::string>& names) {
  for (const auto& n : names)
    if (e.index(n) < 0) return false;
  return true;
}

/// {"gain": [3], "axis_angles_deg": {...}, "bias": [3]} from values named as model::Intrinsic::names.
json intrinsic_shape(const std::vector<std::string>& names, const Eigen::VectorXd& v) {
  auto at = [&](const std::string& n) {
    for (std::size_t i = 0; i < names.size(); ++i)
      if (names[i] == n) return val(v, static_cast<int>(i));
    return std::nan("");
  };
  const double d = units::kRadToDeg;
  return {{"gain", {at("gain0"), at("gain1"), at("gain2")}},
          {"axis_angles_deg",
           {{"xy", at("angle_xy") * d}, {"xz", at("angle_xz") * d}, {"yz", at("angle_yz") * d}}},
          {"bias", {at("b0"), at("b1"), at("b2")}}};
}

std::string yaml_num(double v) { return std::isfinite(v) ? fmt::format("{}", v) : std::string(".nan"); }
std::string yvec(const Vec3& v) {
  return "[" + yaml_num(v(0)) + ", " + yaml_num(v(1)) + ", " + yaml_num(v(2)) + "]";
}
std::string ymat(const Mat3& M) {
  return "[" + yvec(M.row(0).transpose()) + ", " + yvec(M.row(1).transpose()) + ", " +
         yvec(M.row(2).transpose()) + "]";
}

}  // namespace

std::string parameter_unit_in(std::string_view name, ReadingsUnit unit) {
  std::string u = calib::parameter_unit(name);
  if (unit == ReadingsUnit::counts) {
    if (u == "m/s^2") return "counts";
    if (u == "1") return "counts/(m/s^2)";
  }
  return u;
}

Eigen::VectorXd std_errors_of(const calib::Estimate& e) {
  return e.covariance.rows() == e.values.size() && e.values.size() > 0
             ? Eigen::VectorXd(e.covariance.diagonal().cwiseMax(0.0).cwiseSqrt())
             : Eigen::VectorXd::Constant(e.values.size(), std::nan(""));
}

json temperature_json(const calib::Estimate& e) {
  if (!e.theta0_c) return nullptr;
  const Eigen::VectorXd se = std_errors_of(e);
  json c = json::object();
  for (std::size_t i = 0; i < e.names.size(); ++i)
    if (e.names[i].rfind("TB", 0) == 0 || e.names[i].rfind("TSF", 0) == 0)
      c[e.names[i]] = {{"value", val(e.values, static_cast<int>(i))},
                       {"std_error", val(se, static_cast<int>(i))},
                       {"unit", calib::parameter_unit(e.names[i])}};
  return {
      {"theta0_c", *e.theta0_c},
      {"model",
       "m_i = b_i + TB_i d + (1 + TSF_i d) (M f)_i (+ TBq_i d^2 + TSFq_i d^2 (M f)_i), d = theta - theta0_c; "
       "M and b are the calibration at theta0_c"},
      {"coefficients", c}};
}

json result_json(const calib::Estimate& e, const ResultSource& src) {
  json j;
  j["method"] = e.method;
  j["accelbench_version"] = version();
  const bool counts = src.unit == ReadingsUnit::counts;
  const std::string ru = unit_label(src.unit);
  j["units"] = {
      {"readings", ru},
      {"bias", ru},
      {"M", counts ? "counts/(m/s^2)" : "dimensionless"},
      {"gain", counts ? "counts/(m/s^2)" : "dimensionless"},
      {"axis_angles_deg", "deg"},
      {"angles", "rad (in values and covariance)"},
      {"residual_rms", ru},
      {"intervals", ru + " (mean, sd)"},
      {"covariance", counts ? "products of the parameters' units (parameter_units), order as covariance.order"
                            : "SI products of the parameters' units (m/s^2, rad, dimensionless), order as "
                              "covariance.order"}};
  json punits = json::object();
  for (const auto& n : e.names) punits[n] = parameter_unit_in(n, src.unit);
  j["parameter_units"] = punits;
  j["model"] = std::string(
                   "y = M f + b: y raw readings (sensor axes), f specific force in body axes, M rows = axes "
                   "(scale x misalignment x mounting), b bias; correction f = M^-1 (y - b). Intrinsic: "
                   "gain_i = |row_i(M)|, "
                   "angle_ij = acos(r_i . r_j) between the rows' directions") +
               (counts ? "; y in counts (raw), f in m/s^2: M in counts per m/s^2, b in counts" : "");
  const Eigen::VectorXd se = std_errors_of(e);
  const auto& ln = model::linear_names();
  const std::vector<std::string> lin(ln.begin(), ln.end());
  const auto& in = model::Intrinsic::names();
  const std::vector<std::string> intr(in.begin(), in.end());
  json params = json::object(), errs = json::object();
  if (has_all(e, lin)) {
    Mat3 M, Ms;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) {
        M(r, c) = val(e.values, e.index(lin[static_cast<std::size_t>(3 * r + c)]));
        Ms(r, c) = val(se, e.index(lin[static_cast<std::size_t>(3 * r + c)]));
      }
    params["M"] = mat_json(M);
    errs["M"] = mat_json(Ms);
    params["bias"] = {val(e.values, e.index("b0")), val(e.values, e.index("b1")),
                      val(e.values, e.index("b2"))};
    errs["bias"] = {val(se, e.index("b0")), val(se, e.index("b1")), val(se, e.index("b2"))};
  } else if (has_all(e, intr)) {
    params = intrinsic_shape(e.names, e.values);
    errs = intrinsic_shape(e.names, se);
  } else {
    for (std::size_t i = 0; i < e.names.size(); ++i) {
      params[e.names[i]] = val(e.values, static_cast<int>(i));
      errs[e.names[i]] = val(se, static_cast<int>(i));
    }
  }
  j["parameters"] = params;
  j["std_errors"] = errs;
  // flat form of the same, in the estimator's own order (what summaries and regressions use)
  json flat = json::object();
  for (std::size_t i = 0; i < e.names.size(); ++i)
    flat[e.names[i]] = {{"value", val(e.values, static_cast<int>(i))},
                        {"std_error", val(se, static_cast<int>(i))}};
  j["values"] = flat;
  if (e.theta0_c) j["temperature"] = temperature_json(e);
  if (e.intrinsic) {
    const Eigen::VectorXd ise =
        e.intrinsic->covariance.rows() == e.intrinsic->values.size()
            ? Eigen::VectorXd(e.intrinsic->covariance.diagonal().cwiseMax(0.0).cwiseSqrt())
            : Eigen::VectorXd::Constant(e.intrinsic->values.size(), std::nan(""));
    j["intrinsic"] = intrinsic_shape(e.intrinsic->names, e.intrinsic->values);
    j["intrinsic_std_errors"] = intrinsic_shape(e.intrinsic->names, ise);
  } else if (e.linear && has_all(e, lin) && e.covariance.rows() == 12) {
    // 12-parameter methods: the intrinsic set and its covariance by the analytic Jacobian
    Eigen::MatrixXd C(12, 12);
    for (int a = 0; a < 12; ++a)
      for (int b = 0; b < 12; ++b)
        C(a, b) = e.covariance(e.index(lin[static_cast<std::size_t>(a)]),
                               e.index(lin[static_cast<std::size_t>(b)]));
    const calib::ParameterBlock ib = calib::intrinsic_block(*e.linear, C);
    j["intrinsic"] = intrinsic_shape(ib.names, ib.values);
    j["intrinsic_std_errors"] =
        intrinsic_shape(ib.names, Eigen::VectorXd(ib.covariance.diagonal().cwiseMax(0.0).cwiseSqrt()));
  } else if (has_all(e, intr)) {
    j["intrinsic"] = params;
    j["intrinsic_std_errors"] = errs;
  }
  json cov = json::array();
  for (Eigen::Index r = 0; r < e.covariance.rows(); ++r) {
    json row = json::array();
    for (Eigen::Index c = 0; c < e.covariance.cols(); ++c) row.push_back(e.covariance(r, c));
    cov.push_back(row);
  }
  j["covariance"] = {{"order", e.names}, {"matrix", cov}};
  // The covariance scaled by chi2/dof beside it; "fit_quality.primary_covariance" says which to quote.
  if (e.covariance_scaled.rows() == e.values.size() && e.values.size() > 0) {
    json cs = json::array();
    for (Eigen::Index r = 0; r < e.covariance_scaled.rows(); ++r) {
      json row = json::array();
      for (Eigen::Index c = 0; c < e.covariance_scaled.cols(); ++c) row.push_back(e.covariance_scaled(r, c));
      cs.push_back(row);
    }
    j["covariance_scaled"] = {{"order", e.names}, {"matrix", cs}};
  }
  if (e.linear) {
    j["linear"] = {{"M", mat_json(e.linear->M)}, {"bias", vec_json(e.linear->b_mps2)}};
    if (!calib::needs_known_poses(e.method))
      j["linear"]["frame"] =
          "the triad's own frame (z along sensor z, y in the sensor y-z plane), not the body frame";
  }
  json iv = json::array();
  for (const auto& s : e.intervals)
    iv.push_back({{"start_s", units::ns_to_s(s.start_ns)},
                  {"end_s", units::ns_to_s(s.end_ns)},
                  {"samples", s.samples},
                  {"mean", vec_json(s.mean_mps2)},
                  {"sd", vec_json(s.sd_mps2)}});
  j["intervals"] = iv;
  j["residual_rms"] = e.residual_rms_mps2;
  j["chi2"] = e.chi2;
  j["dof"] = e.dof;
  j["fit_quality"] = fit_quality_json(e);
  j["iterations"] = e.iterations;
  j["observability"] = {{"ok", e.observability.ok},
                        {"undetermined", e.observability.undetermined},
                        {"reason", e.observability.reason},
                        {"condition_number", e.observability.condition_number}};
  j["notes"] = e.notes;
  j["source"] = {{"data", src.data_file},
                 {"format", src.format},
                 {"input_units", src.input_units},
                 {"readings_unit", ru},
                 {"sample_rate_hz", src.sample_rate_hz},
                 {"gravity_mps2", src.gravity_mps2}};
  if (src.clock) {
    j["source"]["clock"] = clock_json(*src.clock);
    j["source"]["timing"] = to_string(src.timing);
  }
  return j;
}

std::string kalibr_imu_yaml(const calib::Estimate& e, double rate_hz, ReadingsUnit unit) {
  if (!e.linear)
    throw Error("method " + e.method + " calibrates single axes: no triad matrix for a Kalibr imu.yaml");
  const model::KalibrForm k = model::kalibr_of(e.linear->M);
  const bool counts = unit == ReadingsUnit::counts;
  const std::string ru = unit_label(unit);
  std::string s;
  s += "# Kalibr-style IMU parameters (accelerometer part), accelbench " + version() + ", method " +
       comment_text(e.method) + "\n";
  s += "# Kalibr's scale-misalignment model: y = M C_i_b f + b, here M = accelerometers.M "
       "(lower-triangular),\n";
  if (counts) {
    s += "# C_i_b = accelerometers.C_i_b (body -> IMU), accelbench's M = M C_i_b. Readings y in counts "
         "(raw):\n";
    s += "# M in counts per m/s^2, bias in counts, noise density in counts/sqrt(Hz). Kalibr itself expects\n";
    s += "# m/s^2: correct the readings first (accelbench apply) or divide by the scale.\n";
  } else {
    s += "# C_i_b = accelerometers.C_i_b (body -> IMU), accelbench's M = M C_i_b. SI units.\n";
  }
  if (!calib::needs_known_poses(e.method))
    s += "# " + e.method + ": C_i_b is the triad's own frame, not a body mounting.\n";
  // Keys not estimated are left out (not .nan, not 0): Kalibr stops and asks for a missing key,
  // while a 0 random walk or noise density would be taken as measured.
  s += "# Not estimated, so left out: accelerometer_random_walk (a static calibration does not see it; "
       "measure\n";
  s += "# it with `accelbench allan` on a long static record)";
  double nd = std::nan("");
  if (rate_hz > 0 && !e.intervals.empty()) {
    // white noise: sd of samples in a static interval = N sqrt(f_s)
    double sum = 0;
    int n = 0;
    for (const auto& iv : e.intervals)
      for (int i = 0; i < 3; ++i) sum += iv.sd_mps2(i), ++n;
    nd = sum / n / std::sqrt(rate_hz);
  }
  if (!std::isfinite(nd)) s += ", accelerometer_noise_density (no sample rate or no static intervals)";
  if (!(rate_hz > 0)) s += ", update_rate (no sample rate: a pose table)";
  s += ".\n";
  s += "imu0:\n";
  s += "  model: scale-misalignment\n";
  s += "  rostopic: /imu0\n";
  if (rate_hz > 0) s += "  update_rate: " + yaml_num(rate_hz) + "\n";
  if (std::isfinite(nd))
    s += "  accelerometer_noise_density: " + yaml_num(nd) + "  # " + ru +
         "/sqrt(Hz), from the static intervals' sd (white noise)\n";
  s += "  accelerometers:\n";
  s += "    M: " + ymat(k.M_k) + (counts ? "  # counts per m/s^2\n" : "\n");
  s += "    C_i_b: " + ymat(k.C_i_b) + "\n";
  s += "    bias: " + yvec(e.linear->b_mps2) + "  # " + ru +
       " (not a Kalibr key: Kalibr estimates biases online)\n";
  return s;
}

std::string imu_tk_calibration(const model::LinearCalibration& c, ReadingsUnit unit,
                               const std::string& method) {
  const Mat3 A = c.M.inverse();  // imu_tk's T K
  for (int i = 0; i < 3; ++i)
    if (!(A(i, i) != 0.0) || !std::isfinite(A(i, i)))
      throw Error("imu_tk calibration: M^-1 has a zero diagonal entry: no T K split with a unit-diagonal T");
  Mat3 K = Mat3::Zero(), T;
  for (int j = 0; j < 3; ++j) K(j, j) = A(j, j);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) T(i, j) = i == j ? 1.0 : A(i, j) / A(j, j);
  const auto rows = [](const Mat3& m) {
    std::string r;
    for (int i = 0; i < 3; ++i) r += fmt::format("{} {} {}\n", m(i, 0), m(i, 1), m(i, 2));
    return r;
  };
  const bool counts = unit == ReadingsUnit::counts;
  std::string s = rows(T) + "\n" + rows(K) + "\n";
  for (int i = 0; i < 3; ++i) s += fmt::format("{}\n", c.b_mps2(i));
  s += "\n";
  s += "# imu_tk CalibratedTriad (accelbench " + version() + ", method " + method +
       "): X' = T K (X - B) with\n";
  s +=
      "# T the misalignment, K the scale and B the bias above (imu_tk's load reads those 21 numbers only).\n";
  s += counts ? "# Readings X in counts, X' in m/s^2: K in m/s^2 per count, B in counts.\n"
              : "# Readings X and X' in m/s^2: K dimensionless, B in m/s^2.\n";
  s += std::string("# readings_unit: ") + unit_label(unit) + "\n";
  s += "# method: " + method + "\n";
  return s;
}

CalibrationFile read_imu_tk_calibration(const std::string& path) {
  detail::LineReader in(path);
  std::vector<double> v;
  std::vector<std::string_view> f;
  std::string_view line;
  CalibrationFile cf;
  cf.format = "imu_tk";
  cf.method = "imu_tk";
  cf.unit_known = false;
  while (in.next(line)) {
    const std::string_view t = detail::trim(line);
    if (t.empty()) continue;
    if (t[0] == '#') {
      // accelbench's comments after the numbers
      for (const std::string_view key : {std::string_view("# readings_unit:"), std::string_view("# method:")})
        if (t.substr(0, key.size()) == key) {
          const std::string value(detail::trim(t.substr(key.size())));
          if (key == "# method:") {
            cf.method = value;
          } else {
            try {
              cf.unit = parse_readings_unit(value);
              cf.unit_known = true;
            } catch (const Error& ex) {
              throw Error(path + ":" + std::to_string(in.line_number()) + ": " + ex.what());
            }
          }
        }
      continue;
    }
    detail::split_fields(t, false, f);
    for (const auto& x : f) {
      double d = 0;
      if (detail::parse_number(x, d) != detail::NumberStatus::ok)
        throw Error(path + ":" + std::to_string(in.line_number()) + ": not an imu_tk calibration: '" +
                    detail::excerpt(x) + "' is not a finite number (expected 21 numbers: T 3x3, K 3x3, B 3)");
      if (v.size() == 21)
        throw Error(path + ":" + std::to_string(in.line_number()) +
                    ": more than 21 numbers: expected imu_tk's T 3x3, K 3x3, B 3");
      v.push_back(d);
    }
  }
  if (v.size() != 21)
    throw Error(path + ": not an imu_tk calibration: " + std::to_string(v.size()) +
                " numbers, expected 21 (misalignment T 3x3, scale K 3x3, bias B 3, row by row)");
  Mat3 T, K;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      T(i, j) = v[static_cast<std::size_t>(3 * i + j)];
      K(i, j) = v[static_cast<std::size_t>(9 + 3 * i + j)];
    }
  const Mat3 A = T * K;
  if (!(std::abs(A.determinant()) > 1e-300))
    throw Error(path + ": imu_tk calibration: T K is not invertible (a zero scale?)");
  cf.linear.M = A.inverse();
  cf.linear.b_mps2 = Vec3(v[18], v[19], v[20]);
  if (!cf.linear.M.allFinite()) throw Error(path + ": imu_tk calibration: T K is not invertible");
  return cf;
}

CalibrationFile read_calibration(const std::string& path) {
  char first = 0;
  {
    detail::LineReader in(path);
    std::string_view line;
    while (first == 0 && in.next(line)) {
      const std::string_view t = detail::trim(line);
      if (!t.empty()) first = t[0];
    }
  }
  if (first == '{') return read_result_json(path);
  return read_imu_tk_calibration(path);
}

CalibrationFile read_result_json(const std::string& path) {
  CalibrationFile f;
  try {
    f.json = json::parse(detail::read_small_file(path));
  } catch (const json::parse_error& ex) {
    throw Error(path + ": not a valid JSON result file (byte " + std::to_string(ex.byte) +
                "): " + detail::excerpt(ex.what(), 200));  // the parser quotes what it read: escaped
  }
  if (!f.json.is_object() || !f.json.contains("method"))
    throw Error(path + ": not an accelbench result file (no \"method\" key)");
  f.method = f.json["method"].is_string() ? f.json["method"].get<std::string>() : "";
  f.format = "accelbench";
  if (f.json.contains("units") && f.json["units"].is_object() && f.json["units"].contains("readings") &&
      f.json["units"]["readings"].is_string()) {
    try {
      f.unit = parse_readings_unit(f.json["units"]["readings"].get<std::string>());
    } catch (const Error& ex) {
      throw Error(path + ": key \"units.readings\": " + ex.what());
    }
  }
  if (!f.json.contains("linear"))
    throw Error(
        path + ": method '" + f.method +
        "' gives no triad correction (no \"linear\" key): use known_pose, pose_refine or orientation_free");
  try {
    const json& l = f.json["linear"];
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c)
        f.linear.M(r, c) =
            l.at("M").at(static_cast<std::size_t>(r)).at(static_cast<std::size_t>(c)).get<double>();
      f.linear.b_mps2(r) = l.at("bias").at(static_cast<std::size_t>(r)).get<double>();
    }
  } catch (const json::exception& ex) {
    throw Error(path + ": key \"linear\": expected {\"M\": 3x3 numbers, \"bias\": 3 numbers}: " + ex.what());
  }
  if (!f.linear.M.allFinite() || !f.linear.b_mps2.allFinite() || std::abs(f.linear.M.determinant()) < 1e-12)
    throw Error(path + ": key \"linear\": M must be finite and invertible, bias finite");
  return f;
}

std::string injected_yaml(const Scenario& sc, const model::SensorParams& p, const Vec3& turn_on,
                          std::uint64_t trial) {
  const model::LinearCalibration lin0 = model::linear_part(p.det);
  model::LinearCalibration lin = lin0;
  lin.b_mps2 += turn_on;
  const model::Intrinsic I = model::intrinsic_of(lin);
  const auto& d = p.det;
  std::string s;
  s += "# Parameters injected into trial " + std::to_string(trial) + " of scenario " + comment_text(sc.name) +
       " (SI units).\n";
  s += "# linear: the truth the 12-parameter estimators are compared on, y = M f_B + b with\n";
  s += "#   M = (I + M_dev) C_SB (rows = axes, f_B in body axes), b = K0 + turn-on bias of this trial.\n";
  s += "# intrinsic: the mount-invariant truth of orientation_free (gains, angles between axes, biases).\n";
  try {
    s += "scenario: " + yaml_scalar(sc.name) + "\n";
  } catch (const Error& ex) {
    throw Error(std::string("injected.yaml: the scenario's name: ") + ex.what());
  }
  s += "seed: " + std::to_string(sc.seed) + "\n";
  s += "trial: " + std::to_string(trial) + "\n";
  s += "gravity_mps2: " + yaml_num(sc.rig.gravity_mps2) + "\n";
  s += "convention: \"y = M f_B + b; M = (I + M_dev) C_SB, C_SB = exp([C_SB_rotvec_rad]x); b = K0 + "
       "turn_on_bias\"\n";
  s += "linear:\n";
  s += "  M: " + ymat(lin.M) + "\n";
  s += "  bias_mps2: " + yvec(lin.b_mps2) + "\n";
  s += "intrinsic:\n";
  s += "  gain: " + yvec(I.gain) + "\n";
  s += "  angle_xy_rad: " + yaml_num(I.angle_xy_rad) + "\n";
  s += "  angle_xz_rad: " + yaml_num(I.angle_xz_rad) + "\n";
  s += "  angle_yz_rad: " + yaml_num(I.angle_yz_rad) + "\n";
  s += "  bias_mps2: " + yvec(I.bias_mps2) + "\n";
  s += "deterministic:\n";
  s += "  K0_mps2: " + yvec(d.K0_mps2) + "\n";
  s += "  turn_on_bias_mps2: " + yvec(turn_on) + "\n";
  s += "  M_dev: " + ymat(d.M_dev) + "\n";
  s += "  C_SB_rotvec_rad: " + yvec(d.C_SB_rotvec_rad) + "\n";
  s += "  dK1_asym: " + yvec(d.dK1_asym) + "\n";
  s += "  K2_per_mps2: " + yvec(d.K2_per_mps2) + "\n";
  s += "  K3_per_mps2sq: " + yvec(d.K3_per_mps2sq) + "\n";
  s += "  Kip_per_mps2: " + yvec(d.Kip_per_mps2) + "\n";
  s += "  Kio_per_mps2: " + yvec(d.Kio_per_mps2) + "\n";
  s += "  TB_mps2_per_K: " + yvec(d.TB_mps2_per_K) + "\n";
  s += "  TSF_per_K: " + yvec(d.TSF_per_K) + "\n";
  s += "  theta0_c: " + yaml_num(d.theta0_c) + "\n";
  s += "  size_effect_r_B_m: [" + yvec(d.size_effect_r_B_m[0]) + ", " + yvec(d.size_effect_r_B_m[1]) + ", " +
       yvec(d.size_effect_r_B_m[2]) + "]\n";
  const auto& n = p.noise;
  s += "noise:\n";
  s += "  noise_density_mps2_rthz: " + yvec(n.noise_density_mps2_rthz) + "\n";
  s += "  bias_instability_mps2: " + yvec(n.bias_instability_mps2) + "\n";
  s += "  bias_instability_tau_s: " + yvec(n.bias_instability_tau_s) + "\n";
  s += "  random_walk_mps3_rthz: " + yvec(n.random_walk_mps3_rthz) + "\n";
  s += "  turn_on_bias_sd_mps2: " + yvec(n.turn_on_bias_sd_mps2) + "\n";
  s += "  spike_rate_hz: " + yaml_num(n.spike_rate_hz) + "\n";
  s += "  spike_size_mps2: " + yaml_num(n.spike_size_mps2) + "\n";
  const auto& a = p.acq;
  s += "acquisition:\n";
  s += "  sample_rate_hz: " + yaml_num(a.sample_rate_hz) + "\n";
  s += "  range_mps2: " + (std::isfinite(a.range_mps2) ? yaml_num(a.range_mps2) : std::string(".inf")) + "\n";
  s += "  resolution_mps2: " + yaml_num(a.resolution_mps2) + "\n";
  s += "  antialias_order: " + std::to_string(a.antialias_order) + "\n";
  s += "  antialias_bandwidth_hz: " + yaml_num(a.antialias_bandwidth_hz) + "\n";
  s += "  timestamp_jitter_s: " + yaml_num(a.timestamp_jitter_s) + "\n";
  s += "  drop_probability: " + yaml_num(a.drop_probability) + "\n";
  return s;
}

InjectedTruth read_injected_yaml(const std::string& path) {
  InjectedTruth t;
  try {
    const YAML::Node y = YAML::Load(detail::read_small_file(path));
    auto v3 = [](const YAML::Node& n) {
      return Vec3(n[0].as<double>(), n[1].as<double>(), n[2].as<double>());
    };
    t.scenario = y["scenario"].as<std::string>();
    t.seed = y["seed"].as<std::uint64_t>();
    t.trial = y["trial"].as<std::uint64_t>();
    t.gravity_mps2 = y["gravity_mps2"].as<double>();
    for (int r = 0; r < 3; ++r) t.linear.M.row(r) = v3(y["linear"]["M"][r]).transpose();
    t.linear.b_mps2 = v3(y["linear"]["bias_mps2"]);
    t.intrinsic = model::intrinsic_of(t.linear);
    t.K2_per_mps2 = v3(y["deterministic"]["K2_per_mps2"]);
    t.K3_per_mps2sq = v3(y["deterministic"]["K3_per_mps2sq"]);
    t.Kip_per_mps2 = v3(y["deterministic"]["Kip_per_mps2"]);
    t.Kio_per_mps2 = v3(y["deterministic"]["Kio_per_mps2"]);
    if (y["deterministic"]["dK1_asym"]) t.dK1_asym = v3(y["deterministic"]["dK1_asym"]);
    if (const YAML::Node n = y["noise"]) {
      const auto opt = [&](const char* key, std::optional<Vec3>& out) {
        if (n[key]) out = v3(n[key]);
      };
      opt("noise_density_mps2_rthz", t.noise_density_mps2_rthz);
      opt("bias_instability_mps2", t.bias_instability_mps2);
      opt("bias_instability_tau_s", t.bias_instability_tau_s);
      opt("random_walk_mps3_rthz", t.random_walk_mps3_rthz);
    }
  } catch (const YAML::Exception& ex) {
    throw Error(path + ": not an injected.yaml (line " + std::to_string(ex.mark.line + 1) + "): " + ex.msg);
  }
  return t;
}

std::vector<std::optional<double>> injected_values(const InjectedTruth& t, const calib::Estimate& e,
                                                   int axis) {
  const Mat3& M = t.linear.M;
  const Vec3& b = t.linear.b_mps2;
  if (axis < 0)
    for (const auto& note : e.notes) {
      std::smatch m;
      static const std::regex re("^axis ([0-2])\\b.*");
      if (std::regex_match(note, m, re)) axis = std::stoi(m[1].str());
    }
  const auto letter = [](char c) {
    return c == 'x' ? 0 : c == 'y' ? 1 : c == 'z' ? 2 : (c >= '0' && c <= '2') ? c - '0' : -1;
  };
  std::vector<std::optional<double>> out;
  for (const auto& n : e.names) {
    std::optional<double> v;
    std::smatch m;
    static const std::regex re_M("^M([0-2])([0-2])$"), re_b("^b([0-2])$"), re_gain("^gain([0-2])$"),
        re_kb("^(k|b|alpha)_([xyz])$"), re_K("^(K0|K1|K2|K3|Kip|Kio|dK1)_([xyz0-2])$"),
        re_noise("^(N|B|tau|K)_([xyz])$");
    if (std::regex_match(n, m, re_M))
      v = M(std::stoi(m[1].str()), std::stoi(m[2].str()));
    else if (std::regex_match(n, m, re_b))
      v = b(std::stoi(m[1].str()));
    else if (std::regex_match(n, m, re_gain))
      v = t.intrinsic.gain(std::stoi(m[1].str()));
    else if (n == "angle_xy")
      v = t.intrinsic.angle_xy_rad;
    else if (n == "angle_xz")
      v = t.intrinsic.angle_xz_rad;
    else if (n == "angle_yz")
      v = t.intrinsic.angle_yz_rad;
    else if ((n == "k" || n == "b") && axis >= 0)
      v = n == "k" ? M(axis, axis) : b(axis);
    else if (std::regex_match(n, m, re_kb)) {
      // planar_four: axis i with its plane partner j (the other named axis of the estimate)
      const int i = letter(m[2].str()[0]);
      int j = -1;
      for (const auto& o : e.names)
        if (o.size() == 3 && o.rfind("k_", 0) == 0 && letter(o[2]) != i) j = letter(o[2]);
      const std::string what = m[1].str();
      if (what == "b")
        v = b(i);
      else if (j >= 0 && what == "k")
        v = std::hypot(M(i, i), M(i, j));
      else if (j >= 0)
        v = std::atan2(M(i, j), M(i, i));
    } else if (std::regex_match(n, m, re_K)) {
      const int i = letter(m[2].str()[0]);
      const std::string what = m[1].str();
      const double K1 = M.row(i).norm();
      if (what == "K0")
        v = b(i);
      else if (what == "K1")
        v = K1;
      else if (what == "K2")
        v = t.K2_per_mps2(i);
      else if (what == "K3")
        v = t.K3_per_mps2sq(i);
      else if (what == "Kip")
        v = t.Kip_per_mps2(i);
      else if (what == "Kio")
        v = t.Kio_per_mps2(i);
      else if (what == "dK1")
        v = t.dK1_asym(i);
    } else if (std::regex_match(n, m, re_noise) && e.method == "noise") {
      const int i = letter(m[2].str()[0]);
      const std::string what = m[1].str();
      const std::optional<Vec3>& src = what == "N"     ? t.noise_density_mps2_rthz
                                       : what == "B"   ? t.bias_instability_mps2
                                       : what == "tau" ? t.bias_instability_tau_s
                                                       : t.random_walk_mps3_rthz;
      if (src) v = (*src)(i);
    }
    out.push_back(v);
  }
  return out;
}

}  // namespace accelbench::study
