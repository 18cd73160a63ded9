#include "accelbench/study/engine/summary_json.hpp"

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>

#include "accelbench/model/types.hpp"
#include "accelbench/study/sys/atomic_write.hpp"
#include "accelbench/study/sys/version.hpp"

namespace accelbench::study {

std::string summary_fidelity(const nlohmann::ordered_json& summary) {
  return summary.value("fidelity", std::string("sample"));
}

nlohmann::ordered_json build_summary(const SummaryAccumulator& acc, const RunInfo& info) {
  nlohmann::ordered_json j;
  j["complete"] = info.complete;
  j["accelbench_version"] = version();
  j["scenario_name"] = info.scenario_name;
  j["seed"] = info.seed;
  j["trials"] = acc.trials();
  j["trials_requested"] = info.trials_requested;
  j["trial_begin"] = info.trial_begin;
  j["trial_end"] = info.trial_begin + info.trials_done;
  if (!info.shard.whole()) {
    j["shard"] = {{"index", info.shard.index},
                  {"count", info.shard.count},
                  {"trial_begin", info.shard.begin(info.trials_requested)},
                  {"trial_end", info.shard.end(info.trials_requested)}};
  }
  j["fidelity"] = info.fidelity;
  j["threads"] = info.threads;
  j["wall_s"] = info.wall_s;
  j["trials_per_second"] = info.wall_s > 0 ? static_cast<double>(acc.trials()) / info.wall_s : 0.0;
  auto methods = acc.methods_json();
  j["methods"] = methods;
  nlohmann::ordered_json crlb;
  crlb["model"] =
      !info.crlb_model.empty()
          ? info.crlb_model
          : "white-noise Fisher information of the static-interval means at each trial's true parameters; "
            "sample counts of the intervals each estimator was given; known-pose methods: 12 linear "
            "parameters "
            "(intrinsic set through the Jacobian); orientation-free methods: intrinsic set with the pose "
            "directions as nuisance parameters (Schur complement). crlb_sd = sqrt(mean over trials of the "
            "bound's "
            "variance), efficiency = rmse / crlb_sd";
  // The study's caveats: every method's, first-seen order; is_bound when no method has any.
  std::vector<std::string> caveats;
  nlohmann::ordered_json by_method = nlohmann::ordered_json::object();
  for (std::size_t k = 0; k < info.methods.size() && k < info.method_caveats.size(); ++k) {
    const auto& mc = info.method_caveats[k];
    by_method[info.methods[k]] = {{"is_bound", mc.empty()}, {"caveats", mc}};
    for (const auto& c : mc)
      if (std::find(caveats.begin(), caveats.end(), c) == caveats.end()) caveats.push_back(c);
  }
  crlb["is_bound"] = caveats.empty();
  crlb["caveats"] = caveats;
  if (!caveats.empty())
    crlb["note"] =
        "the sensor has terms a method's bound does not model (crlb.methods says which method): for "
        "that method crlb_sd is the white-noise figure of its own model, not a bound, and efficiency "
        "may be below 1";
  crlb["methods"] = by_method;
  j["crlb"] = crlb;
  j["scenario"] = info.resolved;
  j["timing"] = info.timing;
  return j;
}

nlohmann::ordered_json read_summary(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw Error("cannot read '" + path + "'");
  std::stringstream ss;
  ss << in.rdbuf();
  try {
    return nlohmann::ordered_json::parse(ss.str());
  } catch (const std::exception& e) {
    throw Error("'" + path + "' is not valid JSON: " + e.what());
  }
}

}  // namespace accelbench::study
