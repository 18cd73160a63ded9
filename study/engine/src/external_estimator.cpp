#include "accelbench/study/engine/external_estimator.hpp"

#include <fmt/format.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "accelbench/model/types.hpp"
#include "accelbench/study/engine/summary.hpp"
#include "accelbench/study/io/writers.hpp"
#include "accelbench/study/sys/progress.hpp"
#include "accelbench/study/sys/quote.hpp"
#include "accelbench/study/sys/subprocess.hpp"

namespace accelbench::study {

namespace fs = std::filesystem;

namespace {

// Substitutes each {name} of text by its raw value; an unknown name or an unclosed '{' is an Error
// naming command.
std::string substitute(const std::string& command, const std::string& text,
                       const std::vector<std::pair<std::string, std::string>>& values) {
  std::string out;
  for (std::size_t i = 0; i < text.size(); ++i) {
    if (text[i] != '{') {
      out += text[i];
      continue;
    }
    const auto close = text.find('}', i);
    if (close == std::string::npos)
      throw Error("external command '" + printable(command) + "': unclosed '{'");
    const std::string key = text.substr(i + 1, close - i - 1);
    bool found = false;
    for (const auto& [k, v] : values)
      if (k == key) {
        out += v;
        found = true;
      }
    if (!found) {
      std::string list;
      for (const auto& [k, v] : values) list += (list.empty() ? "{" : ", {") + k + "}";
      throw Error("external command '" + printable(command) + "': unknown placeholder {" + printable(key) +
                  "} (known: " + list + ")");
    }
    i = close;
  }
  return out;
}

const std::vector<std::pair<std::string, std::string>>& blank_values() {
  static const std::vector<std::pair<std::string, std::string>> v = {
      {"readings", ""}, {"schedule", ""}, {"out", ""}, {"trial", ""}, {"seed", ""}, {"dir", ""}};
  return v;
}

}  // namespace

std::vector<std::string> external_argv(const ExternalEstimatorSpec& spec,
                                       const std::vector<std::pair<std::string, std::string>>& values) {
  std::vector<std::string> argv;
  // Split first, substitute after: a value is never split or parsed again.
  for (const std::string& word : split_command_words(spec.command))
    argv.push_back(substitute(spec.command, word, values));
  if (argv.empty()) throw Error("external command '" + printable(spec.command) + "' is empty");
  return argv;
}

std::vector<std::string> external_programs(const CalibrationConfig& calibration,
                                           const std::vector<std::string>& methods) {
  std::vector<std::string> lines;
  for (const std::string& m : methods.empty() ? calibration.methods : methods) {
    if (m.rfind("external:", 0) != 0) continue;
    for (const ExternalEstimatorSpec& x : calibration.external) {
      if (x.name != m.substr(9) && x.name != m) continue;
      std::string program;
      try {
        const auto words = split_command_words(x.command);
        program = words.empty() ? std::string() : words.front();
      } catch (const Error&) {
        program = "(a command that cannot be split into words)";
      }
      lines.push_back(fmt::format("'{}' runs '{}' (calibration.external '{}', by argv: {})", printable(m),
                                  printable(program), printable(x.name), printable(x.command)));
      break;
    }
  }
  return lines;
}

void require_external_consent(const CalibrationConfig& calibration, const std::vector<std::string>& methods,
                              bool allowed, const std::string& what) {
  if (allowed) return;
  const auto lines = external_programs(calibration, methods);
  if (lines.empty()) return;
  std::string list;
  for (const auto& l : lines) list += "\n  " + l;
  throw Error(
      fmt::format("{}: the scenario names external estimator programs, which run only with your "
                  "consent:{}\nRead the commands, then give --allow-external to run them",
                  what, list));
}

namespace {

double num(const nlohmann::json& j, const std::string& what) {
  if (!j.is_number()) throw Error("result: " + what + " is not a number");
  return j.get<double>();
}

void add(calib::Estimate& e, std::vector<double>& vals, std::vector<double>& ses, const std::string& name,
         double v, double se) {
  e.names.push_back(name);
  vals.push_back(v);
  ses.push_back(se);
}

}  // namespace

calib::Estimate parse_external_result(const nlohmann::json& j, const std::string& method) {
  if (!j.is_object()) throw Error("result is not a JSON object");
  calib::Estimate e;
  e.method = method;
  std::vector<double> vals, ses;
  const nlohmann::json* P = j.contains("parameters") ? &j["parameters"] : nullptr;
  const nlohmann::json* S = j.contains("std_errors") ? &j["std_errors"] : nullptr;
  // Standard error at a path of keys / indices; NaN where absent.
  const auto step = [](const nlohmann::json* cur, const auto& key) -> const nlohmann::json* {
    if (!cur) return nullptr;
    if constexpr (std::is_integral_v<std::decay_t<decltype(key)>>) {
      if (!cur->is_array() || cur->size() <= static_cast<std::size_t>(key)) return nullptr;
      return &(*cur)[static_cast<std::size_t>(key)];
    } else {
      if (!cur->is_object() || !cur->contains(key)) return nullptr;
      return &(*cur)[key];
    }
  };
  const auto value_of = [](const nlohmann::json* cur) {
    return cur && cur->is_number() ? cur->get<double>() : kNaN;
  };
  const auto se_at = [&](const nlohmann::json* s0, const auto& k1, const auto& k2) {
    return value_of(step(step(s0, k1), k2));
  };
  const auto se_at1 = [&](const nlohmann::json* s0, int k1) { return value_of(step(s0, k1)); };
  if (P && P->is_object() && P->contains("M") && P->contains("bias")) {
    const auto& M = (*P)["M"];
    const auto& b = (*P)["bias"];
    if (!M.is_array() || M.size() != 3) throw Error("result: parameters.M is not a 3×3 array");
    if (!b.is_array() || b.size() != 3) throw Error("result: parameters.bias is not a 3-array");
    const nlohmann::json* SM = S && S->contains("M") ? &(*S)["M"] : nullptr;
    const nlohmann::json* Sb = S && S->contains("bias") ? &(*S)["bias"] : nullptr;
    for (int r = 0; r < 3; ++r) {
      if (!M[static_cast<std::size_t>(r)].is_array() || M[static_cast<std::size_t>(r)].size() != 3)
        throw Error("result: parameters.M is not a 3×3 array");
      for (int c = 0; c < 3; ++c)
        add(e, vals, ses, fmt::format("M{}{}", r, c),
            num(M[static_cast<std::size_t>(r)][static_cast<std::size_t>(c)],
                fmt::format("parameters.M[{}][{}]", r, c)),
            se_at(SM, r, c));
    }
    for (int i = 0; i < 3; ++i)
      add(e, vals, ses, fmt::format("b{}", i),
          num(b[static_cast<std::size_t>(i)], fmt::format("parameters.bias[{}]", i)), se_at1(Sb, i));
  } else if (j.contains("intrinsic") && j["intrinsic"].is_object() &&
             !(P && P->is_object() && !P->empty() && (*P).begin().value().is_number())) {
    const auto& I = j["intrinsic"];
    const nlohmann::json* SI = j.contains("intrinsic_std_errors") ? &j["intrinsic_std_errors"] : nullptr;
    if (!I.contains("gain") || !I.contains("bias") || !I.contains("axis_angles_deg"))
      throw Error("result: intrinsic needs gain, axis_angles_deg and bias");
    for (int i = 0; i < 3; ++i)
      add(e, vals, ses, fmt::format("gain{}", i),
          num(I["gain"].at(static_cast<std::size_t>(i)), "intrinsic.gain"), se_at(SI, "gain", i));
    for (const char* a : {"xy", "xz", "yz"})
      add(e, vals, ses, std::string("angle_") + a,
          num(I["axis_angles_deg"].at(a), "intrinsic.axis_angles_deg") * units::kDegToRad,
          se_at(SI, "axis_angles_deg", a) * units::kDegToRad);
    for (int i = 0; i < 3; ++i)
      add(e, vals, ses, fmt::format("b{}", i),
          num(I["bias"].at(static_cast<std::size_t>(i)), "intrinsic.bias"), se_at(SI, "bias", i));
  } else if (P && P->is_object() && !P->empty()) {
    for (const auto& [k, v] : P->items()) {
      double se = kNaN;
      if (S && S->is_object() && S->contains(k) && (*S)[k].is_number()) se = (*S)[k].get<double>();
      add(e, vals, ses, k, num(v, "parameters." + k), se);
    }
  } else {
    throw Error("result has neither parameters {M, bias}, intrinsic, nor a flat parameters map");
  }
  const auto n = static_cast<Eigen::Index>(vals.size());
  e.values = Eigen::Map<Eigen::VectorXd>(vals.data(), n);
  e.covariance = Eigen::MatrixXd::Zero(n, n);
  bool full = false;
  if (j.contains("covariance") && j["covariance"].is_object()) {
    const auto& c = j["covariance"];
    if (c.contains("order") && c.contains("matrix") && c["order"].is_array() && c["matrix"].is_array()) {
      std::vector<int> map;
      for (const auto& o : c["order"]) map.push_back(o.is_string() ? e.index(o.get<std::string>()) : -1);
      const auto& m = c["matrix"];
      if (m.size() == map.size()) {
        full = true;
        for (std::size_t r = 0; r < map.size(); ++r) {
          if (!m[r].is_array() || m[r].size() != map.size()) {
            full = false;
            break;
          }
          for (std::size_t q = 0; q < map.size(); ++q)
            if (map[r] >= 0 && map[q] >= 0) e.covariance(map[r], map[q]) = num(m[r][q], "covariance.matrix");
        }
      }
    }
  }
  if (!full) {
    e.covariance.setZero();
    for (Eigen::Index i = 0; i < n; ++i) {
      const double se = ses[static_cast<std::size_t>(i)];
      e.covariance(i, i) = std::isfinite(se) ? se * se : kNaN;
    }
  }
  return e;
}

void write_euroc_readings(const std::string& path, const model::Readings& r) {
  std::ofstream out(path, std::ios::binary);
  out << euroc_csv(r);
  if (!out) throw Error("cannot write '" + path + "'");
}

namespace {

class External final : public Estimator {
 public:
  External(std::string name, ExternalEstimatorSpec spec, double timeout_s)
      : name_(std::move(name)), spec_(std::move(spec)), timeout_s_(timeout_s) {}
  std::string name() const override { return name_; }
  bool known_poses() const override { return true; }
  // A program that reports only the intrinsic set is treated as orientation-free.
  bool bound_with_known_poses(bool intrinsic_set) const override { return !intrinsic_set; }
  calib::Estimate estimate(const calib::CalibInput&) const override {
    throw Error(name_ + ": an external estimator needs the trial's readings (run it in a study)");
  }
  calib::Estimate run_trial(const TrialContext& ctx) const override {
    // One directory per method and trial; the method's name is the scenario's text.
    const fs::path dir = fs::path(ctx.work_dir) / file_name_component(name_) / std::to_string(ctx.trial);
    fs::create_directories(dir);
    const std::string readings = (dir / "imu0.csv").string(), schedule = (dir / "schedule.json").string(),
                      out = (dir / "result.json").string(), log = (dir / "log.txt").string();
    write_euroc_readings(readings, ctx.readings);
    nlohmann::ordered_json sj;
    sj["gravity_mps2"] = ctx.gravity_mps2;
    sj["poses"] = nlohmann::ordered_json::array();
    for (const auto& p : ctx.nominal.poses)
      sj["poses"].push_back({{"up_B", {p.up_B.x(), p.up_B.y(), p.up_B.z()}},
                             {"dwell_start_ns", p.dwell_start_ns},
                             {"dwell_end_ns", p.dwell_end_ns}});
    std::ofstream(schedule) << sj.dump(1) << '\n';
    const std::vector<std::string> argv = external_argv(spec_, {{"readings", readings},
                                                                {"schedule", schedule},
                                                                {"out", out},
                                                                {"trial", std::to_string(ctx.trial)},
                                                                {"seed", std::to_string(ctx.seed)},
                                                                {"dir", dir.string()}});
    SubprocessOptions options;
    options.timeout_s = timeout_s_;  // then SIGKILL at once, as the reason below says
    options.log_path = log;
    options.stop = ctx.stop;
    const SubprocessResult po = run_subprocess(argv, options);
    std::error_code ec;
    if (po.interrupted) {
      // Not a result: the trial runs again when the study is resumed.
      fs::remove_all(dir, ec);
      throw Interrupted(name_ + ": interrupted");
    }
    const auto tail = [&] {
      std::ifstream in(log);
      std::stringstream ss;
      ss << in.rdbuf();
      std::string t = ss.str();
      if (t.size() > 200) t = "…" + t.substr(t.size() - 200);
      for (char& ch : t)
        if (ch == '\n' || ch == '\r') ch = ' ';
      return t;
    };
    std::string reason;
    if (!po.started())
      reason = "cannot start '" + printable(argv[0]) + "': " + po.start_error;
    else if (po.timed_out)
      reason = fmt::format("timeout: killed after {:g} s", timeout_s_);
    else if (po.signal)
      reason = fmt::format("crashed: killed by signal {} ({})", po.signal, strsignal(po.signal));
    else if (po.exit_code != 0)
      reason = fmt::format("exit status {}: {}", po.exit_code, tail());
    if (!reason.empty()) throw Error(reason);
    calib::Estimate e;
    try {
      std::ifstream in(out);
      if (!in) throw Error("no result file written");
      nlohmann::json j;
      try {
        j = nlohmann::json::parse(in);
      } catch (const std::exception& ex) {
        throw Error(std::string("not valid JSON: ") + ex.what());
      }
      e = parse_external_result(j, name_);
    } catch (const Error& ex) {
      throw Error(std::string("unreadable output: ") + ex.what());
    }
    fs::remove_all(dir, ec);
    return e;
  }

 private:
  std::string name_;
  ExternalEstimatorSpec spec_;
  double timeout_s_;
};

}  // namespace

std::shared_ptr<const Estimator> make_external_estimator(const std::string& name,
                                                         const ExternalEstimatorSpec& spec,
                                                         double timeout_s) {
  if (!(timeout_s > 0))
    throw Error(fmt::format("external estimator '{}': timeout {} s must be positive", name, timeout_s));
  // Validate the words and placeholders once, up front, so a typo fails the run and not every trial.
  external_argv(spec, blank_values());
  return std::make_shared<External>(name, spec, timeout_s);
}

std::shared_ptr<const Estimator> external_estimator_for(const std::string& method,
                                                        const std::vector<ExternalEstimatorSpec>& external,
                                                        double timeout_s) {
  if (method.rfind("external:", 0) != 0) return nullptr;
  const std::string short_name = method.substr(9);
  for (const ExternalEstimatorSpec& x : external)
    if (x.name == short_name || x.name == method) return make_external_estimator(method, x, timeout_s);
  std::string list;
  for (const ExternalEstimatorSpec& x : external) list += (list.empty() ? "" : ", ") + x.name;
  throw Error("method '" + method + "': no external estimator '" + short_name +
              "' in the scenario's calibration.external (" +
              (list.empty() ? "none defined" : "defined: " + list) + ")");
}

}  // namespace accelbench::study
