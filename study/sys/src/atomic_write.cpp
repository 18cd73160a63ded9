#include "accelbench/study/sys/atomic_write.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "accelbench/model/types.hpp"

namespace accelbench::study {
namespace fs = std::filesystem;

std::string temp_path_for(const std::string& path) {
  static std::atomic<unsigned long> counter{0};
  const fs::path p(path);
  // built by appends: GCC 12's -Wrestrict misfires on `"." + std::string` at -O2
  std::string name(1, '.');
  name.append(p.filename().string());
  name.append(".tmp.");
  name.append(std::to_string(::getpid()));
  name.push_back('.');
  name.append(std::to_string(counter.fetch_add(1)));
  return (p.parent_path() / name).string();
}

void commit_temp_file(const std::string& tmp, const std::string& path) {
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    const int err = errno;
    std::remove(tmp.c_str());
    throw Error("cannot write '" + path + "': rename of the temporary file failed: " + std::strerror(err));
  }
}

void write_file_atomic(const std::string& path, std::string_view content) {
  if (path.empty()) throw Error("cannot write a file with an empty path");
  if (fs::is_directory(path)) throw Error("cannot write '" + path + "': it is a directory");
  const std::string tmp = temp_path_for(path);
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (fd < 0) throw Error("cannot write '" + path + "': " + std::strerror(errno));
  const auto fail = [&](const char* what) {
    const int err = errno;
    ::close(fd);
    std::remove(tmp.c_str());
    throw Error("cannot write '" + path + "': " + what + ": " + std::strerror(err));
  };
  const char* p = content.data();
  std::size_t left = content.size();
  while (left > 0) {
    const ssize_t n = ::write(fd, p, left);
    if (n < 0) {
      if (errno == EINTR) continue;
      fail("write failed");
    }
    p += n;
    left -= static_cast<std::size_t>(n);
  }
  if (::fsync(fd) != 0) fail("fsync failed");
  if (::close(fd) != 0) {
    const int err = errno;
    std::remove(tmp.c_str());
    throw Error("cannot write '" + path + "': close failed: " + std::strerror(err));
  }
  commit_temp_file(tmp, path);
}

void ensure_directory(const std::string& dir) {
  if (dir.empty()) throw Error("output directory: empty path");
  std::error_code ec;
  if (fs::exists(dir, ec)) {
    if (!fs::is_directory(dir, ec))
      throw Error("output directory '" + dir + "' exists and is not a directory");
    return;
  }
  fs::create_directories(dir, ec);
  if (ec) throw Error("cannot create output directory '" + dir + "': " + ec.message());
}

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error("cannot read '" + path + "': " + std::strerror(errno));
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw Error("cannot read '" + path + "': read error");
  return ss.str();
}

}  // namespace accelbench::study
