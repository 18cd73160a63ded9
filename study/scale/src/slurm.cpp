#include "accelbench/study/scale/slurm.hpp"

#include <fmt/core.h>

#include <cerrno>
#include <charconv>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <sstream>
#include <string_view>
#include <thread>

#include "accelbench/model/types.hpp"
#include "accelbench/study/sys/quote.hpp"
#include "accelbench/study/sys/subprocess.hpp"
#include "accelbench/study/sys/version.hpp"

namespace accelbench::study {

namespace fs = std::filesystem;

// ---------------------------------------------------------------------------------------------
// The shard of an array task.

EnvLookup process_env() {
  return [](const std::string& name) -> std::optional<std::string> {
    const char* v = std::getenv(name.c_str());
    if (v == nullptr) return std::nullopt;
    return std::string(v);
  };
}

namespace {

// A non-negative decimal integer that fits in int (Slurm ids and counts do).
std::optional<int> parse_count(const std::string& s) {
  if (s.empty() || s.size() > 9) return std::nullopt;
  for (char c : s)
    if (c < '0' || c > '9') return std::nullopt;
  int v = 0;
  auto [p, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || p != s.data() + s.size()) return std::nullopt;
  return v;
}

}  // namespace

ShardSpec shard_from_slurm_env(const EnvLookup& env) {
  const std::string what = "--shard slurm";
  const auto id_text = env("SLURM_ARRAY_TASK_ID");
  if (!id_text) {
    const auto job = env("SLURM_JOB_ID");
    if (job)
      throw Error(
          fmt::format("{}: SLURM_ARRAY_TASK_ID is not set: Slurm job {} is not an array job "
                      "(submit it with sbatch --array=1-N, or give --shard I/N)",
                      what, *job));
    throw Error(
        fmt::format("{}: SLURM_ARRAY_TASK_ID is not set: not running inside a Slurm job array "
                    "(submit with sbatch --array=1-N, or give --shard I/N)",
                    what));
  }
  const auto get_int = [&](const char* name, const std::optional<std::string>& text) {
    if (!text)
      throw Error(
          fmt::format("{}: {} is not set although SLURM_ARRAY_TASK_ID={} is (Slurm sets "
                      "SLURM_ARRAY_TASK_ID, _COUNT and _MIN in every array task)",
                      what, name, *id_text));
    const auto v = parse_count(*text);
    if (!v) throw Error(fmt::format("{}: {}='{}' is not a non-negative integer", what, name, *text));
    return *v;
  };
  const int id = get_int("SLURM_ARRAY_TASK_ID", id_text);
  const int count = get_int("SLURM_ARRAY_TASK_COUNT", env("SLURM_ARRAY_TASK_COUNT"));
  const int min = get_int("SLURM_ARRAY_TASK_MIN", env("SLURM_ARRAY_TASK_MIN"));
  if (count < 1) throw Error(fmt::format("{}: SLURM_ARRAY_TASK_COUNT={} (expected at least 1)", what, count));
  const long long last = static_cast<long long>(min) + count - 1;
  if (const auto max_text = env("SLURM_ARRAY_TASK_MAX")) {
    const int max = get_int("SLURM_ARRAY_TASK_MAX", max_text);
    if (max != last)
      throw Error(
          fmt::format("{}: the array is not contiguous: SLURM_ARRAY_TASK_MIN={} SLURM_ARRAY_TASK_MAX={} "
                      "but SLURM_ARRAY_TASK_COUNT={} (a stepped or listed --array such as 1-9:2 or "
                      "1,5,7 leaves a task unable to tell its shard; use --array=A-B)",
                      what, min, max, count));
  }
  if (id < min || id > last)
    throw Error(
        fmt::format("{}: SLURM_ARRAY_TASK_ID={} is outside the array {}-{} "
                    "(SLURM_ARRAY_TASK_MIN={}, SLURM_ARRAY_TASK_COUNT={})",
                    what, id, min, last, min, count));
  ShardSpec s;
  s.index = id - min + 1;
  s.count = count;
  return s;
}

ShardSpec shard_from_slurm_env() { return shard_from_slurm_env(process_env()); }

// ---------------------------------------------------------------------------------------------
// Scripts.

std::string SlurmLayout::shard_dir(int index) const { return shards_dir + "/" + std::to_string(index); }
std::string SlurmLayout::shard_log(int index, bool err) const {
  return logs_dir + "/shard-" + std::to_string(index) + (err ? ".err" : ".out");
}
std::string SlurmLayout::merge_log(bool err) const { return logs_dir + (err ? "/merge.err" : "/merge.out"); }

SlurmLayout slurm_layout(const std::string& out_dir) {
  SlurmLayout l;
  l.slurm_dir = out_dir + "/slurm";
  l.array_script = l.slurm_dir + "/array.sbatch";
  l.merge_script = l.slurm_dir + "/merge.sbatch";
  l.submit_script = l.slurm_dir + "/submit.sh";
  l.logs_dir = out_dir + "/logs";
  l.shards_dir = out_dir + "/shards";
  return l;
}

namespace {

// Every value goes into a script line: a control byte (a newline above all) would end that line,
// and what follows would run in the job, or, before the last #SBATCH line, make sbatch ignore
// the directives after it. Refused, for every field, whatever line it goes into.
void check_line_value(const std::string& field, const std::string& value) {
  for (char c : value)
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7F)
      throw Error(
          fmt::format("slurm: {} '{}' contains a control character ({}), which cannot be written into a "
                      "script line",
                      field, printable(value), printable(std::string(1, c))));
}

// #SBATCH lines are read by sbatch itself, not a shell: no quoting is possible there, and
// '%' starts a filename pattern in --output/--error.
void check_directive_value(const std::string& field, const std::string& value) {
  check_line_value(field, value);
  for (char c : value) {
    if (c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '%' || c == '"' || c == '\'' || c == '\\')
      throw Error(
          fmt::format("slurm: {} '{}' contains '{}', which cannot be written into an #SBATCH line "
                      "(expected no whitespace, quotes, backslash or '%')",
                      field, value, c == '\n' ? std::string("\\n") : std::string(1, c)));
  }
}

std::string header(const SlurmStudy& s, std::string_view what) {
  return fmt::format("#!/bin/bash\n# Written by `accelbench slurm` (accelbench {}): {}\n# scenario {}\n",
                     version(), what, comment_text(s.scenario_path));
}

void common_directives(std::string& t, const SlurmStudy& s) {
  t += fmt::format("#SBATCH --chdir={}\n", s.out_dir);
  if (!s.partition.empty()) t += fmt::format("#SBATCH --partition={}\n", s.partition);
}

std::string run_arguments(const SlurmStudy& s) {
  std::string a;
  if (s.allow_external) a += " --allow-external";
  if (s.trials) a += fmt::format(" --trials {}", *s.trials);
  if (s.seed) a += fmt::format(" --seed {}", *s.seed);
  for (const auto& kv : s.set_overrides) a += " --set " + shell_quote(kv);
  return a;
}

}  // namespace

void validate(const SlurmStudy& s) {
  if (s.accelbench_exe.empty()) throw Error("slurm: the accelbench executable path is empty");
  if (s.scenario_path.empty()) throw Error("slurm: the scenario path is empty");
  check_line_value("--accelbench", s.accelbench_exe);
  check_line_value("the scenario path", s.scenario_path);
  for (const auto& kv : s.set_overrides) check_line_value("--set", kv);
  if (s.out_dir.empty()) throw Error("slurm: --out is empty (expected a directory)");
  check_directive_value("--out", s.out_dir);
  if (s.shards < 1 || s.shards > 1'000'000)
    throw Error(fmt::format("slurm: --shards {} (expected 1 to 1000000)", s.shards));
  if (s.cpus_per_task < 1 || s.cpus_per_task > 4096)
    throw Error(fmt::format("slurm: --cpus-per-task {} (expected 1 to 4096)", s.cpus_per_task));
  if (s.trials && *s.trials < s.shards)
    throw Error(
        fmt::format("slurm: --trials {} is fewer than --shards {} (every shard needs at least one trial)",
                    *s.trials, s.shards));
  if (!s.partition.empty()) check_directive_value("--partition", s.partition);
  if (!s.time_limit.empty()) {
    // sbatch --time: MM, MM:SS, HH:MM:SS, D-HH, D-HH:MM, D-HH:MM:SS, or UNLIMITED/INFINITE.
    static const std::regex kTime(
        R"(^(\d+|\d+:\d+|\d+:\d+:\d+|\d+-\d+|\d+-\d+:\d+|\d+-\d+:\d+:\d+|UNLIMITED|INFINITE)$)");
    if (!std::regex_match(s.time_limit, kTime))
      throw Error(
          fmt::format("slurm: --time '{}' is not a Slurm time limit (expected MM, MM:SS, HH:MM:SS, "
                      "D-HH, D-HH:MM or D-HH:MM:SS)",
                      s.time_limit));
  }
  if (s.job_name.empty()) throw Error("slurm: the job name is empty");
  check_directive_value("job name", s.job_name);
}

std::string slurm_array_script(const SlurmStudy& s) {
  const auto l = slurm_layout(s.out_dir);
  std::string t = header(s, fmt::format("{} shards, task i runs shard i/{}", s.shards, s.shards));
  t += fmt::format("#SBATCH --job-name={}\n", s.job_name);
  t += fmt::format("#SBATCH --array=1-{}\n", s.shards);
  t += fmt::format("#SBATCH --output={}/shard-%a.out\n", l.logs_dir);
  t += fmt::format("#SBATCH --error={}/shard-%a.err\n", l.logs_dir);
  common_directives(t, s);
  t += "#SBATCH --ntasks=1\n";
  t += fmt::format("#SBATCH --cpus-per-task={}\n", s.cpus_per_task);
  if (!s.time_limit.empty()) t += fmt::format("#SBATCH --time={}\n", s.time_limit);
  t += "set -euo pipefail\n";
  t += "# --shard slurm takes the shard from SLURM_ARRAY_TASK_ID/_MIN/_COUNT; the task id names its "
       "directory.\n";
  t += "# No figures per shard: they would show a fraction of the trials; merge the study and plot that.\n";
  t += fmt::format(
      "exec {} run {} --shard slurm --threads {} --no-plots{} --out {}/\"$SLURM_ARRAY_TASK_ID\"\n",
      shell_quote(s.accelbench_exe), shell_quote(s.scenario_path), s.cpus_per_task, run_arguments(s),
      shell_quote(l.shards_dir));
  return t;
}

std::string slurm_merge_script(const SlurmStudy& s) {
  const auto l = slurm_layout(s.out_dir);
  std::string t = header(s, fmt::format("merges the {} shards once every one succeeded", s.shards));
  t += fmt::format("# submit with --dependency=afterok:<array job id> (see submit.sh)\n");
  t += fmt::format("#SBATCH --job-name={}-merge\n", s.job_name);
  t += fmt::format("#SBATCH --output={}\n", l.merge_log(false));
  t += fmt::format("#SBATCH --error={}\n", l.merge_log(true));
  common_directives(t, s);
  t += "#SBATCH --ntasks=1\n#SBATCH --cpus-per-task=1\n";
  // A failed shard makes afterok unsatisfiable: cancel the merge instead of leaving it pending forever.
  t += "#SBATCH --kill-on-invalid-dep=yes\n";
  if (!s.time_limit.empty()) t += fmt::format("#SBATCH --time={}\n", s.time_limit);
  t += "set -euo pipefail\n";
  t += "shards=()\n";
  t += fmt::format("for ((i = 1; i <= {}; i++)); do shards+=({}/\"$i\"); done\n", s.shards,
                   shell_quote(l.shards_dir));
  t += fmt::format("exec {} merge \"${{shards[@]}}\" --out {}\n", shell_quote(s.accelbench_exe),
                   shell_quote(s.out_dir));
  return t;
}

std::string slurm_submit_script(const SlurmStudy& s) {
  const auto l = slurm_layout(s.out_dir);
  std::string t = "#!/bin/bash\n";
  t += fmt::format(
      "# Written by `accelbench slurm` (accelbench {}): submits the shard array and the merge job\n",
      version());
  t += "# that runs only when every shard succeeded. Prints both job ids.\n";
  t += "set -euo pipefail\n";
  t += fmt::format("array=$(sbatch --parsable {})\n", shell_quote(l.array_script));
  t += "array=${array%%;*}\n";
  t += fmt::format("merge=$(sbatch --parsable --dependency=afterok:\"$array\" {})\n",
                   shell_quote(l.merge_script));
  t += "echo \"array job $array\"\necho \"merge job ${merge%%;*}\"\n";
  return t;
}

namespace {
void write_file(const std::string& path, const std::string& text, bool executable) {
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  if (!f) throw Error(fmt::format("slurm: cannot write '{}': {}", path, std::strerror(errno)));
  f << text;
  f.close();
  if (!f) throw Error(fmt::format("slurm: error writing '{}'", path));
  if (executable) {
    std::error_code ec;
    fs::permissions(path, fs::perms::owner_exec | fs::perms::group_exec | fs::perms::others_exec,
                    fs::perm_options::add, ec);
  }
}
}  // namespace

SlurmLayout write_slurm_scripts(const SlurmStudy& s) {
  validate(s);
  const auto l = slurm_layout(s.out_dir);
  for (const auto& d : {l.slurm_dir, l.logs_dir, l.shards_dir}) {
    std::error_code ec;
    fs::create_directories(d, ec);
    if (ec) throw Error(fmt::format("slurm: cannot create directory '{}': {}", d, ec.message()));
  }
  write_file(l.array_script, slurm_array_script(s), true);
  write_file(l.merge_script, slurm_merge_script(s), true);
  write_file(l.submit_script, slurm_submit_script(s), true);
  return l;
}

// ---------------------------------------------------------------------------------------------
// Child processes.

CommandResult run_command(const std::vector<std::string>& argv, double timeout_s) {
  if (argv.empty()) throw Error("run_command: empty command");
  SubprocessOptions options;
  options.timeout_s = timeout_s;  // then SIGKILL at once: sbatch and scontrol have nothing to save
  SubprocessResult p = run_subprocess(argv, options);
  if (!p.started()) throw Error(fmt::format("cannot run '{}': {}", argv[0], p.start_error));
  CommandResult r;
  r.exit_code = p.signal != 0 ? 128 + p.signal : p.exit_code;
  r.timed_out = p.timed_out;
  r.out = std::move(p.out);
  r.err = std::move(p.err);
  return r;
}

// ---------------------------------------------------------------------------------------------
// Submission and waiting.

std::string parse_sbatch_job_id(const std::string& output) {
  std::string line = output.substr(0, output.find('\n'));
  const auto semi = line.find(';');
  if (semi != std::string::npos) line = line.substr(0, semi);
  while (!line.empty() && (line.back() == '\r' || line.back() == ' ')) line.pop_back();
  if (line.empty() || !parse_count(line))
    throw Error(
        fmt::format("sbatch --parsable printed '{}' (expected a job id, e.g. 1234 or 1234;cluster)", output));
  return line;
}

namespace {
constexpr double kSbatchTimeout_s = 60.0;

std::string submit_one(const std::vector<std::string>& argv) {
  const auto r = run_command(argv, kSbatchTimeout_s);
  std::string cmd;
  for (const auto& a : argv) cmd += (cmd.empty() ? "" : " ") + a;
  if (r.timed_out) throw Error(fmt::format("'{}' did not answer within {:.0f} s", cmd, kSbatchTimeout_s));
  if (r.exit_code != 0)
    throw Error(fmt::format("'{}' failed (exit {}): {}", cmd, r.exit_code, r.err.empty() ? r.out : r.err));
  return parse_sbatch_job_id(r.out);
}
}  // namespace

SlurmSubmission submit_slurm(const SlurmLayout& layout, const std::string& sbatch) {
  SlurmSubmission s;
  s.array_job_id = submit_one({sbatch, "--parsable", layout.array_script});
  s.merge_job_id =
      submit_one({sbatch, "--parsable", "--dependency=afterok:" + s.array_job_id, layout.merge_script});
  return s;
}

bool SlurmJobRecord::finished() const {
  static const std::set<std::string> kActive = {
      "PENDING",      "RUNNING",  "COMPLETING", "CONFIGURING", "SUSPENDED", "REQUEUED",     "REQUEUE_FED",
      "REQUEUE_HOLD", "RESIZING", "SIGNALING",  "STAGE_OUT",   "STOPPED",   "RESV_DEL_HOLD"};
  return !state.empty() && kActive.count(state) == 0;
}

namespace {
// Value of " Key=" in a one-line scontrol record: up to the next space.
std::string field(const std::string& line, const std::string& key) {
  const std::string needle = key + "=";
  std::size_t pos = 0;
  while ((pos = line.find(needle, pos)) != std::string::npos) {
    if (pos == 0 || line[pos - 1] == ' ') {
      const auto start = pos + needle.size();
      const auto end = line.find(' ', start);
      return line.substr(start, end == std::string::npos ? std::string::npos : end - start);
    }
    pos += needle.size();
  }
  return {};
}
}  // namespace

std::vector<SlurmJobRecord> parse_scontrol_jobs(const std::string& text) {
  std::vector<SlurmJobRecord> jobs;
  std::istringstream in(text);
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    SlurmJobRecord j;
    j.job_id = field(line, "JobId");
    if (j.job_id.empty()) throw Error(fmt::format("scontrol show job: line {} has no JobId: '{}'", n, line));
    j.array_job_id = field(line, "ArrayJobId");
    j.array_task_id = field(line, "ArrayTaskId");
    j.state = field(line, "JobState");
    j.reason = field(line, "Reason");
    const auto ec = field(line, "ExitCode");
    const auto colon = ec.find(':');
    if (colon != std::string::npos) {
      j.exit_code = parse_count(ec.substr(0, colon)).value_or(0);
      j.exit_signal = parse_count(ec.substr(colon + 1)).value_or(0);
    }
    jobs.push_back(std::move(j));
  }
  return jobs;
}

namespace {
std::vector<SlurmJobRecord> show_job(const std::string& scontrol, const std::string& id) {
  const auto r = run_command({scontrol, "show", "job", id, "-o"}, 30.0);
  if (r.timed_out) throw Error(fmt::format("'{} show job {}' did not answer within 30 s", scontrol, id));
  if (r.exit_code != 0)
    throw Error(
        fmt::format("'{} show job {} -o' failed (exit {}): {} (a finished job is forgotten after "
                    "MinJobAge seconds)",
                    scontrol, id, r.exit_code, r.err.empty() ? r.out : r.err));
  return parse_scontrol_jobs(r.out);
}
}  // namespace

SlurmOutcome wait_slurm(const SlurmSubmission& jobs, const SlurmLayout& layout, double timeout_s,
                        double poll_s, const std::string& scontrol) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  SlurmOutcome o;
  for (;;) {
    const auto merge = show_job(scontrol, jobs.merge_job_id);
    o.shards = show_job(scontrol, jobs.array_job_id);
    bool shards_active = false;
    for (const auto& t : o.shards) shards_active = shards_active || !t.finished();
    const bool merge_done = !merge.empty() && merge.front().finished();
    const bool merge_never = !merge.empty() && merge.front().state == "PENDING" &&
                             merge.front().reason == "DependencyNeverSatisfied";
    if (!merge.empty()) {
      o.merge_state = merge.front().state;
      if (merge_never) o.merge_state += " (DependencyNeverSatisfied)";
      o.merged = merge.front().state == "COMPLETED" && merge.front().exit_code == 0;
    }
    if ((merge_done || merge_never) && !shards_active) break;
    if (std::chrono::steady_clock::now() >= deadline)
      throw Error(
          fmt::format("slurm: waited {:.0f} s and the study is not done (merge job {} {}; array job {} "
                      "has tasks pending or running); they keep running: scancel {} {} to stop them",
                      timeout_s, jobs.merge_job_id, o.merge_state, jobs.array_job_id, jobs.array_job_id,
                      jobs.merge_job_id));
    std::this_thread::sleep_for(std::chrono::duration<double>(poll_s));
  }

  std::string failed;
  for (const auto& t : o.shards) {
    if (t.state == "COMPLETED" && t.exit_code == 0) continue;
    const auto index = parse_count(t.array_task_id);
    if (index) o.failed_shards.push_back(*index);
    failed +=
        fmt::format("\n  shard {} (job {}): {} exit {}{}{}", t.array_task_id, t.job_id, t.state, t.exit_code,
                    t.exit_signal ? fmt::format(" signal {}", t.exit_signal) : std::string(),
                    index ? fmt::format(", log {}", layout.shard_log(*index, true)) : std::string());
  }
  if (o.merged) {
    o.message = fmt::format("merge job {} completed; shard array {} all completed", jobs.merge_job_id,
                            jobs.array_job_id);
  } else if (!failed.empty()) {
    o.message =
        fmt::format("{} of {} shards failed, so merge job {} did not run ({}):{}", o.failed_shards.size(),
                    o.shards.size(), jobs.merge_job_id, o.merge_state, failed);
  } else {
    o.message = fmt::format("every shard of array {} completed but merge job {} ended {}; see {}",
                            jobs.array_job_id, jobs.merge_job_id, o.merge_state, layout.merge_log(true));
  }
  return o;
}

}  // namespace accelbench::study
