#pragma once
// trials.csv: the per-trial records of a study, their CSV form, and reading them back.
//
// One row per trial × method × parameter, in trial order, with the header
//   trial,method,parameter,status,truth,estimate,std_error,error,crlb_sd,nees,reason
// A failed trial of a method is one row with status "failed", an empty parameter and the
// reason. Numbers are written as the shortest decimal that reads back to the same double,
// so a summary computed from trials.csv equals the one computed in memory, bit for bit:
// that is what makes `merge` of shards identical to a single run.
#include <cstdint>
#include <cstdio>
#include <functional>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace accelbench::study {

inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

struct ParamResult {
  std::string name;
  double truth = kNaN;  ///< injected value (NaN where the bench cannot know it)
  double estimate = kNaN;
  double std_error = kNaN;  ///< the estimator's own standard error
  double error = kNaN;      ///< estimate − truth
  double crlb_sd = kNaN;    ///< Cramér–Rao sd at this trial's truth (NaN: no bound)
};

struct MethodResult {
  std::string method;
  bool ok = false;
  std::string reason;               ///< why it failed (ok == false)
  std::vector<ParamResult> params;  ///< ok == true
  double nees = kNaN;               ///< errᵀ C⁻¹ err over the parameters with a truth
};

struct TrialResult {
  std::uint64_t trial = 0;
  std::vector<MethodResult> methods;
  std::string rows;  ///< its trials.csv rows, formatted by the worker (empty: format on write)
};

/// Streams rows to trials.csv. Not thread-safe: the Monte Carlo calls it in trial order.
class TrialsCsvWriter {
 public:
  /// Creates (truncates) the file and writes the header; append = true keeps existing rows.
  explicit TrialsCsvWriter(const std::string& path, bool append = false);
  ~TrialsCsvWriter();
  TrialsCsvWriter(const TrialsCsvWriter&) = delete;
  TrialsCsvWriter& operator=(const TrialsCsvWriter&) = delete;
  void write(const TrialResult& t);
  /// Flushes to the OS (rows of every trial written so far are then on disk in full).
  void flush();
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  std::FILE* f_ = nullptr;
  std::string buf_;
};

inline const char* kTrialsCsvHeader =
    "trial,method,parameter,status,truth,estimate,std_error,error,crlb_sd,nees,reason";

/// Formats one trial's rows (each ending in '\n').
std::string format_trial_rows(const TrialResult& t);

/// Reads trials.csv and calls `on_trial` once per trial, in file order. Throws Error naming
/// the file and line for a malformed row or a trial index that goes backwards.
/// Returns the number of trials read.
std::uint64_t read_trials_csv(const std::string& path,
                              const std::function<void(const TrialResult&)>& on_trial);

/// A double as the shortest decimal that reads back exactly ("nan", "inf", "-inf" otherwise).
std::string format_double(double v);
/// JSON number or null (non-finite).
nlohmann::ordered_json json_number(double v);

/// Cuts trials.csv back to its trials that are certainly whole (see above) and checks that
/// they are the contiguous run trial_begin, trial_begin + 1, …; returns how many there are.
/// A missing or empty file (killed before its header reached the disk) becomes a header
/// only. Throws Error naming the file and line for a row that breaks the order.
std::uint64_t truncate_to_whole_trials(const std::string& trials_path, std::uint64_t trial_begin);

}  // namespace accelbench::study
