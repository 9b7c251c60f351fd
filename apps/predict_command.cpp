// `granmix predict`: steady-state temperatures T_S, T_L from kinetic theory
// (docs/kinetic-theory.md Eq. 14) over one phi or a phi range.
#include <fmt/format.h>

#include <iostream>
#include <memory>
#include <sstream>

#include "commands.hpp"
#include "common.hpp"
#include "granmix/theory/coexistence.hpp"
#include "granmix/theory/contact_values.hpp"
#include "granmix/core/errors.hpp"
#include "granmix/theory/steady_state.hpp"
#include "granmix/core/version.hpp"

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
};

struct PredictRow {
  double phi;
  theory::ContactValues chi;
  theory::SteadyStateSummary summary;
};

nlohmann::json row_json(const PredictRow& r) {
  const auto& s = r.summary;
  return {{"phi", r.phi},
          {"T_S", s.T_S()},
          {"T_L", s.T_L()},
          {"T", s.mean_temperature},
          {"T_ratio", s.T_S() / s.T_L()},
          {"chi_SS", r.chi.SS},
          {"chi_LS", r.chi.LS},
          {"chi_LL", r.chi.LL},
          {"converged", s.converged},
          {"solver", theory::to_string(s.solver)},
          {"iterations", s.iterations},
          {"residual", s.residual_norm}};
}

nlohmann::json phase_json(const theory::PhaseTemperatures& p) {
  return {{"phi", p.phi},       {"T_S", p.T_S},       {"T_L", p.T_L},       {"T", p.T},
          {"chi_SS", p.chi.SS}, {"chi_LS", p.chi.LS}, {"chi_LL", p.chi.LL}, {"chi_model", p.chi_model}};
}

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
    s1 = theory::make_table_chi(theory::read_chi_table(f.chi.chi_table, "s1"), f.chi.chi_table + " (s1)");
  } else {
    if (!f.chi.chi_model.empty())
      throw ParameterError("chi-model", f.chi.chi_model, "(not with --coexistence: each phase uses its default model)");
    ChiSourceFlags source = f.chi;
    fluid = source.make_model(&fluid_name, mixture, restitution);
    source.branch = "s1";
    s1 = source.make_model(&s1_name, mixture, restitution);
  }
  const auto c = theory::predict_coexistence(mixture, restitution, driving, v[0], v[1], *fluid, *s1, options);
  nlohmann::json parameters = f.model.to_json();
  f.chi.record(parameters);
  parameters["coexistence"] = f.coexistence;
  parameters["solver"] = f.solver;
  parameters["chi_validity"] = {{"liquid", fluid->validity()}, {"crystal", s1->validity()}};
  nlohmann::json j = {{"liquid", phase_json(c.liquid)}, {"crystal", phase_json(c.crystal)},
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

  if (!f.coexistence.empty()) return run_coexistence(f, mixture, restitution, driving, options);
  std::string chi_description;
  const auto chi_model = f.chi.make_model(&chi_description, mixture, restitution);

  std::vector<double> phis;
  if (f.phi && !f.phi_range.empty()) throw ParameterError("phi", "both --phi and --phi-range", "one of them");
  if (f.phi) phis = {*f.phi};
  else if (!f.phi_range.empty()) phis = parse_range("phi-range", f.phi_range);
  else if (!f.chi.chi_table.empty()) phis = theory::table_area_fractions(*chi_model);  // the table's own phi values
  else throw ParameterError("phi", "missing", "(0, 1): give --phi X or --phi-range START:STOP:COUNT");

  std::string reason;
  auto solver = theory::make_steady_state_solver(options.solver);
  std::vector<PredictRow> rows;
  rows.reserve(phis.size());
  for (double phi : phis) {
    const theory::ContactValues chi = chi_model->evaluate(mixture, phi);
    const theory::EnergyBalance balance(mixture, phi, restitution, driving, chi);
    if (!balance.has_steady_state(&reason)) throw NoSolution(reason);
    theory::SteadyStateSummary summary = solver->solve(balance, options);
    if (!summary.converged) {
      std::cerr << "granmix predict: error: no steady state found at phi = " << format_number(phi) << ": "
                << summary.BriefReport() << '\n';
      return kExitNoSolution;
    }
    rows.push_back({phi, chi, summary});
  }

  nlohmann::json parameters = f.model.to_json();
  parameters["chi_source"] = chi_description;
  f.chi.record(parameters);
  if (f.phi) parameters["phi"] = *f.phi;
  else parameters["phi_range"] = f.phi_range;
  parameters["solver"] = f.solver;
  if (model_from_table) parameters["model_from_table"] = f.chi.chi_table;
  parameters["chi_model"] = chi_model->name();
  if (!chi_model->validity().empty()) parameters["chi_validity"] = chi_model->validity();
  if (chi_description == "jenkins-mancini" && mixture.contact_rule != theory::ContactRule::additive) {
    parameters["chi_warning"] = "jenkins-mancini is a model of additive mixtures, evaluated with additive sigma_ij; "
                                "use --chi-model lens for this non-additive mixture";
    std::cerr << "granmix predict: warning: " << parameters["chi_warning"].get<std::string>() << '\n';
  }
  const nlohmann::json prov = provenance("predict", parameters);

  std::ostringstream out;
  if (f.format == "json") {
    if (rows.size() == 1 && f.phi) {
      nlohmann::json j = row_json(rows.front());
      j["provenance"] = prov;
      out << checked_dump(j, 2) << '\n';
    } else {
      nlohmann::json arr = nlohmann::json::array();
      for (const auto& r : rows) {
        nlohmann::json j = row_json(r);
        j["provenance"] = prov;
        arr.push_back(std::move(j));
      }
      out << checked_dump(arr, 2) << '\n';
    }
  } else if (f.format == "csv") {
    out << "# " << prov.dump() << '\n';
    out << "phi,T_S,T_L,T,T_ratio,chi_SS,chi_LS,chi_LL,converged,iterations,residual\n";
    for (const auto& r : rows)
      out << fmt::format("{},{},{},{},{},{},{},{},{},{},{}\n", r.phi, r.summary.T_S(), r.summary.T_L(),
                         r.summary.mean_temperature, r.summary.T_S() / r.summary.T_L(), r.chi.SS, r.chi.LS, r.chi.LL,
                         r.summary.converged ? "true" : "false", r.summary.iterations, r.summary.residual_norm);
  } else {
    out << fmt::format("# granmix {} ({}) predict: q={} xs={} alpha={} Tb={} gamma={} chi={} solver={}\n",
                       granmix::version(), granmix::git_revision(), f.model.q, f.model.xs, f.model.alpha,
                       f.model.Tb, f.model.gamma, chi_description, f.solver);
    out << fmt::format("{:>8} {:>12} {:>12} {:>12} {:>9} {:>9} {:>9} {:>9}\n", "phi", "T_S", "T_L", "T", "T_S/T_L",
                       "chi_SS", "chi_LS", "chi_LL");
    for (const auto& r : rows)
      out << fmt::format("{:>8.4f} {:>12.6g} {:>12.6g} {:>12.6g} {:>9.5f} {:>9.4f} {:>9.4f} {:>9.4f}\n", r.phi,
                         r.summary.T_S(), r.summary.T_L(), r.summary.mean_temperature,
                         r.summary.T_S() / r.summary.T_L(), r.chi.SS, r.chi.LS, r.chi.LL);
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
  sub->add_option("--format", flags->format, "json | csv | table")->capture_default_str();
  sub->add_option("--output,-o", flags->output, "write to this file (atomically) instead of stdout");
  sub->callback([flags, set_exit] { set_exit(run_guarded("predict", [&] { return run_predict(*flags); })); });
}

}  // namespace granmix::cli
