#pragma once
// Child processes with a time limit: the one place the bench starts a program (sbatch and
// scontrol for Slurm, external estimator programs once per trial).
//
//   run_subprocess(argv, options):
//     1. posix_spawnp argv in a new process group (its id is the child's pid), stdin from
//        /dev/null, stdout and stderr captured or appended to a log file, an empty signal
//        mask and SIGINT, SIGTERM, SIGPIPE at their defaults (the bench may block or catch
//        them, and a child would inherit that)
//     2. wait for the child, reading its output meanwhile; once timeout_s has passed, signal
//        the whole group: SIGKILL, or SIGTERM and SIGKILL kill_grace_s later
//     3. when the child has exited, SIGKILL what is left of its group (background children
//        of a program do not outlive it), reap the child, read the rest of its output (to end
//        of file, or to the deadline while a process outside the group holds a pipe open)
//   With a stop flag (SubprocessOptions::stop, the InterruptGuard's flag of sys/progress.hpp):
//   when it is set before the start, nothing is started; when it becomes set while the child
//   runs, the wait loop (never a signal handler) sends the group SIGTERM, and SIGKILL
//   stop_grace_s later; either way the result says interrupted. That is how SIGINT/SIGTERM of
//   the bench reaches the programs it runs, which are in process groups of their own and so
//   get no signal from the terminal or from kill of the bench. SIGKILL of the bench cannot be
//   caught: the groups of its running children are left (docs/security.md: finding and
//   killing them).
//
// Safe to call from several threads at once: the capture pipes are O_CLOEXEC (a child that
// another thread starts meanwhile does not inherit them and hold them open), the child is
// waited for by its pid alone (never waitpid(-1), so other runs and other children of the
// process are left alone), and no signal handler is installed.
//
// The group is signalled only while the child is not yet reaped: until then its pid, which is
// the group's id, cannot be given to another process, so no unrelated group is ever hit.
// Grandchildren are children of the child: once killed, they are reparented to and reaped by
// init (or the nearest subreaper), never left to this process.
#include <atomic>
#include <limits>
#include <string>
#include <vector>

namespace accelbench::study {

struct SubprocessOptions {
  /// Seconds until the group is killed; +infinity (the default) for no limit, <= 0 for at once.
  double timeout_s = std::numeric_limits<double>::infinity();
  /// 0 (the default): on timeout SIGKILL at once. > 0: SIGTERM first, then SIGKILL if the
  /// child has not exited this many seconds later.
  double kill_grace_s = 0.0;
  /// The child's working directory; empty: the caller's. A relative argv[0] with a slash
  /// is found from there; log_path is opened before the change, relative to the caller's.
  std::string working_dir;
  /// Empty (the default): stdout and stderr are captured into SubprocessResult::out and err.
  /// Otherwise both are appended to this file (created with mode 0644 when missing).
  std::string log_path;
  /// When set (or once it becomes set): the child is not started, or its group is stopped
  /// (SIGTERM, then SIGKILL stop_grace_s later). Null (the default): no such check.
  const std::atomic<bool>* stop = nullptr;
  double stop_grace_s = 2.0;
};

struct SubprocessResult {
  /// Why nothing ran (the system's reason for posix_spawnp, or "pipe: <reason>"), e.g. argv[0]
  /// not found, working_dir or log_path not usable; empty when the child ran.
  std::string start_error;
  bool timed_out = false;    ///< the time limit passed and the group was signalled
  bool interrupted = false;  ///< the stop flag was set: the child was stopped or never started
  int exit_code = -1;        ///< its exit status when it exited, else -1
  int signal = 0;            ///< the signal that ended it, else 0
  std::string out, err;      ///< captured stdout and stderr (empty with a log_path)
  bool started() const { return start_error.empty(); }
};

/// Runs argv (argv[0] looked up in PATH when it has no slash) as described above, and returns
/// once the child has been reaped. Never throws for the child's sake: a failed start is
/// start_error (so is an empty argv); only running out of memory throws, after killing
/// and reaping the child.
SubprocessResult run_subprocess(const std::vector<std::string>& argv, const SubprocessOptions& options);

}  // namespace accelbench::study
