#pragma once
// `accelbench run --resume DIR`: continue an interrupted study from what is on disk.
//
// DIR/summary.json (written atomically at the start of a run and every few seconds after)
// holds the study's identity: the scenario with every override applied, seed, trial count,
// shard and methods. DIR/trials.csv holds the finished trials in trial order. A trial is
// taken as finished when rows of a later trial follow it: the last trial in the file (whose
// rows a SIGKILL may have cut anywhere, even mid-line) is dropped and run again, which costs
// one trial and needs no other bookkeeping. The summary is then rebuilt from trials.csv through
// the same reduction as a single run (as `merge` does), so the resumed study ends with the
// summary.json of an uninterrupted one, byte for byte apart from the timing keys.
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "accelbench/study/engine/montecarlo.hpp"
#include "accelbench/study/engine/shard.hpp"
#include "accelbench/study/scenario/scenario.hpp"

namespace accelbench::study {

struct ResumePoint {
  std::string dir;
  Scenario scenario;  ///< from summary.json's "scenario" (overrides applied)
  std::uint64_t seed = 0;
  int trials = 0;  ///< of the whole study (all shards)
  ShardSpec shard;
  std::vector<std::string> methods;  ///< in the summary's order
  std::string fidelity = "sample";   ///< the summary's (absent in summaries before it: sample)
  bool complete = false;             ///< the summary says the study already finished
};

/// Keeps the input of a run in DIR/run_input.json (the scenario file's path and the text it was
/// loaded from, and the --set overrides), so that --resume reloads exactly what the interrupted
/// run loaded rather than the resolved form in summary.json (whose unit conversions need not
/// round-trip). DIR must exist (run writes it once DIR is locked and checked).
void write_run_input(const std::string& dir, const std::string& scenario_path,
                     const std::string& scenario_text, const std::vector<std::string>& sets);

/// Reads DIR/summary.json (and DIR/run_input.json where present). Throws Error naming the file when it is
/// missing, not JSON, or lacks a key the resume needs.
ResumePoint read_resume_point(const std::string& dir);

/// What `accelbench run` is asked: a scenario file with its overrides, or a directory to resume.
struct RunRequest {
  std::string scenario_path;  ///< empty with resume_dir
  std::vector<std::string> sets;
  std::string resume_dir;  ///< run --resume DIR: scenario, seed, trials, shard, methods from DIR
  RunOptions options;      ///< the rest (out_dir, trials, seed, shard, methods unused with resume_dir)
};
struct RunOutcome {
  bool nothing_to_do = false;  ///< resume of a complete study
  std::string out_dir;
  RunResult result;
};
/// Loads the scenario from one read of its file (the text that is kept in run_input.json once
/// --out is locked), or the resume point, and runs the study (run_study checks every option
/// before --out is touched).
RunOutcome start_run(RunRequest request);

}  // namespace accelbench::study
