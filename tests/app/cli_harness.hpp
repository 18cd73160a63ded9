#pragma once
// Running the built CLI by argv (no shell: names with quotes, newlines and $(...) reach it as
// they are) and snapshots of a file tree, for the tests that check nothing outside --out changed.
#include <fcntl.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace harness {

namespace fs = std::filesystem;

struct Proc {
  int code = -1;    ///< exit status, -1 when killed
  int signal = 0;   ///< the signal that ended it
  std::string out;  ///< stdout and stderr
};

inline std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

inline Proc status_of(int st) {
  Proc r;
  if (WIFEXITED(st)) r.code = WEXITSTATUS(st);
  if (WIFSIGNALED(st)) r.signal = WTERMSIG(st);
  return r;
}

/// Starts argv in cwd with stdout and stderr into log (appended); optionally under an address-
/// space limit. Returns the pid.
inline pid_t start(const std::vector<std::string>& argv, const fs::path& cwd, const fs::path& log,
                   std::optional<rlim_t> address_space = std::nullopt) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
    if (fd < 0) ::_exit(125);
    ::dup2(fd, 1);
    ::dup2(fd, 2);
    const int null = ::open("/dev/null", O_RDONLY);
    ::dup2(null, 0);
    if (!cwd.empty() && ::chdir(cwd.c_str()) != 0) ::_exit(126);
    if (address_space) {
      const rlimit rl{*address_space, *address_space};
      ::setrlimit(RLIMIT_AS, &rl);
    }
    std::vector<char*> av;
    for (const auto& a : argv) av.push_back(const_cast<char*>(a.c_str()));
    av.push_back(nullptr);
    ::execv(av[0], av.data());
    ::_exit(127);
  }
  return pid;
}

inline Proc finish(pid_t pid, const fs::path& log) {
  int st = 0;
  while (::waitpid(pid, &st, 0) < 0 && errno == EINTR) {
  }
  Proc r = status_of(st);
  r.out = slurp(log);
  return r;
}

/// Runs argv to its end.
inline Proc run(const std::vector<std::string>& argv, const fs::path& cwd,
                std::optional<rlim_t> address_space = std::nullopt) {
  static int n = 0;
  const fs::path log = fs::temp_directory_path() /
                       ("accelbench_cli_" + std::to_string(::getpid()) + "_" + std::to_string(n++) + ".log");
  fs::remove(log);
  const Proc r = finish(start(argv, cwd, log, address_space), log);
  fs::remove(log);
  return r;
}

/// Runs argv, killing it (SIGKILL) if it has not ended after limit_s: what should be refused at
/// once must not make a test wait for a long run.
inline Proc run_for(const std::vector<std::string>& argv, const fs::path& cwd, double limit_s) {
  static int n = 0;
  const fs::path log = fs::temp_directory_path() / ("accelbench_cli_for_" + std::to_string(::getpid()) + "_" +
                                                    std::to_string(n++) + ".log");
  fs::remove(log);
  const pid_t pid = start(argv, cwd, log);
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(limit_s);
  int st = 0;
  while (::waitpid(pid, &st, WNOHANG) == 0) {
    if (std::chrono::steady_clock::now() > end) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, &st, 0);
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  Proc r = status_of(st);
  r.out = slurp(log);
  fs::remove(log);
  return r;
}

/// One entry of a tree: type, size, content hash, modification time, link target.
struct Node {
  char type = '?';
  std::uintmax_t size = 0;
  std::uint64_t hash = 0;
  std::int64_t mtime_ns = 0;
  std::string link;
  bool operator==(const Node& o) const {
    return type == o.type && size == o.size && hash == o.hash && mtime_ns == o.mtime_ns && link == o.link;
  }
};
using Tree = std::map<std::string, Node>;

inline std::uint64_t fnv(const std::string& s) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : s) h = (h ^ c) * 1099511628211ull;
  return h;
}

/// Every entry under root (symlinks not followed). Directories count by their entries, not their
/// times (creating --out changes its parent's mtime).
inline Tree snapshot(const fs::path& root) {
  Tree t;
  for (fs::recursive_directory_iterator it(root), end; it != end; ++it) {
    struct stat st {};
    if (::lstat(it->path().c_str(), &st) != 0) continue;
    Node n;
    if (S_ISDIR(st.st_mode)) {
      n.type = 'd';
    } else if (S_ISLNK(st.st_mode)) {
      n.type = 'l';
      n.link = fs::read_symlink(it->path()).string();
    } else {
      n.type = S_ISREG(st.st_mode) ? 'f' : 'o';
      n.size = static_cast<std::uintmax_t>(st.st_size);
      n.mtime_ns = static_cast<std::int64_t>(st.st_mtim.tv_sec) * 1'000'000'000 + st.st_mtim.tv_nsec;
      if (n.type == 'f') n.hash = fnv(slurp(it->path()));
    }
    t[it->path().string()] = n;
  }
  return t;
}

/// Paths that differ between two snapshots and are not inside one of allowed.
inline std::vector<std::string> changes_outside(const Tree& before, const Tree& after,
                                                const std::vector<fs::path>& allowed) {
  const auto inside = [&](const std::string& p) {
    for (const auto& a : allowed) {
      const std::string s = fs::path(a).lexically_normal().string();
      if (p == s || (p.size() > s.size() && p.compare(0, s.size(), s) == 0 && p[s.size()] == '/'))
        return true;
    }
    return false;
  };
  std::vector<std::string> out;
  for (const auto& [p, n] : before) {
    if (inside(p)) continue;
    const auto it = after.find(p);
    if (it == after.end())
      out.push_back("removed: " + p);
    else if (!(it->second == n))
      out.push_back("changed: " + p);
  }
  for (const auto& [p, n] : after)
    if (!inside(p) && !before.count(p)) out.push_back("added: " + p);
  return out;
}

/// Polls until pred() or limit_s passes; returns pred().
template <class F>
bool wait_until(F&& pred, double limit_s) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(limit_s);
  while (!pred()) {
    if (std::chrono::steady_clock::now() > end) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return true;
}

/// Lines of a file (0 when missing).
inline std::size_t lines_of(const fs::path& p) {
  std::ifstream in(p);
  std::size_t n = 0;
  for (std::string l; std::getline(in, l);) ++n;
  return n;
}

// ---- through /bin/sh, for the tests whose arguments are plain paths and words -------------------

/// What a command printed (stdout and stderr together) and its exit status (-1: no exit).
struct CliRun {
  int code = -1;
  std::string output;
};

/// A word for /bin/sh in single quotes (the tests' paths and values hold no single quote).
inline std::string q(const std::string& s) { return "'" + s + "'"; }
inline std::string q(const char* s) { return q(std::string(s)); }
inline std::string q(const fs::path& p) { return q(p.string()); }

/// Runs `accelbench ARGS 2>&1` through /bin/sh; ARGS are already quoted with q where needed.
inline CliRun run_cli(const std::string& args) {
  CliRun r;
  const std::string cmd = q(ACCELBENCH_EXE) + " " + args + " 2>&1";
  FILE* p = ::popen(cmd.c_str(), "r");
  if (!p) return r;
  char buf[4096];
  std::size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) r.output.append(buf, n);
  const int st = ::pclose(p);
  r.code = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

/// An empty directory ACCELBENCH_BINARY_DIR/test_out/PREFIX_NAME_PID (removed first if there).
inline fs::path fresh_test_dir(const std::string& prefix, const std::string& name) {
  const fs::path d =
      fs::path(ACCELBENCH_BINARY_DIR) / "test_out" / (prefix + "_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

}  // namespace harness
