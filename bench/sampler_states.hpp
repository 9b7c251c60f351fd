#pragma once
// What the sampler benchmarks run (granmix_bench_sampler, granmix_bench_sampler_fixed):
// the elastic model and the seed's bath, and their starting states.
#include "granmix/sim/initial_states.hpp"
#include "granmix/sim/model.hpp"

namespace granmix::bench {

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
inline sim::Configuration prepare(const sim::ModelParameters& m, std::size_t N, double phi) {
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

}  // namespace granmix::bench
