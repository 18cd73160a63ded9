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
  bool complete = false;             ///< the summary says the study already finished
};

/// Keeps the input of a run in DIR/run_input.json (the scenario file's path and text and the
/// --set overrides), so that --resume reloads exactly what the interrupted run loaded rather
/// than the resolved form in summary.json (whose unit conversions need not round-trip).
void write_run_input(const std::string& dir, const std::string& scenario_path,
                     const std::vector<std::string>& sets);

/// Reads DIR/summary.json (and DIR/run_input.json where present). Throws Error naming the file when it is
/// missing, not JSON, or lacks a key the resume needs.
ResumePoint read_resume_point(const std::string& dir);

}  // namespace accelbench::study
