#include "accelbench/study/engine/summary.hpp"

#include <fmt/format.h>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>

#include "accelbench/model/types.hpp"

namespace accelbench::study {

void ParamStats::add(const ParamResult& p) {
  if (!std::isfinite(p.error)) return;
  ++n;
  const double dn = static_cast<double>(n);
  const double d = p.error - err_mean;
  err_mean += d / dn;
  err_m2 += d * (p.error - err_mean);
  err_sq_sum += p.error * p.error;
  truth_mean += (p.truth - truth_mean) / dn;
  if (std::isfinite(p.std_error)) {
    ++se_n;
    se_sq_sum += p.std_error * p.std_error;
    if (std::abs(p.error) <= kZ95 * p.std_error) ++covered;
  }
  if (std::isfinite(p.crlb_sd)) {
    ++crlb_n;
    crlb_var_sum += p.crlb_sd * p.crlb_sd;
  }
}

SummaryAccumulator::SummaryAccumulator(std::vector<std::string> method_order) {
  for (auto& m : method_order) method(m);
}

MethodStats& SummaryAccumulator::method(const std::string& name) {
  for (auto& m : methods_)
    if (m.method == name) return m;
  methods_.push_back(MethodStats{});
  methods_.back().method = name;
  return methods_.back();
}

void SummaryAccumulator::add(const TrialResult& t) {
  if (trials_ > 0 && t.trial <= last_trial_)
    throw Error(fmt::format("summary: trial {} added after trial {} (trials must come in increasing order)",
                            t.trial, last_trial_));
  last_trial_ = t.trial;
  ++trials_;
  for (const auto& r : t.methods) {
    MethodStats& m = method(r.method);
    ++m.trials;
    if (!r.ok) {
      ++m.failures;
      ++m.failure_reasons[r.reason];
      continue;
    }
    std::size_t dof = 0;
    for (const auto& p : r.params) {
      auto it = m.params.find(p.name);
      if (it == m.params.end()) {
        m.order.push_back(p.name);
        it = m.params.emplace(p.name, ParamStats{}).first;
      }
      it->second.add(p);
      if (std::isfinite(p.error)) ++dof;
    }
    if (std::isfinite(r.nees)) {
      m.nees_sum += r.nees;
      ++m.nees_n;
      m.nees_dof = dof;
    }
  }
}

nlohmann::ordered_json SummaryAccumulator::methods_json() const {
  nlohmann::ordered_json out = nlohmann::ordered_json::object();
  for (const auto& m : methods_) {
    nlohmann::ordered_json mj;
    mj["trials"] = m.trials;
    mj["failures"] = m.failures;
    nlohmann::ordered_json reasons = nlohmann::ordered_json::object();
    for (const auto& [r, c] : m.failure_reasons) reasons[r] = c;
    mj["failure_reasons"] = reasons;
    mj["nees_mean"] = json_number(m.nees_n ? m.nees_sum / static_cast<double>(m.nees_n) : kNaN);
    mj["nees_dof"] = m.nees_dof;
    nlohmann::ordered_json pj = nlohmann::ordered_json::object();
    for (const auto& name : m.order) {
      const ParamStats& s = m.params.at(name);
      const double n = static_cast<double>(s.n);
      const double rmse = s.n ? std::sqrt(s.err_sq_sum / n) : kNaN;
      const double sd = s.n > 1 ? std::sqrt(s.err_m2 / (n - 1.0)) : kNaN;
      const double crlb = s.crlb_n ? std::sqrt(s.crlb_var_sum / static_cast<double>(s.crlb_n)) : kNaN;
      nlohmann::ordered_json p;
      p["n"] = s.n;
      p["truth_mean"] = json_number(s.n ? s.truth_mean : kNaN);
      p["mean_error"] = json_number(s.n ? s.err_mean : kNaN);
      p["sd_error"] = json_number(sd);
      p["rmse"] = json_number(rmse);
      p["crlb_sd"] = json_number(crlb);
      p["efficiency"] = json_number(crlb > 0 ? rmse / crlb : kNaN);
      p["coverage95"] =
          json_number(s.se_n ? static_cast<double>(s.covered) / static_cast<double>(s.se_n) : kNaN);
      p["se_rms"] = json_number(s.se_n ? std::sqrt(s.se_sq_sum / static_cast<double>(s.se_n)) : kNaN);
      pj[name] = p;
    }
    mj["parameters"] = pj;
    out[m.method] = mj;
  }
  return out;
}

}  // namespace accelbench::study
