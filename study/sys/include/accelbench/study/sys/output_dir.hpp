#pragma once
// Output directories as transactions: what a command finds in --out decides, before it writes a
// byte, whether it may write there, and nothing outside its own outputs is ever removed.
//
//   OutputDir          run, sweep, calibrate, tilt, allan, merge, slurm, regress: --out is created,
//                      locked for the command's lifetime and its contents checked (below)
//   StagedOutputDir    simulate: the files are made in a temporary sibling and renamed into
//                      place complete, so --out is always the old directory or the new one
//   check_output_file  apply: its one output file
//
// Lock: flock(2) on DIR/.accelbench.lock, which holds the holder's PID and command. A second
// process is refused naming that PID. The kernel drops a flock when its holder exits, however
// it ends, so the lock of a dead process never blocks; the file is removed on release.
//
// Contents, checked under the lock. The entries of DIR (the lock and the manifest aside) are
// this command's outputs (OutputKind::outputs), tolerated (OutputKind::tolerated: left alone) or
// foreign. DIR/.accelbench-output, the manifest, records per command a hash of the identity
// (what determines the outputs: for run the resolved scenario, seed, trials, shard, methods and
// version) it last wrote under.
//   no entries                                     written
//   outputs of the same identity                   replaced: removed first (keep_same: kept,
//                                                  the command continues them, e.g. sweep points)
//   outputs of another identity or none recorded   refused, unless force (removed first) or
//                                                  resume (kept as they are)
//   foreign entries                                refused, unless force (they are left alone;
//                                                  this command's outputs are removed first)
// An input of the command (OutputDirOptions::inputs) that is, or is inside, one of the outputs
// found in DIR is refused before anything is removed: writing or clearing would destroy it.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace accelbench::study {

/// The entries a command writes at the top level of its --out.
struct OutputKind {
  std::string command;                 ///< "run", "calibrate", ... (messages, manifest)
  std::vector<std::string> outputs;    ///< fnmatch(3) patterns of entry names, e.g. "hist_*"
  std::vector<std::string> tolerated;  ///< patterns of entries left alone (merge in a slurm study)
  bool keep_same = false;              ///< same identity: keep the outputs (the command continues them)
};

struct OutputDirOptions {
  std::string identity;             ///< what determines the outputs (hashed into the manifest)
  bool force = false;               ///< replace what is there (--force)
  bool resume = false;              ///< continue what is there (run --resume): contents not checked
  bool shared = false;              ///< a shared lock: shards of one sweep writing beside each other
  std::vector<std::string> inputs;  ///< files the command reads (missing ones are ignored)
};

/// The lock alone: flock on DIR/.accelbench.lock (DIR must exist). Throws Error naming the
/// holder's PID when another process holds it.
class DirLock {
 public:
  DirLock(const std::string& dir, const std::string& command, bool shared = false);
  ~DirLock();
  DirLock(const DirLock&) = delete;
  DirLock& operator=(const DirLock&) = delete;

 private:
  std::string path_;
  int fd_ = -1;
  bool shared_ = false;
};

class OutputDir {
 public:
  /// Call once every option and input is validated: creates dir, locks it, checks and clears
  /// as above and records the identity. Throws Error saying what is there and what to do.
  OutputDir(const std::string& dir, const OutputKind& kind, const OutputDirOptions& options);
  ~OutputDir();  // releases the lock
  OutputDir(const OutputDir&) = delete;
  OutputDir& operator=(const OutputDir&) = delete;
  const std::string& path() const { return dir_; }
  /// What was found and done ("" for an empty directory), for the command to print.
  const std::string& note() const { return note_; }

 private:
  std::string dir_, note_;
  std::unique_ptr<DirLock> lock_;
};

/// simulate's output: built in DIR's parent as .NAME.accelbench-staging.PID.N, renamed onto DIR by
/// commit(). DIR may be missing or empty; simulate's own outputs are replaced only with force;
/// anything else in DIR is refused (replacing the directory would lose it). A helper process
/// (forked at construction, no exec) removes the staging directory if this process dies before
/// commit, SIGKILL included; an exception removes it through the destructor. Staging directories
/// of dead processes found beside DIR are removed.
class StagedOutputDir {
 public:
  StagedOutputDir(const std::string& dir, const OutputKind& kind, bool force,
                  const std::vector<std::string>& inputs);
  ~StagedOutputDir();
  StagedOutputDir(const StagedOutputDir&) = delete;
  StagedOutputDir& operator=(const StagedOutputDir&) = delete;
  /// Where the files go until commit.
  const std::string& path() const { return staging_; }
  /// The directory the outputs end up in.
  const std::string& target() const { return target_; }
  /// Atomically replaces the target (renameat2 RENAME_EXCHANGE, then the old one is removed) or
  /// creates it (RENAME_NOREPLACE: refused when it appeared meanwhile).
  void commit();

 private:
  void finish_helper(bool done);
  std::string target_, staging_;
  std::unique_ptr<DirLock> lock_;
  int helper_fd_ = -1;
  long helper_pid_ = -1;
  bool committed_ = false;
};

/// apply's output file: refused when it exists and is not a regular file (a directory, a
/// symlink, a FIFO, a device) or is one of the inputs (the same inode: by its path, a symlink or
/// a hard link). Error says which.
void check_output_file(const std::string& path, const std::vector<std::string>& inputs,
                       const std::string& command);

/// Stable 64-bit FNV-1a of text, as 16 hex digits (the manifest's identity hash).
std::string identity_hash(const std::string& text);

}  // namespace accelbench::study
