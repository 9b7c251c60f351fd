// Tests of core/src/files.cpp: the one atomic writer, the checksum and the lock.
#include <catch2/catch.hpp>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "granmix/core/errors.hpp"
#include "granmix/core/files.hpp"

using namespace granmix;
namespace fs = std::filesystem;

namespace {
fs::path scratch(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("granmix_core_files_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return dir / name;
}
}  // namespace

TEST_CASE("write_file_atomically replaces a file and leaves no temp file", "[files]") {
  const fs::path p = scratch("a.txt");
  write_file_atomically(p, "old");
  write_file_atomically(p, "new contents\n");
  CHECK(read_file(p) == "new contents\n");
  for (const auto& e : fs::directory_iterator(p.parent_path()))
    CHECK(e.path().filename().string().find(".tmp") == std::string::npos);
  CHECK_THROWS_AS(write_file_atomically(p.parent_path().string(), "x"), InputError);
  CHECK_THROWS_WITH(write_file_atomically("/nonexistent-dir/x", "x"), Catch::Contains("/nonexistent-dir/x: cannot write (No such file"));
}

TEST_CASE("write_file_atomically writes through symlinks and FIFOs, never replacing them", "[files]") {
  const fs::path target = scratch("target.txt"), link = scratch("link.txt");
  fs::remove(link);
  write_file_atomically(target, "x");
  fs::create_symlink(target.filename(), link);
  write_file_atomically(link, "through the link");
  CHECK(fs::is_symlink(fs::symlink_status(link)));
  CHECK(read_file(target) == "through the link");
  const fs::path fifo = scratch("fifo");
  fs::remove(fifo);
  REQUIRE(::mkfifo(fifo.c_str(), 0644) == 0);
  // A reader must be open for the writer's open() to return: open it non-blocking first.
  const int reader = ::open(fifo.c_str(), O_RDONLY | O_NONBLOCK);
  REQUIRE(reader >= 0);
  write_file_atomically(fifo, "piped");
  char buf[16] = {};
  CHECK(::read(reader, buf, sizeof buf) == 5);
  ::close(reader);
  CHECK(std::string(buf) == "piped");
  CHECK(fs::is_fifo(fs::status(fifo)));
}

TEST_CASE("fnv1a is the published 64-bit FNV-1a", "[files]") {
  // Reference values of the FNV test suite (Fowler/Noll/Vo, isthe.com/chongo/tech/comp/fnv).
  CHECK(fnv1a("") == 0xcbf29ce484222325ULL);
  CHECK(fnv1a("a") == 0xaf63dc4c8601ec8cULL);
  CHECK(fnv1a("foobar") == 0x85944171f73967e8ULL);
}

TEST_CASE("a FileLock is exclusive while it lives", "[files]") {
  const fs::path p = scratch("lock");
  {
    FileLock first(p, "the test directory");
    // flock locks belong to the open file description: a second open in this process conflicts too.
    CHECK_THROWS_WITH(FileLock(p, "the test directory"), Catch::Contains("in use by another granmix process"));
  }
  CHECK_NOTHROW(FileLock(p, "the test directory"));
}
