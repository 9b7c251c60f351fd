#include "granmix/sim/trajectory.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <map>
#include <sstream>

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

std::vector<std::string> split_words(const std::string& line) {
  std::vector<std::string> w;
  std::istringstream in(line);
  for (std::string s; in >> s;) w.push_back(s);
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
    if (!std::getline(in, line)) {
      if (drop_truncated_tail) break;
      fail(count_line + 1, "comment line", "missing (the file ends after the count)");
    }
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
      if (!(a[0] > 0 && a[4] > 0)) fail(number, "Lattice", "box lengths must be > 0");
      c.Lx = a[0], c.Ly = a[4];
    }
    if (const auto t = fields.find("time"); t != fields.end()) {
      const auto v = parse_number(t->second);
      if (!v || !std::isfinite(*v)) fail(number, "Time", "'" + t->second + "' is not a finite number");
      c.time = *v;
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
    if (!pos || pos->type != 'R' || pos->count < 2) fail(number, "Properties", "no pos:R:2 or pos:R:3 column");
    if (!type && !species) fail(number, "Properties", "no species or type column (S/L, or H/He)");
    const Column* name_col = type ? type : species;
    if (name_col->type != 'S' && name_col->type != 'I') fail(number, name_col->name, "must be a string column");
    int width = 0;
    for (const auto& col : columns) width = std::max(width, col.first + col.count);
    c.species.reserve(static_cast<size_t>(n));
    for (long long i = 0; i < n; ++i) {
      if (!std::getline(in, line)) {
        if (drop_truncated_tail) return frames;
        fail(number + 1, "particle " + std::to_string(i), "missing: the file ends after " + std::to_string(i) +
                                                             " of " + std::to_string(n) + " particle lines");
      }
      ++number;
      const auto w = split_words(line);
      if (static_cast<int>(w.size()) != width)
        fail(number, "particle " + std::to_string(i),
             std::to_string(w.size()) + " fields where Properties announces " + std::to_string(width));
      auto real = [&](const Column* col, int k) {
        const auto v = parse_number(w[col->first + k]);
        if (!v || !std::isfinite(*v))
          fail(number, col->name, "'" + w[col->first + k] + "' is not a finite number (particle " + std::to_string(i) + ")");
        return *v;
      };
      const std::string& name = w[name_col->first];
      int s = -1;
      if (name == "S" || name == "H" || name == "0") s = kSmall;
      if (name == "L" || name == "He" || name == "1") s = kLarge;
      if (s < 0)
        fail(number, name_col->name, "'" + name + "' is neither S/L nor granmix's H/He (particle " + std::to_string(i) + ")");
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

}  // namespace granmix::sim
