#pragma once
// What the sampler benchmarks run (granmix_bench_sampler, granmix_bench_sampler_fixed):
// the elastic model and the seed's bath, and their starting states.
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "engine/testing.hpp"
#include "granmix/sim/initial_states.hpp"
#include "granmix/sim/model.hpp"

namespace granmix::bench {

// GRANMIX_PAIR_SCAN=branching | compacting | vector | automatic forces `sim`'s pair scan
// (engine/testing.hpp); unset or empty leaves it. Any other value ends the benchmark.
inline void apply_pair_scan_from_environment(sim::Simulation& sim) {
  const char* scan = std::getenv("GRANMIX_PAIR_SCAN");
  if (!scan || !*scan) return;
  using sim::testing::PairScan;
  const std::string name = scan;
  PairScan chosen;
  if (name == "branching") chosen = PairScan::branching;
  else if (name == "compacting") chosen = PairScan::compacting;
  else if (name == "vector") chosen = PairScan::vector;
  else if (name == "automatic") chosen = PairScan::automatic;
  else {
    std::fprintf(stderr, "GRANMIX_PAIR_SCAN = '%s': one of branching, compacting, vector, automatic\n", scan);
    std::exit(2);
  }
  sim::testing::EngineAccess::set_pair_scan(sim, chosen);
}

// Elastic disks without bath (alpha = 1, gamma = 0), T_b = 34.175 for the start's velocities.
inline sim::ModelParameters elastic_model() {
  sim::ModelParameters m;
  m.alpha = {1, 1, 1};
  m.gamma = 0;
  m.bath_temperature = 34.175;
  return m;
}

// The seed's bath: alpha = 0.94, gamma = 1, dt = 0.01 (the defaults), T_b = 34.175.
inline sim::ModelParameters seed_bath_model() {
  sim::ModelParameters m;
  m.bath_temperature = 34.175;
  return m;
}

// An S1 crystal above phi = 0.84, a compressed random fluid below (seed 1).
inline sim::Configuration make_start(const sim::ModelParameters& m, std::size_t N, double phi) {
  if (phi > 0.84) {
    sim::LatticeOptions l;
    l.N = N;
    l.area_fraction = phi;
    return sim::make_s1_crystal(m, l, m.bath_temperature, 1);
  }
  sim::FluidOptions f;
  f.N = N;
  f.area_fraction = phi;
  return sim::make_fluid(m, f, m.bath_temperature, 1);
}

// make_start, or with GRANMIX_BENCH_START_CACHE=dir the start saved there by an earlier run
// (extended XYZ): a fluid start at N = 10^6 takes ~8 minutes to prepare, a comparison of two
// binaries at that size then costs one preparation. Both models here share sizes, masses and T_b,
// all a start depends on (make_fluid grows the disks elastically, without the bath).
inline sim::Configuration prepare(const sim::ModelParameters& m, std::size_t N, double phi) {
  const char* dir = std::getenv("GRANMIX_BENCH_START_CACHE");
  if (dir == nullptr || *dir == '\0') return make_start(m, N, phi);
  char name[160];
  std::snprintf(name, sizeof name, "start-N%zu-phi%.4f-q%.4f-Tb%.4f.xyz", N, phi, m.size_ratio, m.bath_temperature);
  const std::string path = (std::filesystem::path(dir) / name).string();
  if (std::filesystem::exists(path)) return sim::read_xyz(path, m);
  sim::Configuration c = make_start(m, N, phi);
  std::filesystem::create_directories(dir);
  sim::write_xyz(path, c, m);
  return c;
}

}  // namespace granmix::bench
