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

#include <cerrno>
#include <fcntl.h>
#include <sys/stat.h>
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

// The file is read by pread: the header, name list and index once, then only the chunks a frame
// needs, into buffers reused from frame to frame (reading a whole trajectory into memory first
// cost more in page faults than the parsing; bench/README.md).
class GsdFile {
 public:
  explicit GsdFile(const std::string& path) : path_(path) {
    fd_ = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd_ < 0) throw FileError(path + ": cannot open GSD file (" + std::strerror(errno) + ")");
    struct stat st {};
    if (::fstat(fd_, &st) != 0 || st.st_size < 0) throw FileError(path + ": cannot stat GSD file");
    size_ = static_cast<std::uint64_t>(st.st_size);
    if (size_ < sizeof(Header)) fail("shorter than the 256-byte header");
    read_at(0, &header_, sizeof header_);
    if (header_.magic != kMagic) fail("not a GSD file (bad magic number)");
    const std::uint32_t major = header_.gsd_version >> 16;
    if (major != 1 && major != 2) fail("file layer version " + version(header_.gsd_version) + " (granmix reads 1.x and 2.x)");
    // Name list: v2 names separated by 0 in namelist_allocated_entries 64-byte segments, v1 64-byte names.
    const std::uint64_t nl = header_.namelist_location;
    if (nl > size_ || header_.namelist_allocated_entries > (size_ - nl) / 64) fail("name list outside the file");
    std::string list(header_.namelist_allocated_entries * 64, '\0');
    read_at(nl, list.data(), list.size());
    if (major == 2) {
      std::size_t k = 0;
      while (k < list.size() && list[k] != '\0') {
        const std::size_t end = list.find('\0', k);
        if (end == std::string::npos) fail("unterminated name in the name list");
        names_.push_back(list.substr(k, end - k));
        k = end + 1;
      }
    } else {
      for (std::size_t k = 0; k + 64 <= list.size() && list[k] != '\0'; k += 64)
        names_.push_back(std::string(list.data() + k, strnlen(list.data() + k, 64)));
    }
    for (std::size_t id = 0; id < names_.size(); ++id) ids_.emplace(names_[id], static_cast<std::uint16_t>(id));
    const std::uint64_t il = header_.index_location, n = header_.index_allocated_entries;
    if (il > size_ || n > (size_ - il) / sizeof(IndexEntry)) fail("index outside the file");
    std::vector<IndexEntry> raw(static_cast<std::size_t>(n));
    if (n > 0) read_at(il, raw.data(), raw.size() * sizeof(IndexEntry));
    for (std::uint64_t k = 0; k < n; ++k) {
      const IndexEntry& e = raw[k];
      if (e.location == 0) break;  // the first unused entry ends the index
      if (e.id >= names_.size()) fail("index entry " + std::to_string(k) + " names chunk id " + std::to_string(e.id) + " beyond the name list");
      const std::size_t size = type_size(e.type);
      if (size == 0) fail("index entry " + std::to_string(k) + " has unknown type " + std::to_string(e.type));
      if (e.location < 0 || static_cast<std::uint64_t>(e.location) > size_ ||
          (e.M > 0 && e.N > (size_ - e.location) / size / e.M))
        fail("chunk '" + names_[e.id] + "' of frame " + std::to_string(e.frame) + " lies outside the file (truncated?)");
      if (!index_.empty() && e.frame < index_.back().frame) fail("index entries out of frame order");
      index_.push_back(e);
    }
    frames_ = index_.empty() ? 0 : index_.back().frame + 1;
    // Every frame a writer ends holds at least its step: frame numbers far beyond the entries are
    // a corrupt index, not millions of empty frames to read.
    if (frames_ > 4 * index_.size() + 1) fail("frame number " + std::to_string(frames_ - 1) + " with only " +
                                              std::to_string(index_.size()) + " index entries (corrupt index)");
  }
  ~GsdFile() {
    if (fd_ >= 0) ::close(fd_);
  }
  GsdFile(const GsdFile&) = delete;
  GsdFile& operator=(const GsdFile&) = delete;

  std::uint64_t frames() const { return frames_; }
  const std::string& path() const { return path_; }

  // The entry of `name` in `frame`, or null: the frame's entries by binary search (the index is
  // in frame order), then the few of that frame.
  const IndexEntry* find(std::uint64_t frame, const std::string& name) const {
    const auto id = ids_.find(name);
    if (id == ids_.end()) return nullptr;
    auto it = std::lower_bound(index_.begin(), index_.end(), frame, [](const IndexEntry& e, std::uint64_t f) { return e.frame < f; });
    for (; it != index_.end() && it->frame == frame; ++it)
      if (it->id == id->second) return &*it;
    return nullptr;
  }
  // The HOOMD schema's rule: a chunk absent from a frame takes its value in frame 0.
  const IndexEntry* find_or_first(std::uint64_t frame, const std::string& name) const {
    const IndexEntry* e = find(frame, name);
    return e ? e : find(0, name);
  }
  void check_shape(const IndexEntry& e, std::uint64_t N, std::uint32_t M, const std::string& name) const {
    if (e.N != N || e.M != M)
      fail("chunk '" + name + "' of frame " + std::to_string(e.frame) + " is " + std::to_string(e.N) + "x" +
           std::to_string(e.M) + ", expected " + std::to_string(N) + "x" + std::to_string(M));
  }
  // The chunk's bytes (shape-checked) into `buffer`, reused between calls.
  const char* bytes(const IndexEntry& e, std::uint64_t N, std::uint32_t M, const std::string& name, std::vector<char>& buffer) const {
    check_shape(e, N, M, name);
    const std::size_t size = static_cast<std::size_t>(N * M * type_size(e.type));
    if (buffer.size() < size) buffer.resize(size);
    if (size > 0) read_at(static_cast<std::uint64_t>(e.location), buffer.data(), size);
    return buffer.data();
  }
  // Rows [first, first + count) of a chunk whose shape was checked, into `buffer`.
  const char* rows(const IndexEntry& e, std::uint64_t first, std::uint64_t count, std::vector<char>& buffer) const {
    const std::size_t row = static_cast<std::size_t>(e.M * type_size(e.type)), size = static_cast<std::size_t>(count) * row;
    if (buffer.size() < size) buffer.resize(size);
    if (size > 0) read_at(static_cast<std::uint64_t>(e.location) + first * row, buffer.data(), size);
    return buffer.data();
  }
  // Values as doubles (any numeric type), checked against the expected shape.
  std::vector<double> numbers(const IndexEntry& e, std::uint64_t N, std::uint32_t M, const std::string& name) const {
    std::vector<char> buffer;
    const char* p = bytes(e, N, M, name, buffer);
    std::vector<double> v(N * M);
    for (std::uint64_t k = 0; k < N * M; ++k) v[k] = element(p, e.type, k);
    return v;
  }
  std::vector<std::string> strings(const IndexEntry& e) const {  // an N x M int8/char array of 0-padded names
    std::vector<char> buffer;
    const char* p = bytes(e, e.N, e.M, "particles/types", buffer);
    std::vector<std::string> out;
    for (std::uint64_t k = 0; k < e.N; ++k) out.push_back(std::string(p + k * e.M, strnlen(p + k * e.M, e.M)));
    return out;
  }
  [[noreturn]] void fail(const std::string& why) const { throw InputError(path_ + ": GSD: " + why); }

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

 private:
  void read_at(std::uint64_t where, void* out, std::size_t size) const {
    char* p = static_cast<char*>(out);
    while (size > 0) {
      const ssize_t got = ::pread(fd_, p, size, static_cast<off_t>(where));
      if (got < 0 && errno == EINTR) continue;
      if (got <= 0) fail("read failed at byte " + std::to_string(where) + (got < 0 ? std::string(" (") + std::strerror(errno) + ")" : " (file shrank?)"));
      p += got, where += static_cast<std::uint64_t>(got), size -= static_cast<std::size_t>(got);
    }
  }
  static std::string version(std::uint32_t v) { return std::to_string(v >> 16) + "." + std::to_string(v & 0xffff); }
  std::string path_;
  int fd_ = -1;
  std::uint64_t size_ = 0;
  Header header_{};
  std::vector<std::string> names_;
  std::map<std::string, std::uint16_t> ids_;
  std::vector<IndexEntry> index_;
  std::uint64_t frames_ = 0;
};

// Type names -> species: S/L as granmix writes them, else the --species map (NAME=S|L pairs).
std::map<std::string, int> gsd_species_map(const std::string& types) {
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
  return species_of;
}

}  // namespace

struct GsdReader::Impl {
  Impl(const std::string& path, const std::string& types, double t) : file(path), species_of(gsd_species_map(types)), timestep(t) {}
  GsdFile file;
  std::map<std::string, int> species_of;
  double timestep;
  std::vector<char> position, velocity, typeid_, diameter;  // the frame's chunks, reused
  // The species of the last frame read, from this typeid chunk and these type names.
  std::vector<std::uint8_t> species;
  const IndexEntry* species_entry = nullptr;
  std::vector<std::string> species_types;
  bool species_valid = false;
  // The radii of the last frame read, from this diameter chunk (HOOMD writes it in frame 0 only:
  // every later frame falls back to it, read once) with these species.
  const IndexEntry* radius_entry = nullptr;
  const IndexEntry* radius_species_entry = nullptr;
  std::array<double, 2> radius{0.0, 0.0};
};

GsdReader::GsdReader(const std::string& path, const std::string& types, double timestep) {
  require_parameter(std::isfinite(timestep) && timestep > 0, "timestep", timestep, "(0, inf)");
  impl_ = std::make_unique<Impl>(path, types, timestep);
}
GsdReader::~GsdReader() = default;
GsdReader::GsdReader(GsdReader&&) noexcept = default;
GsdReader& GsdReader::operator=(GsdReader&&) noexcept = default;
std::uint64_t GsdReader::frames() const { return impl_->file.frames(); }

void GsdReader::read(std::uint64_t frame, Configuration& c) {
  const GsdFile& f = impl_->file;
  if (frame >= f.frames()) throw ParameterError("frame", std::to_string(frame), "[0, " + std::to_string(f.frames()) + ")");
  const std::string where = "frame " + std::to_string(frame) + ": ";
  const IndexEntry* e = f.find_or_first(frame, "particles/N");
  const double N_value = e ? f.numbers(*e, 1, 1, "particles/N")[0] : 0.0;
  // Checked before the cast (a NaN or 1e30 would be UB) and against the position chunk before
  // anything of size N is allocated.
  if (!(N_value >= 2 && N_value < 4294967296.0 && N_value == std::floor(N_value)))
    f.fail(where + "particles/N = " + format_number(N_value) + " (an integer of at least 2 disks)");
  const std::uint64_t N = static_cast<std::uint64_t>(N_value);
  if (const IndexEntry* p = f.find_or_first(frame, "particles/position")) f.check_shape(*p, N, 3, "particles/position");
  else f.fail(where + "no particles/position");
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
  c.time = static_cast<double>(step) * impl_->timestep;
  if ((e = f.find(frame, "log/time"))) c.time = f.numbers(*e, 1, 1, "log/time")[0];  // granmix's own files
  // HOOMD's logger (hoomd.logging with hoomd.md.compute.ThermodynamicQuantities): the total pressure.
  c.pressure.reset();
  for (const char* name : {"log/md/compute/ThermodynamicQuantities/pressure", "log/pressure"})
    if ((e = f.find(frame, name))) {
      const double P = f.numbers(*e, 1, 1, name)[0];
      if (!std::isfinite(P)) f.fail(where + name + " is not finite");
      c.pressure = P;
      break;
    }
  std::vector<std::string> type_names = {"A"};
  if ((e = f.find_or_first(frame, "particles/types"))) type_names = f.strings(*e);
  // Species of each type id, looked up once per frame (-1: not mapped).
  std::vector<int> species_of_type(type_names.size(), -1);
  for (std::size_t t = 0; t < type_names.size(); ++t)
    if (const auto s = impl_->species_of.find(type_names[t]); s != impl_->species_of.end()) species_of_type[t] = s->second;
  c.species.resize(N), c.x.resize(N), c.y.resize(N), c.vx.resize(N), c.vy.resize(N);
  // Species: uint32 type ids (the schema's type) read in place, any other type converted. Most
  // files store them in frame 0 only: the same chunk and names as the last frame read are not
  // read and checked again.
  e = f.find_or_first(frame, "particles/typeid");
  Impl& I = *impl_;
  if (!(I.species_valid && I.species_entry == e && I.species_types == type_names && I.species.size() == N)) {
    I.species_valid = false;
    I.species.resize(N);
    if (e) {
      const char* p = f.bytes(*e, N, 1, "particles/typeid", I.typeid_);
      const std::uint8_t type = e->type;
      for (std::uint64_t k = 0; k < N; ++k) {
        double t;
        if (type == kUint32) {
          std::uint32_t u;
          std::memcpy(&u, p + 4 * k, 4);
          t = u;
        } else {
          t = GsdFile::element(p, type, k);
        }
        if (!(t >= 0 && t < static_cast<double>(type_names.size())))
          f.fail(where + "particle " + std::to_string(k) + " has typeid " + format_number(t) + " beyond particles/types");
        const int species = species_of_type[static_cast<std::size_t>(t)];
        if (species < 0)
          f.fail(where + "type '" + type_names[static_cast<std::size_t>(t)] + "' is not mapped to S or L (--species NAME=S|L,...)");
        I.species[k] = static_cast<std::uint8_t>(species);
      }
    } else {
      if (species_of_type[0] < 0) f.fail(where + "type '" + type_names[0] + "' is not mapped to S or L (--species NAME=S|L,...)");
      std::fill(I.species.begin(), I.species.end(), static_cast<std::uint8_t>(species_of_type[0]));
    }
    I.species_entry = e, I.species_types = type_names, I.species_valid = true;
  }
  std::copy(I.species.begin(), I.species.end(), c.species.begin());
  const IndexEntry* pos_entry = f.find_or_first(frame, "particles/position");
  if (!pos_entry) f.fail(where + "no particles/position");
  const IndexEntry* vel_entry = f.find_or_first(frame, "particles/velocity");
  const std::uint8_t pos_type = pos_entry->type, vel_type = vel_entry ? vel_entry->type : static_cast<std::uint8_t>(kFloat);
  auto component = [](const char* raw, std::uint8_t type, std::uint64_t k) {
    if (type == kFloat) {
      float x;
      std::memcpy(&x, raw + 4 * k, 4);
      return static_cast<double>(x);
    }
    return GsdFile::element(raw, type, k);
  };
  // HOOMD boxes are centred on the origin, positions in [-L/2, L/2); granmix's run from 0 to L.
  // The loop only shifts and flags what lands outside [0, L) (or is NaN); those few are wrapped,
  // or refused when not finite, after it.
  const double Lx = c.Lx, Ly = c.Ly, hx = 0.5 * Lx, hy = 0.5 * Ly;
  double* const X = c.x.data();
  double* const Y = c.y.data();
  double* const VX = c.vx.data();
  double* const VY = c.vy.data();
  int outside = 0;  // any position outside [0, L) or NaN
  auto put = [&](std::uint64_t k, double x, double y) {
    outside |= !(x >= 0.0) | !(x < Lx) | !(y >= 0.0) | !(y < Ly);
    X[k] = x, Y[k] = y;
  };
  f.check_shape(*pos_entry, N, 3, "particles/position");
  if (vel_entry) f.check_shape(*vel_entry, N, 3, "particles/velocity");
  if (pos_type == kFloat && vel_type == kFloat) {
    // The schema's float32, read in blocks of 4096 particles: each block's bytes land in a buffer
    // that stays in the L2 cache while it is converted (a whole-chunk buffer went through memory).
    constexpr std::uint64_t kBlock = 4096;
    for (std::uint64_t first = 0; first < N; first += kBlock) {
      const std::uint64_t count = std::min(kBlock, N - first);
      const char* pos = f.rows(*pos_entry, first, count, impl_->position);
      for (std::uint64_t k = 0; k < count; ++k) {
        float p[2];
        std::memcpy(p, pos + 12 * k, 8);
        put(first + k, static_cast<double>(p[0]) + hx, static_cast<double>(p[1]) + hy);
      }
      if (!vel_entry) continue;
      const char* vel = f.rows(*vel_entry, first, count, impl_->velocity);
      for (std::uint64_t k = 0; k < count; ++k) {
        float v[2];
        std::memcpy(v, vel + 12 * k, 8);
        VX[first + k] = v[0], VY[first + k] = v[1];
      }
    }
  } else {
    const char* pos = f.bytes(*pos_entry, N, 3, "particles/position", impl_->position);
    for (std::uint64_t k = 0; k < N; ++k) put(k, component(pos, pos_type, 3 * k) + hx, component(pos, pos_type, 3 * k + 1) + hy);
    if (vel_entry) {
      const char* vel = f.bytes(*vel_entry, N, 3, "particles/velocity", impl_->velocity);
      for (std::uint64_t k = 0; k < N; ++k) VX[k] = component(vel, vel_type, 3 * k), VY[k] = component(vel, vel_type, 3 * k + 1);
    }
  }
  if (!vel_entry) std::fill(c.vx.begin(), c.vx.end(), 0.0), std::fill(c.vy.begin(), c.vy.end(), 0.0);
  // The disks' sizes, when the file gives them (granmix writes particles/diameter): one per species,
  // checked against the model by whoever uses the frame (sim::check_disk_sizes).
  if (const IndexEntry* d = f.find_or_first(frame, "particles/diameter");
      d && d == I.radius_entry && I.species_entry == I.radius_species_entry) {
    c.radius = I.radius;  // the chunk and species of the frame before: the same radii
  } else if (d) {
    f.check_shape(*d, N, 1, "particles/diameter");
    const char* raw = f.bytes(*d, N, 1, "particles/diameter", impl_->diameter);
    std::array<double, 2> radius{0.0, 0.0};
    for (std::uint64_t k = 0; k < N; ++k) {
      const double r = 0.5 * component(raw, d->type, k);
      double& known = radius[c.species[k]];
      if (known == 0.0) known = r;
      else if (std::abs(r - known) > 1e-6 * known)
        f.fail(where + "particles/diameter: disks of one species with two diameters (" + format_number(2 * known) +
               ", " + format_number(2 * r) + "): granmix's disks have one per species");
    }
    c.radius = radius;
    I.radius = radius, I.radius_entry = d, I.radius_species_entry = I.species_entry;
  }
  // Rare: non-finite values, or positions more than one box length outside.
  for (std::uint64_t k = 0; outside && k < N; ++k) {
    if ((X[k] >= 0.0 && X[k] < Lx) && (Y[k] >= 0.0 && Y[k] < Ly)) continue;
    if (!std::isfinite(X[k]) || !std::isfinite(Y[k])) f.fail(where + "particle " + std::to_string(k) + ": non-finite position");
    auto wrap_fully = [](double v, double L) {
      v -= L * std::floor(v / L);
      return v >= L || v < 0.0 ? 0.0 : v;
    };
    X[k] = wrap_fully(X[k], Lx), Y[k] = wrap_fully(Y[k], Ly);
  }
}

std::vector<Configuration> read_gsd_frames(const std::string& path, const std::string& types, double timestep) {
  GsdReader reader(path, types, timestep);
  std::vector<Configuration> out(static_cast<std::size_t>(reader.frames()));
  for (std::uint64_t frame = 0; frame < reader.frames(); ++frame) reader.read(frame, out[frame]);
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
