#include "granmix/sim/trajectory.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <algorithm>
#include <map>
#include <sstream>
#include <string_view>

#include "granmix/core/csv.hpp"
#include "granmix/core/errors.hpp"
#include "granmix/core/files.hpp"

namespace granmix::sim {
namespace {

// key=value pairs of a comment line; values may be "quoted". Keys are compared lower-case.
std::map<std::string, std::string> comment_fields(const std::string& line) {
  std::map<std::string, std::string> out;
  size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && std::isspace(static_cast<unsigned char>(line[i]))) ++i;
    size_t k = i;
    while (k < line.size() && line[k] != '=' && !std::isspace(static_cast<unsigned char>(line[k]))) ++k;
    std::string key = line.substr(i, k - i);
    for (char& ch : key) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
    if (k >= line.size() || line[k] != '=') {  // a bare word: a flag (ASE writes some)
      if (!key.empty()) out.insert_or_assign(key, std::string(1, 'T'));
      i = k;
      continue;
    }
    ++k;
    std::string value;
    if (k < line.size() && (line[k] == '"' || line[k] == '\'')) {
      const char quote = line[k++];
      const size_t end = line.find(quote, k);
      value = line.substr(k, end == std::string::npos ? std::string::npos : end - k);
      i = end == std::string::npos ? line.size() : end + 1;
    } else {
      size_t end = k;
      while (end < line.size() && !std::isspace(static_cast<unsigned char>(line[end]))) ++end;
      value = line.substr(k, end - k);
      i = end;
    }
    out[key] = value;
  }
  return out;
}

struct Column {
  std::string name;  // lower-case
  char type;         // S, R, I, L
  int count;
  int first;         // index of its first field on a particle line
};

// Whitespace-separated words (what `>>` would give), without a stream per line: parsing a
// 1e5-particle frame was dominated by the streams (bench/analyze_throughput.sh).
inline bool is_space(char ch) { return ch == ' ' || ch == '\t' || ch == '\r' || ch == '\n' || ch == '\v' || ch == '\f'; }

// The words of a line as views into it (reused vector: no allocation per particle line).
void split_views(const std::string& line, std::vector<std::string_view>& w) {
  w.clear();
  const char* p = line.data();
  const char* end = p + line.size();
  while (p < end) {
    while (p < end && is_space(*p)) ++p;
    const char* start = p;
    while (p < end && !is_space(*p)) ++p;
    if (p > start) w.emplace_back(start, static_cast<std::size_t>(p - start));
  }
}

std::vector<std::string> split_words(const std::string& line) {
  std::vector<std::string> w;
  const char* p = line.data();
  const char* end = p + line.size();
  while (p < end) {
    while (p < end && std::isspace(static_cast<unsigned char>(*p))) ++p;
    const char* start = p;
    while (p < end && !std::isspace(static_cast<unsigned char>(*p))) ++p;
    if (p > start) w.emplace_back(start, p);
  }
  return w;
}

}  // namespace

std::string format_xyz_frame(const Configuration& c, const ModelParameters& model) {
  std::ostringstream out;
  out.precision(17);
  out << c.size() << '\n';
  out << "Lattice=\"" << c.Lx << " 0 0 0 " << c.Ly << " 0 0 0 1\" Origin=\"0 0 0\" "
      << "Properties=species:S:1:pos:R:3:velo:R:3:momenta:R:3:masses:R:1:radius:R:1:type:S:1 Time=" << c.time
      << " pbc=\"T T F\"\n";
  for (size_t i = 0; i < c.size(); ++i) {
    const int s = c.species[i];
    const double m = model.mass(s);
    out << (s == kSmall ? "H " : "He ") << c.x[i] << ' ' << c.y[i] << " 0 " << c.vx[i] << ' ' << c.vy[i] << " 0 "
        << m * c.vx[i] << ' ' << m * c.vy[i] << " 0 " << m << ' ' << 0.5 * model.diameter(s) << ' '
        << (s == kSmall ? 'S' : 'L') << '\n';
  }
  return out.str();
}

std::vector<Configuration> read_xyz_frames(const std::string& path, bool drop_truncated_tail) {
  const std::string text = read_file(path, "extended-XYZ file");
  std::istringstream in(text);
  std::vector<Configuration> frames;
  std::string line;
  int number = 0;
  for (int frame = 0;; ++frame) {
    // Blank lines between frames are tolerated; the count line starts a frame.
    bool have = false;
    while (std::getline(in, line)) {
      ++number;
      if (line.find_first_not_of(" \t\r") != std::string::npos) {
        have = true;
        break;
      }
    }
    if (!have) break;
    const std::string where = path + ": frame " + std::to_string(frame) + ", line ";
    auto fail = [&](int at, const std::string& field, const std::string& why) -> void {
      throw InputError(where + std::to_string(at) + ": " + field + ": " + why);
    };
    try {
      const auto count_words = split_words(line);
      long long n = -1;
      const auto parsed = count_words.size() == 1 ? parse_number(count_words[0]) : std::nullopt;
      if (parsed && *parsed == std::floor(*parsed) && *parsed >= 0 && *parsed <= 1e9) n = static_cast<long long>(*parsed);
      if (n < 0) fail(number, "particle count", "'" + line + "' is not a count in [0, 1e9]");
      const int count_line = number;
      if (!std::getline(in, line)) fail(count_line + 1, "comment line", "missing (the file ends after the count)");
      ++number;
      const auto fields = comment_fields(line);
      Configuration c;
      const auto lattice = fields.find("lattice");
      if (lattice == fields.end()) fail(number, "Lattice", "missing (a box is needed: Lattice=\"Lx 0 0 0 Ly 0 0 0 Lz\")");
      {
        const auto v = split_words(lattice->second);
        double a[9];
        bool ok = v.size() == 9;
        for (size_t k = 0; ok && k < 9; ++k) {
          const auto x = parse_number(v[k]);
          ok = x && std::isfinite(*x);
          if (ok) a[k] = *x;
        }
        if (!ok) fail(number, "Lattice", "'" + lattice->second + "' is not 9 finite numbers");
        if (a[1] != 0 || a[2] != 0 || a[3] != 0 || a[5] != 0 || a[6] != 0 || a[7] != 0)
          fail(number, "Lattice", "a triclinic box; only rectangular boxes are supported");
        if (!(a[0] > 0 && a[4] > 0 && std::isnormal(a[0]) && std::isnormal(a[4])))
          fail(number, "Lattice", "box lengths must be > 0 and not subnormal");
        c.Lx = a[0], c.Ly = a[4];
      }
      if (const auto t = fields.find("time"); t != fields.end()) {
        const auto v = parse_number(t->second);
        if (!v || !std::isfinite(*v)) fail(number, "Time", "'" + t->second + "' is not a finite number");
        c.time = *v;
      }
      if (const auto t = fields.find("pressure"); t != fields.end()) {
        const auto v = parse_number(t->second);
        if (!v || !std::isfinite(*v)) fail(number, "pressure", "'" + t->second + "' is not a finite number");
        c.pressure = *v;
      }
      if (const auto t = fields.find("stress"); t != fields.end()) {
        // ASE: 9 numbers (3 x 3) or 6 (Voigt xx yy zz yz xz xy); the configurational part, so the
        // 2D virial pressure is -(s_xx + s_yy)/2.
        const auto v = split_words(t->second);
        double a[9];
        bool ok = v.size() == 9 || v.size() == 6;
        for (size_t k = 0; ok && k < v.size(); ++k) {
          const auto x = parse_number(v[k]);
          ok = x && std::isfinite(*x);
          if (ok) a[k] = *x;
        }
        if (!ok) fail(number, "stress", "'" + t->second + "' is not 9 (or 6, Voigt) finite numbers");
        const double sxx = a[0], syy = v.size() == 9 ? a[4] : a[1];
        c.virial_pressure = -0.5 * (sxx + syy);
      }
      std::vector<Column> columns;
      {
        const auto p = fields.find("properties");
        const std::string spec = p == fields.end() ? "species:S:1:pos:R:3" : p->second;
        std::vector<std::string> parts;
        std::istringstream s(spec);
        for (std::string part; std::getline(s, part, ':');) parts.push_back(part);
        if (parts.size() % 3 != 0) fail(number, "Properties", "'" + spec + "' is not name:type:count triples");
        int first = 0;
        for (size_t k = 0; k < parts.size(); k += 3) {
          Column col;
          col.name = parts[k];
          for (char& ch : col.name) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
          col.type = parts[k + 1].size() == 1 ? parts[k + 1][0] : '?';
          const auto cnt = parse_number(parts[k + 2]);
          if (std::string("SRIL").find(col.type) == std::string::npos || !cnt || *cnt < 1 || *cnt > 9 ||
              *cnt != std::floor(*cnt))
            fail(number, "Properties", "'" + parts[k] + ":" + parts[k + 1] + ":" + parts[k + 2] + "' is not name:S|R|I|L:count");
          col.count = static_cast<int>(*cnt);
          col.first = first;
          first += col.count;
          columns.push_back(col);
        }
      }
      auto find = [&](std::initializer_list<const char*> names) -> const Column* {
        for (const char* name : names)
          for (const auto& col : columns)
            if (col.name == name) return &col;
        return nullptr;
      };
      const Column* pos = find({"pos", "positions"});
      const Column* type = find({"type"});
      const Column* species = find({"species", "symbols", "element"});
      const Column* velo = find({"velo", "vel", "velocities"});
      const Column* momenta = find({"momenta"});
      const Column* masses = find({"masses", "mass"});
      const Column* radius = find({"radius", "radii"});
      if (!pos || pos->type != 'R' || pos->count < 2) fail(number, "Properties", "no pos:R:2 or pos:R:3 column");
      if (!type && !species) fail(number, "Properties", "no species or type column (S/L, or H/He)");
      const Column* name_col = type ? type : species;
      if (name_col->type != 'S' && name_col->type != 'I') fail(number, name_col->name, "must be a string column");
      int width = 0;
      for (const auto& col : columns) width = std::max(width, col.first + col.count);
      // A count larger than the file could hold is caught line by line; reserve only what fits.
      c.species.reserve(std::min(static_cast<size_t>(n), text.size() / 4));
      std::vector<std::string_view> w;
      for (long long i = 0; i < n; ++i) {
        if (!std::getline(in, line))
          fail(number + 1, "particle " + std::to_string(i), "missing: the file ends after " + std::to_string(i) +
                                                               " of " + std::to_string(n) + " particle lines");
        ++number;
        split_views(line, w);
        if (static_cast<int>(w.size()) != width)
          fail(number, "particle " + std::to_string(i),
               std::to_string(w.size()) + " fields where Properties announces " + std::to_string(width));
        auto real = [&](const Column* col, int k) {
          const auto v = parse_number(w[col->first + k]);
          if (!v || !std::isfinite(*v))
            fail(number, col->name, "'" + std::string(w[col->first + k]) + "' is not a finite number (particle " + std::to_string(i) + ")");
          return *v;
        };
        const std::string_view name = w[name_col->first];
        int s = -1;
        if (name == "S" || name == "H" || name == "0") s = kSmall;
        if (name == "L" || name == "He" || name == "1") s = kLarge;
        if (s < 0)
          fail(number, name_col->name, "'" + std::string(name) + "' is neither S/L nor granmix's H/He (particle " + std::to_string(i) + ")");
        c.species.push_back(static_cast<std::uint8_t>(s));
        const double x = real(pos, 0), y = real(pos, 1);
        c.x.push_back(x - c.Lx * std::floor(x / c.Lx));
        c.y.push_back(y - c.Ly * std::floor(y / c.Ly));
        if (c.x.back() >= c.Lx) c.x.back() = 0;  // -1e-18 wraps to Lx in floating point
        if (c.y.back() >= c.Ly) c.y.back() = 0;
        double vx = 0, vy = 0;
        if (velo && velo->type == 'R' && velo->count >= 2) {
          vx = real(velo, 0), vy = real(velo, 1);
        } else if (momenta && masses && momenta->count >= 2) {
          const double m = real(masses, 0);
          if (!(m > 0)) fail(number, masses->name, "a mass must be > 0 (particle " + std::to_string(i) + ")");
          vx = real(momenta, 0) / m, vy = real(momenta, 1) / m;
        }
        c.vx.push_back(vx);
        c.vy.push_back(vy);
        if (radius && radius->type == 'R') {
          // One radius per species: granmix's disks are bidisperse (a polydisperse file is not its model).
          const double r = real(radius, 0);
          if (!c.radius) c.radius = std::array<double, 2>{0.0, 0.0};
          double& known = (*c.radius)[s];
          if (known == 0.0) known = r;
          else if (std::abs(r - known) > 1e-9 * known)
            fail(number, radius->name, "radius " + std::string(w[radius->first]) + " of a " + (s == kSmall ? "S" : "L") +
                                           " disk where an earlier one has " + format_number(known) +
                                           ": granmix's disks have one radius per species (particle " + std::to_string(i) + ")");
        }
      }
      frames.push_back(std::move(c));
    } catch (const InputError&) {
      // A run killed while appending leaves a torn last frame: nothing but it after the error.
      std::string rest;
      const bool tail = !std::getline(in, rest) || (rest.find_first_not_of(" \t\r") == std::string::npos &&
                                                     in.peek() == std::char_traits<char>::eof());
      if (drop_truncated_tail && tail) return frames;
      throw;
    }
  }
  return frames;
}

std::vector<Configuration> read_lammps_dump(const std::string& path, const std::string& types, double timestep) {
  std::map<std::string, int> species_of;
  {
    std::istringstream in(types);
    for (std::string item; std::getline(in, item, ',');) {
      const auto eq = item.find('=');
      const std::string name = eq == std::string::npos ? "" : item.substr(eq + 1);
      if (eq == std::string::npos || eq == 0 || (name != "S" && name != "L"))
        throw ParameterError("species", types, "TYPE=S|L pairs, e.g. 1=S,2=L");
      species_of[item.substr(0, eq)] = name == "S" ? kSmall : kLarge;
    }
  }
  require_parameter(timestep > 0, "timestep", timestep, "(0, inf)");
  const std::string text = read_file(path, "LAMMPS dump");
  std::istringstream in(text);
  std::vector<Configuration> frames;
  std::string line;
  int number = 0;
  int frame = -1;
  auto fail = [&](const std::string& field, const std::string& why) -> void {
    throw InputError(path + ": frame " + std::to_string(std::max(frame, 0)) + ", line " + std::to_string(number) + ": " +
                     field + ": " + why);
  };
  auto next_line = [&](const std::string& what) {
    if (!std::getline(in, line)) {
      ++number;
      fail(what, "missing (the file ends here)");
    }
    ++number;
    return line;
  };
  auto number_on_line = [&](const std::string& what) {
    const auto w = split_words(next_line(what));
    const auto v = w.size() == 1 ? parse_number(w[0]) : std::nullopt;
    if (!v || !std::isfinite(*v)) fail(what, "'" + line + "' is not a number");
    return *v;
  };
  Configuration c;
  double step_time = 0, time_item = 0;
  bool have_time = false;
  long long n = -1;
  double lo[3] = {0, 0, 0}, hi[3] = {0, 0, 0};
  while (std::getline(in, line)) {
    ++number;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    if (line.rfind("ITEM:", 0) != 0) fail("ITEM", "expected an 'ITEM:' line, found '" + line.substr(0, 40) + "'");
    const std::string item = line.substr(5);
    if (item.find("TIMESTEP") != std::string::npos) {
      ++frame;
      c = Configuration{};
      n = -1;
      step_time = number_on_line("TIMESTEP") * timestep;
    } else if (item.find("TIME") != std::string::npos) {  // `dump_modify time yes`: written before TIMESTEP
      time_item = number_on_line("TIME");
      have_time = true;
    } else if (item.find("UNITS") != std::string::npos) {
      next_line("UNITS");
    } else if (item.find("NUMBER OF ATOMS") != std::string::npos) {
      const double v = number_on_line("NUMBER OF ATOMS");
      if (!(v >= 0 && v <= 1e9 && v == std::floor(v))) fail("NUMBER OF ATOMS", "not a count in [0, 1e9]");
      n = static_cast<long long>(v);
    } else if (item.find("BOX BOUNDS") != std::string::npos) {
      if (item.find("xy") != std::string::npos) fail("BOX BOUNDS", "a triclinic box (xy xz yz); only orthogonal boxes are supported");
      for (int d = 0; d < 3; ++d) {
        const auto w = split_words(next_line("BOX BOUNDS"));
        const auto a = w.size() >= 2 ? parse_number(w[0]) : std::nullopt, b = w.size() >= 2 ? parse_number(w[1]) : std::nullopt;
        if (!a || !b || !std::isfinite(*a) || !std::isfinite(*b) || !(*b > *a)) fail("BOX BOUNDS", "'" + line + "' is not lo < hi");
        lo[d] = *a, hi[d] = *b;
      }
      c.Lx = hi[0] - lo[0], c.Ly = hi[1] - lo[1];
      if (!std::isnormal(c.Lx) || !std::isnormal(c.Ly)) fail("BOX BOUNDS", "box lengths hi - lo must be finite and not subnormal");
    } else if (item.find("ATOMS") != std::string::npos) {
      if (frame < 0) fail("ATOMS", "before any ITEM: TIMESTEP");
      if (n < 0) fail("ATOMS", "before ITEM: NUMBER OF ATOMS");
      if (!(c.Lx > 0)) fail("ATOMS", "before ITEM: BOX BOUNDS");
      const auto names = split_words(item.substr(item.find("ATOMS") + 5));
      auto col = [&](std::initializer_list<const char*> options) -> int {
        for (const char* o : options)
          for (size_t k = 0; k < names.size(); ++k)
            if (names[k] == o) return static_cast<int>(k);
        return -1;
      };
      const int id = col({"id"}), type = col({"type"});
      const int x = col({"x", "xu"}), y = col({"y", "yu"}), xs = col({"xs", "xsu"}), ys = col({"ys", "ysu"});
      const int vx = col({"vx"}), vy = col({"vy"});
      if (type < 0) fail("ATOMS", "no 'type' column");
      if ((x < 0 && xs < 0) || (y < 0 && ys < 0)) fail("ATOMS", "no x/xs/xu and y/ys/yu columns");
      std::vector<std::pair<double, size_t>> order;
      for (long long i = 0; i < n; ++i) {
        const auto w = split_words(next_line("atom " + std::to_string(i)));
        if (w.size() != names.size())
          fail("atom " + std::to_string(i), std::to_string(w.size()) + " fields where ATOMS names " + std::to_string(names.size()));
        auto real = [&](int k) {
          const auto v = parse_number(w[k]);
          if (!v || !std::isfinite(*v)) fail(names[k], "'" + w[k] + "' is not a finite number (atom " + std::to_string(i) + ")");
          return *v;
        };
        const auto t = species_of.find(w[type]);
        if (t == species_of.end()) fail("type", "'" + w[type] + "' is not mapped (--species " + types + ")");
        c.species.push_back(static_cast<std::uint8_t>(t->second));
        const double px = x >= 0 ? real(x) - lo[0] : real(xs) * c.Lx;
        const double py = y >= 0 ? real(y) - lo[1] : real(ys) * c.Ly;
        double wx = px - c.Lx * std::floor(px / c.Lx), wy = py - c.Ly * std::floor(py / c.Ly);
        if (wx >= c.Lx) wx = 0;
        if (wy >= c.Ly) wy = 0;
        c.x.push_back(wx), c.y.push_back(wy);
        c.vx.push_back(vx >= 0 ? real(vx) : 0.0), c.vy.push_back(vy >= 0 ? real(vy) : 0.0);
        order.push_back({id >= 0 ? real(id) : static_cast<double>(i), static_cast<size_t>(i)});
      }
      if (id >= 0) {  // LAMMPS writes atoms in any order: sort by id so frames line up
        std::sort(order.begin(), order.end());
        Configuration sorted = c;
        for (size_t k = 0; k < order.size(); ++k) {
          const size_t j = order[k].second;
          sorted.species[k] = c.species[j], sorted.x[k] = c.x[j], sorted.y[k] = c.y[j];
          sorted.vx[k] = c.vx[j], sorted.vy[k] = c.vy[j];
        }
        c = std::move(sorted);
      }
      c.time = have_time ? time_item : step_time;
      have_time = false;
      frames.push_back(c);
    } else {
      fail("ITEM", "unknown item '" + item + "'");
    }
  }
  return frames;
}

XyzTrajectoryWriter::XyzTrajectoryWriter(std::string path, const ModelParameters& model, double resume_after)
    : path_(std::move(path)), model_(model) {
  std::string kept;
  if (resume_after >= 0 && std::filesystem::exists(path_)) {
    for (const auto& f : read_xyz_frames(path_, true))
      if (f.time <= resume_after * (1 + 1e-12) + 1e-300) {
        kept += format_xyz_frame(f, model_);
        ++frames_;
      }
  }
  write_file_atomically(path_, kept);
}

void XyzTrajectoryWriter::write(const Configuration& c) {
  const std::string frame = format_xyz_frame(c, model_);
  const int fd = ::open(path_.c_str(), O_WRONLY | O_APPEND);
  if (fd < 0) throw FileError(path_ + ": cannot append a frame (" + std::strerror(errno) + ")");
  size_t done = 0;
  while (done < frame.size()) {
    const ssize_t k = ::write(fd, frame.data() + done, frame.size() - done);
    if (k < 0 && errno == EINTR) continue;
    if (k <= 0) {
      const int e = k < 0 ? errno : EIO;
      ::close(fd);
      throw FileError(path_ + ": write failed (" + std::strerror(e) + ")");
    }
    done += static_cast<size_t>(k);
  }
  ::close(fd);
  ++frames_;
}

std::function<void(const Configuration&)> trajectory_frame_writer(const std::string& path, const ModelParameters& model,
                                                                  double resume_after) {
  if (std::filesystem::path(path).extension() == ".gsd") {
    auto w = std::make_shared<GsdTrajectoryWriter>(path, model, resume_after);
    return [w](const Configuration& c) { w->write(c); };
  }
  auto w = std::make_shared<XyzTrajectoryWriter>(path, model, resume_after);
  return [w](const Configuration& c) { w->write(c); };
}

}  // namespace granmix::sim
