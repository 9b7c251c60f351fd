#pragma once
// Minimal binary serialization for checkpoints: raw little-endian PODs and
// vectors; the FNV-1a checksum (core/files.hpp) detects a truncated or corrupted file.
#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <string>
#include <string_view>
#include <vector>

#include "granmix/core/files.hpp"
#include "granmix/sim/model.hpp"

namespace granmix::sim::detail {

using granmix::fnv1a;  // core/files.hpp

class BinaryWriter {
 public:
  template <class T>
  void put(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    buffer_.append(reinterpret_cast<const char*>(&v), sizeof v);
  }
  template <class T>
  void put_vector(const std::vector<T>& v) {
    put<std::uint64_t>(v.size());
    if (!v.empty()) buffer_.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
  }
  void put_string(std::string_view s) {
    put<std::uint64_t>(s.size());
    buffer_.append(s);
  }
  std::string& buffer() { return buffer_; }

 private:
  std::string buffer_;
};

class BinaryReader {
 public:
  explicit BinaryReader(std::string_view data) : data_(data) {}
  template <class T>
  T get() {
    T v;
    need(sizeof v);
    std::memcpy(&v, data_.data() + pos_, sizeof v);
    pos_ += sizeof v;
    return v;
  }
  template <class T>
  std::vector<T> get_vector() {
    const auto n = get<std::uint64_t>();
    if (n > (data_.size() - pos_) / sizeof(T)) throw InputError("checkpoint: truncated vector");
    std::vector<T> v(n);
    if (n) std::memcpy(v.data(), data_.data() + pos_, n * sizeof(T));
    pos_ += n * sizeof(T);
    return v;
  }
  std::string get_string() {
    const auto n = get<std::uint64_t>();
    need(n);
    std::string s(data_.substr(pos_, n));
    pos_ += n;
    return s;
  }
  std::size_t position() const { return pos_; }

 private:
  void need(std::size_t n) const {
    if (pos_ + n > data_.size()) throw InputError("checkpoint: truncated data");
  }
  std::string_view data_;
  std::size_t pos_ = 0;
};

using granmix::write_file_atomically;  // core/files.hpp: the one atomic writer

// The body of a checkpoint `data` (read from `path`) whose last 8 bytes are the FNV-1a checksum of
// the rest: the one check every checkpoint reader (sampler, DSMC) makes before parsing.
inline std::string_view checked_checkpoint_body(const std::string& data, const std::string& path) {
  if (data.size() < 8) throw InputError(path + ": checkpoint too short");
  const std::string_view body(data.data(), data.size() - 8);
  std::uint64_t stored;
  std::memcpy(&stored, data.data() + body.size(), 8);
  if (stored != fnv1a(body)) throw InputError(path + ": checkpoint checksum mismatch (corrupted)");
  return body;
}

}  // namespace granmix::sim::detail
