// study/sys plumbing: the subprocess runner (exit status, signal, the time limit over the
// whole process group, output capture and log file, working directory, use from several
// threads) and shell_quote (read back by a real shell).
#include <fcntl.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/types.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "accelbench/study/sys/quote.hpp"
#include "accelbench/study/sys/subprocess.hpp"

namespace accelbench::study {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

// The tests' own shell scripts (no production code runs a shell).
std::vector<std::string> shell_argv(const std::string& script) { return {"/bin/sh", "-c", script}; }

struct TempDir {
  fs::path path;
  TempDir() {
    std::string t = (fs::temp_directory_path() / "accelbench-sys-test-XXXXXX").string();
    path = mkdtemp(t.data());
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
  std::string operator/(const std::string& name) const { return (path / name).string(); }
};

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

SubprocessOptions with_timeout(double timeout_s) {
  SubprocessOptions o;
  o.timeout_s = timeout_s;
  return o;
}

// Polls until cond() holds, for at most limit (a generous bound: the tests wait for files a
// child writes and for the kernel to finish a killed process, never on how fast anything is).
template <class Cond>
bool eventually(Cond cond, std::chrono::seconds limit = std::chrono::seconds(10)) {
  const auto end = std::chrono::steady_clock::now() + limit;
  while (!cond()) {
    if (std::chrono::steady_clock::now() > end) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return true;
}

pid_t pid_in_file(const std::string& path) {
  pid_t pid = 0;
  if (!eventually([&] { return !read_text(path).empty() && read_text(path).back() == '\n'; })) return 0;
  std::istringstream(read_text(path)) >> pid;
  return pid;
}

// Not running any more: no such process, or a zombie its new parent (init) has yet to reap.
bool process_gone(pid_t pid) {
  if (::kill(pid, 0) != 0 && errno == ESRCH) return true;
  const std::string stat = read_text("/proc/" + std::to_string(pid) + "/stat");
  const auto paren = stat.rfind(')');
  return paren != std::string::npos && paren + 2 < stat.size() &&
         (stat[paren + 2] == 'Z' || stat[paren + 2] == 'X');
}

// The runner reaped its child: the pid is no child of this process any more.
bool reaped(pid_t pid) {
  errno = 0;
  return ::waitpid(pid, nullptr, WNOHANG) == -1 && errno == ECHILD;
}

// The targets ("pipe:[1234]", "/dev/null", ...) of a process's open file descriptors.
std::vector<std::pair<int, std::string>> open_fds(const std::string& pid) {
  std::vector<std::pair<int, std::string>> fds;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator("/proc/" + pid + "/fd", ec)) {
    std::error_code ec2;
    const auto target = fs::read_symlink(e.path(), ec2);
    if (!ec2) fds.emplace_back(std::stoi(e.path().filename().string()), target.string());
  }
  return fds;
}

std::set<std::string> pipes_of(const std::string& pid, int min_fd = 0) {
  std::set<std::string> pipes;
  for (const auto& [fd, target] : open_fds(pid))
    if (fd >= min_fd && target.rfind("pipe:", 0) == 0) pipes.insert(target);
  return pipes;
}

// --- exit status and signal ------------------------------------------------------------------

TEST(Subprocess, ReportsTheExitStatus) {
  auto r = run_subprocess({"sh", "-c", "echo $$; exit 7"}, with_timeout(30));
  EXPECT_TRUE(r.started()) << r.start_error;
  EXPECT_EQ(r.exit_code, 7);
  const pid_t child = std::atoi(r.out.c_str());
  ASSERT_GT(child, 0) << r.out;
  EXPECT_TRUE(reaped(child));
  EXPECT_EQ(r.signal, 0);
  EXPECT_FALSE(r.timed_out);
  r = run_subprocess({"true"}, with_timeout(30));
  EXPECT_EQ(r.exit_code, 0);
}

TEST(Subprocess, ReportsTheSignalThatEndedIt) {
  const auto r = run_subprocess(shell_argv("kill -s USR1 $$"), with_timeout(30));
  EXPECT_TRUE(r.started()) << r.start_error;
  EXPECT_EQ(r.signal, SIGUSR1);
  EXPECT_EQ(r.exit_code, -1);
  EXPECT_FALSE(r.timed_out);
}

TEST(Subprocess, ReportsAProgramThatCannotStart) {
  auto r = run_subprocess({"accelbench-no-such-program"}, with_timeout(30));
  EXPECT_FALSE(r.started());
  EXPECT_THAT(r.start_error, HasSubstr("No such file or directory"));
  r = run_subprocess({}, with_timeout(30));
  EXPECT_FALSE(r.started());
  SubprocessOptions o = with_timeout(30);
  o.log_path = "/nonexistent-accelbench-dir/log.txt";
  r = run_subprocess({"true"}, o);
  EXPECT_FALSE(r.started());
  EXPECT_THAT(r.start_error, HasSubstr("No such file or directory"));
}

// --- the time limit ----------------------------------------------------------------------------

// A shell (the child) waits for `sleep 30` (its child, the grandchild here): at the timeout both
// are killed, not only the shell, and the shell is reaped.
TEST(Subprocess, TimeoutKillsTheWholeProcessGroupGrandchildIncluded) {
  TempDir dir;
  const auto pid_file = dir / "grandchild.pid";
  const auto t0 = std::chrono::steady_clock::now();
  const auto r = run_subprocess(
      shell_argv("echo $$; sleep 30 & echo $! > " + shell_quote(pid_file) + "; wait"), with_timeout(0.5));
  const double took_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_TRUE(r.timed_out);
  EXPECT_EQ(r.signal, SIGKILL);
  EXPECT_LT(took_s, 10.0);
  const pid_t leader = std::atoi(r.out.c_str());
  ASSERT_GT(leader, 0) << r.out;
  EXPECT_TRUE(reaped(leader));
  const pid_t grandchild = pid_in_file(pid_file);
  ASSERT_GT(grandchild, 0);
  EXPECT_TRUE(eventually([&] { return process_gone(grandchild); }, std::chrono::seconds(5)))
      << "the grandchild " << grandchild << " outlived the timeout";
  if (!process_gone(grandchild)) ::kill(grandchild, SIGKILL);
}

TEST(Subprocess, TimeoutWithAGracePeriodSendsSigtermFirst) {
  SubprocessOptions o = with_timeout(0.2);
  o.kill_grace_s = 30;  // sleep ends at SIGTERM, long before the grace is over
  auto r = run_subprocess({"sleep", "30"}, o);
  EXPECT_TRUE(r.timed_out);
  EXPECT_EQ(r.signal, SIGTERM);
  // A program that ignores SIGTERM gets SIGKILL when the grace is over.
  o.kill_grace_s = 0.3;
  const auto t0 = std::chrono::steady_clock::now();
  r = run_subprocess(shell_argv("trap '' TERM; sleep 30"), o);
  EXPECT_TRUE(r.timed_out);
  EXPECT_EQ(r.signal, SIGKILL);
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 10.0);
}

// A program that exits leaving a background child behind: the child dies with it.
TEST(Subprocess, WhatAProgramLeavesRunningInItsGroupIsKilledWhenItExits) {
  TempDir dir;
  const auto pid_file = dir / "leftover.pid";
  const auto r =
      run_subprocess(shell_argv("sleep 30 & echo $! > " + shell_quote(pid_file)), with_timeout(20));
  EXPECT_FALSE(r.timed_out);
  EXPECT_EQ(r.exit_code, 0);
  const pid_t leftover = pid_in_file(pid_file);
  ASSERT_GT(leftover, 0);
  EXPECT_TRUE(eventually([&] { return process_gone(leftover); }, std::chrono::seconds(5)))
      << "the background child " << leftover << " outlived its program";
  if (!process_gone(leftover)) ::kill(leftover, SIGKILL);
}

// --- where input and output go -----------------------------------------------------------------

TEST(Subprocess, CapturesStdoutAndStderrApart) {
  auto r = run_subprocess(shell_argv("printf 'a\\nb'; printf e >&2; printf c"), with_timeout(30));
  EXPECT_EQ(r.out, "a\nbc");
  EXPECT_EQ(r.err, "e");
  // More than a pipe holds: read while the child writes, or it would block for ever.
  r = run_subprocess(shell_argv("head -c 1000000 /dev/zero | tr '\\0' x; echo done >&2"), with_timeout(60));
  EXPECT_FALSE(r.timed_out);
  EXPECT_EQ(r.out, std::string(1000000, 'x'));
  EXPECT_EQ(r.err, "done\n");
}

// Whatever this process's stdin is (here a file put there for the test), the child's is /dev/null.
TEST(Subprocess, StdinIsDevNull) {
  TempDir dir;
  std::ofstream(dir / "stdin.txt") << "not for the child\n";
  const int saved = ::dup(0);
  ASSERT_GE(saved, 0);
  const int file = ::open((dir / "stdin.txt").c_str(), O_RDONLY);
  ASSERT_GE(file, 0);
  ::dup2(file, 0);
  ::close(file);
  const auto r = run_subprocess({"readlink", "/proc/self/fd/0"}, with_timeout(30));
  ::dup2(saved, 0);
  ::close(saved);
  EXPECT_EQ(r.out, "/dev/null\n");
}

TEST(Subprocess, AppendsBothStreamsToTheLogFile) {
  TempDir dir;
  SubprocessOptions o = with_timeout(30);
  o.log_path = dir / "log.txt";
  for (int i = 0; i < 2; ++i) {
    const auto r = run_subprocess(shell_argv("echo out; echo err >&2"), o);
    EXPECT_EQ(r.exit_code, 0);
    EXPECT_EQ(r.out, "");
    EXPECT_EQ(r.err, "");
  }
  EXPECT_EQ(read_text(o.log_path), "out\nerr\nout\nerr\n");
}

TEST(Subprocess, RunsInTheWorkingDirectory) {
  TempDir dir;
  SubprocessOptions o = with_timeout(30);
  o.working_dir = dir.path.string();
  auto r = run_subprocess(shell_argv("pwd -P"), o);
  EXPECT_EQ(r.out, fs::canonical(dir.path).string() + "\n");
  // A relative program path is found from there.
  std::ofstream(dir / "here.sh") << "#!/bin/sh\necho here\n";
  fs::permissions(dir / "here.sh", fs::perms::owner_all, fs::perm_options::add);
  r = run_subprocess({"./here.sh"}, o);
  EXPECT_EQ(r.out, "here\n") << r.start_error;
  o.working_dir = dir / "missing";
  r = run_subprocess({"true"}, o);
  EXPECT_FALSE(r.started());
}

// --- several threads at once -------------------------------------------------------------------

TEST(Subprocess, RunsFromSeveralThreadsKeepTheirOwnOutput) {
  constexpr int kThreads = 8, kRuns = 10;
  std::vector<std::vector<SubprocessResult>> results(kThreads);
  std::vector<std::thread> threads;
  for (int t = 0; t < kThreads; ++t)
    threads.emplace_back([t, &results] {
      for (int i = 0; i < kRuns; ++i)
        results[t].push_back(run_subprocess(
            shell_argv("echo " + std::to_string(t) + "-" + std::to_string(i) + "; exit " + std::to_string(t)),
            with_timeout(60)));
    });
  for (auto& th : threads) th.join();
  for (int t = 0; t < kThreads; ++t)
    for (int i = 0; i < kRuns; ++i) {
      EXPECT_EQ(results[t][i].out, std::to_string(t) + "-" + std::to_string(i) + "\n");
      EXPECT_EQ(results[t][i].exit_code, t);
      EXPECT_FALSE(results[t][i].timed_out);
    }
}

// While run A is capturing, run B starts another child: B's child must not inherit A's pipes
// (it would hold them open, and A would not see end of file until B's child ended).
TEST(Subprocess, CapturePipesAreNotInheritedByAnotherRunsChild) {
  TempDir dir;
  const std::string self = std::to_string(::getpid());
  const auto pipes_before = pipes_of(self);
  const std::string wait_for_stop = "while [ ! -e stop ]; do sleep 0.02; done";
  SubprocessOptions o = with_timeout(60);
  o.working_dir = dir.path.string();
  SubprocessResult a, b;
  std::thread ta([&] { a = run_subprocess(shell_argv("touch a_started; " + wait_for_stop), o); });
  ASSERT_TRUE(eventually([&] { return fs::exists(dir / "a_started"); }));
  std::thread tb([&] { b = run_subprocess(shell_argv("echo $$ > b.pid; " + wait_for_stop), o); });
  const pid_t b_pid = pid_in_file(dir / "b.pid");
  std::set<std::string> leaked;
  if (b_pid > 0) {
    const auto pipes_now = pipes_of(self);
    for (const auto& p : pipes_of(std::to_string(b_pid), 3))  // B's own stdout, stderr are 1, 2
      if (pipes_now.count(p) && !pipes_before.count(p)) leaked.insert(p);
  }
  std::ofstream(dir / "stop") << "";
  ta.join();
  tb.join();
  ASSERT_GT(b_pid, 0);
  EXPECT_TRUE(leaked.empty()) << "B's child holds " << leaked.size() << " capture pipe(s) of this process";
  EXPECT_EQ(a.exit_code, 0);
  EXPECT_EQ(b.exit_code, 0);
}

// --- shell_quote -------------------------------------------------------------------------------

TEST(ShellQuote, TheShellReadsBackExactlyTheText) {
  for (const std::string text : {"",
                                 "plain",
                                 "with space",
                                 "two  spaces",
                                 "tab\there",
                                 "it's",
                                 "'",
                                 "''",
                                 "\"double\"",
                                 "$HOME",
                                 "${HOME}",
                                 "$(echo injected)",
                                 "`echo injected`",
                                 "line\nbreak",
                                 "trailing newline\n",
                                 "back\\slash",
                                 "\\'",
                                 "\\",
                                 "*?[a]~",
                                 ";|&<>()",
                                 "-n",
                                 "%s%d",
                                 "'$(x)'\"`y`\"\\\n"}) {
    const auto r = run_subprocess({"/bin/sh", "-c", "printf %s " + shell_quote(text)}, with_timeout(30));
    EXPECT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(r.out, text);
    EXPECT_EQ(r.err, "");
  }
}

TEST(ShellQuote, SingleQuotesWithEachQuoteEscaped) {
  EXPECT_EQ(shell_quote(""), "''");
  EXPECT_EQ(shell_quote("a b"), "'a b'");
  EXPECT_EQ(shell_quote("it's"), "'it'\\''s'");
}

}  // namespace
}  // namespace accelbench::study
