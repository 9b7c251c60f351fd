#include "granmix/core/files.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "granmix/core/errors.hpp"

namespace granmix {
namespace {
namespace fs = std::filesystem;

std::string errno_text(int e) { return std::strerror(e); }

// Writes all of `data` to `fd`; throws FileError naming `path` and errno on failure.
void write_all(int fd, const std::string& path, std::string_view data) {
  size_t written = 0;
  while (written < data.size()) {
    const ssize_t n = ::write(fd, data.data() + written, data.size() - written);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) throw FileError(path + ": write failed (" + errno_text(n < 0 ? errno : EIO) + ")");
    written += static_cast<size_t>(n);
  }
}
}  // namespace

namespace {
// The test suite's hook (tests/cli/scratch.sh): with GRANMIX_OUTPUT_LOG set, the path of every
// file written is appended to that file, so a test can scan every output it made for NaN,
// inf and null. One short O_APPEND write per line: lines of concurrent processes never mix.
void log_output(const fs::path& target) {
  const char* log = std::getenv("GRANMIX_OUTPUT_LOG");
  if (!log || !*log) return;
  std::error_code ec;
  const fs::path absolute = fs::absolute(target, ec);
  const std::string line = (ec ? target : absolute).string() + "\n";
  const int fd = ::open(log, O_WRONLY | O_CREAT | O_APPEND, 0644);
  if (fd < 0) return;
  [[maybe_unused]] const auto written = ::write(fd, line.data(), line.size());
  ::close(fd);
}
}  // namespace

void write_file_atomically(const std::string& path, std::string_view data) {
  std::error_code ec;
  fs::path target(path);
  // A symlink is followed (even a dangling one): the file it names is written, the link stays.
  for (int hops = 0; fs::is_symlink(fs::symlink_status(target, ec)); ++hops) {
    const fs::path next = fs::read_symlink(target, ec);
    if (ec || hops > 40) throw FileError(path + ": cannot resolve the symbolic link");
    target = next.is_absolute() ? next : target.parent_path() / next;
  }
  const fs::file_status status = fs::status(target, ec);
  if (fs::exists(status) && fs::is_directory(status)) throw InputError(path + ": is a directory, not a file");
  if (fs::exists(status) && !fs::is_regular_file(status)) {
    const int fd = ::open(target.c_str(), O_WRONLY | O_NOCTTY);
    if (fd < 0) throw FileError(path + ": cannot open for writing (" + errno_text(errno) + ")");
    try {
      write_all(fd, path, data);
    } catch (...) {
      ::close(fd);
      throw;
    }
    ::close(fd);
    return;
  }
  // The pid in the temp name: two processes never share one temp file.
  const fs::path temp = target.string() + ".tmp." + std::to_string(::getpid());
  const int fd = ::open(temp.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (fd < 0) throw FileError(path + ": cannot write (" + errno_text(errno) + ")");
  try {
    write_all(fd, path, data);
    if (::fsync(fd) != 0) throw FileError(path + ": fsync failed (" + errno_text(errno) + ")");
  } catch (...) {
    ::close(fd);
    fs::remove(temp, ec);
    throw;
  }
  if (::close(fd) != 0) {
    const int e = errno;
    fs::remove(temp, ec);
    throw FileError(path + ": close failed (" + errno_text(e) + ")");
  }
  fs::rename(temp, target, ec);
  if (ec) {
    std::error_code ignored;
    fs::remove(temp, ignored);
    throw FileError(path + ": cannot replace the file (" + ec.message() + ")");
  }
  const fs::path dir = target.has_parent_path() ? target.parent_path() : fs::path(".");
  const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY);
  if (dfd >= 0) {
    ::fsync(dfd);
    ::close(dfd);
  }
  log_output(target);
}

std::string read_file(const std::string& path, const std::string& what) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open the " + what + " (" + errno_text(errno) + ")");
  std::ostringstream bytes;
  bytes << in.rdbuf();
  if (in.bad()) throw InputError(path + ": cannot read the " + what);
  return std::move(bytes).str();
}

std::uint64_t fnv1a(std::string_view data) {
  std::uint64_t h = 14695981039346656037ULL;  // the FNV-1a 64-bit offset basis
  for (unsigned char c : data) {
    h ^= c;
    h *= 1099511628211ULL;
  }
  return h;
}

FileLock::FileLock(const std::string& path, const std::string& what) {
  fd_ = ::open(path.c_str(), O_RDWR | O_CREAT, 0644);
  if (fd_ < 0) throw FileError(path + ": cannot create the lock file (" + errno_text(errno) + ")");
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    ::close(fd_);
    fd_ = -1;
    throw InputError(what + " is in use by another granmix process (lock " + path +
                     "); wait for it to finish or choose another output");
  }
}

FileLock::~FileLock() {
  if (fd_ >= 0) ::close(fd_);  // closing releases the flock
}

}  // namespace granmix
