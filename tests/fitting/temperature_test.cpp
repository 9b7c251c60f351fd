// Tests of fitting/src/temperature.cpp: the alpha fit recovers a known alpha from
// synthetic temperatures (coverage), curves carry propagated errors, coexistence.
#include <catch2/catch.hpp>
#include <cmath>
#include <random>

#include "granmix/fitting/temperature.hpp"
#include "granmix/theory/contact_values.hpp"
#include "granmix/core/errors.hpp"
#include "granmix/theory/steady_state.hpp"

using namespace granmix;
using namespace granmix::fitting;

namespace {
std::vector<MeasuredPoint> synthetic_temperatures(double alpha, double noise, std::uint64_t seed) {
  theory::Mixture m;
  const auto jm = theory::make_jenkins_mancini_chi();
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> g(0.0, 1.0);
  std::vector<MeasuredPoint> out;
  for (double phi : {0.05, 0.2, 0.4, 0.6, 0.75}) {
    const auto chi = jm->evaluate(m, phi);
    const auto s = theory::steady_state_temperatures(
        theory::EnergyBalance(m, phi, theory::Restitution::uniform(alpha), theory::Driving{theory::DrivingModel::langevin, 1.0, 34.175}, chi));
    MeasuredPoint p{"fluid", phi, chi, 0, 0, 0, 0, 0, 0};
    p.T_S_err = noise * s.T_S();
    p.T_L_err = noise * s.T_L();
    p.T_S = s.T_S() + p.T_S_err * g(rng);
    p.T_L = s.T_L() + p.T_L_err * g(rng);
    p.T = 0.5 * (p.T_S + p.T_L);
    p.T_err = 0.5 * std::hypot(p.T_S_err, p.T_L_err);
    out.push_back(p);
  }
  return out;
}
}  // namespace

TEST_CASE("the alpha fit recovers alpha from synthetic temperatures (coverage)", "[fitting][temperature]") {
  theory::Mixture m;
  const theory::Driving d{theory::DrivingModel::langevin, 1.0, 34.175};
  int within1 = 0, within3 = 0;
  const int seeds = 20;
  for (std::uint64_t seed = 1; seed <= seeds; ++seed) {
    const auto data = synthetic_temperatures(0.9, 0.005, seed);
    const TemperatureFitSummary s = fit_temperatures(data, m, theory::Restitution::uniform(0.97), d, {FreeParameter::alpha});
    INFO(s.BriefReport());
    REQUIRE(s.converged());
    REQUIRE(s.parameters.size() == 1);
    const double pull = (s.parameters[0].value - 0.9) / s.parameters[0].error;
    within1 += std::abs(pull) < 1;
    within3 += std::abs(pull) < 3;
    CHECK(s.parameters[0].error < 0.01);
    CHECK_FALSE(s.ill_conditioned);
  }
  CHECK(within1 >= 0.45 * seeds);
  CHECK(within1 <= 0.90 * seeds);
  CHECK(within3 >= 0.95 * seeds);
}

TEST_CASE("fitting alpha and T_b together recovers both, and the comparison table is consistent", "[fitting][temperature]") {
  theory::Mixture m;
  const auto data = synthetic_temperatures(0.92, 0.002, 7);
  const theory::Driving start{theory::DrivingModel::langevin, 1.0, 30.0};
  const auto s = fit_temperatures(data, m, theory::Restitution::uniform(0.97), start,
                                  {FreeParameter::alpha, FreeParameter::bath_temperature});
  INFO(s.BriefReport());
  REQUIRE(s.converged());
  CHECK(std::abs(s.parameters[0].value - 0.92) < 4 * s.parameters[0].error);
  CHECK(std::abs(s.parameters[1].value - 34.175) < 4 * s.parameters[1].error);
  REQUIRE(s.points.size() == data.size());
  for (const auto& p : s.points) CHECK(std::abs(p.T_S_theory - p.measured.T_S) < 5 * p.measured.T_S_err);
  CHECK_THROWS_WITH(fit_temperatures({data[0]}, m, theory::Restitution::uniform(0.9), start,
                                     {FreeParameter::alpha, FreeParameter::bath_temperature}),
                    Catch::Contains("too few"));
  CHECK_THROWS_WITH(parse_free_parameter("sigma"), Catch::Contains("free = sigma"));
}

TEST_CASE("temperature curves propagate chi uncertainties, and coexistence picks the hotter phase", "[fitting][temperature]") {
  theory::Mixture m;
  ChiBranchModel fluid;
  fluid.branch = Branch::fluid;
  fluid.divergence = 0.84;
  for (int k = 0; k < 3; ++k) fluid.pairs[k] = {true, {-0.4, 0.1}, {1e-4, 0, 0, 1e-4}, 0, 10};
  ChiBranchModel s1;
  s1.branch = Branch::s1;
  s1.divergence = theory::s1_close_packing(m).area_fraction;
  s1.pairs[1] = {true, {0.3, 1.0}, {1e-6, 0, 0, 1e-6}, 0, 10};
  s1.pairs[2] = {true, {0.3, 0.5}, {1e-6, 0, 0, 1e-6}, 0, 10};
  const theory::Driving d{theory::DrivingModel::langevin, 1.0, 34.175};
  const auto curve = temperature_curve(fluid, m, theory::Restitution::uniform(0.94), d, {0.2, 0.5, 0.8});
  REQUIRE(curve.size() == 3);
  CHECK(curve[0].T > curve[1].T);
  CHECK(curve[1].T > curve[2].T);
  for (const auto& c : curve) CHECK(c.T_err > 0);
  // A second method for the band: with the only uncertainty on c1 of chi_LL
  // (sigma = 0.01), the propagated error must equal the change of T when c1 is
  // moved by one sigma and the steady state re-solved (linear regime).
  ChiBranchModel one = fluid;
  for (int k = 0; k < 3; ++k) one.pairs[k].covariance = {0, 0, 0, 0};
  one.pairs[2].covariance = {1e-4, 0, 0, 0};
  ChiBranchModel moved = one;
  moved.pairs[2].parameters[0] += 1e-2;
  const auto base = temperature_curve(one, m, theory::Restitution::uniform(0.94), d, {0.5});
  const auto shifted = temperature_curve(moved, m, theory::Restitution::uniform(0.94), d, {0.5});
  CHECK(base[0].T_err == Approx(std::abs(shifted[0].T - base[0].T)).epsilon(0.01));
  CHECK(base[0].T_L_err == Approx(std::abs(shifted[0].T_L - base[0].T_L)).epsilon(0.01));
  const Coexistence c = coexistence_temperatures(fluid, s1, m, theory::Restitution::uniform(0.94), d, 0.8, 0.86);
  CHECK((c.hotter == "crystal" || c.hotter == "liquid" || c.hotter == "equal within errors"));
  CHECK(c.difference == Approx(c.crystal.T - c.liquid.T));
  CHECK_THROWS_AS(coexistence_temperatures(fluid, s1, m, theory::Restitution::uniform(0.94), d, 0.86, 0.8),
                  ParameterError);
}
