// `granmix predict`: steady-state temperatures T_S, T_L from kinetic theory
// (docs/kinetic-theory.md Eq. 14) over one phi or a phi range.
#include <fmt/format.h>

#include <iostream>
#include <memory>
#include <sstream>

#include "commands.hpp"
#include "common.hpp"
#include "granmix/theory/contact_values.hpp"
#include "granmix/theory/errors.hpp"
#include "granmix/theory/steady_state.hpp"
#include "granmix/theory/version.hpp"

namespace granmix::cli {
namespace {

struct PredictFlags {
  ModelFlags model;
  std::optional<double> phi;
  std::string phi_range;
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

int run_predict(const PredictFlags& f) {
  const theory::Mixture mixture = f.model.mixture();
  const theory::Restitution restitution = f.model.restitution();
  const theory::Driving driving = f.model.driving_model();
  theory::SolverOptions options;
  options.solver = theory::parse_solver_kind(f.solver);
  if (f.format != "json" && f.format != "csv" && f.format != "table")
    throw ParameterError("format", f.format, "{json, csv, table}");

  std::string chi_description;
  const auto chi_model = f.chi.make_model(&chi_description);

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
    if (!balance.has_steady_state(&reason)) throw std::domain_error(reason);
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
  if (chi_description == "jenkins-mancini" && mixture.contact_rule != theory::ContactRule::additive)
    parameters["chi_note"] = "jenkins-mancini is a model of additive mixtures; evaluated with additive sigma_ij";
  const nlohmann::json prov = provenance("predict", parameters);

  std::ostringstream out;
  if (f.format == "json") {
    if (rows.size() == 1 && f.phi) {
      nlohmann::json j = row_json(rows.front());
      j["provenance"] = prov;
      out << j.dump(2) << '\n';
    } else {
      nlohmann::json arr = nlohmann::json::array();
      for (const auto& r : rows) {
        nlohmann::json j = row_json(r);
        j["provenance"] = prov;
        arr.push_back(std::move(j));
      }
      out << arr.dump(2) << '\n';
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
  flags->chi.add_to(*sub);
  sub->add_option("--solver", flags->solver, "newton | gsl | kinsol")->capture_default_str();
  sub->add_option("--format", flags->format, "json | csv | table")->capture_default_str();
  sub->add_option("--output,-o", flags->output, "write to this file (atomically) instead of stdout");
  sub->callback([flags, set_exit] { set_exit(run_guarded("predict", [&] { return run_predict(*flags); })); });
}

}  // namespace granmix::cli
