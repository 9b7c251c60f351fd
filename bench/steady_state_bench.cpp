// Steady-state solves per second for each solver on a fixed set of 10^4
// random state points, and the time of a 1000-point T(phi) curve. Prints
// Google Benchmark's table, then the ratio of each solver to the Newton path
// measured in this same run (absolute times on shared machines are noise).
#include <benchmark/benchmark.h>

#include <cstdio>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "granmix/theory/contact_values.hpp"
#include "granmix/theory/steady_state.hpp"

using namespace granmix::theory;

namespace {

const std::vector<EnergyBalance>& state_points() {
  static const std::vector<EnergyBalance> points = [] {
    std::vector<EnergyBalance> v;
    std::mt19937_64 rng(42);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    const auto jm = make_jenkins_mancini_chi();
    v.reserve(10000);
    while (v.size() < 10000) {
      Mixture m;
      m.size_ratio = 0.3 + 0.7 * u(rng);
      m.small_fraction = u(rng);
      const double phi = 0.01 + 0.8 * u(rng);
      v.emplace_back(m, phi, Restitution::uniform(0.7 + 0.3 * u(rng)),
                     Driving{DrivingModel::langevin, 1.0, 1.0 + 50.0 * u(rng)}, jm->evaluate(m, phi));
    }
    return v;
  }();
  return points;
}

void BM_solves(benchmark::State& state, SolverKind kind) {
  const auto& points = state_points();
  auto solver = make_steady_state_solver(kind);
  SolverOptions options;
  options.solver = kind;
  size_t k = 0;
  long failures = 0;
  for (auto _ : state) {
    const SteadyStateSummary s = solver->solve(points[k], options);
    failures += !s.converged();
    benchmark::DoNotOptimize(s.temperatures);
    k = (k + 1 == points.size()) ? 0 : k + 1;
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["failures"] = static_cast<double>(failures);
}

void BM_curve(benchmark::State& state, SolverKind kind) {
  // 1000-point T(phi) curve at the seed's parameters with the chi model
  // evaluated at every point; each solve starts from the previous solution.
  Mixture m;
  const auto jm = make_jenkins_mancini_chi();
  auto solver = make_steady_state_solver(kind);
  for (auto _ : state) {
    SolverOptions options;
    options.solver = kind;
    double sum = 0;
    for (int k = 0; k < 1000; ++k) {
      const double phi = 0.01 + 0.82 * k / 999.0;
      const EnergyBalance b(m, phi, Restitution::uniform(0.94), Driving{DrivingModel::langevin, 1.0, 34.175},
                            jm->evaluate(m, phi));
      const SteadyStateSummary s = solver->solve(b, options);
      options.initial_guess = s.temperatures;
      sum += s.mean_temperature;
    }
    benchmark::DoNotOptimize(sum);
  }
}

// Collects results so the ratio table can be printed after the run.
class RatioReporter : public benchmark::ConsoleReporter {
 public:
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& r : runs)
      seconds_[r.benchmark_name()] = r.GetAdjustedRealTime() / benchmark::GetTimeUnitMultiplier(r.time_unit);
    ConsoleReporter::ReportRuns(runs);
  }
  void print_ratios() const {
    std::printf("\n| benchmark | time per item | solves per second | ratio to newton |\n|---|---|---|---|\n");
    for (const char* prefix : {"solves", "curve"}) {
      const std::string newton = std::string(prefix) + "/newton";
      if (!seconds_.count(newton)) continue;
      for (const char* solver : {"newton", "gsl", "kinsol"}) {
        const std::string name = std::string(prefix) + "/" + solver;
        if (!seconds_.count(name)) continue;
        const double t = seconds_.at(name);
        const bool small = t < 1e-5;
        std::printf("| %s | %.4g %s | %.3g /s | %.2f |\n", name.c_str(), small ? t * 1e9 : t * 1e3, small ? "ns" : "ms",
                    (std::string(prefix) == "curve" ? 1000.0 : 1.0) / t, t / seconds_.at(newton));
      }
    }
  }

 private:
  std::map<std::string, double> seconds_;
};

}  // namespace

int main(int argc, char** argv) {
  for (auto [name, kind] : {std::pair{"newton", SolverKind::newton}, {"gsl", SolverKind::gsl}, {"kinsol", SolverKind::kinsol}}) {
    benchmark::RegisterBenchmark((std::string("solves/") + name).c_str(), BM_solves, kind);
    benchmark::RegisterBenchmark((std::string("curve/") + name).c_str(), BM_curve, kind)->Unit(benchmark::kMillisecond);
  }
  benchmark::Initialize(&argc, argv);
  RatioReporter reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  reporter.print_ratios();
  benchmark::Shutdown();
  return 0;
}
