// `granmix predict`: steady-state temperatures T_S, T_L from kinetic theory
// (docs/kinetic-theory.md Eq. 14) over one phi or a phi range.
#include <fmt/format.h>

#include <iostream>
#include <memory>
#include <sstream>

#include "commands.hpp"
#include "common.hpp"
#include "granmix/theory/coexistence.hpp"
#include "granmix/theory/prediction.hpp"
#include "granmix/theory/contact_values.hpp"
#include "granmix/core/errors.hpp"
#include "granmix/theory/sonine.hpp"
#include "granmix/theory/steady_state.hpp"
#include "granmix/core/version.hpp"
#include "granmix/workflows/records.hpp"

namespace granmix::cli {
namespace {

struct PredictFlags {
  ModelFlags model;
  std::optional<double> phi;
  std::string phi_range;
  std::string coexistence;  // "phi_liq,phi_sol"
  ChiSourceFlags chi;
  std::string solver = "newton";
  std::string format = "json";
  std::string output;
  bool sonine = false;
};

// predict --coexistence PHI_LIQ,PHI_SOL: the fluid model at phi_liq, the S1 model at
// phi_sol (docs/coexistence.md §4). With a chi table, its fluid and s1 rows.
int run_coexistence(const PredictFlags& f, const theory::Mixture& mixture, const theory::Restitution& restitution,
                    const theory::Driving& driving, const theory::SolverOptions& options) {
  if (f.phi || !f.phi_range.empty()) throw ParameterError("coexistence", f.coexistence, "(not with --phi or --phi-range)");
  if (!f.chi.branch.empty()) throw ParameterError("branch", f.chi.branch, "(not with --coexistence: it uses both phases)");
  if (!f.chi.chi.empty()) throw ParameterError("chi", f.chi.chi, "(not with --coexistence: the phases differ)");
  const auto v = parse_list("coexistence", f.coexistence, 2);
  std::unique_ptr<theory::ContactValueModel> fluid, s1;
  std::string fluid_name, s1_name;
  if (!f.chi.chi_table.empty()) {
    fluid = theory::make_table_chi(theory::read_chi_table(f.chi.chi_table, "fluid"), f.chi.chi_table + " (fluid)");
    std::vector<double> melted;
    s1 = theory::make_table_chi(theory::read_chi_table(f.chi.chi_table, "s1", &melted), f.chi.chi_table + " (s1)");
    note_melted_rows(f.chi.chi_table, melted);
  } else {
    if (!f.chi.chi_model.empty())
      throw ParameterError("chi-model", f.chi.chi_model, "(not with --coexistence: each phase uses its default model)");
    ChiSourceFlags source = f.chi;
    fluid = source.make_model(&fluid_name, mixture, restitution);
    source.branch = "s1";
    s1 = source.make_model(&s1_name, mixture, restitution);
  }
  const auto c = theory::predict_coexistence(mixture, restitution, driving, v[0], v[1], *fluid, *s1, options);
  warn_chi_caveats("predict", c.liquid.chi_model, {{c.liquid.phi, c.liquid.chi_warning}});
  warn_chi_caveats("predict", c.crystal.chi_model, {{c.crystal.phi, c.crystal.chi_warning}});
  nlohmann::json parameters = f.model.to_json();
  f.chi.record(parameters);
  parameters["coexistence"] = f.coexistence;
  parameters["solver"] = f.solver;
  parameters["chi_validity"] = {{"liquid", fluid->validity()}, {"crystal", s1->validity()}};
  nlohmann::json j = {{"liquid", workflows::phase_record(c.liquid)}, {"crystal", workflows::phase_record(c.crystal)},
                      {"difference", c.difference}, {"hotter", c.hotter},
                      {"provenance", provenance("predict", parameters)}};
  std::ostringstream out;
  if (f.format == "json") {
    out << checked_dump(j, 2) << '\n';
  } else if (f.format == "csv") {
    out << "# " << j["provenance"].dump() << '\n' << "phase,phi,T_S,T_L,T,chi_SS,chi_LS,chi_LL,chi_model\n";
    for (const auto* p : {&c.liquid, &c.crystal})
      out << fmt::format("{},{},{},{},{},{},{},{},{}\n", p == &c.liquid ? "liquid" : "crystal", p->phi, p->T_S, p->T_L,
                         p->T, p->chi.SS, p->chi.LS, p->chi.LL, p->chi_model);
  } else {
    out << fmt::format("{:>8} {:>8} {:>12} {:>12} {:>12}  {}\n", "phase", "phi", "T_S", "T_L", "T", "chi model");
    for (const auto* p : {&c.liquid, &c.crystal})
      out << fmt::format("{:>8} {:>8.4f} {:>12.6g} {:>12.6g} {:>12.6g}  {}\n", p == &c.liquid ? "liquid" : "crystal", p->phi,
                         p->T_S, p->T_L, p->T, p->chi_model);
    out << fmt::format("T_crystal - T_liquid = {:.6g}: the {} is hotter\n", c.difference, c.hotter);
  }
  write_output(f.output, out.str());
  return kExitOk;
}

int run_predict(PredictFlags f) {
  const bool model_from_table = adopt_chi_table_model(f.model, f.chi.chi_table, f.chi.override_table_model);
  const theory::Mixture mixture = f.model.mixture();
  const theory::Restitution restitution = f.model.restitution();
  const theory::Driving driving = f.model.driving_model();
  theory::SolverOptions options;
  options.solver = theory::parse_solver_kind(f.solver);
  if (f.format != "json" && f.format != "csv" && f.format != "table")
    throw ParameterError("format", f.format, "{json, csv, table}");
  if (!f.chi.branch.empty()) theory::parse_phase(f.chi.branch);

  if (!f.coexistence.empty()) {
    if (f.sonine) throw ParameterError("sonine", "given", "(not with --coexistence)");
    return run_coexistence(f, mixture, restitution, driving, options);
  }
  std::vector<double> phis;
  if (f.phi && !f.phi_range.empty()) throw ParameterError("phi", "both --phi and --phi-range", "one of them");
  if (f.phi) phis = {*f.phi};
  else if (!f.phi_range.empty()) phis = parse_range("phi-range", f.phi_range);
  f.chi.choose_table_branch(phis);
  std::string chi_description;
  const auto chi_model = f.chi.make_model(&chi_description, mixture, restitution);
  if (phis.empty() && !f.chi.chi_table.empty()) phis = theory::table_area_fractions(*chi_model);  // the table's own phi
  if (phis.empty()) throw ParameterError("phi", "missing", "(0, 1): give --phi X or --phi-range START:STOP:COUNT");

  theory::PredictionOptions prediction_options;
  prediction_options.solver = options;
  prediction_options.sonine = f.sonine;
  prediction_options.stop_at_first_failure = true;  // report the first failure, as before, and exit 3
  const theory::Prediction prediction =
      theory::predict_temperatures(mixture, restitution, driving, phis, *chi_model, prediction_options);
  if (!prediction.converged()) {
    const theory::PredictedPoint& bad = prediction.points[*prediction.failed_point];
    std::cerr << "granmix predict: error: no " << (bad.maxwellian.converged() ? "Sonine " : "")
              << "steady state found at phi = " << format_number(bad.phi) << ": "
              << (bad.maxwellian.converged() ? bad.sonine->BriefReport() : bad.maxwellian.BriefReport()) << '\n';
    return kExitNoSolution;
  }
  const std::vector<theory::PredictedPoint>& rows = prediction.points;

  nlohmann::json parameters = f.model.to_json();
  parameters["chi_source"] = chi_description;
  f.chi.record(parameters);
  if (f.phi) parameters["phi"] = *f.phi;
  else parameters["phi_range"] = f.phi_range;
  parameters["solver"] = f.solver;
  parameters["theory"] = f.sonine ? "sonine" : "maxwellian";
  if (model_from_table) parameters["model_from_table"] = f.chi.chi_table;
  parameters["chi_model"] = chi_model->name();
  if (!chi_model->validity().empty()) parameters["chi_validity"] = chi_model->validity();
  {
    std::vector<std::pair<double, std::string>> caveats;
    for (const auto& r : rows) caveats.emplace_back(r.phi, r.chi_warning);
    warn_chi_caveats("predict", chi_model->name(), caveats);
  }
  const nlohmann::json prov = provenance("predict", parameters);

  std::ostringstream out;
  if (f.format == "json") {
    if (rows.size() == 1 && f.phi) {
      nlohmann::json j = workflows::prediction_record(rows.front());
      j["provenance"] = prov;
      out << checked_dump(j, 2) << '\n';
    } else {
      nlohmann::json arr = nlohmann::json::array();
      for (const auto& r : rows) {
        nlohmann::json j = workflows::prediction_record(r);
        j["provenance"] = prov;
        arr.push_back(std::move(j));
      }
      out << checked_dump(arr, 2) << '\n';
    }
  } else if (f.format == "csv") {
    out << "# " << prov.dump() << '\n';
    out << "phi,T_S,T_L,T,T_ratio,chi_SS,chi_LS,chi_LL,converged,iterations,residual"
        << (f.sonine ? ",a2_S,a2_L,T_S_maxwellian,T_L_maxwellian\n" : "\n");
    for (const auto& r : rows) {
      const theory::Temperatures T = r.temperatures();
      out << fmt::format("{},{},{},{},{},{},{},{},{},{},{}", r.phi, T[0], T[1], r.T(), T[0] / T[1], r.chi.SS, r.chi.LS,
                         r.chi.LL, r.converged() ? "true" : "false",
                         r.sonine ? r.sonine->iterations : r.maxwellian.iterations,
                         r.sonine ? r.sonine->residual_norm : r.maxwellian.residual_norm);
      if (r.sonine)
        out << fmt::format(",{},{},{},{}", r.sonine->cumulants[0], r.sonine->cumulants[1], r.maxwellian.T_S(),
                           r.maxwellian.T_L());
      out << '\n';
    }
  } else {
    out << fmt::format("# granmix {} ({}) predict: q={} xs={} alpha={} Tb={} gamma={} chi={} solver={} theory={}\n",
                       granmix::version(), granmix::git_revision(), f.model.q, f.model.xs, f.model.alpha,
                       f.model.Tb, f.model.gamma, chi_description, f.solver, f.sonine ? "sonine" : "maxwellian");
    out << fmt::format("{:>8} {:>12} {:>12} {:>12} {:>9} {:>9} {:>9} {:>9}", "phi", "T_S", "T_L", "T", "T_S/T_L",
                       "chi_SS", "chi_LS", "chi_LL");
    out << (f.sonine ? fmt::format(" {:>9} {:>9}\n", "a2_S", "a2_L") : std::string("\n"));
    for (const auto& r : rows) {
      const theory::Temperatures T = r.temperatures();
      out << fmt::format("{:>8.4f} {:>12.6g} {:>12.6g} {:>12.6g} {:>9.5f} {:>9.4f} {:>9.4f} {:>9.4f}", r.phi, T[0], T[1],
                         r.T(), T[0] / T[1], r.chi.SS, r.chi.LS, r.chi.LL);
      out << (r.sonine ? fmt::format(" {:>9.5f} {:>9.5f}\n", r.sonine->cumulants[0], r.sonine->cumulants[1])
                       : std::string("\n"));
    }
  }
  write_output(f.output, out.str());
  return kExitOk;
}

}  // namespace

void register_predict(CLI::App& app, std::function<void(int)> set_exit) {
  auto flags = std::make_shared<PredictFlags>();
  CLI::App* sub = app.add_subcommand("predict", "steady-state granular temperatures from kinetic theory");
  flags->model.add_to(*sub);
  sub->add_option("--phi", flags->phi, "area fraction, (0, 1) and within the chi model's range");
  sub->add_option("--phi-range", flags->phi_range, "START:STOP:COUNT evenly spaced area fractions");
  sub->add_option("--coexistence", flags->coexistence,
                  "PHI_LIQ,PHI_SOL: T of the fluid at PHI_LIQ and of the S1 crystal at PHI_SOL, and which is hotter");
  flags->chi.add_to(*sub);
  sub->add_option("--solver", flags->solver, "newton | gsl | kinsol")->capture_default_str();
  sub->add_flag("--sonine", flags->sonine,
                "first Sonine correction (docs/kinetic-theory.md §8): T_S, T_L and a2_S, a2_L; the Maxwellian values beside them");
  sub->add_option("--format", flags->format, "json | csv | table")->capture_default_str();
  sub->add_option("--output,-o", flags->output, "write to this file (atomically) instead of stdout");
  sub->callback([flags, set_exit] { set_exit(run_guarded("predict", [&] { return run_predict(*flags); })); });
}

}  // namespace granmix::cli
