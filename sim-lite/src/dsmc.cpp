// DSMC of the homogeneous Boltzmann/Enskog equation: docs/dsmc.md.
#include "granmix/sim/dsmc.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <numbers>
#include <vector>

#include "binary_io.hpp"
#include "granmix/core/errors.hpp"
#include "granmix/core/files.hpp"
#include "granmix/core/statistics.hpp"
#include "random.hpp"

namespace granmix::sim {

std::string to_string(DsmcDriving d) {
  switch (d) {
    case DsmcDriving::langevin: return "langevin";
    case DsmcDriving::white_noise: return "white-noise";
    case DsmcDriving::cooling: return "cooling";
  }
  return "?";
}

DsmcDriving parse_dsmc_driving(const std::string& name) {
  if (name == "langevin") return DsmcDriving::langevin;
  if (name == "white-noise") return DsmcDriving::white_noise;
  if (name == "cooling") return DsmcDriving::cooling;
  throw ParameterError("driving", name, "{langevin, white-noise, cooling}");
}

void DsmcOptions::validate() const {
  mixture.validate();
  restitution.validate();
  require_parameter(std::isfinite(delta) && delta >= 0.0 && delta <= 1e6, "delta", delta, "[0, 1e6]");
  if (driving == DsmcDriving::cooling) {
    require_parameter(delta == 0.0, "delta", delta, "0 with --cooling (the Delta model drives the system)");
  } else if (delta > 0.0 && driving == DsmcDriving::langevin) {
    require_parameter(std::isfinite(gamma) && gamma >= 0.0 && gamma <= 1e6, "gamma", gamma, "[0, 1e6]");
    if (gamma == 0.0 && restitution.elastic())
      throw ParameterError("delta", delta,
                           "(0 with alpha = 1 and gamma = 0: every collision injects energy and nothing removes it, the "
                           "temperatures grow without bound)");
  } else {
    require_parameter(std::isfinite(gamma) && gamma > 0.0 && gamma <= 1e6, "gamma", gamma,
                      "(0, 1e6] (use --cooling for no bath)");
  }
  if (driving == DsmcDriving::white_noise && restitution.elastic() && delta == 0.0)
    throw ParameterError("driving", "white-noise",
                         "(not with alpha = 1: white noise without dissipation heats the gas without bound, no steady state)");
  // Below 1e-100 the fourth velocity moments (a2) underflow.
  require_parameter(std::isfinite(bath_temperature) && bath_temperature >= 1e-100 && bath_temperature <= 1e12, "Tb",
                    bath_temperature, "[1e-100, 1e12]");
  require_parameter(std::isfinite(area_fraction) && area_fraction > 0.0 && area_fraction < 1.0, "phi", area_fraction,
                    "(0, 1)");
  const char* names[3] = {"chi_SS", "chi_LS", "chi_LL"};
  for (int p = 0; p < 3; ++p)
    require_parameter(std::isfinite(chi[p]) && chi[p] >= 0.0 && chi[p] <= 1e6, names[p], chi[p], "[0, 1e6]");
  require_parameter(particles >= 2 && particles <= 100000000ULL, "N", static_cast<double>(particles), "[2, 1e8]");
  granmix::species_counts(mixture.small_fraction, particles);  // both species present
  require_parameter(std::isfinite(time_step_factor) && time_step_factor > 0.0 && time_step_factor <= 0.5, "dt-factor",
                    time_step_factor, "(0, 0.5]");
  require_parameter(std::isfinite(equilibrate) && equilibrate >= 0.0 && equilibrate <= 1e9, "equilibrate", equilibrate,
                    "[0, 1e9]");
  require_parameter(std::isfinite(time) && time > 0.0 && time <= 1e9, "time", time, "(0, 1e9]");
  require_parameter(blocks >= 2 && blocks <= 100000, "blocks", blocks, "[2, 100000]");
  require_parameter(sample_every >= 1 && sample_every <= 1000000, "sample-every", sample_every, "[1, 1e6]");
}

bool DsmcOptions::IsValid(std::string* error) const { return granmix::is_valid(*this, error); }

namespace {

constexpr const char* kCheckpointMagic = "granmix-dsmc-checkpoint-3";  // 3: the snapshot series
constexpr int kPairs = 3;  // unordered types SS, SL, LL

// 64-bit words of one counter (seed, stream, a, b), several Philox blocks in a row.
class CounterWords {
 public:
  CounterWords(std::uint64_t seed, detail::Stream stream, std::uint64_t a, std::uint64_t b)
      : seed_(seed), stream_(stream), a_(a), b_(b) {}
  std::uint64_t next() {
    if (used_ == 4) {
      quad_ = detail::philox(seed_, stream_, a_, b_, block_++);
      used_ = 0;
    }
    return quad_.v[used_++];
  }
  double uniform() { return detail::uniform01(next()); }  // (0, 1]
  // Uniform integer in [0, n): the high word of the 64x64-bit product (Lemire), bias < n / 2^64.
  std::uint64_t below(std::uint64_t n) {
    const std::uint64_t x = next();
    const std::uint64_t x_hi = x >> 32, x_lo = x & 0xffffffffULL, n_hi = n >> 32, n_lo = n & 0xffffffffULL;
    const std::uint64_t lo_lo = x_lo * n_lo, hi_lo = x_hi * n_lo, lo_hi = x_lo * n_hi, hi_hi = x_hi * n_hi;
    const std::uint64_t cross = (lo_lo >> 32) + (hi_lo & 0xffffffffULL) + lo_hi;
    return hi_hi + (hi_lo >> 32) + (cross >> 32);
  }

 private:
  std::uint64_t seed_;
  detail::Stream stream_;
  std::uint64_t a_, b_, block_ = 0;
  detail::RandomQuad quad_{};
  int used_ = 4;
};

struct BlockSums {
  double snapshots = 0;
  double v2[2] = {0, 0}, v4[2] = {0, 0};  // sums over snapshots of the species means
  double collisions[kPairs] = {0, 0, 0};  // by unordered type
  double loss[4] = {0, 0, 0, 0};          // energy lost by species i in i-j collisions, ordered SS, SL, LS, LL
};

inline int ordered(int i, int j) { return 2 * i + j; }

}  // namespace

struct Dsmc::State {
  DsmcOptions options;
  std::uint64_t N[2] = {0, 0};
  double mass[2] = {0, 0};
  double area = 0;  // V = N / n
  double dt = 0;
  std::uint64_t equilibrate_steps = 0, production_steps = 0, steps_per_block = 0;
  std::uint64_t sample_every = 1;  // steps between snapshots: options.sample_every unless --time needs more
  double time_unit = 1.0;          // of --time: 1, or the mean free time when cooling
  std::vector<double> vx[2], vy[2];
  // Engine state carried between steps (part of a checkpoint).
  std::uint64_t step = 0;
  double carry = 0;          // fractional candidate left from the previous step (NTC)
  double kinetic_target = 0;  // cooling: the total kinetic energy restored every step
  BlockSums current;
  std::vector<BlockSums> done;
  // Per production snapshot, m_i <v^2>_i / 2 of each species: their correlation times say whether
  // the blocks are long enough for honest errors (DsmcResult::effective_samples).
  std::vector<double> series[2];
  std::uint64_t collisions = 0;
  // Output control (not physics).
  std::string checkpoint_path;
  std::uint64_t checkpoint_every = 0;
  int stop_after = -1, checkpoints_written = 0;

  void setup() {
    const Mixture& m = options.mixture;
    const std::uint64_t total = options.particles;
    N[0] = granmix::species_counts(m.small_fraction, total)[kSmall];
    N[1] = total - N[0];
    for (int s = 0; s < 2; ++s) mass[s] = m.mass(s);
    const double n = m.number_density(options.area_fraction);
    area = static_cast<double>(total) / n;
    // Mean free time at T_b (docs/dsmc.md Eq. D2): omega_i = sum_j 2 n_j sigma_ij chi_ij sqrt(pi/2) s_ij.
    // With the Delta model, at the larger of T_b and the one-component Maxwellian Delta-model
    // temperature m_L Delta^2 y^2, (1 - a^2) y^2 = sqrt(pi) a y + 1 at the largest alpha a < 1 (Eq. D2).
    double T_ref = options.bath_temperature;
    if (options.delta > 0.0) {
      const double a = std::min(0.999, std::max({options.restitution.SS, options.restitution.LS, options.restitution.LL}));
      const double c = std::sqrt(std::numbers::pi) * a;
      const double y = (c + std::sqrt(c * c + 4.0 * (1.0 - a * a))) / (2.0 * (1.0 - a * a));
      T_ref = std::max(T_ref, std::max(mass[0], mass[1]) * options.delta * options.delta * y * y);
    }
    double omega_max = 0.0;
    for (int i = 0; i < 2; ++i) {
      double omega = 0.0;
      for (int j = 0; j < 2; ++j) {
        const double nj = static_cast<double>(N[j]) / area;
        const double s2 = T_ref / mass[i] + T_ref / mass[j];
        omega += 2.0 * nj * m.contact_distance(i, j) * options.chi[i + j] * std::sqrt(0.5 * std::numbers::pi * s2);
      }
      if (N[i] > 0) omega_max = std::max(omega_max, omega);
    }
    if (!(omega_max > 0.0))
      throw ParameterError("chi", "all zero", "(some chi_ij > 0 between present species: nothing collides)");
    const double mean_free_time = 1.0 / omega_max;
    dt = options.time_step_factor * (options.driving == DsmcDriving::cooling || options.gamma == 0.0
                                         ? mean_free_time
                                         : std::min(mean_free_time, 1.0 / options.gamma));
    // Cooling: times are in mean free times at the (constant) kinetic energy.
    const double unit = options.driving == DsmcDriving::cooling ? mean_free_time : 1.0;
    time_unit = unit;
    equilibrate_steps = static_cast<std::uint64_t>(std::ceil(options.equilibrate * unit / dt));
    // Each block needs at least one snapshot. When --time at --sample-every holds fewer snapshots
    // than --blocks, the snapshots come more often (the dynamics do not depend on them) so that the
    // run keeps its --time; it used to be lengthened silently instead (--blocks 100000 ran 1e4
    // time units for --time 1). Fewer steps than blocks is refused.
    const double steps = options.time * unit / dt;
    if (steps < options.blocks)
      throw ParameterError("blocks", std::to_string(options.blocks),
                           "[2, " + format_number(std::floor(steps)) + "]: each block needs a snapshot, and --time " +
                               format_number(options.time) + " holds " + format_number(std::floor(steps)) +
                               " steps of dt = " + format_number(dt) + " (lengthen --time or lower --blocks)");
    if (steps / options.sample_every < options.blocks) {
      // One snapshot per block, blocks of round(steps / blocks) steps: --time within half a step per block.
      sample_every = std::max<std::uint64_t>(1, static_cast<std::uint64_t>(std::llround(steps / options.blocks)));
      steps_per_block = sample_every;
      const double production = static_cast<double>(steps_per_block) * options.blocks;
      if (std::abs(production - steps) > 0.25 * steps)  // whole steps per block cannot come within 25 % of --time
        throw ParameterError("blocks", std::to_string(options.blocks),
                             "[2, " + format_number(std::floor(steps / 2.0)) + "]: --time " + format_number(options.time) +
                                 " holds " + format_number(std::floor(steps)) + " steps of dt = " + format_number(dt) +
                                 ", too few for equal blocks of whole steps (lengthen --time or lower --blocks)");
    } else {
      sample_every = static_cast<std::uint64_t>(options.sample_every);
      const std::uint64_t per_block_snapshots = std::max<std::uint64_t>(
          1, static_cast<std::uint64_t>(std::ceil(steps / options.blocks / static_cast<double>(sample_every))));
      steps_per_block = per_block_snapshots * sample_every;
    }
    production_steps = steps_per_block * static_cast<std::uint64_t>(options.blocks);
    if (equilibrate_steps + production_steps > 4000000000ULL)
      throw ParameterError("time", options.time, "(at most 4e9 steps of dt = " + format_number(dt) + ")");
  }

  void initialise() {
    detail::CounterNormals normal(options.seed, detail::Stream::dsmc_initial, 0, 0);
    for (int s = 0; s < 2; ++s) {
      const double sd = std::sqrt(options.bath_temperature / mass[s]);
      vx[s].resize(N[s]);
      vy[s].resize(N[s]);
      for (std::uint64_t k = 0; k < N[s]; ++k) {
        vx[s][k] = sd * normal.next();
        vy[s][k] = sd * normal.next();
      }
    }
    if (options.driving != DsmcDriving::langevin) remove_centre_of_mass();
    kinetic_target = kinetic_energy();
  }

  double kinetic_energy() const {
    double e = 0.0;
    for (int s = 0; s < 2; ++s) {
      double sum = 0.0;
      for (std::uint64_t k = 0; k < N[s]; ++k) sum += vx[s][k] * vx[s][k] + vy[s][k] * vy[s][k];
      e += 0.5 * mass[s] * sum;
    }
    return e;
  }

  void remove_centre_of_mass() {
    double px = 0, py = 0, M = 0;
    for (int s = 0; s < 2; ++s)
      for (std::uint64_t k = 0; k < N[s]; ++k) px += mass[s] * vx[s][k], py += mass[s] * vy[s][k];
    for (int s = 0; s < 2; ++s) M += mass[s] * static_cast<double>(N[s]);
    const double ux = px / M, uy = py / M;
    for (int s = 0; s < 2; ++s)
      for (std::uint64_t k = 0; k < N[s]; ++k) vx[s][k] -= ux, vy[s][k] -= uy;
  }

  // Half a step of the bath, exact for the OU process and for white noise (docs/dsmc.md Eq. D4).
  void bath(double h, std::uint64_t half) {
    if (options.driving == DsmcDriving::cooling || options.gamma == 0.0) return;
    detail::CounterNormals normal(options.seed, detail::Stream::dsmc_bath, step, half);
    const double g = options.gamma, Tb = options.bath_temperature;
    for (int s = 0; s < 2; ++s) {
      double decay = 1.0, sd;
      if (options.driving == DsmcDriving::langevin) {
        decay = std::exp(-g * h);
        sd = std::sqrt(Tb / mass[s] * -std::expm1(-2.0 * g * h));
      } else {
        sd = std::sqrt(2.0 * g * Tb * h / mass[s]);
      }
      for (std::uint64_t k = 0; k < N[s]; ++k) {
        vx[s][k] = decay * vx[s][k] + sd * normal.next();
        vy[s][k] = decay * vy[s][k] + sd * normal.next();
      }
    }
  }

  double max_speed(int s) const {
    double m = 0.0;
    for (std::uint64_t k = 0; k < N[s]; ++k) m = std::max(m, vx[s][k] * vx[s][k] + vy[s][k] * vy[s][k]);
    return std::sqrt(m);
  }

  // No-time-counter collisions over dt (Bird): candidates at the majorant rate
  // K_t G_t, G_t = vmax_i + vmax_j >= |g| for every pair (so no pair is under-sampled),
  // accepted with probability |g| / G_t; the impact parameter uniform (docs/dsmc.md Eq. D3).
  void collide(bool production) {
    const Mixture& m = options.mixture;
    static constexpr int type_i[kPairs] = {0, 0, 1}, type_j[kPairs] = {0, 1, 1};
    double K[kPairs], G[kPairs], vmax[2] = {max_speed(0), max_speed(1)};
    for (int t = 0; t < kPairs; ++t) {
      const int i = type_i[t], j = type_j[t];
      const double Ni = static_cast<double>(N[i]), Nj = static_cast<double>(N[j]);
      const double pairs = i == j ? 0.5 * Ni * (Ni - 1.0) : Ni * Nj;
      K[t] = pairs * 2.0 * m.contact_distance(i, j) * options.chi[t] / area;
      G[t] = vmax[i] + vmax[j];
    }
    auto total_rate = [&] { return K[0] * G[0] + K[1] * G[1] + K[2] * G[2]; };
    double R = total_rate();
    double remaining = R * dt + carry;
    CounterWords rng(options.seed, detail::Stream::dsmc_collision, step, 0);
    while (remaining >= 1.0) {
      remaining -= 1.0;
      const double pick = rng.uniform() * R;
      const int t = pick < K[0] * G[0] ? 0 : pick < K[0] * G[0] + K[1] * G[1] ? 1 : 2;
      const int i = type_i[t], j = type_j[t];
      const std::uint64_t a = rng.below(N[i]);
      std::uint64_t b;
      if (i == j) {
        b = rng.below(N[j] - 1);
        if (b >= a) ++b;
      } else {
        b = rng.below(N[j]);
      }
      const double accept = rng.uniform(), impact = 2.0 * rng.uniform() - 1.0;
      const double gx = vx[i][a] - vx[j][b], gy = vy[i][a] - vy[j][b];
      const double g = std::sqrt(gx * gx + gy * gy);
      if (!(accept * G[t] < g)) continue;
      // n at angle asin(b) from -g: g.n = -g cos(beta) < 0, flux-weighted (Eq. D3).
      const double ex = gx / g, ey = gy / g, cb = std::sqrt(std::max(0.0, 1.0 - impact * impact));
      const double nx = -cb * ex - impact * ey, ny = -cb * ey + impact * ex;
      const double gn = gx * nx + gy * ny;
      const double alpha = options.restitution(i, j);
      const double mi = mass[i], mj = mass[j];
      // Eq. (3), with the Delta model's 2 Delta added to the separating normal velocity.
      const double kick = (1.0 + alpha) * gn - 2.0 * options.delta;
      const double Ai = mj / (mi + mj) * kick, Aj = mi / (mi + mj) * kick;
      const double ai2 = vx[i][a] * vx[i][a] + vy[i][a] * vy[i][a], bj2 = vx[j][b] * vx[j][b] + vy[j][b] * vy[j][b];
      vx[i][a] -= Ai * nx, vy[i][a] -= Ai * ny;  // Eq. (3)
      vx[j][b] += Aj * nx, vy[j][b] += Aj * ny;
      const double ai2p = vx[i][a] * vx[i][a] + vy[i][a] * vy[i][a], bj2p = vx[j][b] * vx[j][b] + vy[j][b] * vy[j][b];
      ++collisions;
      if (production) {
        current.collisions[t] += 1.0;
        current.loss[ordered(i, j)] -= 0.5 * mi * (ai2p - ai2);
        current.loss[ordered(j, i)] -= 0.5 * mj * (bj2p - bj2);
      }
      // A faster particle raises the majorant: the rest of the step's candidates scale with it.
      const double sa = std::sqrt(ai2p), sb = std::sqrt(bj2p);
      if (sa > vmax[i] || sb > vmax[j]) {
        vmax[i] = std::max(vmax[i], sa);
        vmax[j] = std::max(vmax[j], sb);
        for (int u = 0; u < kPairs; ++u) G[u] = vmax[type_i[u]] + vmax[type_j[u]];
        const double R_new = total_rate();
        remaining *= R_new / R;
        R = R_new;
      }
    }
    carry = remaining;
  }

  void snapshot() {
    current.snapshots += 1.0;
    for (int s = 0; s < 2; ++s) {
      if (N[s] == 0) continue;
      double s2 = 0.0, s4 = 0.0;
      for (std::uint64_t k = 0; k < N[s]; ++k) {
        const double v2 = vx[s][k] * vx[s][k] + vy[s][k] * vy[s][k];
        s2 += v2;
        s4 += v2 * v2;
      }
      current.v2[s] += s2 / static_cast<double>(N[s]);
      current.v4[s] += s4 / static_cast<double>(N[s]);
      series[s].push_back(0.5 * mass[s] * s2 / static_cast<double>(N[s]));
    }
  }

  void advance() {
    const bool production = step >= equilibrate_steps;
    bath(0.5 * dt, 0);
    collide(production);
    bath(0.5 * dt, 1);
    // The centre-of-mass velocity is conserved by collisions: under white noise it would random-walk,
    // and under the cooling's rescaling the round-off part would grow exponentially until every
    // particle moves with it (a2 -> -1/2). Removed every step in both (docs/dsmc.md Eq. D5).
    if (options.driving != DsmcDriving::langevin) remove_centre_of_mass();
    if (options.driving == DsmcDriving::cooling) {
      // Rescaled time: restore the kinetic energy (the cooling state's shape and T_S/T_L are
      // unchanged by a common velocity scale), docs/dsmc.md Eq. D5.
      const double e = kinetic_energy();
      if (!(e > 0.0)) throw SimulationError("dsmc: the kinetic energy vanished (inelastic collapse)");
      const double f = std::sqrt(kinetic_target / e);
      for (int s = 0; s < 2; ++s)
        for (std::uint64_t k = 0; k < N[s]; ++k) vx[s][k] *= f, vy[s][k] *= f;
    }
    ++step;
    if (production) {
      const std::uint64_t k = step - equilibrate_steps;
      if (k % sample_every == 0) snapshot();
      if (k % steps_per_block == 0) {
        done.push_back(current);
        current = BlockSums{};
      }
    }
  }

  std::string serialize() const {
    detail::BinaryWriter w;
    w.put_string(kCheckpointMagic);
    const Mixture& m = options.mixture;
    w.put(m.size_ratio), w.put(m.small_fraction);
    w.put<std::uint8_t>(m.mass_ratio.has_value()), w.put(m.mass_ratio.value_or(0.0));
    w.put<std::int32_t>(static_cast<std::int32_t>(m.contact_rule)), w.put(m.explicit_sigma_LS);
    w.put(options.restitution.SS), w.put(options.restitution.LS), w.put(options.restitution.LL);
    w.put<std::int32_t>(static_cast<std::int32_t>(options.driving));
    w.put(options.gamma), w.put(options.bath_temperature), w.put(options.area_fraction);
    w.put(options.chi);
    w.put(options.delta);
    w.put(options.particles), w.put(options.time_step_factor), w.put(options.equilibrate), w.put(options.time);
    w.put(options.blocks), w.put(options.sample_every), w.put(options.seed);
    w.put(step), w.put(carry), w.put(kinetic_target), w.put(collisions);
    w.put(current);
    w.put_vector(done);
    w.put_vector(series[0]), w.put_vector(series[1]);
    for (int s = 0; s < 2; ++s) w.put_vector(vx[s]), w.put_vector(vy[s]);
    w.put(detail::fnv1a(w.buffer()));
    return std::move(w.buffer());
  }

  void write_checkpoint() {
    granmix::write_file_atomically(checkpoint_path, serialize());
    ++checkpoints_written;
    if (stop_after >= 0 && checkpoints_written >= stop_after) throw DsmcInterrupted("dsmc: stopped after a checkpoint");
  }
};

Dsmc::Dsmc(const DsmcOptions& options) : state_(std::make_unique<State>()) {
  options.validate();
  state_->options = options;
  state_->setup();
  state_->initialise();
}

Dsmc::Dsmc(std::unique_ptr<State> state) : state_(std::move(state)) {}
Dsmc::~Dsmc() = default;
Dsmc::Dsmc(Dsmc&&) noexcept = default;

Dsmc Dsmc::resume(const std::string& path) {
  const std::string data = granmix::read_file(path, "dsmc checkpoint");
  const std::string_view body = detail::checked_checkpoint_body(data, path);
  detail::BinaryReader r(body);
  if (r.get_string() != kCheckpointMagic) throw InputError(path + ": not a granmix dsmc checkpoint");
  auto st = std::make_unique<State>();
  DsmcOptions& o = st->options;
  o.mixture.size_ratio = r.get<double>(), o.mixture.small_fraction = r.get<double>();
  const bool has_mass = r.get<std::uint8_t>() != 0;
  const double mass_ratio = r.get<double>();
  if (has_mass) o.mixture.mass_ratio = mass_ratio;
  const auto rule = r.get<std::int32_t>();
  if (rule < 0 || rule > 2) throw InputError(path + ": checkpoint: bad contact rule");
  o.mixture.contact_rule = static_cast<ContactRule>(rule);
  o.mixture.explicit_sigma_LS = r.get<double>();
  o.restitution.SS = r.get<double>(), o.restitution.LS = r.get<double>(), o.restitution.LL = r.get<double>();
  const auto driving = r.get<std::int32_t>();
  if (driving < 0 || driving > 2) throw InputError(path + ": checkpoint: bad driving");
  o.driving = static_cast<DsmcDriving>(driving);
  o.gamma = r.get<double>(), o.bath_temperature = r.get<double>(), o.area_fraction = r.get<double>();
  o.chi = r.get<std::array<double, 3>>();
  o.delta = r.get<double>();
  o.particles = r.get<std::uint64_t>(), o.time_step_factor = r.get<double>();
  o.equilibrate = r.get<double>(), o.time = r.get<double>();
  o.blocks = r.get<int>(), o.sample_every = r.get<int>(), o.seed = r.get<std::uint64_t>();
  try {
    o.validate();
  } catch (const ParameterError& e) {
    throw InputError(path + ": checkpoint holds invalid options: " + e.what());
  }
  st->setup();
  st->step = r.get<std::uint64_t>(), st->carry = r.get<double>();
  st->kinetic_target = r.get<double>(), st->collisions = r.get<std::uint64_t>();
  st->current = r.get<BlockSums>();
  st->done = r.get_vector<BlockSums>();
  st->series[0] = r.get_vector<double>();
  st->series[1] = r.get_vector<double>();
  for (int s = 0; s < 2; ++s) {
    st->vx[s] = r.get_vector<double>();
    st->vy[s] = r.get_vector<double>();
    if (st->vx[s].size() != st->N[s] || st->vy[s].size() != st->N[s])
      throw InputError(path + ": checkpoint: velocity arrays do not match N");
    for (std::uint64_t k = 0; k < st->N[s]; ++k)
      if (!std::isfinite(st->vx[s][k]) || !std::isfinite(st->vy[s][k]))
        throw InputError(path + ": checkpoint: non-finite velocity");
  }
  if (r.position() != body.size()) throw InputError(path + ": checkpoint: trailing data");
  if (st->step > st->equilibrate_steps + st->production_steps || !(st->carry >= 0.0 && st->carry < 1.0) ||
      st->done.size() > static_cast<std::size_t>(o.blocks))
    throw InputError(path + ": checkpoint: counters out of range");
  return Dsmc(std::move(st));
}

void Dsmc::set_checkpoint(const std::string& path, std::uint64_t every_steps) {
  state_->checkpoint_path = path;
  state_->checkpoint_every = path.empty() ? 0 : every_steps;
}
void Dsmc::stop_after_checkpoints(int count) { state_->stop_after = count; }
const DsmcOptions& Dsmc::options() const { return state_->options; }
double Dsmc::time_step() const { return state_->dt; }
std::uint64_t Dsmc::total_steps() const { return state_->equilibrate_steps + state_->production_steps; }

DsmcResult Dsmc::run(const DsmcProgress& progress) {
  State& s = *state_;
  const std::uint64_t total = s.equilibrate_steps + s.production_steps;
  const auto start = std::chrono::steady_clock::now();
  const std::uint64_t collisions_at_start = s.collisions;
  std::uint64_t report = std::max<std::uint64_t>(1, total / 100);
  while (s.step < total) {
    s.advance();
    if (s.checkpoint_every > 0 && s.step % s.checkpoint_every == 0 && s.step < total) s.write_checkpoint();
    if (progress && s.step % report == 0) progress(static_cast<double>(s.step) / static_cast<double>(total));
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  DsmcResult out;
  out.N_S = s.N[0], out.N_L = s.N[1];
  out.time_step = s.dt;
  out.steps = s.step;
  out.production_time = static_cast<double>(s.production_steps) * s.dt / s.time_unit;
  out.collisions = s.collisions;
  out.collisions_per_second = wall > 0 ? static_cast<double>(s.collisions - collisions_at_start) / wall : 0.0;
  const double block_time = static_cast<double>(s.steps_per_block) * s.dt;
  std::vector<double> T[2], a2[2], Tm, ratio, freq[4], loss[4];
  const double xs = static_cast<double>(s.N[0]) / static_cast<double>(s.N[0] + s.N[1]);
  for (const BlockSums& b : s.done) {
    double Tb[2] = {0, 0};
    for (int i = 0; i < 2; ++i) {
      if (s.N[i] == 0) continue;
      const double v2 = b.v2[i] / b.snapshots, v4 = b.v4[i] / b.snapshots;
      Tb[i] = 0.5 * s.mass[i] * v2;
      T[i].push_back(Tb[i]);
      a2[i].push_back(v4 / (2.0 * v2 * v2) - 1.0);
    }
    Tm.push_back(xs * Tb[0] + (1.0 - xs) * Tb[1]);
    if (s.N[0] > 0 && s.N[1] > 0) ratio.push_back(Tb[0] / Tb[1]);
    for (int i = 0; i < 2; ++i)
      for (int j = 0; j < 2; ++j) {
        if (s.N[i] == 0) continue;
        const int t = i + j;  // SS 0, SL/LS 1, LL 2
        const double c = b.collisions[t];
        // Each i-i collision involves two i particles; an i-j one, one of each.
        const double per_particle = (i == j ? 2.0 : 1.0) * c / (static_cast<double>(s.N[i]) * block_time);
        freq[ordered(i, j)].push_back(per_particle);
        if (c > 0) loss[ordered(i, j)].push_back(b.loss[ordered(i, j)] / ((i == j ? 2.0 : 1.0) * c));
      }
  }
  // Correlation times from the snapshot series (Chodera's statistical inefficiency, core/statistics.hpp).
  out.snapshot_interval = static_cast<double>(s.sample_every) * s.dt / s.time_unit;
  out.block_time = block_time / s.time_unit;
  {
    std::vector<double> mixed;
    if (s.N[0] > 0 && s.N[1] > 0)
      for (std::size_t k = 0; k < s.series[0].size() && k < s.series[1].size(); ++k)
        mixed.push_back(xs * s.series[0][k] + (1.0 - xs) * s.series[1][k]);
    const std::vector<double>* series[3] = {&s.series[0], &s.series[1], s.N[0] > 0 && s.N[1] > 0 ? &mixed : &s.series[s.N[0] > 0 ? 0 : 1]};
    for (int k = 0; k < 3; ++k) {
      if (series[k]->size() < 2) continue;
      const double g = statistical_inefficiency(*series[k]);
      out.correlation_time[k] = 0.5 * (g - 1.0) * out.snapshot_interval;
      out.effective_samples[k] = static_cast<double>(series[k]->size()) / g;
    }
  }
  out.T_S = mean_and_standard_error(T[0]);
  out.T_L = mean_and_standard_error(T[1]);
  out.T = mean_and_standard_error(Tm);
  out.T_ratio = mean_and_standard_error(ratio);
  out.a2_S = mean_and_standard_error(a2[0]);
  out.a2_L = mean_and_standard_error(a2[1]);
  for (int k = 0; k < 4; ++k) {
    out.collision_frequency[k] = mean_and_standard_error(freq[k]);
    out.energy_loss_per_collision[k] = mean_and_standard_error(loss[k]);
  }
  return out;
}

}  // namespace granmix::sim
