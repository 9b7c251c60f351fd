#include "granmix/sim/initial_states.hpp"

#include <filesystem>

#include "granmix/sim/trajectory.hpp"

#include "binary_io.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <numbers>
#include <sstream>

#include "granmix/sim/simulation.hpp"
#include "random.hpp"

namespace granmix::sim {
namespace {

double mean_disk_area(const ModelParameters& m, double xs) {
  const double q = m.diameter(kSmall);
  return 0.25 * std::numbers::pi * (xs * q * q + (1.0 - xs) * 1.0);
}

void check_count(std::size_t N) {
  if (N < 2) throw ParameterError("N", static_cast<double>(N), "[2, inf)");
}

}  // namespace

// The initial Maxwellian's temperature: checked before any work (a negative one gave NaN velocities).
static void check_temperature(double temperature) {
  if (!(temperature >= 0.0) || !std::isfinite(temperature))
    throw ParameterError("temperature", temperature, "[0, inf): the initial velocities' temperature");
}

void assign_velocities(const ModelParameters& model, Configuration& c, double temperature, std::uint64_t seed) {
  check_temperature(temperature);
  const size_t n = c.size();
  c.vx.assign(n, 0.0);
  c.vy.assign(n, 0.0);
  double px = 0, py = 0, mass = 0;
  for (size_t i = 0; i < n; ++i) {
    const auto r = detail::philox(seed, detail::Stream::initial_velocity, i, 0);
    double n1, n2;
    detail::two_normals(r.v[0], r.v[1], n1, n2);
    const double m = model.mass(c.species[i]);
    const double sd = std::sqrt(temperature / m);
    c.vx[i] = sd * n1;
    c.vy[i] = sd * n2;
    px += m * c.vx[i];
    py += m * c.vy[i];
    mass += m;
  }
  // Remove the centre-of-mass velocity, then restore the exact kinetic temperature.
  double kinetic = 0;
  for (size_t i = 0; i < n; ++i) {
    c.vx[i] -= px / mass;
    c.vy[i] -= py / mass;
    kinetic += 0.5 * model.mass(c.species[i]) * (c.vx[i] * c.vx[i] + c.vy[i] * c.vy[i]);
  }
  if (kinetic > 0) {
    const double f = std::sqrt(temperature * static_cast<double>(n) / kinetic);
    for (size_t i = 0; i < n; ++i) c.vx[i] *= f, c.vy[i] *= f;
  }
}

Configuration make_fluid(const ModelParameters& model, const FluidOptions& o, double temperature,
                         std::uint64_t seed) {
  model.validate();
  check_temperature(temperature);
  check_count(o.N);
  if (!(o.aspect > 0)) throw ParameterError("aspect", o.aspect, "(0, inf)");
  // The densest binary disk fluid reachable by compression is ~0.82-0.84 (jamming).
  // Below 1e-3 the box (N / phi disk areas) outgrows any cell grid in memory (phi = 1e-7 ran out
  // of it) while a disk meets another once per ~1/phi mean free paths: nothing left to sample.
  if (!(o.area_fraction >= kMinFluidStartAreaFraction && o.area_fraction <= kMaxFluidStartAreaFraction))
    throw ParameterError("phi", o.area_fraction,
                         "[0.001, 0.82] for --init fluid (random close packing ~0.84; below 0.001 the box outgrows memory)");
  const size_t NS = granmix::species_counts(o.small_fraction, o.N)[kSmall];
  Configuration c;
  const double area = static_cast<double>(o.N) * mean_disk_area(model, static_cast<double>(NS) / o.N) / o.area_fraction;
  c.Ly = std::sqrt(area / o.aspect);
  c.Lx = area / c.Ly;
  c.species.resize(o.N);
  // Large disks first (harder to place), species shuffled afterwards by id order.
  for (size_t i = 0; i < o.N; ++i) c.species[i] = i < o.N - NS ? kLarge : kSmall;
  const double phi0 = std::min(o.area_fraction, o.insertion_fraction);
  const double scale0 = std::sqrt(phi0 / o.area_fraction);
  // Random sequential insertion with diameters scale0 * sigma, on a cell grid.
  const double w = model.max_contact_distance() * scale0 * 1.0001;
  const int ncx = std::max(1, static_cast<int>(c.Lx / w)), ncy = std::max(1, static_cast<int>(c.Ly / w));
  const double wx = c.Lx / ncx, wy = c.Ly / ncy;
  std::vector<std::vector<std::int32_t>> cells(static_cast<size_t>(ncx) * ncy);
  c.x.resize(o.N);
  c.y.resize(o.N);
  std::uint64_t attempt = 0;
  const std::uint64_t max_attempts = 2000ULL * o.N + 1000000ULL;
  for (size_t i = 0; i < o.N; ++i) {
    bool placed = false;
    while (!placed) {
      if (++attempt > max_attempts)
        throw SimulationError("random insertion failed at phi = " + std::to_string(phi0) + " after " +
                              std::to_string(attempt) + " attempts");
      const auto r = detail::philox(seed, detail::Stream::placement, attempt, 0);
      const double x = c.Lx * (1.0 - detail::uniform01(r.v[0])), y = c.Ly * (1.0 - detail::uniform01(r.v[1]));
      const int cx = std::min(ncx - 1, static_cast<int>(x / wx)), cy = std::min(ncy - 1, static_cast<int>(y / wy));
      bool ok = true;
      for (int dy = -1; dy <= 1 && ok; ++dy)
        for (int dx = -1; dx <= 1 && ok; ++dx) {
          const auto& cell = cells[((cy + dy + ncy) % ncy) * ncx + (cx + dx + ncx) % ncx];
          for (std::int32_t j : cell) {
            double ddx = c.x[j] - x, ddy = c.y[j] - y;
            ddx -= c.Lx * std::nearbyint(ddx / c.Lx);
            ddy -= c.Ly * std::nearbyint(ddy / c.Ly);
            const double sig = model.contact_distance(c.species[i], c.species[j]) * scale0 * 1.000001;
            if (ddx * ddx + ddy * ddy < sig * sig) {
              ok = false;
              break;
            }
          }
        }
      if (ok) {
        c.x[i] = x;
        c.y[i] = y;
        cells[static_cast<size_t>(cy) * ncx + cx].push_back(static_cast<std::int32_t>(i));
        placed = true;
      }
    }
  }
  assign_velocities(model, c, 1.0, seed);
  if (scale0 >= 1.0) {
    assign_velocities(model, c, temperature, seed);
    return c;
  }
  // Lubachevsky-Stillinger growth: elastic, no bath, T kept near 1 by rescaling.
  ModelParameters grow = model;
  grow.alpha = {1.0, 1.0, 1.0};
  grow.gamma = 0.0;
  grow.delta = 0.0;  // the growth is elastic: no Delta injection either
  grow.bath_temperature = 1.0;
  Simulation sim(grow, c, seed, scale0);
  sim.set_collision_rate_limit(1e5);
  sim.set_diameter_scale(scale0, o.growth_rate);
  const double t_end = (1.0 - scale0) / o.growth_rate;
  const double rescale_every = 0.5;
  double mean_mass = 0;
  for (auto s : c.species) mean_mass += model.mass(s);
  for (double t = rescale_every; t < t_end; t += rescale_every) {
    try {
      sim.run_until(t);
    } catch (const SimulationError& e) {
      const double reached = o.area_fraction * sim.diameter_scale() * sim.diameter_scale();
      throw SimulationError("compression to phi = " + std::to_string(o.area_fraction) + " jammed at phi = " +
                            std::to_string(reached) + ": " + e.what());
    }
    const Configuration now = sim.configuration();
    double kinetic = 0;
    for (size_t i = 0; i < now.size(); ++i)
      kinetic += 0.5 * model.mass(now.species[i]) * (now.vx[i] * now.vx[i] + now.vy[i] * now.vy[i]);
    sim.scale_velocities(std::sqrt(static_cast<double>(now.size()) / kinetic));
  }
  sim.run_until(t_end);
  sim.set_diameter_scale(1.0, 0.0);
  sim.check_no_overlaps();
  Configuration out = sim.configuration();
  out.time = 0.0;
  assign_velocities(model, out, temperature, seed ^ 0x9e3779b97f4a7c15ULL);
  return out;
}

double s1_min_lattice_constant(const ModelParameters& model) {
  return granmix::s1_close_packing(model.mixture()).lattice_constant;
}

double s1_close_packing(const ModelParameters& model) { return granmix::s1_close_packing(model.mixture()).area_fraction; }

namespace {
// Places nx x ny S1 cells with lattice constants ax, ay starting at x0.
void place_s1_block(Configuration& c, int nx, int ny, double ax, double ay, double x0) {
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      c.species.push_back(kLarge);
      c.x.push_back(x0 + (i + 0.25) * ax);
      c.y.push_back((j + 0.25) * ay);
      c.species.push_back(kSmall);
      c.x.push_back(x0 + (i + 0.75) * ax);
      c.y.push_back((j + 0.75) * ay);
    }
}

// nx * ny = cells with nx / ny closest to `ratio`.
std::pair<int, int> factor_cells(std::size_t cells, double ratio) {
  std::pair<int, int> best{static_cast<int>(cells), 1};
  double best_err = 1e300;
  for (std::size_t ny = 1; ny <= cells; ++ny) {
    if (cells % ny) continue;
    const std::size_t nx = cells / ny;
    const double err = std::abs(std::log(static_cast<double>(nx) / static_cast<double>(ny) / ratio));
    if (err < best_err) best_err = err, best = {static_cast<int>(nx), static_cast<int>(ny)};
  }
  return best;
}
}  // namespace

Configuration make_s1_crystal(const ModelParameters& model, const LatticeOptions& o, double temperature,
                              std::uint64_t seed) {
  model.validate();
  if (o.N < 2 || o.N % 2) throw ParameterError("N", static_cast<double>(o.N), "(even, >= 2: one S and one L per S1 cell)");
  const double phi_cp = s1_close_packing(model);
  if (!(o.area_fraction > 0 && o.area_fraction < phi_cp))
    throw ParameterError("phi", o.area_fraction,
                           "(0, " + std::to_string(phi_cp) + ") below the S1 close packing for this q and sigma_LS");
  const double a = granmix::s1_lattice_constant(model.mixture(), o.area_fraction);
  const auto [nx, ny] = factor_cells(o.N / 2, o.aspect);
  Configuration c;
  c.Lx = nx * a;
  c.Ly = ny * a;
  place_s1_block(c, nx, ny, a, a, 0.0);
  assign_velocities(model, c, temperature, seed);
  return c;
}

Configuration make_slab(const ModelParameters& model, const SlabOptions& o, double temperature, std::uint64_t seed) {
  model.validate();
  if (o.N < 2 || o.N % 2) throw ParameterError("N", static_cast<double>(o.N), "(even, >= 2)");
  if (!(o.aspect >= 1)) throw ParameterError("aspect", o.aspect, "[1, inf) for a slab");
  const double q = model.diameter(kSmall);
  const double cell_area_covered = std::numbers::pi * (1.0 + q * q) / 4.0;
  double ax = o.a_x, ay = o.a_y;
  if (ax <= 0 || ay <= 0) {
    if (!(o.crystal_fraction > 0 && o.crystal_fraction < s1_close_packing(model)))
      throw ParameterError("phi-crystal", o.crystal_fraction, "(0, S1 close packing)");
    const double a = std::sqrt(cell_area_covered / o.crystal_fraction);
    if (ax <= 0) ax = a;
    if (ay <= 0) ay = a;
  }
  const double amin = s1_min_lattice_constant(model);
  if (ax < amin || ay < amin)
    throw ParameterError(ax < amin ? "a-x" : "a-y", ax < amin ? ax : ay,
                         "[" + format_number(amin) + ", inf): S1 cells would overlap");
  if (!(o.area_fraction > 0 && o.area_fraction < cell_area_covered / (ax * ay)))
    throw ParameterError("phi", o.area_fraction,
                           "(0, " + std::to_string(cell_area_covered / (ax * ay)) + "): below the slab's own density");
  const double area = static_cast<double>(o.N) / 2.0 * cell_area_covered / o.area_fraction;
  const double Ly_target = std::sqrt(area / o.aspect);
  // ny must divide the N/2 cells; choose the divisor closest to Ly / a_y.
  const std::size_t cells = o.N / 2;
  std::size_t ny = 1;
  double best = 1e300;
  for (std::size_t d = 1; d <= cells; ++d)
    if (cells % d == 0 && std::abs(static_cast<double>(d) - Ly_target / ay) < best)
      best = std::abs(static_cast<double>(d) - Ly_target / ay), ny = d;
  const std::size_t nx = cells / ny;
  Configuration c;
  c.Ly = static_cast<double>(ny) * ay;
  c.Lx = area / c.Ly;
  if (static_cast<double>(nx) * ax > c.Lx)
    throw ParameterError("phi", o.area_fraction, "(too dense: the slab does not fit; lower --phi or a_x)");
  place_s1_block(c, static_cast<int>(nx), static_cast<int>(ny), ax, ay, 0.0);
  assign_velocities(model, c, temperature, seed);
  return c;
}

Configuration make_hex_patches(const ModelParameters& model, const FluidOptions& o, double temperature,
                               std::uint64_t seed) {
  model.validate();
  check_count(o.N);
  const size_t NS = granmix::species_counts(o.small_fraction, o.N)[kSmall];
  const size_t NL = o.N - NS;
  const double area = static_cast<double>(o.N) * mean_disk_area(model, static_cast<double>(NS) / o.N) / o.area_fraction;
  Configuration c;
  c.Ly = std::sqrt(area / o.aspect);
  c.Lx = area / c.Ly;
  // Each species gets a share of the box in x proportional to its covered area.
  const double q = model.diameter(kSmall);
  const double covered_L = static_cast<double>(NL), covered_S = static_cast<double>(NS) * q * q;
  const double split = c.Lx * covered_L / (covered_L + covered_S);
  auto place_hex = [&](size_t count, int species, double x0, double width, double sigma) {
    if (count == 0) return;
    // rows spaced sqrt(3)/2 d, columns d; d chosen so that `count` sites fit in width x Ly.
    double d = std::sqrt(width * c.Ly / (static_cast<double>(count) * std::sqrt(3.0) / 2.0));
    for (int tries = 0; tries < 200; ++tries, d *= 0.995) {
      const int ncol = static_cast<int>(std::floor(width / d));
      const int nrow = static_cast<int>(std::floor(c.Ly / (d * std::sqrt(3.0) / 2.0)));
      if (static_cast<size_t>(ncol) * nrow >= count && d >= sigma * 1.0001) {
        size_t k = 0;
        for (int r = 0; r < nrow && k < count; ++r)
          for (int col = 0; col < ncol && k < count; ++col, ++k) {
            c.species.push_back(static_cast<std::uint8_t>(species));
            c.x.push_back(x0 + (col + 0.5 * (r % 2) + 0.25) * d);
            c.y.push_back((r + 0.5) * d * std::sqrt(3.0) / 2.0);
          }
        return;
      }
    }
    throw ParameterError("phi", o.area_fraction, "(too dense for segregated hexagonal patches)");
  };
  place_hex(NL, kLarge, 0.0, split - 0.5 * model.contact_distance(kSmall, kLarge), 1.0);
  place_hex(NS, kSmall, split, c.Lx - split - 0.5, q);
  assign_velocities(model, c, temperature, seed);
  return c;
}

void write_xyz(const std::string& path, const Configuration& c, const ModelParameters& model) {
  detail::write_file_atomically(path, format_xyz_frame(c, model));
}

void check_disk_sizes(const Configuration& c, const ModelParameters& model, const std::string& source) {
  // Disks of another size than the model's would be simulated (or analysed) at another area
  // fraction, silently: a radius column (granmix writes one) must say the model's sigma_i / 2.
  const auto& r = c.radius;
  if (!r) return;
  const char* names[2] = {"S", "L"};
  for (int s = 0; s < 2; ++s) {
    const double want = 0.5 * model.diameter(s);
    if ((*r)[s] > 0.0 && std::abs((*r)[s] - want) > 1e-6 * want)
      throw InputError(source + ": its " + names[s] + " disks have radius " + format_number((*r)[s]) +
                       ", the model's have " + format_number(want) + " (q = " + format_number(model.size_ratio) +
                       ", lengths in units of sigma_L): give the file's q (sigma_S / sigma_L = " +
                       format_number((*r)[0] > 0 && (*r)[1] > 0 ? (*r)[0] / (*r)[1] : 0.0) +
                       ", --q) or a file of this model");
  }
}

Configuration read_xyz(const std::string& path, const ModelParameters& model) {
  if (!std::filesystem::exists(path)) throw InputError(path + ": no such extended-XYZ file");
  auto frames = read_xyz_frames(path);
  if (frames.empty()) throw InputError(path + ": no frame in the extended-XYZ file");
  if (frames.back().size() < 2) throw InputError(path + ": the last frame holds fewer than 2 particles");
  check_disk_sizes(frames.back(), model, path);
  return std::move(frames.back());
}

}  // namespace granmix::sim
