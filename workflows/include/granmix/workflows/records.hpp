#pragma once
// What a run reports: the records of `granmix sample`'s and `granmix dsmc`'s summary.json and
// of Python's SampleResult and DsmcResult, built in one place so the CLI and Python never
// drift apart (docs/sampler.md §5, docs/dsmc.md).
#include <nlohmann/json.hpp>

#include "granmix/fitting/chi_fit.hpp"
#include "granmix/fitting/profile_fit.hpp"
#include "granmix/fitting/temperature.hpp"
#include "granmix/sim/dsmc.hpp"
#include "granmix/sim/model.hpp"
#include "granmix/sim/sampler.hpp"
#include "granmix/theory/coexistence.hpp"
#include "granmix/theory/prediction.hpp"
#include "granmix/workflows/analyze.hpp"
#include "granmix/workflows/start.hpp"
#include "granmix/workflows/table_fits.hpp"

namespace granmix::workflows {

// Version of summary.json (docs/sampler.md §5): 2 = chi_ij is the collision route,
// chi_ij_contact the contact route (version 1 used chi_ij for the contact route).
inline constexpr int kSummaryFormatVersion = 2;

// Every average as <key> and <key>_err, per-pair rates as {"SS": {mean, error}, ...}, the
// time-series statistics, a targeted run's report, `stationary` and the warnings of
// run_diagnostics (diagnostics.hpp) under their keys. Callers add provenance (and validation).
nlohmann::json sample_summary(const sim::SampleResult& result, const sim::ModelParameters& model);

// A DSMC run (docs/dsmc.md §4): T_S, T_L, T, T_ratio, a2_S, a2_L as <key>, <key>_err, the
// per-pair rates, N_S, N_L, time_step, steps, collisions, collisions_per_second.
nlohmann::json dsmc_summary(const sim::DsmcResult& result);
// Every option of a DSMC run (its provenance parameters), the mixture spelled out.
nlohmann::json dsmc_parameters(const sim::DsmcOptions& options);

// The model as every record spells it: q, xs, alpha_SS, alpha_LS, alpha_LL, Tb, gamma, driving
// ("langevin", "white-noise" or "delta": the Delta model on the bath), delta, mass_ratio (m_S/m_L),
// sigma_LS, contact_rule. The chi table's model line (chi_table_origin) reads these keys back.
nlohmann::json model_record(const theory::Mixture& mixture, const theory::Restitution& restitution,
                            const theory::Driving& driving);
// The model and run of a sampler run (or each point of a scan) under the names `granmix sample` /
// `scan` record them in their provenance (so chi_table_origin reads a Python-written table too).
nlohmann::json sample_parameters(const sim::ModelParameters& model, const StartSpec& start,
                                 const sim::SampleOptions& sampling, std::uint64_t seed);
// j.dump(indent), refusing (std::runtime_error naming the JSON path) a non-finite number, which JSON
// would print as null: no NaN ever reaches an output file.
std::string checked_json(const nlohmann::json& j, int indent = 2);
// {"program", "version", "git_revision", "command", "parameters"}: a record's provenance.
nlohmann::json provenance_record(const std::string& command, const nlohmann::json& parameters);

// One point of `granmix predict` (its JSON; Python's PredictedPoint.to_dict()): T_S, T_L, T, T_ratio,
// chi_ij, converged, termination, Z, collision_frequency / energy_loss_per_collision per ordered pair,
// cooling_rate, chi_warning, the solve; with Sonine, a2_i and the Maxwellian values (docs Eqs. 9, 38, 39).
nlohmann::json prediction_record(const theory::PredictedPoint& point);
// One phase of `granmix predict --coexistence` (Python's PhaseTemperatures.to_dict()).
nlohmann::json phase_record(const theory::PhaseTemperatures& phase);

// A fitted branch model of chi_ij(phi) (docs/fitting.md Eqs. F1, F2): per pair its form, parameters,
// errors, covariance and quality (chi2, reduced_chi2, p_value, error_scale, rejected); `granmix fit chi`'s
// JSON and Python's ChiBranchModel.to_dict().
nlohmann::json chi_branch_model_record(const fitting::ChiBranchModel& model);
// T(phi) of a fitted branch with propagated errors: [{phi, T_S, T_L, T, T_S_err, T_L_err, T_err}, ...].
nlohmann::json curve_record(const std::vector<fitting::CurvePoint>& curve);
// A two-tanh profile fit (Eq. F6): `granmix fit profile`'s JSON and Python's ProfileFit.to_dict().
nlohmann::json profile_fit_record(const fitting::ProfileFit& fit);

// A temperature fit (alpha, gamma, T_b free): the fitted parameters {value, error}, chi2, dof,
// reduced_chi2, p_value, error_scale, rejected, converged, termination, ill_conditioned, warning.
nlohmann::json temperature_fit_record(const fitting::TemperatureFitSummary& summary);
// One measured point beside the theory: branch, phi, T (_err), T_S, T_L, T_theory, T_S_theory,
// T_L_theory, relative_error (_err), chi_ij.
nlohmann::json point_comparison_record(const fitting::PointComparison& comparison);

// `granmix fit temperature`'s JSON but its provenance (Python's TemperatureTableFit.to_dict()):
// "fit" (with free parameters), "points" (each with chi_warning, chi_ij_err where known),
// "curves" per branch {chi_model, rejected, warning, curve}, "coexistence_profile_fit", "coexistence".
nlohmann::json temperature_table_record(const TemperatureTableFit& fit);

// A trajectory's analysis (docs/sampler.md §9): `granmix analyze --format json`'s result per file (the
// CLI adds file and branch) and Python's TrajectoryAnalysis.to_dict(); estimates as {mean, error}.
nlohmann::json analysis_record(const TrajectoryAnalysis& analysis);

// Per ordered pair ij, {"SS": {mean, error}, "SL": ..., "LS": ..., "LL": ...}: the one shape of
// collision_frequency and energy_loss_per_collision in sample's and dsmc's JSON.
nlohmann::json per_ordered_pair(const std::array<Estimate, 4>& values);

}  // namespace granmix::workflows
