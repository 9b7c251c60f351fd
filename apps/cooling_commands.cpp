// `granmix hcs` (homogeneous cooling state, docs Eqs. 23-25) and
// `granmix relax` (CVODE transient after a change of driving, Eq. 14).
#include <fmt/format.h>

#include <sstream>

#include "commands.hpp"
#include "common.hpp"
#include "granmix/core/errors.hpp"
#include "granmix/theory/sonine.hpp"
#include "granmix/theory/steady_state.hpp"
#include "granmix/theory/transient.hpp"

namespace granmix::cli {
namespace {

struct CoolingFlags {
  ModelFlags model;
  ChiSourceFlags chi;
  double phi = 0.1;
  // relax only: the driving before t = 0 (the system starts in its steady state)
  std::optional<double> from_Tb;
  std::optional<double> from_gamma;
  std::string times = "0:10:11";
  std::string output;
  std::string format;   // hcs: json | table (default json); relax: csv | json | table (default csv)
  bool sonine = false;  // hcs only
};

int run_hcs(const CoolingFlags& f) {
  // The homogeneous cooling state has no bath: bath flags would be silently ignored.
  for (const char* flag : {"gamma", "Tb", "driving"})
    if (f.model.given(flag))
      throw ParameterError(flag, "given", "(none: hcs is free cooling without a bath; use predict or relax for a bath)");
  const theory::Mixture mixture = f.model.mixture();
  std::string chi_description;
  const auto chi_model = f.chi.make_model(&chi_description, mixture, f.model.restitution());
  const theory::ContactValues chi = chi_model->evaluate(mixture, f.phi);
  const std::string caveat = warn_chi_caveat("hcs", *chi_model, mixture, f.phi);
  theory::Driving none = f.model.driving_model();
  none.gamma = 0.0;
  const theory::EnergyBalance balance(mixture, f.phi, f.model.restitution(), none, chi);
  const theory::CoolingState state = theory::homogeneous_cooling_state(balance);
  nlohmann::json parameters = f.model.to_json();
  parameters["phi"] = f.phi;
  f.chi.record(parameters);
  parameters["chi_model"] = chi_model->name();
  parameters["chi_validity"] = chi_model->validity();
  if (!caveat.empty()) parameters["chi_warning"] = caveat;
  nlohmann::json j = {{"phi", f.phi},
                      {"T_ratio", state.temperature_ratio},
                      {"cooling_coefficient", state.cooling_coefficient},
                      {"haff_law", "T_L(t) = T_L(0) / (1 + cooling_coefficient sqrt(T_L(0)) t / 2)^2"},
                      {"chi_SS", chi.SS},
                      {"chi_LS", chi.LS},
                      {"chi_LL", chi.LL},
                      {"provenance", provenance("hcs", parameters)}};
  j["theory"] = f.sonine ? "sonine" : "maxwellian";
  j["provenance"]["parameters"]["theory"] = j["theory"];
  if (f.sonine) {
    // First Sonine correction, docs/kinetic-theory.md Eqs. (36-37); the Maxwellian values beside it.
    const theory::SonineCoolingState s = theory::sonine_homogeneous_cooling_state(balance);
    j["maxwellian"] = {{"T_ratio", j["T_ratio"]}, {"cooling_coefficient", j["cooling_coefficient"]}};
    j["T_ratio"] = s.temperature_ratio;
    j["cooling_coefficient"] = s.cooling_coefficient;
    j["a2_S"] = s.cumulants[0];
    j["a2_L"] = s.cumulants[1];
  }
  write_output(f.output, render_result(j, f.format, "hcs"));
  return kExitOk;
}

int run_relax(const CoolingFlags& f) {
  const theory::Mixture mixture = f.model.mixture();
  const theory::Restitution restitution = f.model.restitution();
  std::string chi_description;
  const auto chi_model = f.chi.make_model(&chi_description, mixture, f.model.restitution());
  if (f.format != "csv" && f.format != "json" && f.format != "table")
    throw ParameterError("format", f.format, "{csv, json, table}");
  const theory::ContactValues chi = chi_model->evaluate(mixture, f.phi);
  const std::string caveat = warn_chi_caveat("relax", *chi_model, mixture, f.phi);
  const theory::Driving after = f.model.driving_model();
  theory::Driving before = after;
  if (f.from_Tb) before.bath_temperature = *f.from_Tb;
  if (f.from_gamma) before.gamma = *f.from_gamma;
  before.validate();
  const theory::EnergyBalance old_balance(mixture, f.phi, restitution, before, chi);
  const theory::EnergyBalance new_balance(mixture, f.phi, restitution, after, chi);
  const auto start = theory::steady_state_temperatures(old_balance);
  if (!start.converged()) throw NoSolution("initial steady state: " + start.BriefReport());
  const std::vector<double> times = parse_range("times", f.times);
  const auto history = theory::integrate_temperatures(new_balance, start.temperatures, times);
  if (!history.success) throw NoSolution(history.message);
  nlohmann::json parameters = f.model.to_json();
  parameters["phi"] = f.phi;
  parameters["from_Tb"] = before.bath_temperature;
  parameters["from_gamma"] = before.gamma;
  parameters["times"] = f.times;
  f.chi.record(parameters);
  // The contact values the whole relaxation used (one phi), as hcs records them.
  parameters["chi_model"] = chi_model->name();
  parameters["chi_validity"] = chi_model->validity();
  if (!caveat.empty()) parameters["chi_warning"] = caveat;
  parameters.update({{"chi_SS", chi.SS}, {"chi_LS", chi.LS}, {"chi_LL", chi.LL}});
  const double xs = mixture.number_fraction(theory::kSmall);
  std::vector<double> TS, TL, T;
  for (const auto& Tk : history.temperatures)
    TS.push_back(Tk[0]), TL.push_back(Tk[1]), T.push_back(xs * Tk[0] + (1 - xs) * Tk[1]);
  std::ostringstream out;
  if (f.format == "json") {
    const nlohmann::json j = {{"t", history.times}, {"T_S", TS}, {"T_L", TL}, {"T", T},
                              {"provenance", provenance("relax", parameters)}};
    out << checked_dump(j, 2) << '\n';
  } else {
    const bool csv = f.format == "csv";
    out << "# " << provenance("relax", parameters).dump() << '\n'
        << (csv ? "t,T_S,T_L,T\n" : fmt::format("{:>12} {:>14} {:>14} {:>14}\n", "t", "T_S", "T_L", "T"));
    for (size_t k = 0; k < history.times.size(); ++k)
      out << (csv ? fmt::format("{},{},{},{}\n", history.times[k], TS[k], TL[k], T[k])
                  : fmt::format("{:>12.6g} {:>14.8g} {:>14.8g} {:>14.8g}\n", history.times[k], TS[k], TL[k], T[k]));
  }
  write_output(f.output, out.str());
  return kExitOk;
}

}  // namespace

void register_cooling(CLI::App& app, std::function<void(int)> set_exit) {
  auto hcs = std::make_shared<CoolingFlags>();
  CLI::App* sub = app.add_subcommand("hcs", "homogeneous cooling state (no bath): T_S/T_L and Haff's law");
  hcs->model.add_to(*sub);
  hcs->chi.add_to(*sub);
  sub->add_option("--phi", hcs->phi, "area fraction")->capture_default_str();
  sub->add_flag("--sonine", hcs->sonine, "first Sonine correction (docs/kinetic-theory.md §8): T_S/T_L and a2_S, a2_L");
  sub->add_option("--output,-o", hcs->output, "write to this file (atomically) instead of stdout");
  hcs->format = "json";
  add_result_format(*sub, hcs->format);
  sub->callback([hcs, set_exit] { set_exit(run_guarded("hcs", [&] { return run_hcs(*hcs); })); });

  auto relax = std::make_shared<CoolingFlags>();
  CLI::App* rsub = app.add_subcommand("relax", "transient T_i(t) after a change of the bath (CVODE)");
  relax->model.add_to(*rsub);
  relax->chi.add_to(*rsub);
  rsub->add_option("--phi", relax->phi, "area fraction")->capture_default_str();
  rsub->add_option("--from-Tb", relax->from_Tb, "bath temperature before t = 0 (default --Tb)");
  rsub->add_option("--from-gamma", relax->from_gamma, "friction before t = 0 (default --gamma)");
  rsub->add_option("--times", relax->times, "output times START:STOP:COUNT")->capture_default_str();
  rsub->add_option("--output,-o", relax->output, "write to this file (atomically) instead of stdout");
  relax->format = "csv";
  rsub->add_option("--format", relax->format, "csv | json | table")->capture_default_str();
  rsub->callback([relax, set_exit] { set_exit(run_guarded("relax", [&] { return run_relax(*relax); })); });
}

}  // namespace granmix::cli
