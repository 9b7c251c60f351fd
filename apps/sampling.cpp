#include "sampling.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <optional>
#include <filesystem>
#include <limits>

#include "granmix/core/csv.hpp"
#include "granmix/core/errors.hpp"
#include "granmix/core/termination.hpp"
#include "granmix/workflows/records.hpp"

namespace granmix::cli {

void RunFlags::add_to(CLI::App& app) {
  model.add_to(app);
  app.add_option("--N", N, "number of disks, >= 2")->capture_default_str()->check(decimal_integer(2, 100000000));
  app.add_option("--aspect", aspect, "box aspect ratio Lx/Ly")->capture_default_str();
  app.add_option("--dt", dt, "interval of the Ornstein-Uhlenbeck bath kicks (keep gamma dt <= 0.01)")->capture_default_str();
  app.add_option("--time", time, "production time (after equilibration)")->capture_default_str();
  app.add_option("--equilibrate", equilibrate, "equilibration time")->capture_default_str();
  app.add_option("--sample-interval", sample_interval, "time between snapshots")->capture_default_str();
  app.add_option("--blocks", blocks, "blocks for block-averaged errors, >= 2")->capture_default_str()->check(decimal_integer(2, 1000000));
  app.add_option("--seed", seed, "random seed (same seed, same trajectory)")
      ->capture_default_str()
      ->check(decimal_integer(0, std::numeric_limits<std::uint64_t>::max()));
  app.add_option("--rc", rc, "neighbour cutoff for q4, q6 (large disks only), in sigma_L")->capture_default_str();
  app.add_option("--profile-bin", profile_bin, "bin width of the x-profiles")->capture_default_str();
  app.add_option("--elastic-threshold", elastic_threshold, "inelastic-collapse guard (units of sqrt(T_b/m_L))")->capture_default_str();
  app.add_option("--a-x", a_x, "slab lattice constant along x (0: from the crystal density 0.86)");
  app.add_option("--a-y", a_y, "slab lattice constant along y (0: from the crystal density 0.86)");
  app.add_option("--kick-schedule", kick_schedule,
                 "when the bath kicks: staggered (each disk at its own phase) or synchronous (all at k dt, "
                 "re-predicted together: cheaper kicks, snapshots at one kick phase; docs/sampler.md §3)")
      ->capture_default_str();
  app.add_flag("--allow-large-dt", allow_large_dt, "allow gamma dt > 0.01 (a biased bath, docs/sampler.md §3)");
  app.add_option("--target-error", target_error,
                 "run until the relative standard error of T_S, T_L, chi_SS, chi_LS, chi_LL is <= this, [0, 1) "
                 "(0: the fixed --time); --time is then the minimum production, --blocks / --time the block length");
  app.add_option("--target", targets, "KEY=E: a target for one key (T_S, T_L, chi_SS, chi_LS, chi_LL; repeatable)");
  app.add_option("--max-time", max_time, "production limit of a targeted run (default 10 x --time; reaching it first: results written, exit 3)");
}

void RunFlags::apply_caps(const std::string& command, bool cap_N) {
  // A targeted run's default limit is 10 x --time: made explicit first, so the cap covers it too.
  // (sample_options and to_json read max_time > 0 as given, so the explicit value means the same.)
  if ((target_error > 0.0 || !targets.empty()) && max_time == 0.0) max_time = 10.0 * time;
  apply_run_caps(command, cap_N ? &N : nullptr,
                 {{"--equilibrate", &equilibrate}, {"--time", &time}, {"--max-time", &max_time}});
}

std::array<double, 5> RunFlags::target_errors() const {
  std::array<double, 5> t{};
  t.fill(target_error);
  for (const auto& spec : targets) {
    const auto eq = spec.find('=');
    const std::string key = spec.substr(0, eq == std::string::npos ? spec.size() : eq);
    int k = 0;
    while (k < 5 && key != sim::kTargetNames[k]) ++k;
    const auto value = eq == std::string::npos ? std::nullopt : parse_number(spec.substr(eq + 1));
    if (k == 5 || !value)
      throw ParameterError("target", spec, "KEY=E with KEY one of T_S, T_L, chi_SS, chi_LS, chi_LL and E in [0, 1)");
    t[k] = *value;
  }
  return t;
}

sim::ModelParameters RunFlags::sim_model() const {
  model.mixture();  // same validation and messages as predict
  const theory::Restitution r = model.restitution();
  sim::ModelParameters m;
  m.size_ratio = model.q;
  m.mass_ratio = model.mass_ratio;
  m.sigma_LS = model.sigma_ls;
  m.additive = model.additive;
  m.alpha = {r.SS, r.LS, r.LL};
  m.gamma = model.gamma;
  m.bath_temperature = model.Tb;
  m.bath_interval = dt;
  m.elastic_threshold = elastic_threshold;
  m.kick_schedule = sim::parse_kick_schedule(kick_schedule);
  if (model.driving != "langevin" && model.driving != "delta")
    throw ParameterError("driving", model.driving, "{langevin, delta} for the sampler");
  m.delta = model.driving_model().delta;
  m.validate();
  if (N < 2) throw ParameterError("N", static_cast<double>(N), "[2, inf)");
  // A box far from square holds fewer than a few disks across (the cell grid needs three).
  if (!std::isfinite(aspect) || !(aspect >= 0.01 && aspect <= 100)) throw ParameterError("aspect", aspect, "[0.01, 100]");
  m.check_bath_interval(allow_large_dt);
  sample_options();  // time, equilibrate, sample-interval, blocks: sim::SampleOptions::validate
  return m;
}

sim::SampleOptions RunFlags::sample_options() const {
  sim::SampleOptions o;
  o.equilibrate = equilibrate;
  o.time = time;
  o.sample_interval = std::min(sample_interval, time);
  o.blocks = blocks;
  o.order_cutoff = rc;
  o.profile_bin = profile_bin;
  o.target_error = target_errors();
  if (!(max_time >= 0.0)) throw ParameterError("max-time", max_time, "[0, inf) (0: 10 x --time)");
  if (o.targeted()) o.max_time = max_time > 0 ? max_time : 10.0 * time;
  else if (max_time > 0)
    throw ParameterError("max-time", max_time, "(only with --target-error or --target: a fixed run lasts --time)");
  o.validate();
  return o;
}

nlohmann::json RunFlags::to_json() const {
  // The record Python's runs carry too (workflows::sample_parameters); the start's kind is the caller's.
  nlohmann::json p = workflows::sample_parameters(sim_model(), start(""), sample_options(), seed);
  p.erase("init");
  return p;
}

workflows::StartSpec RunFlags::start(const std::string& kind) const {
  workflows::StartSpec s;
  s.kind = kind;
  s.N = N;
  s.small_fraction = model.xs;
  s.aspect = aspect;
  s.temperature = model.Tb;
  s.a_x = a_x;
  s.a_y = a_y;
  return s;
}

}  // namespace granmix::cli
