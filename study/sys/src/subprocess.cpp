#include "accelbench/study/sys/subprocess.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstring>
#include <utility>

extern char** environ;

namespace accelbench::study {

namespace {

using Clock = std::chrono::steady_clock;

std::string os_error(int err) { return std::strerror(err); }

// The read ends of the capture pipes, closed on every way out.
struct Pipes {
  pollfd fds[2] = {{-1, POLLIN, 0}, {-1, POLLIN, 0}};
  std::string* sinks[2] = {nullptr, nullptr};
  ~Pipes() {
    for (auto& f : fds)
      if (f.fd >= 0) ::close(f.fd);
  }
  bool open() const { return fds[0].fd >= 0 || fds[1].fd >= 0; }

  // Waits up to `wait` for output and appends what is readable; closes a pipe at end of file.
  // With no pipe open this is a sleep. Returns whether anything was readable.
  bool read_some(std::chrono::nanoseconds wait) {
    wait = std::max(wait, std::chrono::nanoseconds(0));
    const timespec ts{static_cast<time_t>(wait.count() / 1'000'000'000),
                      static_cast<long>(wait.count() % 1'000'000'000)};
    // ppoll ignores entries with fd < 0, so both stay in place whether open or not.
    const int n = ::ppoll(fds, 2, &ts, nullptr);
    if (n <= 0) return false;
    char buf[65536];
    for (int i = 0; i < 2; ++i) {
      if (fds[i].fd < 0 || (fds[i].revents & (POLLIN | POLLHUP | POLLERR)) == 0) continue;
      const ssize_t got = ::read(fds[i].fd, buf, sizeof buf);
      if (got > 0) {
        sinks[i]->append(buf, static_cast<std::size_t>(got));
      } else if (got == 0 || errno != EINTR) {
        ::close(fds[i].fd);
        fds[i].fd = -1;
      }
    }
    return true;
  }
};

// The spawned child: killed (with its group) and reaped if an exception leaves the wait.
struct Child {
  pid_t pid = -1;
  bool reaped = false;
  bool lost = false;  // waitid failed (ECHILD: SIGCHLD ignored, or reaped elsewhere): nothing to signal
  ~Child() {
    if (pid > 0 && !reaped && !lost) {
      ::kill(-pid, SIGKILL);
      int status = 0;
      while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
      }
    }
  }
  // Exited (or lost), without reaping it: the zombie keeps the pid, and with it the group id,
  // from being given to another process while the group is signalled.
  bool exited() {
    siginfo_t info{};
    for (;;) {
      info.si_pid = 0;
      if (::waitid(P_PID, static_cast<id_t>(pid), &info, WEXITED | WNOHANG | WNOWAIT) == 0)
        return info.si_pid == pid;
      if (errno != EINTR) return lost = true;
    }
  }
};

// The spawn attributes every child gets: its own process group, a clean signal state.
struct SpawnSetup {
  posix_spawn_file_actions_t actions;
  posix_spawnattr_t attr;
  SpawnSetup() {
    posix_spawn_file_actions_init(&actions);
    posix_spawnattr_init(&attr);
    posix_spawnattr_setpgroup(&attr, 0);
    sigset_t none, defaults;
    sigemptyset(&none);
    posix_spawnattr_setsigmask(&attr, &none);
    sigemptyset(&defaults);
    sigaddset(&defaults, SIGINT);
    sigaddset(&defaults, SIGTERM);
    sigaddset(&defaults, SIGPIPE);
    posix_spawnattr_setsigdefault(&attr, &defaults);
    posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETPGROUP | POSIX_SPAWN_SETSIGMASK | POSIX_SPAWN_SETSIGDEF);
  }
  ~SpawnSetup() {
    posix_spawn_file_actions_destroy(&actions);
    posix_spawnattr_destroy(&attr);
  }
  SpawnSetup(const SpawnSetup&) = delete;
  SpawnSetup& operator=(const SpawnSetup&) = delete;
};

}  // namespace

SubprocessResult run_subprocess(const std::vector<std::string>& argv, const SubprocessOptions& options) {
  SubprocessResult r;
  if (argv.empty()) {
    r.start_error = "empty command";
    return r;
  }
  const auto stop_requested = [&] { return options.stop && options.stop->load(std::memory_order_relaxed); };
  if (stop_requested()) {
    r.interrupted = true;
    r.start_error = "not started: the bench was interrupted";
    return r;
  }
  const bool capture = options.log_path.empty();
  Pipes pipes;
  int write_ends[2] = {-1, -1};
  const auto close_write_ends = [&] {
    for (int& fd : write_ends)
      if (fd >= 0) ::close(std::exchange(fd, -1));
  };
  if (capture) {
    pipes.sinks[0] = &r.out;
    pipes.sinks[1] = &r.err;
    for (int i = 0; i < 2; ++i) {
      int p[2];
      if (::pipe2(p, O_CLOEXEC) != 0) {
        r.start_error = "pipe: " + os_error(errno);
        close_write_ends();
        return r;
      }
      pipes.fds[i].fd = p[0];
      write_ends[i] = p[1];
    }
  }

  Child child;
  {
    SpawnSetup s;
    posix_spawn_file_actions_addopen(&s.actions, 0, "/dev/null", O_RDONLY, 0);
    if (capture) {
      // dup2 clears O_CLOEXEC on the child's 1 and 2; the originals close at exec.
      posix_spawn_file_actions_adddup2(&s.actions, write_ends[0], 1);
      posix_spawn_file_actions_adddup2(&s.actions, write_ends[1], 2);
    } else {
      posix_spawn_file_actions_addopen(&s.actions, 1, options.log_path.c_str(), O_WRONLY | O_CREAT | O_APPEND,
                                       0644);
      posix_spawn_file_actions_adddup2(&s.actions, 1, 2);
    }
    if (!options.working_dir.empty())
      posix_spawn_file_actions_addchdir_np(&s.actions, options.working_dir.c_str());
    std::vector<char*> args;
    args.reserve(argv.size() + 1);
    for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    pid_t pid = -1;
    const int rc = ::posix_spawnp(&pid, argv[0].c_str(), &s.actions, &s.attr, args.data(), environ);
    close_write_ends();
    if (rc != 0) {
      r.start_error = os_error(rc);
      return r;
    }
    child.pid = pid;
  }

  // Wait, polling the child's state with a pause that grows from 50 µs to 5 ms (quick programs
  // return quickly, long ones cost little), reading output as it comes.
  const double timeout_s = std::isnan(options.timeout_s) ? 0.0 : options.timeout_s;
  const bool limited = timeout_s < 1e9;  // beyond ~30 years (or infinite): no limit
  const auto start = Clock::now();
  const auto deadline = limited ? start + std::chrono::duration_cast<Clock::duration>(
                                              std::chrono::duration<double>(std::max(timeout_s, 0.0)))
                                : Clock::time_point::max();
  const auto grace = std::chrono::duration_cast<Clock::duration>(
      std::chrono::duration<double>(std::clamp(options.kill_grace_s, 0.0, 1e9)));
  const auto stop_grace = std::chrono::duration_cast<Clock::duration>(
      std::chrono::duration<double>(std::clamp(options.stop_grace_s, 0.0, 1e9)));
  Clock::time_point kill_at = Clock::time_point::max();
  bool killed = false;
  auto pause = std::chrono::nanoseconds(std::chrono::microseconds(50));
  while (!child.exited()) {
    const auto now = Clock::now();
    if (!r.interrupted && !killed && stop_requested()) {
      r.interrupted = true;
      ::kill(-child.pid, SIGTERM);
      kill_at = std::min(kill_at, now + stop_grace);
    }
    if (!r.timed_out && now >= deadline) {
      r.timed_out = true;
      if (grace.count() > 0) {
        ::kill(-child.pid, SIGTERM);
        kill_at = std::min(kill_at, now + grace);
      } else {
        ::kill(-child.pid, SIGKILL);
        killed = true;
      }
    } else if (!killed && now >= kill_at) {
      ::kill(-child.pid, SIGKILL);
      killed = true;
    }
    const auto next = std::min(!r.timed_out ? deadline : Clock::time_point::max(),
                               !killed ? kill_at : Clock::time_point::max());
    pipes.read_some(std::min<std::chrono::nanoseconds>(pause, next - now));
    pause = std::min<std::chrono::nanoseconds>(pause * 2, std::chrono::milliseconds(5));
  }

  if (!child.lost) {
    ::kill(-child.pid, SIGKILL);  // what is left of the group: the program's background children
    int status = 0;
    pid_t w;
    while ((w = ::waitpid(child.pid, &status, 0)) < 0 && errno == EINTR) {
    }
    child.reaped = true;
    if (w == child.pid) {
      if (WIFEXITED(status)) r.exit_code = WEXITSTATUS(status);
      if (WIFSIGNALED(status)) r.signal = WTERMSIG(status);
    }
  }

  // The rest of the output: to end of file, or until the deadline when a process outside the
  // group still holds a pipe; past the deadline only what is already buffered (a pipe holds
  // at most 1 MiB, 16 reads of 64 KiB per pipe).
  for (int late_reads = 0; pipes.open() && late_reads < 16;) {
    const auto left = deadline - Clock::now();
    if (left > Clock::duration::zero()) {
      pipes.read_some(std::min<std::chrono::nanoseconds>(left, std::chrono::milliseconds(100)));
    } else {
      if (!pipes.read_some(std::chrono::nanoseconds(0))) break;
      ++late_reads;
    }
  }
  return r;
}

}  // namespace accelbench::study
