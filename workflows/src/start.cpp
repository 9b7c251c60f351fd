#include "granmix/workflows/start.hpp"

#include <cmath>
#include <filesystem>

#include "granmix/core/errors.hpp"
#include "granmix/sim/initial_states.hpp"

namespace granmix::workflows {

void StartSpec::validate() const {
  if (is_file_start(kind) && !std::filesystem::exists(kind))
    throw ParameterError("init", kind, "{fluid, s1, hex-patches, slab} or an existing extended-XYZ file");
  if (N < 2) throw ParameterError("N", static_cast<double>(N), "[2, inf)");
  if (!(small_fraction >= 0.0 && small_fraction <= 1.0)) throw ParameterError("xs", small_fraction, "[0, 1]");
  if (!std::isfinite(aspect) || !(aspect >= 0.01 && aspect <= 100)) throw ParameterError("aspect", aspect, "[0.01, 100]");
  if (!(temperature >= 0.0) || !std::isfinite(temperature))
    throw ParameterError("temperature", temperature, "[0, inf): the initial velocities' temperature");
  if (!(a_x >= 0.0)) throw ParameterError("a-x", a_x, "[0, inf) (0: from the crystal density)");
  if (!(a_y >= 0.0)) throw ParameterError("a-y", a_y, "[0, inf) (0: from the crystal density)");
}

bool is_file_start(const std::string& kind) {
  return kind != "fluid" && kind != "s1" && kind != "hex-patches" && kind != "slab";
}

void check_file_start(const sim::Configuration& initial, const sim::ModelParameters& m, const StartSpec& spec,
                      std::optional<double> phi, const std::string& source) {
  if (!is_file_start(spec.kind)) return;
  if (spec.N_given && initial.size() != spec.N)
    throw ParameterError("N", static_cast<double>(spec.N), "{" + std::to_string(initial.size()) + "}: the disks of " + source);
  const double phi_file = initial.area_fraction(m);
  if (phi && std::abs(phi_file - *phi) > 1e-9)
    throw ParameterError("phi", *phi, "{" + format_number(phi_file) + "}: the area fraction of " + source);
  const double xs_file = static_cast<double>(initial.count(kSmall)) / static_cast<double>(initial.size());
  if (spec.xs_given && std::abs(xs_file - spec.small_fraction) > 1e-9)
    throw ParameterError("xs", spec.small_fraction, "{" + format_number(xs_file) + "}: the small fraction of " + source);
}

sim::Configuration make_start(const sim::ModelParameters& m, const StartSpec& spec, double phi, std::uint64_t seed) {
  spec.validate();
  const std::string& init = spec.kind;
  if (init == "fluid" || init == "hex-patches") {
    sim::FluidOptions o;
    o.N = spec.N;
    o.small_fraction = spec.small_fraction;
    o.area_fraction = phi;
    o.aspect = spec.aspect;
    return init == "fluid" ? sim::make_fluid(m, o, spec.temperature, seed)
                           : sim::make_hex_patches(m, o, spec.temperature, seed);
  }
  if (init == "s1" || init == "slab") {
    if (spec.small_fraction != 0.5)
      throw ParameterError("xs", spec.small_fraction, "{0.5} for --init " + init + " (one S per L)");
    if (init == "s1") {
      sim::LatticeOptions o;
      o.N = spec.N;
      o.area_fraction = phi;
      o.aspect = spec.aspect;
      return sim::make_s1_crystal(m, o, spec.temperature, seed);
    }
    sim::SlabOptions o;
    o.N = spec.N;
    o.area_fraction = phi;
    o.aspect = spec.aspect;
    o.a_x = spec.a_x;
    o.a_y = spec.a_y;
    o.crystal_fraction = spec.crystal_phi;
    return sim::make_slab(m, o, spec.temperature, seed);
  }
  return sim::read_xyz(init, m);  // validate(): an existing file
}

sim::Configuration make_checked_start(const sim::ModelParameters& m, const StartSpec& spec, std::optional<double> phi,
                                      std::uint64_t seed, const std::string& source) {
  if (!phi && !is_file_start(spec.kind))
    throw ParameterError("phi", "None", "(0, 1): only a file start has its own area fraction");
  sim::Configuration c = make_start(m, spec, phi.value_or(0.0), seed);
  check_file_start(c, m, spec, phi, source);
  return c;
}

int trajectory_snapshots_per_frame(const std::string& path, double every_requested, double interval) {
  if (!(every_requested >= 0.0))
    throw ParameterError("trajectory-every", every_requested, "[0, inf) (0: every snapshot)");
  const double every = every_requested > 0 ? every_requested : interval;
  const double k = std::round(every / interval);
  // Bounded before the cast to int (a frame every 1e9 snapshots is as good as none).
  if (!(k >= 1 && k <= 1e9 && std::abs(k * interval - every) <= 1e-9 * every))
    throw ParameterError("trajectory-every", every,
                         "multiples of --sample-interval = " + format_number(interval) +
                             ", at most 1e9 of them (frames are snapshots)");
  const std::string ext = std::filesystem::path(path).extension().string();
  if (ext != ".xyz" && ext != ".extxyz" && ext != ".gsd")
    throw ParameterError("trajectory", path, "a FILE.xyz or FILE.extxyz (extended XYZ) or FILE.gsd (HOOMD's GSD)");
  return static_cast<int>(k);
}

std::string branch_of(const std::string& kind) { return kind == "s1" ? "s1" : "fluid"; }

}  // namespace granmix::workflows
