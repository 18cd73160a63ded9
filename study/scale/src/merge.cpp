#include "accelbench/study/scale/merge.hpp"

#include <fmt/format.h>

#include <filesystem>
#include <fstream>
#include <map>

#include "accelbench/model/types.hpp"
#include "accelbench/study/engine/summary.hpp"
#include "accelbench/study/engine/summary_json.hpp"
#include "accelbench/study/io/outputs.hpp"
#include "accelbench/study/sys/atomic_write.hpp"
#include "accelbench/study/sys/output_dir.hpp"

namespace accelbench::study {

namespace fs = std::filesystem;

namespace {

struct Shard {
  std::string dir;
  nlohmann::ordered_json summary;
  int index = 1, count = 1;
  std::uint64_t begin = 0, end = 0;
  std::string label() const { return fmt::format("shard {}/{} ({})", index, count, dir); }
};

std::string show(const nlohmann::ordered_json& j) {
  std::string s = j.dump();
  return s.size() > 80 ? s.substr(0, 77) + "..." : s;
}

}  // namespace

MergeResult merge_shards(const std::vector<std::string>& dirs, const std::string& out_dir, bool force) {
  if (dirs.empty()) throw Error("merge: no shard directories given");
  std::vector<Shard> shards;
  std::vector<std::string> failed;
  for (const auto& d : dirs) {
    const fs::path sp = fs::path(d) / "summary.json";
    if (!fs::exists(sp)) {
      failed.push_back(fmt::format("{}: no summary.json (the shard failed or never ran)", d));
      continue;
    }
    Shard s;
    s.dir = d;
    s.summary = read_summary(sp.string());
    const auto& j = s.summary;
    for (const char* k :
         {"complete", "seed", "trials", "trials_requested", "accelbench_version", "scenario", "methods"})
      if (!j.contains(k))
        throw Error(
            fmt::format("merge: {} has no '{}' (not a summary.json of accelbench run)", sp.string(), k));
    if (j.contains("shard")) {
      s.index = j["shard"].at("index").get<int>();
      s.count = j["shard"].at("count").get<int>();
    }
    const auto req = j["trials_requested"].get<std::uint64_t>();
    s.begin = j.contains("shard") ? j["shard"].at("trial_begin").get<std::uint64_t>() : 0;
    s.end = j.contains("shard") ? j["shard"].at("trial_end").get<std::uint64_t>() : req;
    if (!j["complete"].get<bool>())
      failed.push_back(fmt::format("{}: incomplete ({} of {} trials; it failed or was interrupted)",
                                   s.label(), j["trials"].get<std::uint64_t>(), s.end - s.begin));
    if (!fs::exists(fs::path(d) / "trials.csv"))
      failed.push_back(fmt::format("{}: no trials.csv", s.label()));
    shards.push_back(std::move(s));
  }
  if (!failed.empty()) {
    std::string msg = "merge: refusing, shard(s) did not complete:";
    for (const auto& f : failed) msg += "\n  " + f;
    throw Error(msg);
  }
  const Shard& ref = shards.front();
  for (const auto& s : shards) {
    const auto differ = [&](const char* what, const nlohmann::ordered_json& a,
                            const nlohmann::ordered_json& b) {
      if (a != b)
        throw Error(fmt::format("merge: {} and {} have different {}: {} vs {}", ref.label(), s.label(), what,
                                show(a), show(b)));
    };
    differ("accelbench versions", ref.summary["accelbench_version"], s.summary["accelbench_version"]);
    differ("seeds", ref.summary["seed"], s.summary["seed"]);
    differ("fidelities", summary_fidelity(ref.summary), summary_fidelity(s.summary));
    differ("trial counts (trials_requested)", ref.summary["trials_requested"], s.summary["trials_requested"]);
    if (ref.summary["scenario"] != s.summary["scenario"]) {
      std::string key = "?";
      const auto& a = ref.summary["scenario"];
      const auto& b = s.summary["scenario"];
      const auto diff = nlohmann::json::diff(nlohmann::json(a), nlohmann::json(b));
      if (!diff.empty()) key = diff[0].value("path", "?");
      throw Error(fmt::format("merge: {} and {} are of different scenarios (first difference at {})",
                              ref.label(), s.label(), key));
    }
    if (s.count != ref.count)
      throw Error(fmt::format("merge: {} and {} have different shard counts ({} vs {})", ref.label(),
                              s.label(), ref.count, s.count));
  }
  std::map<int, const Shard*> by_index;
  for (const auto& s : shards) {
    auto [it, fresh] = by_index.emplace(s.index, &s);
    if (!fresh)
      throw Error(
          fmt::format("merge: shard {}/{} given twice: {} and {}", s.index, s.count, it->second->dir, s.dir));
  }
  std::string missing;
  for (int i = 1; i <= ref.count; ++i)
    if (!by_index.count(i)) missing += (missing.empty() ? "" : ", ") + fmt::format("{}/{}", i, ref.count);
  if (!missing.empty()) throw Error("merge: missing shard(s) " + missing);

  MergeResult res;
  res.trials_path = (fs::path(out_dir) / "trials.csv").string();
  res.summary_path = (fs::path(out_dir) / "summary.json").string();
  OutputDirOptions od;
  for (const auto& s : shards) {
    std::error_code ec;
    if (fs::exists(res.trials_path, ec) &&
        fs::equivalent(fs::path(s.dir) / "trials.csv", res.trials_path, ec))
      throw Error("merge: --out " + out_dir + " is one of the shards");
    od.inputs.push_back((fs::path(s.dir) / "trials.csv").string());
    od.inputs.push_back((fs::path(s.dir) / "summary.json").string());
  }
  std::vector<std::string> method_names;
  for (const auto& [m, _] : ref.summary["methods"].items()) method_names.push_back(m);
  od.identity = nlohmann::json{{"scenario", ref.summary["scenario"]},
                               {"seed", ref.summary["seed"]},
                               {"trials", ref.summary["trials_requested"]},
                               {"methods", method_names},
                               {"shards", ref.count},
                               {"fidelity", summary_fidelity(ref.summary)},
                               {"version", ref.summary["accelbench_version"]}}
                    .dump();
  od.force = force;
  const OutputDir out(out_dir, merge_outputs(), od);
  std::vector<std::string> order;
  for (const auto& [m, _] : ref.summary["methods"].items()) order.push_back(m);
  SummaryAccumulator acc(order);
  RunInfo info;
  info.fidelity = summary_fidelity(ref.summary);
  double wall = 0;
  int threads = 1;
  nlohmann::ordered_json shard_wall = nlohmann::ordered_json::array();
  {
    TrialsCsvWriter out(res.trials_path);
    for (const auto& entry : by_index) {
      const auto& s = entry.second;  // a plain reference: clang 14 cannot capture a structured binding
      const std::string csv = (fs::path(s->dir) / "trials.csv").string();
      std::uint64_t expect = s->begin;
      const std::uint64_t n = read_trials_csv(csv, [&](const TrialResult& t) {
        if (t.trial != expect)
          throw Error(fmt::format("merge: {} trials.csv has trial {} where trial {} was expected", s->label(),
                                  t.trial, expect));
        ++expect;
        out.write(t);
        acc.add(t);
      });
      if (s->begin + n != s->end)
        throw Error(fmt::format("merge: {} trials.csv has {} trials, its summary covers {}", s->label(), n,
                                s->end - s->begin));
      wall += s->summary.value("wall_s", 0.0);
      threads = std::max(threads, s->summary.value("threads", 1));
      shard_wall.push_back(s->summary.value("wall_s", 0.0));
    }
    out.flush();
  }
  info.complete = true;
  info.seed = ref.summary["seed"].get<std::uint64_t>();
  info.trials_requested = ref.summary["trials_requested"].get<std::uint64_t>();
  info.trial_begin = 0;
  info.trials_done = acc.trials();
  info.threads = threads;
  info.wall_s = wall;
  info.scenario_name = ref.summary.value("scenario_name", "");
  info.resolved = nlohmann::json(ref.summary["scenario"]);
  // Each method's caveats as the shards wrote them (crlb.methods; a summary without it: the
  // study's caveats for every method).
  const auto strings = [&](const nlohmann::json& list, const std::string& key) {
    std::vector<std::string> out;
    if (!list.is_array()) throw Error("merge: " + ref.dir + "/summary.json " + key + ": expected a list");
    for (const auto& c : list) {
      if (!c.is_string())
        throw Error("merge: " + ref.dir + "/summary.json " + key + ": expected strings, got " + c.dump());
      out.push_back(c.get<std::string>());
    }
    return out;
  };
  info.methods = order;
  const nlohmann::json crlb = ref.summary.value("crlb", nlohmann::json::object());
  for (const auto& m : order) {
    if (crlb.contains("methods") && crlb["methods"].contains(m) && crlb["methods"][m].contains("caveats"))
      info.method_caveats.push_back(strings(crlb["methods"][m]["caveats"], "crlb.methods." + m + ".caveats"));
    else if (crlb.contains("caveats"))
      info.method_caveats.push_back(strings(crlb["caveats"], "crlb.caveats"));
    else
      info.method_caveats.emplace_back();
  }
  // The shards' own text of the bound (white-noise or whole-noise), as the unsharded run writes it.
  if (crlb.contains("model") && crlb["model"].is_string()) info.crlb_model = crlb["model"].get<std::string>();
  info.timing = {{"merged_shards", ref.count}, {"shard_wall_s", shard_wall}};
  res.summary = build_summary(acc, info);
  write_file_atomic(res.summary_path, res.summary.dump(2) + "\n");
  res.trials = acc.trials();
  res.shards = ref.count;
  return res;
}

}  // namespace accelbench::study
