#pragma once
// Progress bar for long studies, and SIGINT/SIGTERM handling that lets trials in flight finish.
#include <atomic>
#include <chrono>
#include <cstdint>
#include <stdexcept>
#include <string>

namespace accelbench::study {

/// "[#######.....] 1234/2000  1520 trials/s  0:01 left" on stderr, redrawn at most 10×/s.
/// Disabled (prints nothing) when stderr is not a terminal, unless forced.
class ProgressBar {
 public:
  ProgressBar(std::uint64_t total, std::string label, bool enabled);
  ~ProgressBar();
  void update(std::uint64_t done);
  void finish();
  bool enabled() const { return enabled_; }
  /// Whether stderr is a terminal.
  static bool stderr_is_terminal();

 private:
  void draw(std::uint64_t done, bool final);
  std::uint64_t total_;
  std::string label_;
  bool enabled_;
  bool finished_ = false;
  std::chrono::steady_clock::time_point start_, last_;
};

/// Work given up because the bench was interrupted: not a result and not a failure (it derives
/// from std::runtime_error, not Error, so that no catch of Error counts it). The Monte Carlo
/// loop commits no trial from the one that throws it on; a resumed run runs them again.
class Interrupted : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Installs SIGINT and SIGTERM handlers for its lifetime that only set a flag (the
/// previous handlers come back in the destructor). One at a time per process. The handlers
/// do nothing else (async-signal safety): whoever waits on a child process polls the flag and
/// signals the child's group itself (SubprocessOptions::stop, sys/subprocess.hpp).
class InterruptGuard {
 public:
  InterruptGuard();
  ~InterruptGuard();
  InterruptGuard(const InterruptGuard&) = delete;
  InterruptGuard& operator=(const InterruptGuard&) = delete;
  const std::atomic<bool>* flag() const;
  bool interrupted() const;
  /// The signal that arrived (0: none).
  int signal() const;
};

}  // namespace accelbench::study
