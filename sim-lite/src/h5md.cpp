// H5MD (HDF5 for molecular data; de Buyl, Colberg & Höfling, Comput. Phys. Commun. 185, 1546
// (2014), specification 1.1) read through the HDF5 C library; docs/sampler.md §8.
#include <hdf5.h>

#include <cmath>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "granmix/core/errors.hpp"
#include "granmix/sim/trajectory.hpp"

namespace granmix::sim {
namespace {

// RAII for HDF5 identifiers.
class Handle {
 public:
  Handle(hid_t id, herr_t (*close)(hid_t)) : id_(id), close_(close) {}
  ~Handle() {
    if (id_ >= 0) close_(id_);
  }
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  hid_t get() const { return id_; }
  bool valid() const { return id_ >= 0; }

 private:
  hid_t id_;
  herr_t (*close_)(hid_t);
};

class H5mdFile {
 public:
  explicit H5mdFile(const std::string& path) : path_(path), file_(open(path), H5Fclose) {
    if (!file_.valid()) fail("cannot open as HDF5 (missing, unreadable or not an HDF5 file)");
    if (!exists("/h5md")) fail("no /h5md group: not an H5MD file");
    if (!exists("/particles")) fail("no /particles group");
  }
  bool exists(const std::string& name) const {
    // Each path component must exist before the next is tested (H5Lexists' rule).
    std::string prefix;
    std::istringstream in(name);
    for (std::string part; std::getline(in, part, '/');) {
      if (part.empty()) continue;
      prefix += "/" + part;
      if (H5Lexists(file_.get(), prefix.c_str(), H5P_DEFAULT) <= 0) return false;
    }
    return true;
  }
  bool is_group(const std::string& name) const {
    H5O_info_t info;
    return exists(name) && H5Oget_info_by_name(file_.get(), name.c_str(), &info, H5P_DEFAULT) >= 0 &&
           info.type == H5O_TYPE_GROUP;
  }
  std::vector<std::string> children(const std::string& group) const {
    Handle g(H5Gopen2(file_.get(), group.c_str(), H5P_DEFAULT), H5Gclose);
    if (!g.valid()) fail("cannot open group " + group);
    H5G_info_t info;
    if (H5Gget_info(g.get(), &info) < 0) fail("cannot list group " + group);
    std::vector<std::string> out;
    for (hsize_t k = 0; k < info.nlinks; ++k) {
      const ssize_t n = H5Lget_name_by_idx(g.get(), ".", H5_INDEX_NAME, H5_ITER_INC, k, nullptr, 0, H5P_DEFAULT);
      if (n < 0) fail("cannot list group " + group);
      std::string name(static_cast<std::size_t>(n), '\0');
      H5Lget_name_by_idx(g.get(), ".", H5_INDEX_NAME, H5_ITER_INC, k, name.data(), name.size() + 1, H5P_DEFAULT);
      out.push_back(name);
    }
    return out;
  }
  // A dataset as doubles (HDF5 converts any numeric type) with its dimensions.
  std::vector<double> dataset(const std::string& name, std::vector<hsize_t>* dims) const {
    Handle d(H5Dopen2(file_.get(), name.c_str(), H5P_DEFAULT), H5Dclose);
    if (!d.valid()) fail("cannot open dataset " + name);
    Handle space(H5Dget_space(d.get()), H5Sclose);
    const int rank = H5Sget_simple_extent_ndims(space.get());
    if (rank < 0 || rank > 3) fail(name + ": rank " + std::to_string(rank) + " (expected 0 to 3)");
    dims->assign(static_cast<std::size_t>(rank), 0);
    if (rank > 0) H5Sget_simple_extent_dims(space.get(), dims->data(), nullptr);
    hsize_t count = 1;
    for (hsize_t n : *dims) {
      if (n > 0 && count > (hsize_t{1} << 36) / n) fail(name + ": implausibly large");
      count *= n;
    }
    Handle type(H5Dget_type(d.get()), H5Tclose);
    const H5T_class_t cls = H5Tget_class(type.get());
    if (cls != H5T_INTEGER && cls != H5T_FLOAT) fail(name + ": not numeric");
    std::vector<double> v(count);
    if (count > 0 && H5Dread(d.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()) < 0)
      fail("cannot read " + name);
    return v;
  }
  // An integer attribute of an object, or the fallback.
  long attribute_int(const std::string& object, const std::string& attribute, long fallback) const {
    if (H5Aexists_by_name(file_.get(), object.c_str(), attribute.c_str(), H5P_DEFAULT) <= 0) return fallback;
    Handle a(H5Aopen_by_name(file_.get(), object.c_str(), attribute.c_str(), H5P_DEFAULT, H5P_DEFAULT), H5Aclose);
    Handle space(H5Aget_space(a.get()), H5Sclose);
    if (H5Sget_simple_extent_npoints(space.get()) != 1) fail(object + ": attribute " + attribute + " is not a scalar");
    long value = fallback;
    if (H5Aread(a.get(), H5T_NATIVE_LONG, &value) < 0) fail(object + ": cannot read attribute " + attribute);
    return value;
  }
  [[noreturn]] void fail(const std::string& why) const { throw InputError(path_ + ": H5MD: " + why); }

 private:
  static hid_t open(const std::string& path) {
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);  // errors come back as return codes, not printed stacks
    return H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  }
  std::string path_;
  Handle file_;
};

// A time-dependent H5MD element: value [F, ...] with time [F] (or a scalar fixed interval).
struct Element {
  std::vector<double> value;
  std::vector<hsize_t> dims;
  std::vector<double> time;
};

Element read_element(const H5mdFile& f, const std::string& path, bool time_dependent_expected) {
  Element e;
  if (f.is_group(path)) {
    e.value = f.dataset(path + "/value", &e.dims);
    const hsize_t frames = e.dims.empty() ? 0 : e.dims[0];
    if (f.exists(path + "/time")) {
      std::vector<hsize_t> td;
      const std::vector<double> t = f.dataset(path + "/time", &td);
      if (td.empty() && t.size() == 1) {  // a fixed interval (H5MD 1.1: time = offset + k * interval)
        const double offset = static_cast<double>(f.attribute_int(path + "/time", "offset", 0));
        for (hsize_t k = 0; k < frames; ++k) e.time.push_back(offset + static_cast<double>(k) * t[0]);
      } else {
        if (t.size() != frames) f.fail(path + "/time has " + std::to_string(t.size()) + " entries for " + std::to_string(frames) + " frames");
        e.time = t;
      }
    } else {
      for (hsize_t k = 0; k < frames; ++k) e.time.push_back(static_cast<double>(k));
    }
  } else if (f.exists(path)) {
    if (time_dependent_expected) f.fail(path + " must be a time-dependent group (value, step, time)");
    e.value = f.dataset(path, &e.dims);
  }
  return e;
}

}  // namespace

std::vector<Configuration> read_h5md_frames(const std::string& path, const std::string& types, const std::string& group) {
  const H5mdFile f(path);
  std::string g = group;
  if (g.empty()) {
    const auto groups = f.children("/particles");
    if (groups.size() != 1)
      throw ParameterError("h5md-group", "(not given)", "the particles group to read: the file has " + std::to_string(groups.size()));
    g = groups.front();
  }
  const std::string root = "/particles/" + g;
  if (!f.is_group(root)) f.fail("no group " + root);
  std::map<long, int> species_of;
  {
    std::istringstream in(types);
    for (std::string item; std::getline(in, item, ',');) {
      const auto eq = item.find('=');
      const std::string name = eq == std::string::npos ? "" : item.substr(eq + 1);
      char* end = nullptr;
      const long id = eq == std::string::npos ? 0 : std::strtol(item.c_str(), &end, 10);
      if (eq == std::string::npos || eq == 0 || end != item.c_str() + eq || (name != "S" && name != "L"))
        throw ParameterError("species", types, "SPECIES=S|L pairs of the file's integer species, e.g. 1=S,2=L");
      species_of[id] = name == "S" ? kSmall : kLarge;
    }
  }
  // Box: dimension 2, rectangular edges (a fixed [2] dataset or a time-dependent one).
  const long dimension = f.attribute_int(root + "/box", "dimension", -1);
  if (dimension != 2) f.fail(root + "/box: dimension = " + std::to_string(dimension) + " (granmix reads 2D files)");
  const Element edges = read_element(f, root + "/box/edges", false);
  if (edges.value.empty()) f.fail(root + "/box/edges missing");
  if (edges.dims.size() == 2 && edges.dims[1] != 2) f.fail(root + "/box/edges: not 2 numbers per frame");
  if (edges.dims.size() > 2 || (edges.dims.size() == 1 && edges.dims[0] != 2))
    f.fail(root + "/box/edges: a triclinic box (edge vectors) is not supported, only the rectangular [Lx, Ly]");
  const Element position = read_element(f, root + "/position", true);
  if (position.dims.size() != 3 || position.dims[2] != 2)
    f.fail(root + "/position/value: expected [frames, N, 2]");
  const hsize_t frames = position.dims[0], N = position.dims[1];
  if (N < 2) f.fail(root + "/position: N = " + std::to_string(N) + " (at least 2 disks)");
  const Element velocity = read_element(f, root + "/velocity", true);
  if (!velocity.value.empty() && velocity.dims != position.dims) f.fail(root + "/velocity/value: shape differs from position");
  const Element species = read_element(f, root + "/species", false);
  const bool species_per_frame = species.dims.size() == 2;
  if (species.value.empty()) f.fail(root + "/species missing (which disk is S, which L?)");
  if ((species_per_frame && (species.dims[0] != frames || species.dims[1] != N)) ||
      (!species_per_frame && (species.dims.size() != 1 || species.dims[0] != N)))
    f.fail(root + "/species: shape does not match " + std::to_string(N) + " particles");
  std::vector<Configuration> out;
  for (hsize_t k = 0; k < frames; ++k) {
    Configuration c;
    const double* L = edges.dims.size() == 2 ? &edges.value[std::min<hsize_t>(k, edges.dims[0] - 1) * 2] : edges.value.data();
    if (!(L[0] > 0 && L[1] > 0) || !std::isnormal(L[0]) || !std::isnormal(L[1]))
      f.fail("frame " + std::to_string(k) + ": box edges must be positive, finite and not subnormal");
    c.Lx = L[0], c.Ly = L[1];
    c.time = position.time[k];
    c.species.resize(N), c.x.resize(N), c.y.resize(N), c.vx.assign(N, 0.0), c.vy.assign(N, 0.0);
    for (hsize_t i = 0; i < N; ++i) {
      const double s = species.value[species_per_frame ? k * N + i : i];
      const auto it = species_of.find(std::lround(s));
      if (it == species_of.end() || s != std::round(s))
        f.fail("frame " + std::to_string(k) + ": particle " + std::to_string(i) + " has species " + format_number(s) +
               ", not mapped (--species " + types + ")");
      c.species[i] = static_cast<std::uint8_t>(it->second);
      double x = position.value[(k * N + i) * 2], y = position.value[(k * N + i) * 2 + 1];
      if (!std::isfinite(x) || !std::isfinite(y)) f.fail("frame " + std::to_string(k) + ": particle " + std::to_string(i) + ": non-finite position");
      x -= c.Lx * std::floor(x / c.Lx), y -= c.Ly * std::floor(y / c.Ly);  // H5MD fixes no origin: wrap
      c.x[i] = x >= c.Lx ? 0.0 : x, c.y[i] = y >= c.Ly ? 0.0 : y;
      if (!velocity.value.empty()) c.vx[i] = velocity.value[(k * N + i) * 2], c.vy[i] = velocity.value[(k * N + i) * 2 + 1];
    }
    out.push_back(std::move(c));
  }
  return out;
}

}  // namespace granmix::sim
