#pragma once
// Files that survive faults (docs/sampler.md §6): every file granmix writes goes
// through write_file_atomically; checkpoints carry an fnv1a checksum; one process
// owns an output directory at a time (FileLock).
#include <cstdint>
#include <string>
#include <string_view>

namespace granmix {

// Writes `data` to `path` so that a crash or a full disk leaves either the old file or
// the new one, never a mix: a temp file beside the target, fsync, rename over it, fsync
// of the directory. A symbolic link is followed (the file it names is replaced, the link
// stays); a device or FIFO (/dev/stdout, a pipe) is written through, never replaced.
// Throws InputError if `path` is a directory, FileError naming the file and errno otherwise.
void write_file_atomically(const std::string& path, std::string_view data);

// The whole file as bytes. Throws InputError naming the file if it cannot be read.
std::string read_file(const std::string& path, const std::string& what = "file");

// FNV-1a, 64 bit: detects truncated or corrupted checkpoints (not an adversary).
std::uint64_t fnv1a(std::string_view data);

// An exclusive lock on `path` (created if missing) held while the object lives, so two
// processes never write one output. Throws InputError naming `what` if another process
// holds it. The kernel releases it when the process dies (flock).
class FileLock {
 public:
  FileLock(const std::string& path, const std::string& what);
  ~FileLock();
  FileLock(const FileLock&) = delete;
  FileLock& operator=(const FileLock&) = delete;

 private:
  int fd_ = -1;
};

}  // namespace granmix
