#include "accelbench/study/scale/resume.hpp"

#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "accelbench/model/types.hpp"
#include "accelbench/study/engine/summary.hpp"
#include "accelbench/study/engine/summary_json.hpp"
#include "accelbench/study/scenario/loader.hpp"
#include "accelbench/study/sys/atomic_write.hpp"

namespace accelbench::study {

namespace fs = std::filesystem;

ResumePoint read_resume_point(const std::string& dir) {
  const std::string path = (fs::path(dir) / "summary.json").string();
  if (!fs::exists(path))
    throw Error(
        "--resume " + dir +
        ": no summary.json there (the directory of an interrupted `accelbench run --out DIR` is expected)");
  const nlohmann::ordered_json s = read_summary(path);
  const auto need = [&](const char* key) -> const nlohmann::ordered_json& {
    if (!s.is_object() || !s.contains(key))
      throw Error("--resume: '" + path + "' has no key '" + key + "'; not a run summary");
    return s[key];
  };
  ResumePoint p;
  p.dir = dir;
  try {
    p.complete = need("complete").get<bool>();
    p.seed = need("seed").get<std::uint64_t>();
    p.trials = need("trials_requested").get<int>();
    if (s.contains("shard")) {
      p.shard.index = s["shard"]["index"].get<int>();
      p.shard.count = s["shard"]["count"].get<int>();
    }
    p.fidelity = summary_fidelity(s);
    for (const auto& [name, m] : need("methods").items()) {
      (void)m;
      p.methods.push_back(name);
    }
  } catch (const nlohmann::json::exception& e) {
    throw Error("--resume: '" + path + "': " + e.what());
  }
  const auto& resolved = need("scenario");
  if (!resolved.is_object()) throw Error("--resume: '" + path + "': 'scenario' is not a map");
  // JSON is YAML: the resolved scenario loads (and validates) like the file it came from,
  // once the keys the loader writes as a report (not as input) are taken out.
  const fs::path input_path = fs::path(dir) / "run_input.json";
  if (fs::exists(input_path)) {
    nlohmann::json in;
    try {
      in = nlohmann::json::parse(read_file(input_path.string()));
      p.scenario = load_scenario_text(in.at("scenario_text").get<std::string>(),
                                      in.at("scenario_path").get<std::string>(),
                                      in.at("sets").get<std::vector<std::string>>());
    } catch (const nlohmann::json::exception& e) {
      throw Error("--resume: '" + input_path.string() + "': " + e.what());
    }
  } else {
    nlohmann::ordered_json input = resolved;
    if (input.contains("sensor") && input["sensor"].is_object()) input["sensor"].erase("misalignment_form");
    p.scenario = load_scenario_text(input.dump(), path + " (scenario)");
    p.scenario.resolved = resolved;
  }
  p.scenario.seed = p.seed;
  if (p.methods.empty()) p.methods = p.scenario.calibration.methods;
  return p;
}

void write_run_input(const std::string& dir, const std::string& scenario_path,
                     const std::string& scenario_text, const std::vector<std::string>& sets) {
  nlohmann::json j;
  j["scenario_path"] = scenario_path;
  j["scenario_text"] = scenario_text;
  j["sets"] = sets;
  write_file_atomic((fs::path(dir) / "run_input.json").string(), j.dump(1) + "\n");
}

RunOutcome start_run(RunRequest req) {
  RunOutcome oc;
  RunOptions& opt = req.options;
  Scenario sc;
  if (!req.resume_dir.empty()) {
    const ResumePoint p = read_resume_point(req.resume_dir);
    oc.out_dir = p.dir;
    if (p.complete) {
      oc.nothing_to_do = true;
      return oc;
    }
    sc = p.scenario;
    opt.trials = p.trials;
    opt.seed = p.seed;
    opt.methods = p.methods;
    opt.out_dir = p.dir;
    opt.shard = p.shard;
    opt.fidelity = p.fidelity;
    opt.resume = true;
  } else {
    // One read: the text loaded is the text kept for --resume, even if the file changes meanwhile.
    const std::string text = read_file(req.scenario_path);
    sc = load_scenario_text(text, req.scenario_path, req.sets);
    oc.out_dir = opt.out_dir;
    opt.on_locked = [path = req.scenario_path, text, sets = req.sets](const std::string& dir) {
      write_run_input(dir, path, text, sets);
    };
  }
  oc.result = run_study(sc, opt);
  return oc;
}

}  // namespace accelbench::study
