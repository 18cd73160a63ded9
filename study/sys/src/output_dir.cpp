#include "accelbench/study/sys/output_dir.hpp"

#include <fcntl.h>
#include <fnmatch.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <set>
#include <thread>
#include <utility>

#include "accelbench/model/types.hpp"
#include "accelbench/study/sys/atomic_write.hpp"

namespace accelbench::study {

namespace fs = std::filesystem;

namespace {

constexpr const char* kLockName = ".accelbench.lock";
constexpr const char* kManifestName = ".accelbench-output";

std::string sys_error(int err) { return std::strerror(err); }

/// A name as it can be printed on one line: control bytes shown as '?'.
std::string without_controls(const std::string& s) {
  std::string out;
  for (char c : s) out += (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) ? '?' : c;
  return out;
}

std::string in_quotes(const std::string& path) { return "'" + without_controls(path) + "'"; }

std::string list_names(const std::vector<std::string>& names) {
  std::string s;
  for (std::size_t i = 0; i < names.size() && i < 5; ++i) s += (i ? ", " : "") + without_controls(names[i]);
  if (names.size() > 5) s += ", and " + std::to_string(names.size() - 5) + " more";
  return s;
}

bool matches(const std::vector<std::string>& patterns, const std::string& name) {
  for (const auto& p : patterns)
    if (::fnmatch(p.c_str(), name.c_str(), 0) == 0) return true;
  return false;
}

/// One of the command's outputs: a pattern matches, or it is the temporary of one that
/// write_file_atomic or a figure left behind (".NAME.tmp.PID.N").
bool is_output(const OutputKind& kind, const std::string& name) {
  if (matches(kind.outputs, name)) return true;
  const auto tmp = name.find(".tmp.");
  return name.size() > 1 && name[0] == '.' && tmp != std::string::npos && tmp > 1 &&
         matches(kind.outputs, name.substr(1, tmp - 1));
}

struct Contents {
  std::vector<std::string> outputs, foreign;
};

Contents classify(const std::string& dir, const OutputKind& kind) {
  Contents c;
  std::error_code ec;
  for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name == kLockName || name == kManifestName) continue;
    if (is_output(kind, name))
      c.outputs.push_back(name);
    else if (!matches(kind.tolerated, name))
      c.foreign.push_back(name);
  }
  if (ec) throw Error(kind.command + ": cannot list --out " + in_quotes(dir) + ": " + ec.message());
  // The command's main files first (the order of its patterns), so a message names them.
  const auto rank = [&](const std::string& n) {
    for (std::size_t i = 0; i < kind.outputs.size(); ++i)
      if (::fnmatch(kind.outputs[i].c_str(), n.c_str(), 0) == 0) return i;
    return kind.outputs.size();
  };
  std::sort(c.outputs.begin(), c.outputs.end(), [&](const std::string& a, const std::string& b) {
    const auto ra = rank(a), rb = rank(b);
    return ra != rb ? ra < rb : a < b;
  });
  std::sort(c.foreign.begin(), c.foreign.end());
  return c;
}

using FileId = std::pair<dev_t, ino_t>;

std::set<FileId> input_ids(const std::vector<std::string>& inputs) {
  std::set<FileId> ids;
  for (const auto& in : inputs) {
    struct stat st {};
    if (!in.empty() && ::stat(in.c_str(), &st) == 0) ids.insert({st.st_dev, st.st_ino});
  }
  return ids;
}

/// The first path at or under p (symlinks not followed) that is one of ids, or "".
std::string find_input(const fs::path& p, const std::set<FileId>& ids) {
  struct stat st {};
  if (::lstat(p.c_str(), &st) != 0) return "";
  if (ids.count({st.st_dev, st.st_ino})) return p.string();
  if (!S_ISDIR(st.st_mode)) return "";
  std::error_code ec;
  for (fs::recursive_directory_iterator it(p, fs::directory_options::none, ec), end; !ec && it != end;
       it.increment(ec)) {
    struct stat s {};
    if (::lstat(it->path().c_str(), &s) == 0 && ids.count({s.st_dev, s.st_ino})) return it->path().string();
  }
  return "";
}

void refuse_inputs(const std::string& dir, const std::vector<std::string>& entries,
                   const std::vector<std::string>& inputs, const std::string& command, const char* why) {
  const auto ids = input_ids(inputs);
  if (ids.empty()) return;
  for (const auto& e : entries) {
    const std::string hit = find_input(fs::path(dir) / e, ids);
    if (!hit.empty())
      throw Error(command + ": --out " + in_quotes(dir) + " holds " + in_quotes(hit) + ", an input of this " +
                  command + "; " + why + ": choose another --out");
  }
}

void remove_entries(const std::string& dir, const std::vector<std::string>& names,
                    const std::string& command) {
  for (const auto& n : names) {
    std::error_code ec;
    fs::remove_all(fs::path(dir) / n, ec);  // removes a symlink, never what it points to
    if (ec)
      throw Error(command + ": cannot remove the earlier output " + in_quotes((fs::path(dir) / n).string()) +
                  ": " + ec.message());
  }
}

/// The manifest: "COMMAND HASH" lines.
std::vector<std::pair<std::string, std::string>> read_manifest(const std::string& dir) {
  std::vector<std::pair<std::string, std::string>> lines;
  const fs::path p = fs::path(dir) / kManifestName;
  struct stat st {};
  if (::lstat(p.c_str(), &st) != 0 || !S_ISREG(st.st_mode)) return lines;
  std::string text;
  try {
    text = read_file(p.string());
  } catch (const Error&) {
    return lines;
  }
  std::size_t pos = 0;
  while (pos < text.size()) {
    std::size_t end = text.find('\n', pos);
    if (end == std::string::npos) end = text.size();
    const std::string line = text.substr(pos, end - pos);
    pos = end + 1;
    const auto sp = line.find(' ');
    if (line.empty() || line[0] == '#' || sp == std::string::npos) continue;
    lines.emplace_back(line.substr(0, sp), line.substr(sp + 1));
  }
  return lines;
}

void write_manifest(const std::string& dir, const std::string& command, const std::string& hash) {
  auto lines = read_manifest(dir);
  std::string text =
      "# accelbench: the commands that wrote this directory and a hash of what determined it\n";
  bool put = false;
  for (auto& [c, h] : lines) {
    if (c == command) h = hash, put = true;
    text += c + " " + h + "\n";
  }
  if (!put) text += command + " " + hash + "\n";
  write_file_atomic((fs::path(dir) / kManifestName).string(), text);
}

std::string holder_of(int fd) {
  char buf[256];
  const ssize_t n = ::pread(fd, buf, sizeof buf - 1, 0);
  std::string s = n > 0 ? std::string(buf, static_cast<std::size_t>(n)) : std::string();
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
  const auto sp = s.find(' ');
  if (s.empty()) return "PID unknown";
  return "PID " + without_controls(s.substr(0, sp)) +
         (sp == std::string::npos ? "" : ", accelbench " + without_controls(s.substr(sp + 1)));
}

const char* kind_of(mode_t m) {
  if (S_ISDIR(m)) return "a directory";
  if (S_ISLNK(m)) return "a symbolic link";
  if (S_ISFIFO(m)) return "a FIFO";
  if (S_ISCHR(m) || S_ISBLK(m)) return "a device file";
  if (S_ISSOCK(m)) return "a socket";
  return "a regular file";
}

/// dir as an existing directory (created with its parents when missing); Error for anything else.
void make_directory(const std::string& dir, const std::string& command) {
  if (dir.empty()) throw Error(command + ": --out is empty");
  struct stat st {};
  if (::stat(dir.c_str(), &st) == 0) {
    if (!S_ISDIR(st.st_mode))
      throw Error(command + ": --out " + in_quotes(dir) + " exists and is " + kind_of(st.st_mode) +
                  ", not a directory; give a directory (it is created when missing)");
    return;
  }
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw Error(command + ": cannot create --out " + in_quotes(dir) + ": " + ec.message());
}

}  // namespace

std::string identity_hash(const std::string& text) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : text) {
    h ^= c;
    h *= 1099511628211ull;
  }
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

// ---------------------------------------------------------------------------------------------

DirLock::DirLock(const std::string& dir, const std::string& command, bool shared) : shared_(shared) {
  path_ = (fs::path(dir) / kLockName).string();
  for (int attempt = 0;; ++attempt) {
    // O_NOFOLLOW: a symlink planted under the lock's name is never followed and truncated.
    const int fd = ::open(path_.c_str(), O_RDWR | O_CREAT | O_NOFOLLOW | O_CLOEXEC, 0644);
    if (fd < 0)
      throw Error(command + ": cannot lock --out " + in_quotes(dir) + ": " + in_quotes(path_) + ": " +
                  sys_error(errno));
    if (::flock(fd, (shared ? LOCK_SH : LOCK_EX) | LOCK_NB) != 0) {
      const int err = errno;
      const std::string holder = holder_of(fd);
      ::close(fd);
      if (err == EWOULDBLOCK)
        throw Error(command + ": --out " + in_quotes(dir) + " is in use by another accelbench process (" +
                    holder + "); wait for it to end or choose another --out");
      throw Error(command + ": cannot lock --out " + in_quotes(dir) + ": " + sys_error(err));
    }
    // The last holder removes the file on release: a lock taken on a removed (or replaced) file
    // guards nothing, so take it again on the file now there.
    struct stat a {};
    struct stat b {};
    if (::fstat(fd, &a) == 0 && ::lstat(path_.c_str(), &b) == 0 && a.st_dev == b.st_dev &&
        a.st_ino == b.st_ino) {
      fd_ = fd;
      break;
    }
    ::close(fd);
    if (attempt >= 100)
      throw Error(command + ": cannot lock --out " + in_quotes(dir) + ": the lock file keeps changing");
  }
  const std::string me = std::to_string(::getpid()) + " " + command + "\n";
  if (::ftruncate(fd_, 0) != 0 || ::pwrite(fd_, me.data(), me.size(), 0) < 0) {
    // the lock holds without the PID; a refused process then says "PID unknown"
  }
}

DirLock::~DirLock() {
  if (fd_ < 0) return;
  // Remove the file only while it is still ours and nobody shares it (a shared holder that can
  // take it exclusively is the last one).
  struct stat a {};
  struct stat b {};
  const bool ours = ::fstat(fd_, &a) == 0 && ::lstat(path_.c_str(), &b) == 0 && a.st_dev == b.st_dev &&
                    a.st_ino == b.st_ino;
  if (ours && (!shared_ || ::flock(fd_, LOCK_EX | LOCK_NB) == 0)) ::unlink(path_.c_str());
  ::close(fd_);
}

// ---------------------------------------------------------------------------------------------

OutputDir::OutputDir(const std::string& dir, const OutputKind& kind, const OutputDirOptions& o) : dir_(dir) {
  const std::string& cmd = kind.command;
  make_directory(dir, cmd);
  lock_ = std::make_unique<DirLock>(dir, cmd, o.shared);
  const std::string hash = identity_hash(cmd + "\n" + o.identity);
  if (!o.resume) {
    const Contents c = classify(dir, kind);
    std::string recorded;
    for (const auto& [command, h] : read_manifest(dir))
      if (command == cmd) recorded = h;
    if (!c.foreign.empty() && !o.force)
      throw Error(cmd + ": --out " + in_quotes(dir) + " is not empty and holds entries " + cmd +
                  " does not write (" + list_names(c.foreign) +
                  "); choose a new or empty directory, or give --force to write beside them (only " + cmd +
                  "'s own outputs there are removed first)");
    bool clear = false;
    if (!c.outputs.empty()) {
      if (!recorded.empty() && recorded == hash) {
        clear = !kind.keep_same;
        if (clear) note_ = "replaced the earlier output of the same " + cmd + " in " + without_controls(dir);
      } else if (o.force) {
        clear = true;
        note_ = "--force: removed the earlier " + cmd + " output in " + without_controls(dir) + " (" +
                list_names(c.outputs) + ")";
      } else {
        const std::string what = recorded.empty()
                                     ? cmd + " outputs this accelbench did not record writing (" +
                                           list_names(c.outputs) + ": an older version's, or copied in)"
                                     : "the output of another " + cmd + " (" + list_names(c.outputs) +
                                           "), made from different inputs or options";
        throw Error(cmd + ": --out " + in_quotes(dir) + " holds " + what + "; give --force to replace it, " +
                    (cmd == "run" ? "run --resume DIR to continue it, " : "") + "or choose another --out");
      }
    }
    refuse_inputs(
        dir, c.outputs, o.inputs, cmd,
        clear ? "removing the earlier output would destroy it" : "writing the outputs would destroy it");
    if (clear) remove_entries(dir, c.outputs, cmd);
    if (!c.foreign.empty()) {
      const std::string beside = "writing beside " + std::to_string(c.foreign.size()) +
                                 " entries that are not " + cmd + "'s (" + list_names(c.foreign) + ")";
      note_ = note_.empty() ? "--force: " + beside : note_ + "; " + beside;
    }
  }
  write_manifest(dir, cmd, hash);
}

OutputDir::~OutputDir() = default;

// ---------------------------------------------------------------------------------------------

namespace {

constexpr const char* kStagingTag = ".accelbench-staging.";

/// Removes what a staging directory's creator left behind when it died without a helper to clean
/// up (its whole process group killed).
void remove_stale_staging(const fs::path& parent, const std::string& name) {
  const std::string prefix = "." + name + kStagingTag;
  std::error_code ec;
  for (fs::directory_iterator it(parent, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string n = it->path().filename().string();
    if (n.compare(0, prefix.size(), prefix) != 0) continue;
    const long pid = std::strtol(n.c_str() + prefix.size(), nullptr, 10);
    if (pid > 0 && ::kill(static_cast<pid_t>(pid), 0) != 0 && errno == ESRCH) {
      std::error_code rm;
      fs::remove_all(it->path(), rm);
    }
  }
}

/// Removes a lock file once nobody holds it. The dead holder's lock goes a moment after its pipe
/// closes (the kernel releases files late in an exit), so wait a little; a live holder keeps it.
void remove_free_lock(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDWR | O_NOFOLLOW | O_CLOEXEC);
  if (fd < 0) return;
  bool free = false;
  for (int i = 0; i < 100 && !(free = ::flock(fd, LOCK_EX | LOCK_NB) == 0); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  struct stat a {};
  struct stat b {};
  if (free && ::fstat(fd, &a) == 0 && ::lstat(path.c_str(), &b) == 0 && a.st_dev == b.st_dev &&
      a.st_ino == b.st_ino)
    ::unlink(path.c_str());
  ::close(fd);
}

[[noreturn]] void run_helper(int fd, const std::string& staging, const std::string& lock) {
  // A child of a fork without exec: only what is needed. Own process group and no SIGINT/TERM,
  // so the signal that ends the parent (a terminal's Ctrl-C goes to the whole group) leaves the
  // helper to clean up after it.
  ::setpgid(0, 0);
  ::signal(SIGINT, SIG_IGN);
  ::signal(SIGTERM, SIG_IGN);
  ::signal(SIGHUP, SIG_IGN);
  const int null = ::open("/dev/null", O_RDWR);
  if (null >= 0)
    for (int i = 0; i < 3; ++i) ::dup2(null, i);
  // Nothing else of the parent's stays open here: not its output pipes, not its lock.
  if (fd != 3) {
    ::dup2(fd, 3);
    fd = 3;
  }
  ::close_range(4, ~0U, 0);
  char c = 0;
  ssize_t n;
  do n = ::read(fd, &c, 1);
  while (n < 0 && errno == EINTR);
  if (n == 1 && c == 'K') ::_exit(0);  // the parent finished or cleaned up itself
  // The parent ended without a word: the old --out as it was, without the dead process's lock,
  // then its staging directory removed last (so once it is gone, all is clean). A figure program
  // it started may still be writing there, so try for a while.
  if (!lock.empty()) remove_free_lock(lock);
  for (int i = 0; i < 50; ++i) {
    std::error_code ec;
    fs::remove_all(staging, ec);
    if (!fs::exists(fs::symlink_status(staging, ec))) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  ::_exit(0);
}

}  // namespace

StagedOutputDir::StagedOutputDir(const std::string& dir, const OutputKind& kind, bool force,
                                 const std::vector<std::string>& inputs) {
  const std::string& cmd = kind.command;
  if (dir.empty()) throw Error(cmd + ": --out is empty");
  fs::path t = fs::absolute(fs::path(dir)).lexically_normal();
  if (!t.has_filename()) t = t.parent_path();  // a trailing '/'
  std::error_code ec;
  struct stat st {};
  if (::lstat(t.c_str(), &st) == 0 && S_ISLNK(st.st_mode)) {
    t = fs::canonical(t, ec);  // replace the directory the link names, keep the link
    if (ec) throw Error(cmd + ": --out " + in_quotes(dir) + ": " + ec.message());
  }
  const std::string name = t.filename().string();
  if (name.empty() || name == "." || name == ".." || t == t.root_path())
    throw Error(cmd + ": --out " + in_quotes(dir) +
                " must name a directory of its own (it is replaced as a whole)");
  target_ = t.string();
  const fs::path parent = t.parent_path();
  if (::lstat(target_.c_str(), &st) == 0) {
    if (!S_ISDIR(st.st_mode))
      throw Error(cmd + ": --out " + in_quotes(dir) + " exists and is " + kind_of(st.st_mode) +
                  ", not a directory; give a directory (it is created when missing)");
    lock_ = std::make_unique<DirLock>(target_, cmd);
    const Contents c = classify(target_, kind);
    if (!c.foreign.empty())
      throw Error(cmd + ": --out " + in_quotes(dir) + " holds entries " + cmd + " does not write (" +
                  list_names(c.foreign) + "); " + cmd +
                  " replaces the whole directory, so they would be lost: move them or choose another --out");
    if (!c.outputs.empty() && !force)
      throw Error(cmd + ": --out " + in_quotes(dir) + " holds an earlier " + cmd + " output (" +
                  list_names(c.outputs) +
                  "); give --force to replace it (the old one stays until the new one is complete) or choose "
                  "another --out");
    refuse_inputs(target_, c.outputs, inputs, cmd, "replacing the directory would destroy it");
  } else if (errno == ENOENT) {
    fs::create_directories(parent, ec);
    if (ec) throw Error(cmd + ": cannot create the parent of --out " + in_quotes(dir) + ": " + ec.message());
  } else {
    throw Error(cmd + ": --out " + in_quotes(dir) + ": " + sys_error(errno));
  }
  remove_stale_staging(parent, name);
  static std::atomic<unsigned> counter{0};
  staging_ = (parent / ("." + name + kStagingTag + std::to_string(::getpid()) + "." +
                        std::to_string(counter.fetch_add(1))))
                 .string();
  if (::mkdir(staging_.c_str(), 0755) != 0)
    throw Error(cmd + ": cannot create a directory beside --out " + in_quotes(dir) + ": " + sys_error(errno));
  int p[2];
  if (::pipe2(p, O_CLOEXEC) != 0) {
    const int err = errno;
    fs::remove_all(staging_, ec);
    throw Error(cmd + ": pipe: " + sys_error(err));
  }
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::close(p[1]);
    run_helper(p[0], staging_, lock_ ? (fs::path(target_) / kLockName).string() : std::string());
  }
  ::close(p[0]);
  if (pid < 0) {
    const int err = errno;
    ::close(p[1]);
    fs::remove_all(staging_, ec);
    throw Error(cmd + ": fork: " + sys_error(err));
  }
  helper_fd_ = p[1];
  helper_pid_ = pid;
}

void StagedOutputDir::finish_helper(bool done) {
  if (helper_fd_ < 0) return;
  if (done) {
    const char k = 'K';
    (void)!::write(helper_fd_, &k, 1);
  }
  ::close(helper_fd_);  // without 'K' the helper removes the staging directory
  helper_fd_ = -1;
  int status = 0;
  while (::waitpid(static_cast<pid_t>(helper_pid_), &status, 0) < 0 && errno == EINTR) {
  }
}

void StagedOutputDir::commit() {
  struct stat st {};
  const bool exists = ::lstat(target_.c_str(), &st) == 0;
  int r = ::renameat2(AT_FDCWD, staging_.c_str(), AT_FDCWD, target_.c_str(),
                      exists ? RENAME_EXCHANGE : RENAME_NOREPLACE);
  if (r != 0 && (errno == EINVAL || errno == ENOSYS)) {
    // A file system without renameat2's flags: move the old one aside first (for a moment --out
    // is missing, never mixed).
    if (exists) {
      const std::string aside = staging_ + ".old";
      if (::rename(target_.c_str(), aside.c_str()) != 0)
        r = -1;
      else if ((r = ::rename(staging_.c_str(), target_.c_str())) != 0)
        ::rename(aside.c_str(), target_.c_str());
      else if (::rename(aside.c_str(), staging_.c_str()) != 0) {
        std::error_code ec;
        fs::remove_all(aside, ec);
      }
    } else {
      r = ::rename(staging_.c_str(), target_.c_str());
    }
  }
  if (r != 0) {
    const int err = errno;
    throw Error("cannot put the output in place at " + in_quotes(target_) + ": " +
                (err == EEXIST || err == ENOTEMPTY ? std::string("it appeared meanwhile (another process?)")
                                                   : sys_error(err)));
  }
  committed_ = true;
  // staging_ now holds the old directory (or nothing): the helper must not need to remove it.
  std::error_code ec;
  fs::remove_all(staging_, ec);
  finish_helper(true);
  lock_.reset();
}

StagedOutputDir::~StagedOutputDir() {
  if (!committed_) {
    std::error_code ec;
    fs::remove_all(staging_, ec);
    finish_helper(!fs::exists(fs::symlink_status(staging_, ec)));
  }
  lock_.reset();
}

// ---------------------------------------------------------------------------------------------

void check_output_file(const std::string& path, const std::vector<std::string>& inputs,
                       const std::string& command) {
  if (path.empty()) throw Error(command + ": --out is empty");
  struct stat st {};
  if (::lstat(path.c_str(), &st) != 0) return;  // a new file
  if (!S_ISREG(st.st_mode))
    throw Error(command + ": --out " + in_quotes(path) + " exists and is " + kind_of(st.st_mode) +
                ", not a regular file; it is left alone: give the path of a new or regular file");
  for (const auto& in : inputs) {
    struct stat s {};
    if (!in.empty() && ::stat(in.c_str(), &s) == 0 && s.st_dev == st.st_dev && s.st_ino == st.st_ino)
      throw Error(command + ": --out " + in_quotes(path) + " is the input " + in_quotes(in) +
                  " (the same file" + (path == in ? "" : ", through a link") +
                  "); writing it would destroy the input: give another --out");
  }
}

}  // namespace accelbench::study
