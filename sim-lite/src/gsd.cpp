// GSD (HOOMD-blue's General Simulation Data format), file layer 2.x and the HOOMD schema,
// implemented from the published specification (glotzerlab/gsd doc/file-layer.rst and
// doc/schema-hoomd.rst); docs/sampler.md §8. No third-party code.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <unistd.h>

#include "granmix/core/errors.hpp"
#include "granmix/core/files.hpp"
#include "granmix/sim/trajectory.hpp"

namespace granmix::sim {
namespace {

constexpr std::uint64_t kMagic = 0x65DF65DF65DF65DFULL;
constexpr std::uint32_t kFileLayer = 0x00020000;    // file layer 2.0, as python3-gsd 2.7 writes it
constexpr std::uint32_t kHoomdSchema = 0x00010004;  // hoomd schema 1.4

// Type ids of the file layer and their sizes.
enum : std::uint8_t { kUint8 = 1, kUint16, kUint32, kUint64, kInt8, kInt16, kInt32, kInt64, kFloat, kDouble, kCharacter };
std::size_t type_size(std::uint8_t type) {
  switch (type) {
    case kUint8: case kInt8: case kCharacter: return 1;
    case kUint16: case kInt16: return 2;
    case kUint32: case kInt32: case kFloat: return 4;
    case kUint64: case kInt64: case kDouble: return 8;
    default: return 0;
  }
}

#pragma pack(push, 1)
struct Header {
  std::uint64_t magic, index_location, index_allocated_entries, namelist_location, namelist_allocated_entries;
  std::uint32_t schema_version, gsd_version;
  char application[64], schema[64], reserved[80];
};
struct IndexEntry {
  std::uint64_t frame, N;
  std::int64_t location;
  std::uint32_t M;
  std::uint16_t id;
  std::uint8_t type, flags;
};
#pragma pack(pop)
static_assert(sizeof(Header) == 256 && sizeof(IndexEntry) == 32, "GSD blocks must be tightly packed");

struct Chunk {
  const IndexEntry* entry;
};

class GsdFile {
 public:
  explicit GsdFile(const std::string& path) : path_(path), data_(read_file(path, "GSD file")) {
    if (data_.size() < sizeof(Header)) fail("shorter than the 256-byte header");
    std::memcpy(&header_, data_.data(), sizeof header_);
    if (header_.magic != kMagic) fail("not a GSD file (bad magic number)");
    const std::uint32_t major = header_.gsd_version >> 16;
    if (major != 1 && major != 2) fail("file layer version " + version(header_.gsd_version) + " (granmix reads 1.x and 2.x)");
    // Name list: v2 names separated by 0 in namelist_allocated_entries 64-byte segments, v1 64-byte names.
    const std::uint64_t nl = header_.namelist_location, nl_size = header_.namelist_allocated_entries * 64;
    if (nl > data_.size() || nl_size > data_.size() - nl) fail("name list outside the file");
    if (major == 2) {
      std::size_t k = nl;
      while (k < nl + nl_size && data_[k] != '\0') {
        const std::size_t end = data_.find('\0', k);
        if (end == std::string::npos || end > nl + nl_size) fail("unterminated name in the name list");
        names_.push_back(data_.substr(k, end - k));
        k = end + 1;
      }
    } else {
      for (std::size_t k = nl; k + 64 <= nl + nl_size && data_[k] != '\0'; k += 64)
        names_.push_back(std::string(data_.data() + k, strnlen(data_.data() + k, 64)));
    }
    const std::uint64_t il = header_.index_location, n = header_.index_allocated_entries;
    if (il > data_.size() || n > (data_.size() - il) / sizeof(IndexEntry)) fail("index outside the file");
    for (std::uint64_t k = 0; k < n; ++k) {
      IndexEntry e;
      std::memcpy(&e, data_.data() + il + k * sizeof e, sizeof e);
      if (e.location == 0) break;  // the first unused entry ends the index
      if (e.id >= names_.size()) fail("index entry " + std::to_string(k) + " names chunk id " + std::to_string(e.id) + " beyond the name list");
      const std::size_t size = type_size(e.type);
      if (size == 0) fail("index entry " + std::to_string(k) + " has unknown type " + std::to_string(e.type));
      if (e.location < 0 || static_cast<std::uint64_t>(e.location) > data_.size() ||
          (e.M > 0 && e.N > (data_.size() - e.location) / size / e.M))
        fail("chunk '" + names_[e.id] + "' of frame " + std::to_string(e.frame) + " lies outside the file (truncated?)");
      if (!index_.empty() && e.frame < index_.back().frame) fail("index entries out of frame order");
      index_.push_back(e);
    }
    frames_ = index_.empty() ? 0 : index_.back().frame + 1;
  }

  std::uint64_t frames() const { return frames_; }
  const std::string& path() const { return path_; }

  // The entry of `name` in `frame`, or null.
  const IndexEntry* find(std::uint64_t frame, const std::string& name) const {
    for (const IndexEntry& e : index_)
      if (e.frame == frame && names_[e.id] == name) return &e;
    return nullptr;
  }
  // The HOOMD schema's rule: a chunk absent from a frame takes its value in frame 0.
  const IndexEntry* find_or_first(std::uint64_t frame, const std::string& name) const {
    const IndexEntry* e = find(frame, name);
    return e ? e : find(0, name);
  }
  // Values as doubles (any numeric type), checked against the expected shape.
  std::vector<double> numbers(const IndexEntry& e, std::uint64_t N, std::uint32_t M, const std::string& name) const {
    if (e.N != N || e.M != M)
      fail("chunk '" + name + "' of frame " + std::to_string(e.frame) + " is " + std::to_string(e.N) + "x" +
           std::to_string(e.M) + ", expected " + std::to_string(N) + "x" + std::to_string(M));
    std::vector<double> v(N * M);
    const char* p = data_.data() + e.location;
    if (e.type == kFloat) {  // the schema's positions and velocities: one copy, one converting loop
      std::vector<float> f(N * M);
      if (!f.empty()) std::memcpy(f.data(), p, f.size() * sizeof(float));
      for (std::uint64_t k = 0; k < N * M; ++k) v[k] = f[k];
    } else if (e.type == kDouble) {
      if (!v.empty()) std::memcpy(v.data(), p, v.size() * sizeof(double));
    } else {
      for (std::uint64_t k = 0; k < N * M; ++k) v[k] = element(p, e.type, k);
    }
    return v;
  }
  // The chunk's bytes after the same shape check (for a direct, copy-free float read).
  const char* raw(const IndexEntry& e, std::uint64_t N, std::uint32_t M, const std::string& name) const {
    if (e.N != N || e.M != M)
      fail("chunk '" + name + "' of frame " + std::to_string(e.frame) + " is " + std::to_string(e.N) + "x" +
           std::to_string(e.M) + ", expected " + std::to_string(N) + "x" + std::to_string(M));
    return data_.data() + e.location;
  }
  std::vector<std::string> strings(const IndexEntry& e) const {  // an N x M int8/char array of 0-padded names
    std::vector<std::string> out;
    const char* p = data_.data() + e.location;
    for (std::uint64_t k = 0; k < e.N; ++k) out.push_back(std::string(p + k * e.M, strnlen(p + k * e.M, e.M)));
    return out;
  }
  [[noreturn]] void fail(const std::string& why) const { throw InputError(path_ + ": GSD: " + why); }

 private:
  static std::string version(std::uint32_t v) { return std::to_string(v >> 16) + "." + std::to_string(v & 0xffff); }
  static double element(const char* p, std::uint8_t type, std::uint64_t k) {
    auto get = [&](auto tag) {
      decltype(tag) x;
      std::memcpy(&x, p + k * sizeof x, sizeof x);
      return static_cast<double>(x);
    };
    switch (type) {
      case kUint8: return get(std::uint8_t{});
      case kUint16: return get(std::uint16_t{});
      case kUint32: return get(std::uint32_t{});
      case kUint64: return get(std::uint64_t{});
      case kInt8: case kCharacter: return get(std::int8_t{});
      case kInt16: return get(std::int16_t{});
      case kInt32: return get(std::int32_t{});
      case kInt64: return get(std::int64_t{});
      case kFloat: return get(float{});
      case kDouble: return get(double{});
      default: return 0.0;
    }
  }
  std::string path_, data_;
  Header header_{};
  std::vector<std::string> names_;
  std::vector<IndexEntry> index_;
  std::uint64_t frames_ = 0;
};

}  // namespace

std::vector<Configuration> read_gsd_frames(const std::string& path, const std::string& types, double timestep) {
  require_parameter(std::isfinite(timestep) && timestep > 0, "timestep", timestep, "(0, inf)");
  const GsdFile f(path);
  // Type names -> species: S/L as granmix writes them, else the --species map (NAME=S|L pairs).
  std::map<std::string, int> species_of{{"S", kSmall}, {"L", kLarge}};
  if (!types.empty() && types != "1=S,2=L") {  // the LAMMPS default means "no map given"
    species_of.clear();
    std::istringstream in(types);
    for (std::string item; std::getline(in, item, ',');) {
      const auto eq = item.find('=');
      const std::string name = eq == std::string::npos ? "" : item.substr(eq + 1);
      if (eq == std::string::npos || eq == 0 || (name != "S" && name != "L"))
        throw ParameterError("species", types, "TYPE=S|L pairs, e.g. A=S,B=L");
      species_of[item.substr(0, eq)] = name == "S" ? kSmall : kLarge;
    }
  }
  std::vector<Configuration> out;
  for (std::uint64_t frame = 0; frame < f.frames(); ++frame) {
    const std::string where = "frame " + std::to_string(frame) + ": ";
    Configuration c;
    const IndexEntry* e = f.find_or_first(frame, "particles/N");
    const std::uint64_t N = e ? static_cast<std::uint64_t>(f.numbers(*e, 1, 1, "particles/N")[0]) : 0;
    if (N < 2) f.fail(where + "particles/N = " + std::to_string(N) + " (at least 2 disks)");
    std::vector<double> box = {1, 1, 1, 0, 0, 0};  // the schema's default
    if ((e = f.find_or_first(frame, "configuration/box"))) box = f.numbers(*e, 6, 1, "configuration/box");
    // Without the chunk, 2D when L_z = 0 (gsd.hoomd leaves the default out).
    double dimensions = box[2] == 0.0 ? 2 : 3;
    if ((e = f.find_or_first(frame, "configuration/dimensions"))) dimensions = f.numbers(*e, 1, 1, "configuration/dimensions")[0];
    if (dimensions != 2) f.fail(where + "configuration/dimensions is not 2 (granmix analyses 2D disks)");
    if (box[3] != 0.0 || box[4] != 0.0 || box[5] != 0.0)
      f.fail(where + "tilted box (xy, xz, yz = " + format_number(box[3]) + ", " + format_number(box[4]) + ", " +
             format_number(box[5]) + "): granmix handles rectangular boxes only");
    if (!(box[0] > 0 && box[1] > 0) || !std::isnormal(box[0]) || !std::isnormal(box[1]))
      f.fail(where + "box lengths must be positive, finite and not subnormal");
    c.Lx = box[0], c.Ly = box[1];
    std::uint64_t step = 0;
    if ((e = f.find_or_first(frame, "configuration/step"))) {
      const double value = f.numbers(*e, 1, 1, "configuration/step")[0];
      // 2^64 itself (a uint64 rounded up to double) does not convert back: refuse, never UB.
      if (!(value >= 0 && value < 18446744073709551616.0)) f.fail(where + "configuration/step is not a uint64");
      step = static_cast<std::uint64_t>(value);
    }
    c.time = static_cast<double>(step) * timestep;
    if ((e = f.find(frame, "log/time"))) c.time = f.numbers(*e, 1, 1, "log/time")[0];  // granmix's own files
    std::vector<std::string> type_names = {"A"};
    if ((e = f.find_or_first(frame, "particles/types"))) type_names = f.strings(*e);
    std::vector<double> typeid_(N, 0.0);
    if ((e = f.find_or_first(frame, "particles/typeid"))) typeid_ = f.numbers(*e, N, 1, "particles/typeid");
    const IndexEntry* pos_entry = f.find_or_first(frame, "particles/position");
    if (!pos_entry) f.fail(where + "no particles/position");
    const IndexEntry* vel_entry = f.find_or_first(frame, "particles/velocity");
    // float32 (the schema's type) is read in place; any other type through the converting path.
    const bool fast = pos_entry->type == kFloat && (!vel_entry || vel_entry->type == kFloat);
    std::vector<double> pos, vel;
    const char* pos_raw = nullptr;
    const char* vel_raw = nullptr;
    if (fast) {
      pos_raw = f.raw(*pos_entry, N, 3, "particles/position");
      if (vel_entry) vel_raw = f.raw(*vel_entry, N, 3, "particles/velocity");
    } else {
      pos = f.numbers(*pos_entry, N, 3, "particles/position");
      vel.assign(3 * N, 0.0);
      if (vel_entry) vel = f.numbers(*vel_entry, N, 3, "particles/velocity");
    }
    auto component = [](const char* raw, const std::vector<double>& v, std::uint64_t k) {
      if (!raw) return v.empty() ? 0.0 : v[k];
      float x;
      std::memcpy(&x, raw + 4 * k, 4);
      return static_cast<double>(x);
    };
    // Species of each type id, looked up once per frame (-1: not mapped).
    std::vector<int> species_of_type(type_names.size(), -1);
    for (std::size_t t = 0; t < type_names.size(); ++t)
      if (const auto s = species_of.find(type_names[t]); s != species_of.end()) species_of_type[t] = s->second;
    c.species.resize(N), c.x.resize(N), c.y.resize(N), c.vx.resize(N), c.vy.resize(N);
    auto wrap = [](double v, double L) {  // into [0, L); one box length off is the common case
      if (v < 0.0) v += L;
      else if (v >= L) v -= L;
      if (!(v >= 0.0 && v < L)) v -= L * std::floor(v / L);
      return v >= L ? 0.0 : v;
    };
    for (std::uint64_t k = 0; k < N; ++k) {
      const double t = typeid_[k];
      if (!(t >= 0 && t < static_cast<double>(type_names.size())))
        f.fail(where + "particle " + std::to_string(k) + " has typeid " + format_number(t) + " beyond particles/types");
      const int species = species_of_type[static_cast<std::size_t>(t)];
      if (species < 0)
        f.fail(where + "type '" + type_names[static_cast<std::size_t>(t)] + "' is not mapped to S or L (--species NAME=S|L,...)");
      c.species[k] = static_cast<std::uint8_t>(species);
      // HOOMD boxes are centred on the origin; granmix's run from 0 to L.
      const double x = component(pos_raw, pos, 3 * k) + 0.5 * c.Lx, y = component(pos_raw, pos, 3 * k + 1) + 0.5 * c.Ly;
      if (!std::isfinite(x) || !std::isfinite(y)) f.fail(where + "particle " + std::to_string(k) + ": non-finite position");
      c.x[k] = wrap(x, c.Lx), c.y[k] = wrap(y, c.Ly);
      c.vx[k] = component(vel_raw, vel, 3 * k), c.vy[k] = component(vel_raw, vel, 3 * k + 1);
    }
    out.push_back(std::move(c));
  }
  return out;
}

// ---- writer ----

namespace {
// Chunk names in the order of the name list (ids): frame 0 writes all, later frames the first
// (step) and the last two (position, velocity); every frame's entries are sorted by id.
const char* const kNames[] = {"configuration/step",  "configuration/dimensions", "configuration/box",
                              "particles/N",         "particles/types",          "particles/typeid",
                              "particles/mass",      "particles/diameter",       "particles/position",
                              "particles/velocity",  "log/time"};
constexpr std::uint64_t kNamelistSegments = 16;  // 1024 bytes: room for the names above
}  // namespace

struct GsdTrajectoryWriter::Impl {
  std::FILE* file = nullptr;
  std::uint64_t index_location = 0, index_capacity = 0, end = 0;
  std::vector<IndexEntry> entries;
  ~Impl() {
    if (file) std::fclose(file);
  }
  void write_at(std::uint64_t where, const void* data, std::size_t size) {
    if (fseeko(file, static_cast<off_t>(where), SEEK_SET) != 0 || std::fwrite(data, 1, size, file) != size)
      throw FileError("GSD trajectory: write failed");
  }
  std::uint64_t append(const void* data, std::size_t size) {
    const std::uint64_t at = end;
    write_at(at, data, size);
    end += size;
    return at;
  }
  void write_header() {
    Header h{};
    h.magic = kMagic;
    h.index_location = index_location, h.index_allocated_entries = index_capacity;
    h.namelist_location = sizeof(Header), h.namelist_allocated_entries = kNamelistSegments;
    h.schema_version = kHoomdSchema, h.gsd_version = kFileLayer;
    std::snprintf(h.application, sizeof h.application, "granmix");
    std::snprintf(h.schema, sizeof h.schema, "hoomd");
    write_at(0, &h, sizeof h);
  }
};

GsdTrajectoryWriter::GsdTrajectoryWriter(std::string path, const ModelParameters& model, double resume_after)
    : path_(std::move(path)), model_(model), impl_(std::make_unique<Impl>()) {
  // A resumed run: keep the frames up to the checkpoint's time, rewritten into a temporary file that
  // replaces the old one atomically (the open handle then keeps appending to it).
  std::vector<Configuration> kept;
  if (resume_after >= 0) {
    if (std::FILE* existing = std::fopen(path_.c_str(), "rb")) {
      std::fclose(existing);
      for (Configuration& c : read_gsd_frames(path_))
        if (c.time <= resume_after * (1 + 1e-12) + 1e-300) kept.push_back(std::move(c));
    }
  }
  const std::string target = kept.empty() ? path_ : path_ + ".tmp";
  impl_->file = std::fopen(target.c_str(), "wb+");
  if (!impl_->file) throw FileError(target + ": cannot create the GSD trajectory");
  // Header, name list, then an empty index of 256 entries; the header is rewritten last on every
  // frame, so a run killed mid-frame leaves the previous frames readable.
  std::string namelist(kNamelistSegments * 64, '\0');
  std::size_t k = 0;
  for (const char* name : kNames) {
    std::memcpy(&namelist[k], name, std::strlen(name));
    k += std::strlen(name) + 1;
  }
  impl_->end = sizeof(Header);
  impl_->append(namelist.data(), namelist.size());
  impl_->index_capacity = 256;
  const std::vector<IndexEntry> empty(impl_->index_capacity, IndexEntry{});
  impl_->index_location = impl_->append(empty.data(), empty.size() * sizeof(IndexEntry));
  impl_->write_header();
  std::fflush(impl_->file);
  if (!kept.empty()) {
    for (const Configuration& c : kept) write(c);
    if (::fsync(fileno(impl_->file)) != 0 || std::rename(target.c_str(), path_.c_str()) != 0)
      throw FileError(path_ + ": cannot replace the GSD trajectory on resume");
  }
}

GsdTrajectoryWriter::~GsdTrajectoryWriter() = default;

void GsdTrajectoryWriter::write(const Configuration& c) {
  Impl& w = *impl_;
  const std::uint64_t frame = frames_, N = c.size();
  std::vector<IndexEntry> added;
  auto chunk = [&](std::uint16_t id, std::uint8_t type, std::uint64_t n, std::uint32_t m, const void* data) {
    const std::uint64_t at = w.append(data, n * m * type_size(type));
    added.push_back(IndexEntry{frame, n, static_cast<std::int64_t>(at), m, id, type, 0});
  };
  // The step is the frame number (a GSD step is an integer); the time goes into log/time.
  const std::uint64_t step = frame;
  chunk(0, kUint64, 1, 1, &step);
  std::vector<float> pos(3 * N), vel(3 * N);
  for (std::uint64_t k = 0; k < N; ++k) {
    pos[3 * k] = static_cast<float>(c.x[k] - 0.5 * c.Lx), pos[3 * k + 1] = static_cast<float>(c.y[k] - 0.5 * c.Ly);
    pos[3 * k + 2] = 0.0f;
    vel[3 * k] = static_cast<float>(c.vx[k]), vel[3 * k + 1] = static_cast<float>(c.vy[k]), vel[3 * k + 2] = 0.0f;
  }
  if (frame == 0) {
    const std::uint8_t dimensions = 2;
    chunk(1, kUint8, 1, 1, &dimensions);
    const float box[6] = {static_cast<float>(c.Lx), static_cast<float>(c.Ly), 1.0f, 0.0f, 0.0f, 0.0f};
    chunk(2, kFloat, 6, 1, box);
    const std::uint32_t n32 = static_cast<std::uint32_t>(N);
    chunk(3, kUint32, 1, 1, &n32);
    const char types[4] = {'S', '\0', 'L', '\0'};
    chunk(4, kInt8, 2, 2, types);
    std::vector<std::uint32_t> typeid_(N);
    std::vector<float> mass(N), diameter(N);
    for (std::uint64_t k = 0; k < N; ++k) {
      typeid_[k] = c.species[k];
      mass[k] = static_cast<float>(model_.mass(c.species[k]));
      diameter[k] = static_cast<float>(model_.diameter(c.species[k]));
    }
    chunk(5, kUint32, N, 1, typeid_.data());
    chunk(6, kFloat, N, 1, mass.data());
    chunk(7, kFloat, N, 1, diameter.data());
  }
  chunk(8, kFloat, N, 3, pos.data());
  chunk(9, kFloat, N, 3, vel.data());
  chunk(10, kDouble, 1, 1, &c.time);
  // Index: in place while it has room, else a twice larger copy at the end; then the header.
  if (w.entries.size() + added.size() > w.index_capacity) {
    w.index_capacity = std::max<std::uint64_t>(2 * w.index_capacity, w.entries.size() + added.size());
    std::vector<IndexEntry> all = w.entries;
    all.insert(all.end(), added.begin(), added.end());
    all.resize(w.index_capacity, IndexEntry{});
    w.index_location = w.append(all.data(), all.size() * sizeof(IndexEntry));
  } else {
    w.write_at(w.index_location + w.entries.size() * sizeof(IndexEntry), added.data(), added.size() * sizeof(IndexEntry));
  }
  w.entries.insert(w.entries.end(), added.begin(), added.end());
  if (std::fflush(w.file) != 0) throw FileError(path_ + ": GSD trajectory: write failed");
  w.write_header();
  if (std::fflush(w.file) != 0) throw FileError(path_ + ": GSD trajectory: write failed");
  ++frames_;
}

}  // namespace granmix::sim
