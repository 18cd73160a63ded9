#pragma once
// Atomic file output: a result file either has its complete new content or its old one.
//
//   write_file_atomic(path, content):
//     1. write content to "<dir>/.<name>.tmp.<pid>.<n>" (same directory, so rename is atomic;
//        the temporary never carries the final name, so a crash leaves only a dot-file)
//     2. fsync it, close it, rename it over path (POSIX rename: readers see old or new)
//   On any failure the temporary is removed, path is untouched and Error names the file and
//   the system's reason. A path that exists and is not a regular file (a directory, symlink,
//   FIFO, device) is refused: the rename would replace it.
#include <string>
#include <string_view>

namespace accelbench::study {

void write_file_atomic(const std::string& path, std::string_view content);

/// Creates dir and its parents if missing; Error names the directory when that fails or when
/// the path exists and is not a directory.
void ensure_directory(const std::string& dir);

/// Reads a whole file; Error names the file and the reason.
std::string read_file(const std::string& path);

/// A temporary path in the same directory as path that write_file_atomic would use
/// (exposed for other writers that must produce a file through a rename, e.g. gnuplot output).
std::string temp_path_for(const std::string& path);

/// Renames tmp over path (atomic), removing tmp and throwing Error naming path on failure.
void commit_temp_file(const std::string& tmp, const std::string& path);

}  // namespace accelbench::study
