// The progress bar of `run` as a user sees it: on a terminal (a pseudo-terminal from forkpty)
// it is drawn and ends complete on its own line; into a pipe or with --quiet nothing is drawn.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <pty.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <filesystem>
#include <string>
#include <vector>

#include "cli_harness.hpp"

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;

namespace {

const std::string kDodeca = std::string(ACCELBENCH_SOURCE_DIR) + "/scenarios/seed_3d_dodecahedron.yaml";

fs::path out_dir(const std::string& name) {
  const fs::path d =
      fs::path(ACCELBENCH_BINARY_DIR) / "test_out" / ("pty_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d.parent_path());
  return d;
}

struct PtyRun {
  int code = -1;
  std::string out;  // everything the terminal received (stdout and stderr)
};

// argv on a pseudo-terminal: stdin, stdout and stderr are its slave side, as in a shell.
PtyRun run_on_pty(const std::vector<std::string>& argv) {
  int master = -1;
  struct winsize ws {};
  ws.ws_row = 24;
  ws.ws_col = 120;
  const pid_t pid = ::forkpty(&master, nullptr, nullptr, &ws);
  if (pid < 0) return {};
  if (pid == 0) {
    std::vector<char*> av;
    for (const auto& a : argv) av.push_back(const_cast<char*>(a.c_str()));
    av.push_back(nullptr);
    ::execv(av[0], av.data());
    ::_exit(127);
  }
  PtyRun r;
  char buf[4096];
  for (;;) {
    const ssize_t n = ::read(master, buf, sizeof buf);
    if (n > 0) {
      r.out.append(buf, static_cast<std::size_t>(n));
      continue;
    }
    if (n < 0 && errno == EINTR) continue;
    break;  // EIO: the child closed the slave side (it ended)
  }
  ::close(master);
  int st = 0;
  while (::waitpid(pid, &st, 0) < 0 && errno == EINTR) {
  }
  r.code = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

}  // namespace

TEST(ProgressBar, DrawnOnATerminalAndCompleteAtTheEnd) {
  // Six trials: the last redraw is the full bar "[##...#] 6/6" with its rate and "0:00 left",
  // and the line is ended before anything else is printed. Caught when broken: the bar drawn on
  // stdout's terminal test but to a pipe (see the next test), the final draw skipped (the bar
  // stays at its last 100 ms redraw), the bar's line not ended (the table would follow on it).
  const fs::path d = out_dir("tty");
  const PtyRun r =
      run_on_pty({ACCELBENCH_EXE, "run", kDodeca, "--trials", "6", "--no-plots", "--out", d.string()});
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_THAT(r.out, HasSubstr("\rrun [" + std::string(30, '#') + "] 6/6  "));
  EXPECT_THAT(r.out, HasSubstr(" trials/s  0:00 left "));
  const std::size_t last = r.out.rfind("] 6/6  ");
  ASSERT_NE(last, std::string::npos);
  const std::size_t eol = r.out.find('\n', last);
  ASSERT_NE(eol, std::string::npos) << "the bar's line is never ended";
  // The final draw is the last thing on its line (a pty shows the newline as "\r\n").
  EXPECT_THAT(r.out.substr(last, eol - last),
              ::testing::MatchesRegex("\\] 6/6  [0-9]+ trials/s  0:00 left \r?"));
  // Every draw of the bar shows a count no greater than the total.
  EXPECT_THAT(r.out, Not(HasSubstr("7/6")));
}

TEST(ProgressBar, NotDrawnIntoAPipeOrWithQuiet) {
  // stderr a file (not a terminal): no bar at all. --quiet on a terminal: no bar either.
  // Caught when broken: the terminal test dropped (a log would fill with carriage returns),
  // --quiet ignored.
  const fs::path d = out_dir("pipe");
  const harness::Proc p = harness::run(
      {ACCELBENCH_EXE, "run", kDodeca, "--trials", "3", "--no-plots", "--out", d.string()}, fs::path());
  ASSERT_EQ(p.code, 0) << p.out;
  EXPECT_THAT(p.out, Not(HasSubstr("\rrun [")));
  EXPECT_THAT(p.out, Not(HasSubstr("trials/s  ")));
  const fs::path q = out_dir("quiet");
  const PtyRun r = run_on_pty(
      {ACCELBENCH_EXE, "run", kDodeca, "--trials", "3", "--no-plots", "--quiet", "--out", q.string()});
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_THAT(r.out, Not(HasSubstr("\rrun [")));
}
