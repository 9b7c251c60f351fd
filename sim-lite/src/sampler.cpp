#include "granmix/sim/sampler.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <numbers>
#include <sstream>

#include "binary_io.hpp"

namespace granmix::sim {
namespace {

constexpr char kCheckpointMagic[] = "granmix-sampler-checkpoint-v5";

struct BlockData : SnapshotSums {
  CollisionStatistics start, end;
};

void put_block(detail::BinaryWriter& w, const BlockData& b) {
  w.put(b.samples);
  w.put(b.sum_TS), w.put(b.sum_TL), w.put(b.sum_T), w.put(b.sum_q4), w.put(b.sum_q6), w.put(b.sum_F), w.put(b.sum_psi6);
  for (int s = 0; s < 2; ++s) w.put(b.v2[s]), w.put(b.v4[s]), w.put(b.vcount[s]);
  for (const auto& v : b.histogram.counts) w.put_vector(v);
  w.put(b.start);
  w.put(b.end);
}

BlockData get_block(detail::BinaryReader& r) {
  BlockData b;
  b.samples = r.get<double>();
  b.sum_TS = r.get<double>(), b.sum_TL = r.get<double>(), b.sum_T = r.get<double>();
  b.sum_q4 = r.get<double>(), b.sum_q6 = r.get<double>(), b.sum_F = r.get<double>(),
  b.sum_psi6 = r.get<double>();
  for (int s = 0; s < 2; ++s) b.v2[s] = r.get<double>(), b.v4[s] = r.get<double>(), b.vcount[s] = r.get<double>();
  for (auto& v : b.histogram.counts) v = r.get_vector<double>();
  b.histogram.bins = static_cast<int>(b.histogram.counts[0].size());
  b.start = r.get<CollisionStatistics>();
  b.end = r.get<CollisionStatistics>();
  return b;
}

Estimate estimate(const std::vector<double>& values) { return granmix::mean_and_standard_error(values); }

}  // namespace

void SampleOptions::validate() const {
  // Weeks of events at any density long before 1e9 (the sampler's own event bound names the rate).
  require_parameter(equilibrate >= 0 && equilibrate <= 1e9, "equilibrate", equilibrate, "[0, 1e9]");
  require_parameter(time > 0 && time <= 1e9, "time", time, "(0, 1e9]");
  require_parameter(sample_interval >= 1e-6 && sample_interval <= time, "sample-interval", sample_interval,
                    "[1e-6, time] = [1e-6, " + format_number(time) + "]");
  // Each snapshot is a stored row (timeseries.csv): 1e8 of them is gigabytes.
  if (time / sample_interval > 1e8)
    throw ParameterError("sample-interval", sample_interval,
                         "[time / 1e8, time] = [" + format_number(time / 1e8) + ", " + format_number(time) +
                             "]: at most 1e8 snapshots");
  if (blocks < 2) throw ParameterError("blocks", std::to_string(blocks), "[2, inf)");
  require_parameter(checkpoint_every >= 0, "checkpoint-every", checkpoint_every, "[0, inf)");
  if (checkpoint_every > 0 && checkpoint_path.empty())
    throw ParameterError("checkpoint-every", checkpoint_every, "0 without a checkpoint path (--out DIR)");
  require_parameter(order_cutoff > 0 && std::isfinite(order_cutoff), "rc", order_cutoff, "(0, inf)");
  require_parameter(contact_bin > 0 && contact_bin < 0.5, "contact-bin", contact_bin, "(0, 0.5)");
  if (contact_bins < 3) throw ParameterError("contact-bins", std::to_string(contact_bins), "[3, inf)");
  require_parameter(profile_bin > 0 && std::isfinite(profile_bin), "profile-bin", profile_bin, "(0, inf)");
  for (int k = 0; k < 5; ++k)
    require_parameter(target_error[k] >= 0 && target_error[k] < 1, std::string("target-error (") + kTargetNames[k] + ")",
                      target_error[k], "[0, 1): a relative standard error, 0 = not targeted");
  if (targeted())
    require_parameter(max_time >= time && std::isfinite(max_time), "max-time", max_time,
                      "[time, inf) = [" + format_number(time) + ", inf): the production limit of a --target-error run");
}

bool SampleOptions::targeted() const {
  for (double e : target_error)
    if (e > 0) return true;
  return false;
}

bool SampleOptions::IsValid(std::string* error) const { return is_valid(*this, error); }

struct Sampler::State {
  Simulation sim;
  SampleOptions options;
  int frame_every = 0;
  Sampler::FrameCallback frame;
  double start_time = 0;
  // progress
  bool in_production = false;
  int block = 0, sample = 0;
  std::uint64_t checkpoints_done = 0;
  std::vector<BlockData> blocks;  // completed blocks + the current one
  std::vector<TimeSeriesRow> series;
  ProfileAccumulator profiles;
  double production_wall = 0;
  int stop_after = -1;
  const std::atomic<bool>* stop_flag = nullptr;
  // Blocks this run will make: options.blocks, grown one at a time by a targeted run.
  int target_blocks = 0;
  bool target_reached = false;
  // The kinetic-energy integral at the previous snapshot (or the start of production).
  std::array<double, 2> integral_at_snapshot{};
  double snapshot_time = 0;

  State(Simulation s, const SampleOptions& o) : sim(std::move(s)), options(o), target_blocks(o.blocks) {}

  double t_eq() const { return start_time + options.equilibrate; }
  double t_end() const { return t_eq() + target_blocks * block_length(); }
  double block_length() const { return options.time / options.blocks; }
  int samples_per_block() const { return options.samples_per_block(); }
  double sample_time(int b, int k) const {
    return t_eq() + b * block_length() + (k + 1) * (block_length() / samples_per_block());
  }
  double checkpoint_time(std::uint64_t m) const {
    return start_time + static_cast<double>(m) * options.checkpoint_every;
  }

  std::string serialize() const {
    detail::BinaryWriter w;
    w.put_string(kCheckpointMagic);
    w.put(options.equilibrate), w.put(options.time), w.put(options.sample_interval);
    w.put(options.blocks), w.put(options.checkpoint_every);
    w.put_string(options.checkpoint_path);
    w.put(options.order_cutoff), w.put(options.profile_bin);
    w.put(options.contact_bin), w.put(options.contact_bins);
    w.put<std::uint8_t>(options.align_profiles);
    w.put(start_time);
    w.put<std::uint8_t>(in_production);
    w.put(block), w.put(sample), w.put(checkpoints_done);
    w.put<std::uint64_t>(blocks.size());
    for (const auto& b : blocks) put_block(w, b);
    w.put_vector(series);
    w.put(profiles.bin_width), w.put(profiles.bins), w.put(profiles.width), w.put(profiles.snapshots);
    for (auto* v : {&profiles.covered, &profiles.count_S, &profiles.count_L, &profiles.q4_sum, &profiles.kinetic_S,
                    &profiles.kinetic_L})
      w.put_vector(*v);
    w.put(production_wall);
    for (double e : options.target_error) w.put(e);
    w.put(options.max_time), w.put(target_blocks), w.put<std::uint8_t>(target_reached);
    w.put(integral_at_snapshot[0]), w.put(integral_at_snapshot[1]), w.put(snapshot_time);
    w.put_string(sim.state());
    w.put(detail::fnv1a(w.buffer()));
    return std::move(w.buffer());
  }

  void measure() {
    const Configuration c = sim.configuration();
    const ModelParameters& m = sim.model();
    BlockData& bd = blocks.back();
    bd.histogram.relative_width = options.contact_bin;
    bd.histogram.bins = options.contact_bins;
    const SnapshotSums::Snapshot snap = bd.add(c, m, options.order_cutoff);
    profiles.add(c, m, snap.order, options.align_profiles ? slab_centring_shift(c, snap.order) : 0.0);
    const auto& integral = sim.statistics().kinetic_time_integral;
    const double dt = c.time - snapshot_time;
    const double N_S = static_cast<double>(c.count(kSmall)), N_L = static_cast<double>(c.count(kLarge));
    const double avg_S = N_S > 0 && dt > 0 ? (integral[0] - integral_at_snapshot[0]) / (N_S * dt) : 0.0;
    const double avg_L = N_L > 0 && dt > 0 ? (integral[1] - integral_at_snapshot[1]) / (N_L * dt) : 0.0;
    series.push_back({c.time, snap.T_S, snap.T_L, snap.T, snap.order.q4, snap.order.F_S1, avg_S, avg_L});
    integral_at_snapshot = integral;
    snapshot_time = c.time;
  }

  // A block's time-averaged temperatures T_S, T_L, T from the kinetic-energy integral.
  std::array<double, 3> block_temperatures(const BlockData& b, const double N[2]) const {
    const double tau = block_length();
    const double dS = b.end.kinetic_time_integral[0] - b.start.kinetic_time_integral[0];
    const double dL = b.end.kinetic_time_integral[1] - b.start.kinetic_time_integral[1];
    return {N[0] > 0 ? dS / (N[0] * tau) : 0.0, N[1] > 0 ? dL / (N[1] * tau) : 0.0, (dS + dL) / ((N[0] + N[1]) * tau)};
  }

  // Collision-route chi of pair (a, b) in one block (Eq. S4): omega_ab = 2 n_b' sigma_ab chi_ab
  // sqrt(pi/2) s_ab, with the block's mean temperatures.
  double block_chi(const BlockData& b, int a, int bb, const double (&N)[2], double area) const {
    const int p = pair_index(a, bb);
    const auto Tb = block_temperatures(b, N);
    const double Tsp[2] = {Tb[0], Tb[1]};
    const double collisions = static_cast<double>(b.end.collisions[p] - b.start.collisions[p]);
    return collision_route_chi(collisions, block_length(), a, bb, N, area, Tsp, sim.model());
  }

  // What a targeted run's stopping rule sees (docs/sampler.md §6a): the end of equilibration
  // detected on the T_S and T_L snapshot series (the later of the two), rounded up to a block
  // boundary; from there, T_S and T_L with the error of their statistical inefficiency, and
  // chi_ij from the complete blocks with the statistical inefficiency of the block series.
  struct TargetAnalysis {
    std::size_t first_block = 0, first_snapshot = 0;
    std::array<Estimate, 5> value{};
    std::array<double, 5> correlation_time{}, effective_samples{};
    int blocks_used = 0;
  };
  static Estimate correlated_estimate(const std::vector<double>& x, std::size_t start, double* g_out) {
    Estimate e;
    const std::size_t n = x.size() > start ? x.size() - start : 0;
    *g_out = 1.0;
    if (n == 0) return e;
    for (std::size_t k = start; k < x.size(); ++k) e.mean += x[k];
    e.mean /= static_cast<double>(n);
    if (n < 2) return e;
    double ss = 0;
    for (std::size_t k = start; k < x.size(); ++k) ss += (x[k] - e.mean) * (x[k] - e.mean);
    *g_out = statistical_inefficiency(x, start);
    e.error = std::sqrt(ss / static_cast<double>(n - 1) * *g_out / static_cast<double>(n));
    return e;
  }
  TargetAnalysis analyse_targets() const {
    TargetAnalysis a;
    const std::size_t spb = static_cast<std::size_t>(samples_per_block());
    std::size_t complete = 0;
    while (complete < blocks.size() && blocks[complete].samples == static_cast<int>(spb) &&
           (complete + 1 < blocks.size() || static_cast<int>(complete) < block)) ++complete;
    if (complete * spb > series.size()) complete = series.size() / spb;
    std::vector<double> T[2];
    // The time averages between snapshots: the same stationarity, less variance per sample.
    for (std::size_t k = 0; k < complete * spb; ++k)
      T[0].push_back(series[k].T_S_time_average), T[1].push_back(series[k].T_L_time_average);
    const std::size_t i0 = std::max(detect_equilibration(T[0]).equilibration_index,
                                    detect_equilibration(T[1]).equilibration_index);
    a.first_block = (i0 + spb - 1) / spb;
    a.first_snapshot = a.first_block * spb;
    a.blocks_used = static_cast<int>(complete > a.first_block ? complete - a.first_block : 0);
    const double dt = block_length() / static_cast<double>(spb);
    for (int s = 0; s < 2; ++s) {
      double g = 1;
      a.value[s] = correlated_estimate(T[s], a.first_snapshot, &g);
      a.correlation_time[s] = 0.5 * (g - 1.0) * dt;
      a.effective_samples[s] = T[s].size() > a.first_snapshot ? static_cast<double>(T[s].size() - a.first_snapshot) / g : 0.0;
    }
    const Configuration c = sim.configuration();
    const double N[2] = {static_cast<double>(c.count(kSmall)), static_cast<double>(c.count(kLarge))};
    for (int pa = 0; pa < 2; ++pa)
      for (int pb = pa; pb < 2; ++pb) {
        const int p = pair_index(pa, pb);
        std::vector<double> chi;
        for (std::size_t b = a.first_block; b < complete; ++b) chi.push_back(block_chi(blocks[b], pa, pb, N, c.Lx * c.Ly));
        double g = 1;
        a.value[2 + p] = correlated_estimate(chi, 0, &g);
        a.correlation_time[2 + p] = 0.5 * (g - 1.0) * block_length();
        a.effective_samples[2 + p] = static_cast<double>(chi.size()) / g;
      }
    return a;
  }
  // Every target met, on at least 4 blocks after equilibration (fewer cannot estimate the
  // block series' correlations). A pair with no collisions at all (chi = 0 +- 0) has nothing to
  // measure and counts as met.
  bool targets_met(const TargetAnalysis& a) const {
    if (a.blocks_used < 4) return false;
    for (int k = 0; k < 5; ++k) {
      const double target = options.target_error[k];
      if (!(target > 0)) continue;
      const Estimate& e = a.value[k];
      if (e.mean == 0.0 && e.error == 0.0) continue;
      if (!(e.mean > 0 && e.error / e.mean <= target)) return false;
    }
    return true;
  }

  SampleResult result() const {
    SampleResult r;
    const Configuration c = sim.configuration();
    const ModelParameters& m = sim.model();
    r.N = c.size();
    r.N_S = c.count(kSmall);
    r.N_L = c.count(kLarge);
    r.Lx = c.Lx;
    r.Ly = c.Ly;
    r.phi = c.area_fraction(m);
    r.blocks = target_blocks;
    const bool targeted = options.targeted();
    const TargetAnalysis analysis = targeted ? analyse_targets() : TargetAnalysis{};
    r.samples_per_block = samples_per_block();
    r.production_start = t_eq();
    r.production_end = t_end();
    const double area = c.Lx * c.Ly;
    const double N[2] = {static_cast<double>(r.N_S), static_cast<double>(r.N_L)};
    const double tau = block_length();
    std::vector<double> TS, TL, T, snapTS, snapTL, snapT, q4, q6, F, psi6, Z, kurt[2], chi_k[3], freq[4], loss[4];
    for (std::size_t bi = analysis.first_block; bi < blocks.size(); ++bi) {
      const BlockData& b = blocks[bi];
      if (b.samples <= 0) continue;
      const auto bTemp = block_temperatures(b, N);
      const double bTS = bTemp[0], bTL = bTemp[1], bT = bTemp[2];
      TS.push_back(bTS), TL.push_back(bTL), T.push_back(bT);
      snapTS.push_back(b.sum_TS / b.samples), snapTL.push_back(b.sum_TL / b.samples), snapT.push_back(b.sum_T / b.samples);
      q4.push_back(b.sum_q4 / b.samples), q6.push_back(b.sum_q6 / b.samples), F.push_back(b.sum_F / b.samples);
      psi6.push_back(b.sum_psi6 / b.samples);
      for (int s = 0; s < 2; ++s) kurt[s].push_back(b.excess_kurtosis(s));
      // Pressure from the collisional virial (Eq. S3): Z = 1 + sum r.dp / (2 tau N T).
      double virial = 0;
      for (int p = 0; p < 3; ++p) virial += b.end.virial[p] - b.start.virial[p];
      Z.push_back(bT > 0 ? 1.0 + virial / (2.0 * tau * static_cast<double>(r.N) * bT) : 0.0);
      for (int a = 0; a < 2; ++a)
        for (int bb = a; bb < 2; ++bb) chi_k[pair_index(a, bb)].push_back(block_chi(b, a, bb, N, area));
      for (int a = 0; a < 2; ++a)
        for (int bb = 0; bb < 2; ++bb) {
          if (N[a] <= 0) continue;
          const int p = pair_index(a, bb), o = 2 * a + bb;
          // Each a-a collision involves two a particles, an a-b collision one of each.
          const double involved = static_cast<double>(b.end.collisions[p] - b.start.collisions[p]) * (a == bb ? 2.0 : 1.0);
          freq[o].push_back(involved / (N[a] * tau));
          if (involved > 0) loss[o].push_back((b.end.energy_loss[o] - b.start.energy_loss[o]) / involved);
        }
    }
    // Contact route: pooled histograms, jackknife errors over the blocks.
    std::vector<const ContactHistogram*> histograms;
    std::vector<double> block_samples;
    for (std::size_t bi = analysis.first_block; bi < blocks.size(); ++bi)
      histograms.push_back(&blocks[bi].histogram), block_samples.push_back(blocks[bi].samples);
    const auto contact = pooled_contact_values(histograms, block_samples, c, m, options.contact_bin, options.contact_bins);
    r.T_S = estimate(TS), r.T_L = estimate(TL), r.T = estimate(T);
    r.T_snapshot = {estimate(snapTS), estimate(snapTL), estimate(snapT)};
    r.q4 = estimate(q4), r.q6 = estimate(q6), r.F_S1 = estimate(F), r.Z = estimate(Z);
    r.psi6 = estimate(psi6);
    for (int s = 0; s < 2; ++s) {
      r.kurtosis[s] = estimate(kurt[s]);
      r.a2[s] = {r.kurtosis[s].mean / 3.0, r.kurtosis[s].error / 3.0};
    }
    for (int o = 0; o < 4; ++o) {
      r.collision_frequency[o] = estimate(freq[o]);
      r.energy_loss_per_collision[o] = estimate(loss[o]);
    }
    {
      std::vector<double> s_T[3];
      for (const auto& row : series) s_T[0].push_back(row.T_S), s_T[1].push_back(row.T_L), s_T[2].push_back(row.T);
      for (int k = 0; k < 3; ++k) r.temperature_series[k] = detect_equilibration(s_T[k]);
      r.snapshot_interval = series.size() >= 2 ? (series.back().t - series.front().t) / static_cast<double>(series.size() - 1) : 0.0;
    }
    for (int p = 0; p < 3; ++p) {
      r.chi[p] = estimate(chi_k[p]);
      r.chi_contact[p] = contact[p];
      // Error of the difference: both errors added in quadrature (conservative).
      r.chi_difference[p] = {r.chi[p].mean - contact[p].mean,
                             std::sqrt(contact[p].error * contact[p].error + std::pow(r.chi[p].error, 2))};
    }
    if (targeted) {
      // The estimates the stopping rule judged (errors from the statistical inefficiency).
      r.T_S = analysis.value[0], r.T_L = analysis.value[1];
      std::vector<double> T;
      const double NS = static_cast<double>(r.N_S), NL = static_cast<double>(r.N_L);
      for (std::size_t k = analysis.first_snapshot; k < series.size(); ++k)
        T.push_back((NS * series[k].T_S_time_average + NL * series[k].T_L_time_average) / (NS + NL));
      double g = 1;
      r.T = correlated_estimate(T, 0, &g);
      for (int p = 0; p < 3; ++p) {
        r.chi[p] = analysis.value[2 + p];
        r.chi_difference[p] = {r.chi[p].mean - r.chi_contact[p].mean,
                               std::sqrt(std::pow(r.chi_contact[p].error, 2) + std::pow(r.chi[p].error, 2))};
      }
      r.target.active = true;
      r.target.reached = target_reached;
      r.target.blocks_used = analysis.blocks_used;
      r.target.equilibration_time = static_cast<double>(analysis.first_block) * block_length();
      for (int k = 0; k < 5; ++k) {
        const Estimate& e = analysis.value[k];
        r.target.target[k] = options.target_error[k];
        r.target.relative_error[k] = e.mean > 0 ? e.error / e.mean : 0.0;
        r.target.correlation_time[k] = analysis.correlation_time[k];
        r.target.effective_samples[k] = analysis.effective_samples[k];
      }
    }
    if (!blocks.empty()) {
      const CollisionStatistics& first = blocks.front().start;
      const CollisionStatistics& last = blocks.back().end;
      r.collisions = last.total_collisions() - first.total_collisions();
      r.guarded_elastic = last.guarded_elastic - first.guarded_elastic;
    }
    r.wall_seconds = production_wall;
    r.collisions_per_second = production_wall > 0 ? static_cast<double>(r.collisions) / production_wall : 0.0;
    r.series = series;
    r.profiles = profiles.result(c.Ly);
    return r;
  }
};

Sampler::Sampler(std::unique_ptr<State> state) : state_(std::move(state)) {}
Sampler::~Sampler() = default;
Sampler::Sampler(Sampler&&) noexcept = default;

Sampler::Sampler(Simulation simulation, const SampleOptions& options)
    : state_(std::make_unique<State>(std::move(simulation), options)) {
  options.validate();
  // A derived bound (docs/sampler.md §4): the run must end. Every disk crosses about one
  // diameter per thermal time, so N (equilibrate + time) sqrt(T/m_L) / sigma_L is a lower
  // bound on its events; more than 1e13 (weeks at 1e7 events/s) is a mistake in the units.
  {
    const Simulation& sim = state_->sim;
    const double crossings = static_cast<double>(sim.size()) * (options.equilibrate + options.time) * sim.thermal_speed();
    if (!(crossings <= 1e13)) {
      // Name the flag that asks for it: the longer of the two phases.
      const bool equilibration = options.equilibrate > options.time;
      const double limit = 1e13 / (static_cast<double>(sim.size()) * sim.thermal_speed());
      throw ParameterError(equilibration ? "equilibrate" : "time", equilibration ? options.equilibrate : options.time,
                           "(0, " + format_number(limit) + " - " + (equilibration ? "time" : "equilibrate") +
                               "]: at least N (equilibrate + time) sqrt(T/m_L)/sigma_L = " + format_number(crossings) +
                               " events; at most 1e13 (is T_b in the units you meant?)");
    }
  }
  state_->start_time = state_->sim.time();
  state_->profiles.bin_width = options.profile_bin;
}

Sampler Sampler::resume(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ParameterError("resume", path, "(a readable granmix checkpoint)");
  std::string data((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string_view body = detail::checked_checkpoint_body(data, path);
  detail::BinaryReader r(body);
  if (r.get_string() != kCheckpointMagic) throw InputError(path + ": not a granmix sampler checkpoint");
  SampleOptions o;
  o.equilibrate = r.get<double>(), o.time = r.get<double>(), o.sample_interval = r.get<double>();
  o.blocks = r.get<int>(), o.checkpoint_every = r.get<double>();
  o.checkpoint_path = r.get_string();
  o.order_cutoff = r.get<double>(), o.profile_bin = r.get<double>();
  o.contact_bin = r.get<double>(), o.contact_bins = r.get<int>();
  o.align_profiles = r.get<std::uint8_t>();
  const double start_time = r.get<double>();
  const bool in_production = r.get<std::uint8_t>();
  const int block = r.get<int>(), sample = r.get<int>();
  const auto checkpoints_done = r.get<std::uint64_t>();
  const auto nblocks = r.get<std::uint64_t>();
  std::vector<BlockData> blocks;
  for (std::uint64_t k = 0; k < nblocks; ++k) blocks.push_back(get_block(r));
  auto series = r.get_vector<TimeSeriesRow>();
  ProfileAccumulator profiles;
  profiles.bin_width = r.get<double>(), profiles.bins = r.get<int>(), profiles.width = r.get<double>();
  profiles.snapshots = r.get<double>();
  for (auto* v : {&profiles.covered, &profiles.count_S, &profiles.count_L, &profiles.q4_sum, &profiles.kinetic_S,
                  &profiles.kinetic_L})
    *v = r.get_vector<double>();
  const double wall = r.get<double>();
  for (double& e : o.target_error) e = r.get<double>();
  o.max_time = r.get<double>();
  const int target_blocks = r.get<int>();
  const bool target_reached = r.get<std::uint8_t>();
  std::array<double, 2> integral_at_snapshot{};
  integral_at_snapshot[0] = r.get<double>(), integral_at_snapshot[1] = r.get<double>();
  const double snapshot_time = r.get<double>();
  const std::string sim_state = r.get_string();
  // Checked like the state (a valid checksum is not valid contents): options, counters and
  // every restored array's size, before anything indexes with them.
  auto bad = [&path](const std::string& why) {
    throw InputError(path + ": checkpoint " + why + " (not a checkpoint this sampler wrote)");
  };
  {
    SampleOptions check = o;
    check.checkpoint_path = path;
    std::string why;
    if (!check.IsValid(&why)) bad("options: " + why);
  }
  if (!std::isfinite(start_time) || !std::isfinite(wall) || wall < 0) bad("times are not finite");
  // A targeted run grows its blocks up to max_time / block length; a fixed run has o.blocks.
  const double max_blocks = o.targeted() ? std::floor(o.max_time / (o.time / o.blocks) * (1 + 1e-12)) : o.blocks;
  if (!(target_blocks >= o.blocks && target_blocks <= std::max<double>(o.blocks, max_blocks)))
    bad("target block count is out of range");
  if (block < 0 || block > target_blocks || sample < 0) bad("block counters are out of range");
  const std::uint64_t expected_blocks =
      in_production ? static_cast<std::uint64_t>(std::min(block + 1, target_blocks)) : 0;
  if (blocks.size() != expected_blocks) bad("holds " + std::to_string(blocks.size()) + " blocks, not " + std::to_string(expected_blocks));
  for (const auto& b : blocks)
    for (const auto& v : b.histogram.counts)
      if (!v.empty() && v.size() != static_cast<size_t>(o.contact_bins)) bad("holds a contact histogram of another size");
  if (profiles.bins < 0 || profiles.bins > 10000000) bad("holds an implausible profile");
  for (const auto* v : {&profiles.covered, &profiles.count_S, &profiles.count_L, &profiles.q4_sum, &profiles.kinetic_S,
                        &profiles.kinetic_L})
    if (v->size() != static_cast<size_t>(profiles.bins)) bad("holds profiles of inconsistent sizes");
  if (profiles.bins > 0 && !(std::isfinite(profiles.width) && profiles.width > 0)) bad("holds a profile bin width <= 0");
  auto state = std::make_unique<State>(Simulation::from_state(sim_state), o);
  if (!(std::isfinite(integral_at_snapshot[0]) && std::isfinite(integral_at_snapshot[1]) && std::isfinite(snapshot_time)))
    bad("kinetic-energy integrals are not finite");
  state->integral_at_snapshot = integral_at_snapshot;
  state->snapshot_time = snapshot_time;
  state->target_blocks = target_blocks;
  state->target_reached = target_reached;
  if (block == target_blocks ? false : sample >= state->samples_per_block()) bad("sample counter is out of range");
  state->options.checkpoint_path = path;  // keep writing where we resumed from
  state->start_time = start_time;
  state->in_production = in_production;
  state->block = block, state->sample = sample, state->checkpoints_done = checkpoints_done;
  state->blocks = std::move(blocks);
  state->series = std::move(series);
  state->profiles = std::move(profiles);
  state->production_wall = wall;
  return Sampler(std::move(state));
}

const Simulation& Sampler::simulation() const { return state_->sim; }
const SampleOptions& Sampler::options() const { return state_->options; }
void Sampler::stop_after_checkpoints(int count) { state_->stop_after = count; }
void Sampler::set_stop_flag(const std::atomic<bool>* flag) {
  state_->stop_flag = flag;
  state_->sim.set_interrupt_flag(flag);  // so a long stretch between snapshots ends promptly too
}

void Sampler::set_frame_callback(int every, FrameCallback frame) {
  if (every < 0) throw ParameterError("trajectory-every", std::to_string(every), "[0, inf) snapshots");
  state_->frame_every = frame ? every : 0;
  state_->frame = std::move(frame);
}

SampleResult Sampler::run(const ProgressCallback& progress) {
  State& s = *state_;
  using clock = std::chrono::steady_clock;
  const double ce = s.options.checkpoint_every;
  auto wall_start = clock::now();
  auto last_report = wall_start;
  const std::uint64_t collisions_at_start = s.sim.statistics().total_collisions();
  int checkpoints_this_run = 0;
  while (!(s.in_production && s.block >= s.target_blocks)) {
    if (s.stop_flag && s.stop_flag->load()) {
      std::string where = "no checkpoint path: nothing saved";
      if (!s.options.checkpoint_path.empty()) {
        s.sim.resynchronize();
        if (s.in_production) s.production_wall += std::chrono::duration<double>(clock::now() - wall_start).count();
        detail::write_file_atomically(s.options.checkpoint_path, s.serialize());
        where = "checkpoint written at t = " + format_number(s.sim.time());
      }
      throw SamplerInterrupted("stopped by a signal (" + where + ")");
    }
    const double milestone = s.in_production ? s.sample_time(s.block, s.sample) : s.t_eq();
    const double t_ckpt = ce > 0 ? s.checkpoint_time(s.checkpoints_done + 1) : INFINITY;
    if (t_ckpt < milestone) {
      s.sim.run_until(t_ckpt);
      if (s.sim.interrupted()) continue;  // the stop flag: handled at the top of the loop
      s.sim.resynchronize();  // part of the trajectory, in resumed and uninterrupted runs alike
      ++s.checkpoints_done;
      if (s.in_production) s.production_wall += std::chrono::duration<double>(clock::now() - wall_start).count();
      wall_start = clock::now();
      detail::write_file_atomically(s.options.checkpoint_path, s.serialize());
      ++checkpoints_this_run;
      if (s.stop_after >= 0 && checkpoints_this_run >= s.stop_after)
        throw SamplerInterrupted("stopped after " + std::to_string(checkpoints_this_run) + " checkpoint(s)");
      continue;
    }
    s.sim.run_until(milestone);
    if (s.sim.interrupted()) continue;
    if (!s.in_production) {
      s.in_production = true;
      s.blocks.emplace_back();
      s.blocks.back().start = s.sim.statistics();
      s.integral_at_snapshot = s.sim.statistics().kinetic_time_integral;
      s.snapshot_time = s.sim.time();
      wall_start = clock::now();
    } else {
      s.measure();
      if (s.frame_every > 0) {
        const long index = static_cast<long>(s.block) * s.samples_per_block() + s.sample;
        if (index % s.frame_every == 0) s.frame(s.sim.configuration());
      }
      if (++s.sample == s.samples_per_block()) {
        s.blocks.back().end = s.sim.statistics();
        s.sample = 0;
        bool another = ++s.block < s.target_blocks;
        if (!another && s.options.targeted() && !s.target_reached) {
          // The stopping rule (docs/sampler.md §6a): one more block unless every target is
          // met or one more would pass max_time.
          if (s.targets_met(s.analyse_targets())) s.target_reached = true;
          else if ((s.target_blocks + 1) * s.block_length() <= s.options.max_time * (1 + 1e-12)) another = true, ++s.target_blocks;
        }
        if (another) {
          s.blocks.emplace_back();
          s.blocks.back().start = s.sim.statistics();
        }
      }
    }
    if (progress && std::chrono::duration<double>(clock::now() - last_report).count() > 0.5) {
      last_report = clock::now();
      const double total = s.t_end() - s.start_time;
      const double done = (s.sim.time() - s.start_time) / total;
      const double elapsed = std::chrono::duration<double>(last_report - wall_start).count();
      const double rate = elapsed > 0 ? static_cast<double>(s.sim.statistics().total_collisions() - collisions_at_start) / elapsed : 0.0;
      progress(done, rate, done > 0 ? elapsed * (1.0 - done) / done : 0.0);
    }
  }
  if (s.in_production) s.production_wall += std::chrono::duration<double>(clock::now() - wall_start).count();
  if (progress) progress(1.0, 0.0, 0.0);
  return s.result();
}

}  // namespace granmix::sim
