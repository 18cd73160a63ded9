#pragma once
// Monte Carlo study of a scenario against the Cramér–Rao bound (`accelbench run`).
//
// Per trial t (a pure function of scenario, seed and t, whatever thread or shard runs it):
//   1. sensor parameters: the scenario's, with every montecarlo draw from its own stream
//      (study::sensor_for_trial), turn-on bias from model's "turn_on" stream
//   2. readings = model::simulate_readings(params, truth, TrialKey{seed, t}) from the truth
//      simulated once and shared read-only
//   3. static intervals (calib::detect_static with the scenario's detector), associated with
//      the nominal poses; every configured estimator runs on them
//   4. error = estimate − truth on the estimator's own parameter set: the 12-parameter linear
//      model (M = linear_part(det).M, b = K0 + turn-on bias) or the intrinsic set of that
//      truth; CRLB at the trial's truth from the intervals the estimator was given
// Results are reduced in trial order (a reorder window between workers and the writer), so
// summary.json is the same bytes for any thread count, and for shards merged in order.
#include <atomic>
#include <cstdint>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "accelbench/study/engine/registry.hpp"
#include "accelbench/study/engine/shard.hpp"
#include "accelbench/study/engine/summary.hpp"
#include "accelbench/study/scenario/scenario.hpp"

namespace accelbench::study {

struct RunOptions {
  std::optional<int> trials;  ///< total trials of the study (all shards); default: scenario's
  int threads = 1;
  std::optional<std::uint64_t> seed;        ///< default: scenario's
  ShardSpec shard;                          ///< which block of the trials this process runs
  std::string out_dir;                      ///< trials.csv, summary.json, plots; created if missing
  std::vector<std::string> methods;         ///< empty: the scenario's calibration.methods
  const Registry* registry = nullptr;       ///< user estimators (resolved before built-ins)
  const std::atomic<bool>* stop = nullptr;  ///< set (e.g. by SIGINT): finish trials in flight, stop
  bool progress = false;                    ///< progress bar on stderr
  bool plots = true;                        ///< histograms and the tilt figure (gnuplot)
  /// The user's consent to run the scenario's external estimator programs: without it a study
  /// whose methods name one is refused before anything is written (require_external_consent,
  /// external_estimator.hpp). A resumed study needs it again.
  bool allow_external = false;
  /// Continue the study already in out_dir (resume.hpp): keep the whole trials of its
  /// trials.csv, rebuild the running summary from them, run the rest.
  bool resume = false;
  /// out_dir holding another study (or files run does not write): replace it, run's outputs
  /// removed first (sys/output_dir.hpp). Without it such a directory is refused; the output of
  /// the same study (same resolved scenario, seed, trials, shard, methods, version) is replaced.
  bool force = false;
  /// --max-memory ("": the default, sys/memory.hpp); the estimate is engine/memory_estimate.hpp's.
  std::string max_memory;
  /// "sample": readings and detection each trial; "means": the interval means drawn from their
  /// joint distribution (means_level.hpp), the methods that read samples left out.
  std::string fidelity = "sample";
  /// Called once out_dir is locked and checked, before run writes anything there (the CLI keeps
  /// the run's input in run_input.json).
  std::function<void(const std::string& out_dir)> on_locked;
  /// Called after each committed trial (trials done in this run, total of this run).
  std::function<void(std::uint64_t, std::uint64_t)> on_progress;
};

/// Error "COMMAND: --fidelity '…': expected sample or means" unless fidelity is one of them.
void check_fidelity(const std::string& fidelity, const std::string& command);

struct RunResult {
  bool complete = false;
  std::uint64_t trials_done = 0;
  std::uint64_t trials_resumed = 0;  ///< of trials_done, read back from trials.csv (resume)
  double wall_s = 0.0;
  nlohmann::ordered_json summary;
  std::string summary_path, trials_path;
  std::vector<std::string> plots;  ///< figure files written
  std::string note;                ///< what was in out_dir and what was done with it
  /// Scratch directories of failed external trials kept for inspection, under work_dir
  /// (out_dir/.work/<method>/<trial>/); 0 and "" when none.
  std::size_t kept_trial_dirs = 0;
  std::string work_dir;
};

/// Runs the study, writing out_dir/trials.csv and out_dir/summary.json (atomically; also a
/// partial one every few seconds, marked "complete": false). Every option is checked (threads,
/// trials against kMaxTrials, shard, methods with "all" expanded, the memory estimate against
/// max_memory) before out_dir is touched; then out_dir is taken as an OutputDir (locked for the
/// run; another study there refused unless force or resume). Throws Error for bad input
/// (unknown method, unsimulatable scenario); failed trials are counted, never thrown.
RunResult run_study(const Scenario& scenario, const RunOptions& options);

/// What a study of the scenario would report of each method, from trials [0, trials) run in
/// memory exactly as run_study runs them (sample level: readings, detection, the estimators, the
/// truth and bound of each trial), nothing written: SummaryAccumulator::methods_json() of those
/// trials. Its crlb_sd is the bound the study reports (averaged over the trials' detected
/// intervals). Built-in methods only (external ones are refused).
nlohmann::ordered_json predict_study(const Scenario& scenario, const std::vector<std::string>& methods,
                                     int trials, int threads = 1);

/// Keys of summary.json that hold timing (they differ between runs that are otherwise
/// byte-identical): threads, wall_s, trials_per_second, timing.
const std::vector<std::string>& summary_timing_keys();
/// The summary without its timing keys (what determinism checks compare).
nlohmann::ordered_json without_timing(nlohmann::ordered_json summary);

/// The ordered reduction at the heart of run_study, exposed for tests: runs trial(t) for t in
/// [begin, end) on `threads` worker threads (the caller waits) and calls commit(result) in
/// increasing t, one call at a time, on whichever worker finds the next result ready. Stops
/// taking new trials once *stop is set, or once a trial throws Interrupted (sys/progress.hpp),
/// which commits neither that trial nor any after it; returns the number committed (always a
/// prefix [begin, begin + n)). Any other exception from trial or commit stops the run and is
/// rethrown.
std::uint64_t run_ordered(std::uint64_t begin, std::uint64_t end, int threads,
                          const std::function<TrialResult(std::uint64_t)>& trial,
                          const std::function<void(TrialResult&&)>& commit, const std::atomic<bool>* stop);

}  // namespace accelbench::study
