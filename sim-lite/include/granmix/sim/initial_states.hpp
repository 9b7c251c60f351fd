#pragma once
// Initial configurations (docs/sampler.md §5). Velocities are Maxwellian at
// `temperature` with zero total momentum, drawn from the counter-based RNG.
#include <cstdint>
#include <string>

#include "granmix/sim/model.hpp"

namespace granmix::sim {

struct FluidOptions {
  std::size_t N = 4000;
  double small_fraction = 0.5;
  double area_fraction = 0.5;
  double aspect = 1.0;               // Lx / Ly
  double insertion_fraction = 0.3;   // random sequential insertion up to this phi, then LS growth
  double growth_rate = 0.02;         // d(scale)/dt during Lubachevsky-Stillinger growth
};
// The densest fluid start make_fluid places: binary disk fluids compressed by growth jam at
// ~0.82-0.84 (random close packing). One number for make_fluid and the scan plans.
inline constexpr double kMaxFluidStartAreaFraction = 0.82;
inline constexpr double kMinFluidStartAreaFraction = 1e-3;

// Random fluid: random sequential insertion at low density, then event-driven
// compression by growing diameters (Lubachevsky-Stillinger) to the target phi,
// elastic and without bath, velocities rescaled to `temperature` along the way.
// Throws SimulationError if the growth jams before the target.
Configuration make_fluid(const ModelParameters& model, const FluidOptions& options, double temperature,
                         std::uint64_t seed);

struct LatticeOptions {
  std::size_t N = 4000;     // 2 nx ny (one L and one S per cell)
  double area_fraction = 0.86;
  double aspect = 1.0;      // Lx / Ly of the box (the crystal's cell counts approximate it)
};
// Perfect S1 crystal: square lattice of L with one S at each cell centre,
// area fraction pi (1 + q^2) / (4 a_x a_y) (here a_x = a_y = a).
Configuration make_s1_crystal(const ModelParameters& model, const LatticeOptions& options, double temperature,
                              std::uint64_t seed);
// Smallest S1 lattice constant: max(sigma_L, sqrt(2) sigma_LS); close packing phi_cp.
double s1_min_lattice_constant(const ModelParameters& model);
double s1_close_packing(const ModelParameters& model);

struct SlabOptions {
  std::size_t N = 4000;
  double area_fraction = 0.84;  // global phi (sets the free space)
  double aspect = 3.0;          // Lx / Ly
  double a_x = 0.0, a_y = 0.0;  // lattice constants; 0 = from phi_crystal
  double crystal_fraction = 0.86;  // area fraction of the slab when a_x, a_y are not given
};
// Direct-coexistence start: an S1 block filling the box in y, free space beside it in x.
Configuration make_slab(const ModelParameters& model, const SlabOptions& options, double temperature,
                        std::uint64_t seed);

// Segregated start (the seed's DEM start): the L disks on a hexagonal lattice in
// one part of the box, the S disks on a hexagonal lattice in the rest.
Configuration make_hex_patches(const ModelParameters& model, const FluidOptions& options, double temperature,
                               std::uint64_t seed);

// Maxwellian velocities at `temperature`, zero total momentum, from stream (seed, initial_velocity).
void assign_velocities(const ModelParameters& model, Configuration& c, double temperature, std::uint64_t seed);

// Extended XYZ (trajectory.hpp: readable by OVITO and ASE). write_xyz writes one frame
// atomically; read_xyz reads the last frame of a file (a trajectory continues where it ended).
void write_xyz(const std::string& path, const Configuration& c, const ModelParameters& model);
// Throws InputError (naming `source`) when c carries disk radii (a trajectory's radius column) other
// than the model's sigma_i / 2: another q would be simulated or analysed at another phi, silently.
void check_disk_sizes(const Configuration& c, const ModelParameters& model, const std::string& source);
Configuration read_xyz(const std::string& path, const ModelParameters& model);

}  // namespace granmix::sim
