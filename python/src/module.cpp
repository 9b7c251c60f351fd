// pybind11 bindings of granmix (docs: docs/kinetic-theory.md, docs/sampler.md,
// docs/fitting.md). NumPy arrays of a Configuration view its memory (no copy).
#include <pybind11/numpy.h>

#include <algorithm>
#include <cmath>
#include <pybind11/pybind11.h>

#include <mutex>
#include <set>
#include <stdexcept>
#include <pybind11/stl.h>

#include <stdexcept>

#include "granmix/fitting/chi_fit.hpp"
#include "granmix/fitting/profile_fit.hpp"
#include "granmix/fitting/temperature.hpp"
#include "granmix/sim/dsmc.hpp"
#include "granmix/sim/initial_states.hpp"
#include "granmix/sim/sampler.hpp"
#include "granmix/theory/coexistence.hpp"
#include "granmix/workflows/chi_table.hpp"
#include "granmix/workflows/diagnostics.hpp"
#include "granmix/workflows/records.hpp"
#include "granmix/workflows/run_directory.hpp"
#include "granmix/workflows/start.hpp"
#include "granmix/theory/prediction.hpp"
#include "granmix/theory/contact_values.hpp"
#include "granmix/core/errors.hpp"
#include "granmix/core/files.hpp"
#include "granmix/theory/sonine.hpp"
#include "granmix/theory/steady_state.hpp"
#include "granmix/theory/transient.hpp"
#include "granmix/core/version.hpp"

namespace py = pybind11;
using namespace granmix;

namespace {

// Three numbers per pair (SS, LS, LL) from a Python value: one number for all three, or a sequence
// of three. Anything else is a ParameterError naming the argument (not pybind's "Unable to cast").
std::array<double, 3> per_pair(const py::object& value, const char* name, bool one_number_allowed) {
  if (one_number_allowed && (py::isinstance<py::float_>(value) || py::isinstance<py::int_>(value))) {
    const double a = value.cast<double>();
    return {a, a, a};
  }
  try {
    if (!py::isinstance<py::str>(value) && py::isinstance<py::sequence>(value) && py::len(value) == 3)
      return value.cast<std::array<double, 3>>();
  } catch (const py::cast_error&) {
  }
  throw ParameterError(name, py::repr(value).cast<std::string>(),
                       one_number_allowed ? "one number or three (SS, LS, LL)" : "three numbers (SS, LS, LL) or a ContactValues");
}
// Refuses a second concurrent use of one C++ object from Python threads (its run()
// releases the GIL): a clear error instead of two threads mutating one engine.
class ExclusiveUse {
 public:
  ExclusiveUse(const void* object, const char* what) : object_(object) {
    std::lock_guard<std::mutex> lock(mutex());
    if (!busy().insert(object).second)
      throw std::runtime_error(std::string(what) + " is already running on this object in another thread");
  }
  ~ExclusiveUse() {
    std::lock_guard<std::mutex> lock(mutex());
    busy().erase(object_);
  }
  ExclusiveUse(const ExclusiveUse&) = delete;
  ExclusiveUse& operator=(const ExclusiveUse&) = delete;

 private:
  static std::mutex& mutex() {
    static std::mutex m;
    return m;
  }
  static std::set<const void*>& busy() {
    static std::set<const void*> s;
    return s;
  }
  const void* object_;
};
// A summary.json record (workflows/records.hpp) as Python values: <key> with <key>_err
// becomes {mean, error} (results.py makes it an Estimate); everything else as it is.
py::dict summary_dict(const nlohmann::json& j) {
  const py::dict flat = py::module_::import("json").attr("loads")(j.dump());
  py::dict d;
  for (auto item : flat) {
    const std::string key = py::str(item.first);
    if (key.size() > 4 && key.compare(key.size() - 4, 4, "_err") == 0 && j.contains(key.substr(0, key.size() - 4)))
      continue;
    if (j.contains(key + "_err") && j[key].is_number() && j[key + "_err"].is_number())
      d[py::str(key)] = py::dict(py::arg("mean") = item.second, py::arg("error") = flat[py::str(key + "_err")]);
    else
      d[py::str(key)] = item.second;
  }
  return d;
}

}  // namespace

namespace {

// A NumPy view of a std::vector owned by `owner` (kept alive by the array).
template <class T>
py::array_t<T> view(std::vector<T>& v, py::handle owner) {
  return py::array_t<T>({static_cast<py::ssize_t>(v.size())}, {static_cast<py::ssize_t>(sizeof(T))}, v.data(), owner);
}

template <class T>
std::vector<T> to_vector(const py::array_t<T, py::array::c_style | py::array::forcecast>& a) {
  return std::vector<T>(a.data(), a.data() + a.size());
}

// One number per point of a prediction, as a NumPy array (a copy: the Prediction stays immutable).
template <class F>
py::array_t<double> per_point(const granmix::theory::Prediction& p, F value) {
  py::array_t<double> out(static_cast<py::ssize_t>(p.points.size()));
  auto w = out.mutable_unchecked<1>();
  for (std::size_t k = 0; k < p.points.size(); ++k) w(static_cast<py::ssize_t>(k)) = value(p.points[k]);
  return out;
}


}  // namespace

// A SampleResult's dict: summary.json's numbers (`j`, built by the one function the CLI uses),
// the time series as an array, the warnings by key, the profiles.
py::dict sample_result_dict(const nlohmann::json& j, const sim::SampleResult& r) {
  // summary.json's numbers, built by the one function the CLI uses
  // (workflows/records.hpp): <key> and <key>_err become {mean, error}.
  py::dict d = summary_dict(j);
  py::array_t<double> series({static_cast<py::ssize_t>(r.series.size()), py::ssize_t{8}});
  auto w = series.mutable_unchecked<2>();
  for (size_t k = 0; k < r.series.size(); ++k) {
    const auto& row = r.series[k];
    w(k, 0) = row.t, w(k, 1) = row.T_S, w(k, 2) = row.T_L, w(k, 3) = row.T, w(k, 4) = row.q4, w(k, 5) = row.F_S1;
    w(k, 6) = row.T_S_time_average, w(k, 7) = row.T_L_time_average;
  }
  d["series"] = series;  // columns t, T_S, T_L, T, q4, F_S1, T_S_time_average, T_L_time_average
  // The same warnings, also gathered as key -> message.
  py::dict warnings;
  for (const char* key : workflows::kDiagnosticKeys)
    if (j.contains(key)) warnings[key] = j[key].get<std::string>();
  d["warnings"] = warnings;
  d["profiles"] = py::dict(py::arg("x") = r.profiles.x, py::arg("phi") = r.profiles.phi,
                           py::arg("x_S") = r.profiles.x_S, py::arg("q4") = r.profiles.q4,
                           py::arg("T_S") = r.profiles.T_S, py::arg("T_L") = r.profiles.T_L);
  return d;
}

// Runs `sampler` to its end (the GIL released) and writes its results into `dir`, as `granmix
// sample --out` does; the directory's notes become Python warnings.
py::dict run_in(const workflows::RunDirectory& dir, sim::Sampler& sampler) {
  sim::SampleResult r;
  {
    py::gil_scoped_release release;
    r = sampler.run();
  }
  const nlohmann::json j = workflows::run_summary(r, sampler.simulation().model(), dir.record());
  for (const auto& note : dir.write_results(r, sampler.simulation(), j))
    if (PyErr_WarnEx(PyExc_UserWarning, note.c_str(), 1) != 0) throw py::error_already_set();
  return sample_result_dict(j, r);
}

void bind_workflows(py::module_& m);  // workflows_bindings.cpp

PYBIND11_MODULE(_granmix, m) {
  m.doc() = "granmix C++ core (see the granmix package docstring)";
  m.attr("__version__") = granmix::version();
  m.def("git_revision", &granmix::git_revision, "git commit of the granmix build");

  // ---- errors: the same messages as the CLI (which adds the flag's dashes) ----
  // Deliberately leaked: destroying them after the interpreter has shut down would crash.
  static auto& parameter_error = *new py::exception<ParameterError>(m, "ParameterError", PyExc_ValueError);
  static auto& input_error = *new py::exception<InputError>(m, "InputError", PyExc_ValueError);
  static auto& file_error = *new py::exception<FileError>(m, "FileError", PyExc_OSError);
  static auto& no_solution = *new py::exception<NoSolution>(m, "NoSolution", PyExc_RuntimeError);
  // A run that failed is a NoSolution too (core/errors.hpp), so `except NoSolution` catches both.
  static auto& simulation_error = *new py::exception<sim::SimulationError>(m, "SimulationError", no_solution.ptr());
  m.attr("NoSteadyState") = no_solution;  // the name of granmix <= 0.1 for the same class
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const ParameterError& e) {
      // The parameter as Python spells it: the CLI's --sample-interval is sample_interval here.
      std::string message = e.what();
      const std::string& name = e.parameter();
      if (message.rfind(name, 0) == 0) {
        std::string python_name = name;
        std::replace(python_name.begin(), python_name.end(), '-', '_');
        message.replace(0, name.size(), python_name);
      }
      PyErr_SetString(parameter_error.ptr(), message.c_str());
    } catch (const InputError& e) {
      PyErr_SetString(input_error.ptr(), e.what());
    } catch (const FileError& e) {
      PyErr_SetString(file_error.ptr(), e.what());
    } catch (const sim::SimulationError& e) {
      PyErr_SetString(simulation_error.ptr(), e.what());
    } catch (const NoSolution& e) {
      PyErr_SetString(no_solution.ptr(), e.what());
    }
  });

  // ---- theory ----
  using namespace granmix::theory;
  py::enum_<ContactRule>(m, "ContactRule")
      .value("geometric", ContactRule::geometric)
      .value("additive", ContactRule::additive)
      .value("explicit_value", ContactRule::explicit_value);
  py::enum_<DrivingModel>(m, "DrivingModel")
      .value("langevin", DrivingModel::langevin)
      .value("white_noise", DrivingModel::white_noise);
  py::enum_<SolverKind>(m, "SolverKind")
      .value("newton", SolverKind::newton)
      .value("gsl", SolverKind::gsl)
      .value("kinsol", SolverKind::kinsol);

  py::class_<Mixture>(m, "Mixture", "Binary disk mixture (Eqs. 1-2): q = sigma_S/sigma_L, x_S, m_S/m_L (default q^2).")
      .def(py::init([](double q, double xs, std::optional<double> mass_ratio, ContactRule rule, double sigma_ls) {
             Mixture mix;
             mix.size_ratio = q;
             mix.small_fraction = xs;
             mix.mass_ratio = mass_ratio;
             mix.contact_rule = rule;
             mix.explicit_sigma_LS = sigma_ls;
             mix.validate();
             return mix;
           }),
           py::arg("q") = 0.476, py::arg("xs") = 0.5, py::arg("mass_ratio") = py::none(),
           py::arg("contact_rule") = ContactRule::geometric, py::arg("sigma_ls") = 0.0)
      .def_readwrite("size_ratio", &Mixture::size_ratio)
      .def_readwrite("small_fraction", &Mixture::small_fraction)
      .def_property_readonly("q", [](const Mixture& m) { return m.size_ratio; }, "size_ratio, as the constructor names it")
      .def_property_readonly("xs", [](const Mixture& m) { return m.small_fraction; }, "small_fraction, as the constructor names it")
      .def("__repr__", [](const Mixture& m) {
        return "Mixture(q=" + format_number(m.size_ratio) + ", xs=" + format_number(m.small_fraction) + ", sigma_LS=" +
               format_number(m.contact_distance(kSmall, kLarge)) + ", mass_ratio=" + format_number(m.mass(kSmall)) + ")";
      })
      .def("diameter", &Mixture::diameter, py::arg("species"))
      .def("mass", &Mixture::mass, py::arg("species"))
      .def("contact_distance", &Mixture::contact_distance, py::arg("i"), py::arg("j"), "sigma_ij, Eq. (1)")
      .def("number_density", &Mixture::number_density, py::arg("phi"), "n = 4 phi / (pi sum x_i sigma_i^2), Eq. (2)");
  py::class_<Restitution>(m, "Restitution", "Normal restitution per pair (Eq. 3), each in (0, 1].")
      .def(py::init([](double alpha, std::optional<double> ss, std::optional<double> ls, std::optional<double> ll) {
             Restitution r{ss.value_or(alpha), ls.value_or(alpha), ll.value_or(alpha)};
             r.validate();
             return r;
           }),
           py::arg("alpha") = 0.94, py::arg("SS") = py::none(), py::arg("LS") = py::none(), py::arg("LL") = py::none())
      .def_readwrite("SS", &Restitution::SS)
      .def_readwrite("LS", &Restitution::LS)
      .def_readwrite("LL", &Restitution::LL);
  py::class_<Driving>(m, "Driving",
                      "Bath (Eq. 4 Langevin, Eq. 5 white noise): gamma >= 0, T_b > 0; delta > 0: the Delta model "
                      "(Eq. 40, every collision adds 2 Delta to the normal relative velocity; `granmix --driving delta`), "
                      "on top of the bath (gamma >= 0).")
      .def(py::init([](double gamma, double Tb, DrivingModel model, double delta) {
             Driving d{model, gamma, Tb, delta};
             d.validate();
             return d;
           }),
           py::arg("gamma") = 1.0, py::arg("Tb") = 25.0, py::arg("model") = DrivingModel::langevin,
           py::arg("delta") = 0.0)
      .def_readwrite("gamma", &Driving::gamma)
      .def_readwrite("bath_temperature", &Driving::bath_temperature)
      .def_property_readonly("Tb", [](const Driving& d) { return d.bath_temperature; }, "bath_temperature, as the constructor names it")
      .def_readwrite("model", &Driving::model)
      .def_readwrite("delta", &Driving::delta)
      .def("__repr__", [](const Driving& d) {
        return "Driving(gamma=" + format_number(d.gamma) + ", Tb=" + format_number(d.bath_temperature) + ", model=" +
               to_string(d.model) + (d.delta > 0 ? ", delta=" + format_number(d.delta) : std::string()) + ")";
      });
  py::class_<ContactValues>(m, "ContactValues", "chi_SS, chi_LS, chi_LL (each >= 0).")
      .def(py::init([](double SS, double LS, double LL) {
             ContactValues c{SS, LS, LL};
             c.validate();
             return c;
           }),
           py::arg("SS") = 1.0, py::arg("LS") = 1.0, py::arg("LL") = 1.0)
      .def_readwrite("SS", &ContactValues::SS)
      .def_readwrite("LS", &ContactValues::LS)
      .def_readwrite("LL", &ContactValues::LL)
      .def("__repr__", [](const ContactValues& c) {
        return "ContactValues(SS=" + format_number(c.SS) + ", LS=" + format_number(c.LS) + ", LL=" + format_number(c.LL) + ")";
      });

  py::class_<EnergyBalance>(m, "EnergyBalance", "One state point of Eq. (14): dT_i/dt = P_i - sum_j Gamma_ij.")
      .def(py::init<const Mixture&, double, const Restitution&, const Driving&, const ContactValues&>(),
           py::arg("mixture"), py::arg("phi"), py::arg("restitution"), py::arg("driving"), py::arg("chi"))
      .def("time_derivative", &EnergyBalance::time_derivative, py::arg("T"), "F_i = dT_i/dt at T = (T_S, T_L), Eq. (14)")
      .def("jacobian", &EnergyBalance::jacobian, py::arg("T"), "dF_i/dT_k, Eq. (15)")
      .def("collisional_loss_rate",
           py::overload_cast<int, int, const Temperatures&>(&EnergyBalance::collisional_loss_rate, py::const_),
           py::arg("i"), py::arg("j"), py::arg("T"), "Gamma_ij, Eq. (12)")
      .def("collision_frequency", &EnergyBalance::collision_frequency, py::arg("i"), py::arg("j"), py::arg("T"), "Eq. (9)")
      .def("energy_loss_per_collision", &EnergyBalance::energy_loss_per_collision, py::arg("i"), py::arg("j"), py::arg("T"),
           "Gamma_ij / omega_ij: energy one i particle loses per collision with a j particle, Eq. (38)")
      .def("cooling_rate", &EnergyBalance::cooling_rate, py::arg("i"), py::arg("T"), "zeta_i = sum_j Gamma_ij / T_i, Eq. (38)")
      .def("pressure", &EnergyBalance::pressure, py::arg("T"), "Enskog pressure, Eq. (39)")
      .def("compressibility_factor", &EnergyBalance::compressibility_factor, py::arg("T"),
           "Z = P / (n T), T = x_S T_S + x_L T_L, Eq. (39)");
  py::class_<SonineBalance>(m, "SonineBalance", "Collision moments with the first Sonine correction (docs §8, Eq. 32).")
      .def(py::init<const EnergyBalance&>(), py::arg("balance"))
      .def("collision_frequency", &SonineBalance::collision_frequency, py::arg("i"), py::arg("j"), py::arg("T"), py::arg("a"))
      .def("collisional_loss_rate", &SonineBalance::collisional_loss_rate, py::arg("i"), py::arg("j"), py::arg("T"),
           py::arg("a"), "Gamma_ij = -(m_i/2) d<v^2>_i/dt|_j at cumulants a = (a2_S, a2_L)")
      .def("fourth_moment_rate", &SonineBalance::fourth_moment_rate, py::arg("i"), py::arg("j"), py::arg("T"), py::arg("a"))
      .def("stationary_cumulants", &SonineBalance::stationary_cumulants, py::arg("T"), py::arg("cooling_state") = false,
           "a_i making the fourth-moment balances stationary at T, Eqs. (34), (36)")
      .def("time_derivative", &SonineBalance::time_derivative, py::arg("T"), py::arg("a"));

  py::class_<SteadyStateSummary>(m, "SteadyStateSummary",
                                 "How a steady-state solve of Eq. (14) ended: temperatures (energy units), "
                                 "termination ('converged', 'no_convergence', 'failure'), iterations, residual")
      .def_property_readonly("converged", &SteadyStateSummary::converged)
      .def_property_readonly("termination", [](const SteadyStateSummary& s) { return to_string(s.termination); })
      .def_readonly("temperatures", &SteadyStateSummary::temperatures)
      .def_readonly("mean_temperature", &SteadyStateSummary::mean_temperature)
      .def_property_readonly("T", [](const SteadyStateSummary& s) { return s.mean_temperature; },
                             "mean_temperature, as `granmix predict` names it")
      .def_readonly("iterations", &SteadyStateSummary::iterations)
      .def_readonly("residual_norm", &SteadyStateSummary::residual_norm)
      .def_property_readonly("residual", [](const SteadyStateSummary& s) { return s.residual_norm; },
                             "residual_norm, as `granmix predict` names it")
      .def_readonly("message", &SteadyStateSummary::message)
      .def_property_readonly("T_S", &SteadyStateSummary::T_S)
      .def_property_readonly("T_L", &SteadyStateSummary::T_L)
      .def("brief_report", &SteadyStateSummary::BriefReport);
  m.def(
      "steady_state",
      [](const EnergyBalance& b, SolverKind solver) {
        SolverOptions o;
        o.solver = solver;
        const SteadyStateSummary s = steady_state_temperatures(b, o);
        if (!s.converged()) throw NoSolution("no steady state: " + s.BriefReport());
        return s;
      },
      py::arg("balance"), py::arg("solver") = SolverKind::newton,
      "Steady-state T_S, T_L of Eq. (14) (temperatures in epsilon). Raises NoSteadyState if none exists or the "
      "solver fails.");

  py::class_<ContactValueModel, std::shared_ptr<ContactValueModel>>(
      m, "ContactValueModel", "A chi_ij(phi) model (docs/kinetic-theory.md §4): evaluate(mixture, phi), validity()")
      .def("evaluate", &ContactValueModel::evaluate, py::arg("mixture"), py::arg("phi"), "chi_ij at phi (Eqs. 18-21)")
      .def("name", &ContactValueModel::name)
      .def("validity", &ContactValueModel::validity, "what the model describes and where it was validated")
      .def("min_area_fraction", &ContactValueModel::min_area_fraction, py::arg("mixture"))
      .def("max_area_fraction", &ContactValueModel::max_area_fraction, py::arg("mixture"))
      .def("__repr__", [](const ContactValueModel& c) { return "<granmix.ContactValueModel '" + c.name() + "'>"; });
  m.def("lens_fluid", [] { return std::shared_ptr<ContactValueModel>(make_lens_fluid_chi()); },
        "fluid contact values of (non-)additive binary disks, exact to second order (docs Eqs. 26-28); the default fluid model");
  m.def("s1_cell", [](const Restitution& r) { return std::shared_ptr<ContactValueModel>(make_s1_cell_chi(r)); },
        py::arg("restitution") = Restitution::uniform(1.0),
        "S1 crystal contact values, bond free-volume theory with its inelastic factor (docs Eqs. 29-31); the default S1 model");
  m.def("chi_model",
        [](const std::string& name, const Restitution& r) { return std::shared_ptr<ContactValueModel>(make_chi_model(name, r)); },
        py::arg("name"), py::arg("restitution") = Restitution::uniform(1.0),
        "a chi model by its CLI name: lens, henderson, jenkins-mancini, s1-cell");
  m.def("default_chi",
        [](const std::string& branch, const Mixture& mix, const Restitution& r) {
          return std::shared_ptr<ContactValueModel>(make_default_chi(parse_phase(branch), mix, r));
        },
        py::arg("branch"), py::arg("mixture"), py::arg("restitution") = Restitution::uniform(1.0),
        "the default chi model of a branch ('fluid' or 's1'), as granmix predict picks it");
  py::class_<PhaseTemperatures>(m, "PhaseTemperatures", "T_S, T_L, T (energy units) of one phase at its phi and chi")
      .def_readonly("phi", &PhaseTemperatures::phi)
      .def_readonly("chi", &PhaseTemperatures::chi)
      .def_readonly("T_S", &PhaseTemperatures::T_S)
      .def_readonly("T_L", &PhaseTemperatures::T_L)
      .def_readonly("T", &PhaseTemperatures::T)
      .def_readonly("chi_model", &PhaseTemperatures::chi_model)
      .def_readonly("chi_warning", &PhaseTemperatures::chi_warning,
                    "where the chi model was not validated for this phase's phi and mixture (\"\" where it was)")
      .def("to_dict", [](const PhaseTemperatures& p) { return summary_dict(workflows::phase_record(p)); },
           "the phase as `granmix predict --coexistence` writes it in its JSON (same keys, same numbers)")
      .def("__repr__", [](const PhaseTemperatures& p) {
        return "<granmix.PhaseTemperatures phi = " + format_number(p.phi) + ": T_S = " + format_number(p.T_S) +
               ", T_L = " + format_number(p.T_L) + ", T = " + format_number(p.T) + " (" + p.chi_model + ")>";
      });
  py::class_<CoexistencePrediction>(m, "CoexistencePrediction",
                                    "Theory-only coexistence (docs/coexistence.md §4): liquid, crystal, difference "
                                    "= T_crystal - T_liquid, hotter")
      .def_readonly("liquid", &CoexistencePrediction::liquid)
      .def_readonly("crystal", &CoexistencePrediction::crystal)
      .def_readonly("difference", &CoexistencePrediction::difference)
      .def_readonly("hotter", &CoexistencePrediction::hotter)
      .def("to_dict",
           [](const CoexistencePrediction& c) {
             return summary_dict({{"liquid", workflows::phase_record(c.liquid)},
                                  {"crystal", workflows::phase_record(c.crystal)},
                                  {"difference", c.difference},
                                  {"hotter", c.hotter}});
           },
           "`granmix predict --coexistence`'s JSON without its provenance (same keys, same numbers)")
      .def("__repr__", [](const CoexistencePrediction& c) {
        return "<granmix.CoexistencePrediction T_crystal - T_liquid = " + format_number(c.difference) + ": the " +
               c.hotter + " is hotter>";
      });
  m.def(
      "predict_coexistence",
      [](const Mixture& mix, const Restitution& r, const Driving& d, double phi_liq, double phi_sol,
         std::shared_ptr<ContactValueModel> fluid_chi, std::shared_ptr<ContactValueModel> s1_chi) {
        if (!fluid_chi) fluid_chi.reset(make_default_chi(Phase::fluid, mix, r).release());
        if (!s1_chi) s1_chi.reset(make_default_chi(Phase::s1, mix, r).release());
        return predict_coexistence(mix, r, d, phi_liq, phi_sol, *fluid_chi, *s1_chi);
      },
      py::arg("mixture"), py::arg("restitution"), py::arg("driving"), py::arg("phi_liq"), py::arg("phi_sol"),
      py::arg("fluid_chi") = nullptr, py::arg("s1_chi") = nullptr,
      "theory-only T_S, T_L, T of the fluid at phi_liq and the S1 crystal at phi_sol (docs/coexistence.md §4); "
      ".difference = T_crystal - T_liquid. chi from the default models, or fluid_chi / s1_chi (e.g. "
      "read_chi_table(path, 'fluid') and read_chi_table(path, 's1'): `granmix predict --coexistence --chi-table`; "
      "a table made with another model raises InputError)");
  py::class_<PredictedPoint>(m, "PredictedPoint", "one area fraction of a Prediction")
      .def_readonly("phi", &PredictedPoint::phi)
      .def_readonly("chi", &PredictedPoint::chi, "chi_ij used (collision route, dimensionless)")
      .def_readonly("chi_warning", &PredictedPoint::chi_warning,
                    "where the chi model was not validated for this phi and mixture (\"\" where it was)")
      .def_readonly("maxwellian", &PredictedPoint::maxwellian, "the zeroth-order solve (Eq. 14)")
      .def_readonly("sonine", &PredictedPoint::sonine, "the Sonine solve (Eqs. 34-35), or None")
      .def_property_readonly("T_S", &PredictedPoint::T_S, "T_S (energy units; Sonine's when computed)")
      .def_property_readonly("T_L", &PredictedPoint::T_L)
      .def_property_readonly("T", &PredictedPoint::T, "x_S T_S + x_L T_L")
      .def_readonly("Z", &PredictedPoint::compressibility_factor, "compressibility factor p/(n T), Eq. 38")
      .def_readonly("collision_frequency", &PredictedPoint::collision_frequency,
                    "omega_ij per particle of i with j, [i][j], 1/time (Eq. 9)")
      .def_readonly("energy_loss_per_collision", &PredictedPoint::energy_loss_per_collision, "[i][j], energy")
      .def_readonly("cooling_rate", &PredictedPoint::cooling_rate, "[S, L], 1/time (Eq. 39)")
      .def_property_readonly("converged", &PredictedPoint::converged)
      .def_property_readonly("termination", [](const PredictedPoint& p) { return to_string(p.termination()); })
      .def("to_dict", [](const PredictedPoint& p) { return summary_dict(workflows::prediction_record(p)); },
           "the point as `granmix predict` writes it in its JSON: collision_frequency and energy_loss_per_collision "
           "per ordered pair {SS, SL, LS, LL}, cooling_rate {S, L}, solver, iterations, residual (same keys, same numbers)")
      .def("__repr__", &PredictedPoint::BriefReport);
  py::class_<Prediction>(m, "Prediction",
                         "T_S, T_L over area fractions (granmix.predict): NumPy arrays, one entry per phi given")
      .def_property_readonly("phi", [](const Prediction& p) { return per_point(p, [](const PredictedPoint& q) { return q.phi; }); })
      .def_property_readonly(
          "chi_warnings",
          [](const Prediction& p) {
            std::vector<std::string> w;
            for (const auto& q : p.points) w.push_back(q.chi_warning);
            return w;
          },
          "per point, where the chi model was not validated (\"\" where it was); granmix predict prints them")
      .def_property_readonly("T_S", [](const Prediction& p) { return per_point(p, [](const PredictedPoint& q) { return q.T_S(); }); },
                             "energy units (Sonine's with sonine=True)")
      .def_property_readonly("T_L", [](const Prediction& p) { return per_point(p, [](const PredictedPoint& q) { return q.T_L(); }); })
      .def_property_readonly("T", [](const Prediction& p) { return per_point(p, [](const PredictedPoint& q) { return q.T(); }); },
                             "x_S T_S + x_L T_L")
      .def_property_readonly("T_ratio", [](const Prediction& p) {
        return per_point(p, [](const PredictedPoint& q) { return q.T_S() / q.T_L(); });
      })
      .def_property_readonly("chi_SS", [](const Prediction& p) { return per_point(p, [](const PredictedPoint& q) { return q.chi.SS; }); })
      .def_property_readonly("chi_LS", [](const Prediction& p) { return per_point(p, [](const PredictedPoint& q) { return q.chi.LS; }); })
      .def_property_readonly("chi_LL", [](const Prediction& p) { return per_point(p, [](const PredictedPoint& q) { return q.chi.LL; }); })
      .def_property_readonly("Z", [](const Prediction& p) {
        return per_point(p, [](const PredictedPoint& q) { return q.compressibility_factor; });
      }, "compressibility factor, Eq. 38")
      .def_property_readonly("a2_S", [](const Prediction& p) -> py::object {
        if (!p.sonine) return py::none();
        // NaN where a point has no Sonine solve (its Maxwellian one did not converge: see termination)
        return per_point(p, [](const PredictedPoint& q) { return q.sonine ? q.sonine->cumulants[0] : std::nan(""); });
      }, "Sonine cumulant of S (None without sonine=True; NaN at a point whose solve failed: see termination)")
      .def_property_readonly("a2_L", [](const Prediction& p) -> py::object {
        if (!p.sonine) return py::none();
        return per_point(p, [](const PredictedPoint& q) { return q.sonine ? q.sonine->cumulants[1] : std::nan(""); });
      })
      .def_readonly("points", &Prediction::points)
      .def("to_dicts",
           [](const Prediction& p) {
             py::list out;
             for (const auto& q : p.points) out.append(summary_dict(workflows::prediction_record(q)));
             return out;
           },
           "per point, `granmix predict --phi-range`'s JSON rows without provenance (PredictedPoint.to_dict())")
      .def_readonly("chi_model", &Prediction::chi_model)
      .def_readonly("chi_validity", &Prediction::chi_validity)
      .def_property_readonly("converged", &Prediction::converged)
      .def_property_readonly("termination", [](const Prediction& p) { return to_string(p.termination); })
      .def_readonly("failed_point", &Prediction::failed_point, "index of the first point without convergence, or None")
      .def("__len__", [](const Prediction& p) { return p.points.size(); })
      .def("__repr__", &Prediction::BriefReport);
  m.def(
      "predict",
      [](const Mixture& mix, py::array_t<double, py::array::c_style | py::array::forcecast> phi, const Restitution& r,
         const Driving& d, std::shared_ptr<ContactValueModel> chi, const std::string& branch, bool sonine,
         SolverKind solver) {
        if (phi.ndim() > 1) throw ParameterError("phi", std::to_string(phi.ndim()) + " dimensions", "(a number or a 1-d array)");
        const std::shared_ptr<ContactValueModel> model =
            chi ? chi : std::shared_ptr<ContactValueModel>(make_default_chi(parse_phase(branch), mix, r));
        PredictionOptions o;
        o.solver.solver = solver;
        o.sonine = sonine;
        return predict_temperatures(mix, r, d, to_vector(phi), *model, o);
      },
      py::arg("mixture"), py::arg("phi"), py::arg("restitution") = Restitution{}, py::arg("driving") = Driving{},
      py::arg("chi") = py::none(), py::arg("branch") = "fluid", py::arg("sonine") = false,
      py::arg("solver") = SolverKind::newton,
      "T_S, T_L at every phi of an array, what `granmix predict --phi-range` computes: chi from `chi` or the "
      "branch's default model ('fluid': lens, 's1': s1-cell), the Maxwellian steady state (Eq. 14), with "
      "sonine=True the first Sonine correction. Returns a Prediction (NumPy arrays T_S, T_L, T, chi_SS, ..., Z).");
  py::class_<S1ClosePacking>(m, "S1ClosePacking",
                             "Close packing of the S1 lattice (Eq. 29): area fraction, lattice constant, the pair that limits it")
      .def_readonly("area_fraction", &S1ClosePacking::area_fraction)
      .def_readonly("lattice_constant", &S1ClosePacking::lattice_constant)
      .def_readonly("limiting_pair", &S1ClosePacking::limiting_pair);
  m.def("s1_close_packing", &s1_close_packing, py::arg("mixture"),
        "close packing of the S1 crystal: phi_cp, a_cp and the pair that touches first (docs Eq. 29)");
  m.def("first_order_chi_coefficients", [](const Mixture& mix) { return first_order_chi_coefficients(mix); },
        py::arg("mixture"), "exact c_ij of chi_ij = 1 + c_ij phi + O(phi^2): lens areas (docs Eq. 26)");
  m.def("second_order_chi_coefficients", [](const Mixture& mix) { return second_order_chi_coefficients(mix); },
        py::arg("mixture"), "exact d_ij of chi_ij = 1 + c_ij phi + d_ij phi^2 + O(phi^3) (docs Eq. 28)");
  m.def("henderson", [] { return std::shared_ptr<ContactValueModel>(make_henderson_chi()); }, "Henderson (1975), Eq. (19)");
  m.def("jenkins_mancini", [] { return std::shared_ptr<ContactValueModel>(make_jenkins_mancini_chi()); },
        "Jenkins-Mancini (1987) / SYL with Henderson, Eq. (20)");
  m.def("constant_chi", [](const ContactValues& c) { return std::shared_ptr<ContactValueModel>(make_constant_chi(c)); },
        py::arg("chi"), "chi_ij fixed at these values at every phi (e.g. ContactValues(1, 1, 1): Boltzmann)");
  m.def(
      "table_chi",
      [](py::array_t<double> phi, py::array_t<double> SS, py::array_t<double> LS, py::array_t<double> LL) {
        const auto p = to_vector<double>(phi), a = to_vector<double>(SS), b = to_vector<double>(LS), c = to_vector<double>(LL);
        if (a.size() != p.size() || b.size() != p.size() || c.size() != p.size())
          throw ParameterError("chi table", "arrays of different lengths", "(one chi_SS, chi_LS, chi_LL per phi)");
        std::vector<ChiTableRow> rows;
        for (size_t k = 0; k < p.size(); ++k) rows.push_back({p[k], a[k], b[k], c[k]});
        return std::shared_ptr<ContactValueModel>(make_table_chi(rows, "python"));
      },
      py::arg("phi"), py::arg("chi_SS"), py::arg("chi_LS"), py::arg("chi_LL"), "Measured chi_ij(phi), Eq. (21)");
  m.def(
      "read_chi_table",
      [](const std::string& path, std::string branch, bool override_table_model, py::object phi) {
        // Both branches in the table and none named: the one spanning phi (as `granmix predict`).
        if (branch.empty() && !phi.is_none()) {
          std::vector<double> phis;
          for (auto v : py::array_t<double, py::array::forcecast>(phi).reshape({-1})) phis.push_back(v.cast<double>());
          branch = chi_table_branch_for(path, phis);
        }
        std::vector<double> melted;
        auto rows = read_chi_table(path, branch, &melted);
        if (!melted.empty()) {  // the CLI's note, as a Python warning
          const std::string text = path + ": " + melted_s1_note(melted) + ": left out of the s1 contact values";
          if (PyErr_WarnEx(PyExc_UserWarning, text.c_str(), 1) != 0) throw py::error_already_set();
        }
        // A granmix table carries its model: predict refuses another one (as the CLI does).
        auto origin = override_table_model ? std::nullopt : granmix::workflows::chi_table_origin(path);
        return std::shared_ptr<ContactValueModel>(make_table_chi(std::move(rows), path, std::move(origin)));
      },
      py::arg("path"), py::arg("branch") = "", py::arg("override_table_model") = false, py::arg("phi") = py::none(),
      "chi_ij(phi) from a granmix chi table (scan/sample output; branch 'fluid' or 's1', '' = all rows), "
      "interpolated as Eq. (21) (monotone Steffen splines; linear between two rows); InputError names file, line "
      "and column of a bad value. A granmix table keeps the model it was made with (its model line): predict and "
      "predict_coexistence with another mixture, restitution or driving raise InputError naming the quantity "
      "(chi_table_model(path) gives the table's own; override_table_model=True to insist). A table of both "
      "branches with branch '' and phi given (a number or array) is read on the branch whose rows span phi.");
  m.def(
      "chi_table_model",
      [](const std::string& path) -> py::object {
        const auto o = granmix::workflows::chi_table_origin(path);
        if (!o) return py::none();
        return py::make_tuple(o->mixture, o->restitution, o->driving);
      },
      py::arg("path"),
      "(Mixture, Restitution, Driving) a granmix chi table was made with (its model line), or None for a table "
      "without one (your own). E.g. mix, r, d = chi_table_model(path); predict(mix, phi, r, d, read_chi_table(path)).");

  m.def(
      "integrate_temperatures",
      [](const EnergyBalance& b, const Temperatures& initial, const std::vector<double>& times) {
        const TemperatureHistory h = integrate_temperatures(b, initial, times);
        if (!h.success) throw NoSolution(h.message);
        py::array_t<double> T({static_cast<py::ssize_t>(h.times.size()), py::ssize_t{2}});
        auto r = T.mutable_unchecked<2>();
        for (size_t k = 0; k < h.times.size(); ++k) r(k, 0) = h.temperatures[k][0], r(k, 1) = h.temperatures[k][1];
        return T;
      },
      py::arg("balance"), py::arg("initial"), py::arg("times"),
      "T_i(t) of Eq. (14) by CVODE (Eq. 22); returns an array (len(times), 2) of (T_S, T_L).");
  m.def(
      "homogeneous_cooling_state",
      [](const EnergyBalance& b) {
        const CoolingState s = homogeneous_cooling_state(b);
        return py::dict(py::arg("T_ratio") = s.temperature_ratio, py::arg("cooling_coefficient") = s.cooling_coefficient);
      },
      py::arg("balance"),
      "HCS: the bath inside `balance` is ignored (gamma treated as 0): T_S/T_L of Eq. (23) and cooling_coefficient "
      "c of zeta_L = c sqrt(T_L), Eq. (24); haff_temperature(T0, c * sqrt(T0), t) gives T_L(t)");
  py::class_<SonineSummary>(m, "SonineSummary",
                            "First Sonine correction (docs/kinetic-theory.md §8): T_S, T_L and a2_S, a2_L.")
      .def_property_readonly("converged", &SonineSummary::converged)
      .def_property_readonly("termination", [](const SonineSummary& s) { return to_string(s.termination); })
      .def_readonly("temperatures", &SonineSummary::temperatures)
      .def_readonly("cumulants", &SonineSummary::cumulants, "(a2_S, a2_L)")
      .def_readonly("maxwellian", &SonineSummary::maxwellian, "the zeroth order (Eq. 14): (T_S, T_L)")
      .def_readonly("mean_temperature", &SonineSummary::mean_temperature)
      .def_readonly("iterations", &SonineSummary::iterations)
      .def_readonly("residual_norm", &SonineSummary::residual_norm)
      .def_readonly("message", &SonineSummary::message)
      .def_property_readonly("T_S", &SonineSummary::T_S)
      .def_property_readonly("T_L", &SonineSummary::T_L)
      .def_property_readonly("a2_S", [](const SonineSummary& s) { return s.cumulants[0]; })
      .def_property_readonly("a2_L", [](const SonineSummary& s) { return s.cumulants[1]; })
      .def("brief_report", &SonineSummary::BriefReport)
      .def("__repr__", [](const SonineSummary& s) { return "<granmix.SonineSummary " + s.BriefReport() + ">"; });
  m.def(
      "sonine_steady_state",
      [](const EnergyBalance& b) {
        const SonineSummary s = sonine_steady_state(b);
        if (!s.converged()) throw NoSolution("no Sonine steady state: " + s.BriefReport());
        return s;
      },
      py::arg("balance"), "Steady state with the first Sonine correction, Eqs. (14), (34)-(35). Raises NoSteadyState.");
  py::class_<SonineCoolingState>(m, "SonineCoolingState",
                                 "Homogeneous cooling state with the first Sonine correction (Eqs. 36-37)")
      .def_readonly("T_ratio", &SonineCoolingState::temperature_ratio)
      .def_readonly("cumulants", &SonineCoolingState::cumulants, "(a2_S, a2_L)")
      .def_readonly("cooling_coefficient", &SonineCoolingState::cooling_coefficient)
      .def("__repr__", [](const SonineCoolingState& s) {
        return "<granmix.SonineCoolingState T_ratio=" + format_number(s.temperature_ratio) +
               " a2_S=" + format_number(s.cumulants[0]) + " a2_L=" + format_number(s.cumulants[1]) + ">";
      });
  m.def("sonine_homogeneous_cooling_state", &sonine_homogeneous_cooling_state, py::arg("balance"),
        "HCS with the first Sonine correction, Eqs. (36)-(37): T_S/T_L and a2_S, a2_L");
  m.def("haff_temperature", &haff_temperature, py::arg("T0"), py::arg("zeta0"), py::arg("t"),
        "Haff's law, Eq. (25): T(t) = T0 / (1 + zeta0 t / 2)^2 with zeta0 = zeta(T0), the cooling RATE at T0: "
        "cooling_coefficient * sqrt(T0) of homogeneous_cooling_state (not the coefficient itself). "
        "ParameterError for T0, zeta0 or t < 0.");

  // ---- sampler ----
  py::class_<sim::ModelParameters>(m, "ModelParameters", "The sampled model (docs/sampler.md §1).")
      .def(py::init([](double q, std::optional<double> mass_ratio, std::optional<double> sigma_ls, bool additive,
                       py::object alpha, double gamma, double Tb, double dt, double elastic_threshold, double delta,
                       bool allow_large_dt, const std::string& kick_schedule) {
             sim::ModelParameters p;
             p.size_ratio = q;
             p.mass_ratio = mass_ratio;
             p.sigma_LS = sigma_ls;
             p.additive = additive;
             p.alpha = per_pair(alpha, "alpha", true);  // one value or (SS, LS, LL)
             p.gamma = gamma;
             p.bath_temperature = Tb;
             p.bath_interval = dt;
             p.elastic_threshold = elastic_threshold;
             p.delta = delta;
             p.kick_schedule = sim::parse_kick_schedule(kick_schedule, "kick_schedule");
             p.validate();
             p.check_bath_interval(allow_large_dt);  // the CLI's --allow-large-dt
             return p;
           }),
           py::arg("q") = 0.476, py::arg("mass_ratio") = py::none(), py::arg("sigma_ls") = py::none(),
           py::arg("additive") = false, py::arg("alpha") = 0.94, py::arg("gamma") = 1.0, py::arg("Tb") = 25.0,
           py::arg("dt") = 0.01, py::arg("elastic_threshold") = 1e-7, py::arg("delta") = 0.0,
           py::arg("allow_large_dt") = false, py::arg("kick_schedule") = "staggered",
           "alpha: one restitution or (SS, LS, LL); delta: the Delta model (docs/kinetic-theory.md Eq. 40); "
           "gamma dt > 0.01 biases the bath and is refused unless allow_large_dt; kick_schedule: 'staggered' "
           "(each disk at its own phase) or 'synchronous' (all at k dt, cheaper kicks; docs/sampler.md §3)")
      .def_property(
          "kick_schedule", [](const sim::ModelParameters& p) { return sim::to_string(p.kick_schedule); },
          [](sim::ModelParameters& p, const std::string& name) {
            p.kick_schedule = sim::parse_kick_schedule(name, "kick_schedule");
          })
      .def_readwrite("alpha", &sim::ModelParameters::alpha)
      .def_readwrite("gamma", &sim::ModelParameters::gamma)
      .def_readwrite("bath_temperature", &sim::ModelParameters::bath_temperature)
      .def_readwrite("bath_interval", &sim::ModelParameters::bath_interval)
      .def_readwrite("delta", &sim::ModelParameters::delta)
      .def("mass", &sim::ModelParameters::mass)
      .def("diameter", &sim::ModelParameters::diameter)
      .def("contact_distance", &sim::ModelParameters::contact_distance);

  py::class_<sim::Configuration>(m, "Configuration",
                                 "Positions, velocities and species (0 = S, 1 = L) of every disk; arrays are views.")
      .def(py::init([](double Lx, double Ly, py::array_t<std::uint8_t> species, py::array_t<double> x,
                       py::array_t<double> y, py::array_t<double> vx, py::array_t<double> vy) {
             sim::Configuration c;
             c.Lx = Lx, c.Ly = Ly;
             c.species = to_vector<std::uint8_t>(species);
             c.x = to_vector<double>(x), c.y = to_vector<double>(y);
             c.vx = to_vector<double>(vx), c.vy = to_vector<double>(vy);
             const size_t n = c.species.size();
             if (c.x.size() != n || c.y.size() != n || c.vx.size() != n || c.vy.size() != n)
               throw ParameterError("configuration", "arrays of different lengths", "(one species, x, y, vx, vy per disk)");
             for (auto sp : c.species)
               if (sp > 1) throw ParameterError("species", static_cast<double>(sp), "{0 (S), 1 (L)}");
             if (!(Lx > 0 && Ly > 0)) throw ParameterError("box", std::to_string(Lx) + " x " + std::to_string(Ly), "(0, inf)^2");
             return c;
           }),
           py::arg("Lx"), py::arg("Ly"), py::arg("species"), py::arg("x"), py::arg("y"), py::arg("vx"), py::arg("vy"))
      .def_readwrite("Lx", &sim::Configuration::Lx)
      .def_readwrite("Ly", &sim::Configuration::Ly)
      .def_readwrite("time", &sim::Configuration::time)
      .def_property_readonly("x", [](py::object self) { return view(self.cast<sim::Configuration&>().x, self); })
      .def_property_readonly("y", [](py::object self) { return view(self.cast<sim::Configuration&>().y, self); })
      .def_property_readonly("vx", [](py::object self) { return view(self.cast<sim::Configuration&>().vx, self); })
      .def_property_readonly("vy", [](py::object self) { return view(self.cast<sim::Configuration&>().vy, self); })
      .def_property_readonly("species", [](py::object self) { return view(self.cast<sim::Configuration&>().species, self); })
      .def("__len__", &sim::Configuration::size)
      .def("area_fraction", &sim::Configuration::area_fraction, py::arg("model"));

  m.def(
      "make_fluid",
      [](const sim::ModelParameters& p, std::size_t N, double phi, double xs, double aspect, double T, std::uint64_t seed) {
        sim::FluidOptions o;
        o.N = N, o.area_fraction = phi, o.small_fraction = xs, o.aspect = aspect;
        return sim::make_fluid(p, o, T, seed);
      },
      py::arg("model"), py::arg("N"), py::arg("phi"), py::arg("xs") = 0.5, py::arg("aspect") = 1.0,
      py::arg("temperature") = 25.0, py::arg("seed") = 1, "Random fluid by insertion + Lubachevsky-Stillinger growth");
  m.def(
      "make_s1_crystal",
      [](const sim::ModelParameters& p, std::size_t N, double phi, double aspect, double T, std::uint64_t seed) {
        sim::LatticeOptions o;
        o.N = N, o.area_fraction = phi, o.aspect = aspect;
        return sim::make_s1_crystal(p, o, T, seed);
      },
      py::arg("model"), py::arg("N"), py::arg("phi"), py::arg("aspect") = 1.0, py::arg("temperature") = 25.0,
      py::arg("seed") = 1, "Perfect S1 crystal, a = sqrt(pi (1 + q^2) / (4 phi))");
  m.def(
      "make_slab",
      [](const sim::ModelParameters& p, std::size_t N, double phi, double aspect, double ax, double ay, double T,
         std::uint64_t seed) {
        sim::SlabOptions o;
        o.N = N, o.area_fraction = phi, o.aspect = aspect, o.a_x = ax, o.a_y = ay;
        return sim::make_slab(p, o, T, seed);
      },
      py::arg("model"), py::arg("N"), py::arg("phi"), py::arg("aspect") = 3.0, py::arg("a_x") = 0.0,
      py::arg("a_y") = 0.0, py::arg("temperature") = 25.0, py::arg("seed") = 1,
      "Slab start for direct coexistence: an S1 crystal stripe (lattice a_x, a_y; 0: from phi = 0.86) in a "
      "fluid, box aspect Lx/Ly (docs/coexistence.md §1); velocities Maxwellian at `temperature`");
  m.def(
      "make_hex_patches",
      [](const sim::ModelParameters& p, std::size_t N, double phi, double xs, double T, std::uint64_t seed) {
        sim::FluidOptions o;
        o.N = N, o.area_fraction = phi, o.small_fraction = xs;
        return sim::make_hex_patches(p, o, T, seed);
      },
      py::arg("model"), py::arg("N"), py::arg("phi"), py::arg("xs") = 0.5, py::arg("temperature") = 25.0,
      py::arg("seed") = 1, "Fluid start seeded with hexagonal patches of large disks (a start that may order)");
  m.def("read_xyz", &sim::read_xyz, py::arg("path"), py::arg("model"),
        "The last frame of an extended-XYZ file (granmix's or ASE's: species S/L or H/He, velo or momenta; "
        "docs/sampler.md §8) as a Configuration (lengths in sigma_L)");
  m.def("write_xyz", &sim::write_xyz, py::arg("path"), py::arg("configuration"), py::arg("model"),
        "One extended-XYZ frame that ASE and OVITO read (17 digits: read back bit for bit), written atomically");

  py::class_<sim::Simulation>(m, "Simulation", "The EDMD engine (docs/sampler.md §2-4).")
      .def(py::init<const sim::ModelParameters&, const sim::Configuration&, std::uint64_t, double>(), py::arg("model"),
           py::arg("configuration"), py::arg("seed"), py::arg("diameter_scale") = 1.0)
      .def("run",
           [](sim::Simulation& s, double duration) {
             const ExclusiveUse busy(&s, "Simulation.run()");
             s.run_until(s.time() + duration);
           },
           py::arg("time"),
           py::call_guard<py::gil_scoped_release>(), "advance the dynamics by `time`")
      .def("run_until", &sim::Simulation::run_until, py::arg("t"), py::call_guard<py::gil_scoped_release>())
      .def_property_readonly("time", &sim::Simulation::time)
      .def("configuration", &sim::Simulation::configuration)
      .def("check_no_overlaps", &sim::Simulation::check_no_overlaps, py::arg("relative_tolerance") = 1e-9)
      .def("statistics",
           [](const sim::Simulation& s) {
             const auto& st = s.statistics();
             return py::dict(py::arg("collisions") = st.collisions, py::arg("virial") = st.virial,
                             py::arg("kicks") = st.kicks, py::arg("guarded_elastic") = st.guarded_elastic,
                             py::arg("list_updates") = st.list_updates, py::arg("stale_events") = st.stale_events);
           })
      .def_property("list_shell", &sim::Simulation::list_shell, &sim::Simulation::set_list_shell,
                    "neighbour-list shell half-width d / max sigma_ij: a speed knob (docs/sampler.md §2)")
      .def_property_readonly("mean_list_length", &sim::Simulation::mean_list_length)
      .def("resynchronize", &sim::Simulation::resynchronize,
           "bring every particle to now and re-predict every event (what a checkpoint does first)")
      .def("state", [](const sim::Simulation& s) { return py::bytes(s.state()); },
           "binary state; exact (restores bit for bit) right after resynchronize()")
      .def_static("from_state", [](py::bytes b) { return sim::Simulation::from_state(std::string(b)); }, py::arg("state"));

  py::class_<sim::SampleOptions>(m, "SampleOptions", "Equilibration, production, sampling, blocks (docs/sampler.md §6).")
      .def(py::init([](double equilibrate, double time, double sample_interval, int blocks, double rc,
                       double checkpoint_every, std::string checkpoint_path, double profile_bin, py::object target_error,
                       double max_time) {
             sim::SampleOptions o;
             o.equilibrate = equilibrate, o.time = time, o.sample_interval = sample_interval, o.blocks = blocks;
             o.order_cutoff = rc, o.checkpoint_every = checkpoint_every, o.checkpoint_path = checkpoint_path;
             o.profile_bin = profile_bin;
             // target_error: one relative error for every key, or {key: error} (docs/sampler.md §6a).
             if (py::isinstance<py::dict>(target_error)) {
               for (auto [key, value] : target_error.cast<py::dict>()) {
                 const std::string k = key.cast<std::string>();
                 int i = 0;
                 while (i < 5 && k != sim::kTargetNames[i]) ++i;
                 if (i == 5) throw ParameterError("target_error", k, "keys T_S, T_L, chi_SS, chi_LS, chi_LL");
                 o.target_error[i] = value.cast<double>();
               }
             } else if (!target_error.is_none()) {
               o.target_error.fill(target_error.cast<double>());
             }
             if (o.targeted()) o.max_time = max_time > 0 ? max_time : 10.0 * time;
             o.validate();
             return o;
           }),
           py::arg("equilibrate") = 5.0, py::arg("time") = 20.0, py::arg("sample_interval") = 0.1, py::arg("blocks") = 10,
           py::arg("rc") = 1.25, py::arg("checkpoint_every") = 0.0, py::arg("checkpoint_path") = "",
           py::arg("profile_bin") = 2.2, py::arg("target_error") = py::none(), py::arg("max_time") = 0.0,
           "target_error: a relative standard error for T_S, T_L, chi_SS, chi_LS, chi_LL, or a dict per key; the run "
           "then lasts from `time` to `max_time` (default 10 x time) as the stopping rule decides (docs/sampler.md §6a). "
           "checkpoint_every > 0 writes checkpoint_path atomically at those times; each checkpoint resyncs the "
           "engine, so the trajectory is that of runs with the same interval (a resumed run continues it bit for "
           "bit), not that of a run without checkpoints (docs/sampler.md §7)");

  py::class_<sim::Sampler>(m, "Sampler", "Compute object: Sampler(simulation, options); run() returns a SampleResult (averages with errors, docs/sampler.md §6).")
      .def(py::init([](const sim::Simulation& s, const sim::SampleOptions& o) {
             return sim::Sampler(sim::Simulation::from_state(s.state()), o);
           }),
           py::arg("simulation"), py::arg("options"),
           "Samples a copy of `simulation` (restored from its exact state), leaving the original untouched.")
      .def(py::init([](const sim::ModelParameters& model, const sim::Configuration& c, std::uint64_t seed,
                       const sim::SampleOptions& o) { return sim::Sampler(sim::Simulation(model, c, seed), o); }),
           py::arg("model"), py::arg("configuration"), py::arg("seed"), py::arg("options"),
           "The same run as `granmix sample` with these inputs (bit for bit).")
      .def_static("resume", &sim::Sampler::resume, py::arg("checkpoint_path"))
      .def(
          "run",
          [](sim::Sampler& s) {
            sim::SampleResult r;
            {
              const ExclusiveUse busy(&s, "Sampler.run()");  // another thread must not run it meanwhile
              py::gil_scoped_release release;
              r = s.run();
            }
            return sample_result_dict(workflows::sample_summary(r, s.simulation().model()), r);
          })
      .def("simulation", &sim::Sampler::simulation, py::return_value_policy::reference_internal);
  // ---- run directories: `granmix sample --out DIR` / `--resume DIR` (workflows/run_directory.hpp) ----
  m.def(
      "_run_in_directory",
      [](const std::string& out, const sim::ModelParameters& model, std::optional<double> phi_given,
         workflows::StartSpec start, sim::SampleOptions options, std::uint64_t seed, double checkpoint_every) {
        if (options.checkpoint_every > 0)
          throw ParameterError("checkpoint_every", options.checkpoint_every,
                               "0 in the options: give run_in_directory's checkpoint_every (to OUT/checkpoint.bin)");
        require_parameter(checkpoint_every >= 0 && std::isfinite(checkpoint_every), "checkpoint_every", checkpoint_every, "[0, inf)");
        options.checkpoint_every = checkpoint_every;
        sim::Configuration initial = workflows::make_checked_start(model, start, phi_given, seed, "the start file " + start.kind);
        const double phi = workflows::is_file_start(start.kind) ? initial.area_fraction(model) : *phi_given;
        // A start file fixes N, x_S and phi: the record is the file's system (as the CLI records it).
        start.N = initial.size();
        start.small_fraction = static_cast<double>(initial.count(kSmall)) / static_cast<double>(initial.size());
        nlohmann::json parameters = workflows::sample_parameters(model, start, options, seed);
        parameters.update({{"phi_requested", phi}, {"checkpoint_every", options.checkpoint_every}});
        const nlohmann::json record = {{"provenance", workflows::provenance_record("sample", parameters)},
                                       {"format", "json"}, {"init", start.kind}};
        auto dir = workflows::RunDirectory::create(out, record);
        if (checkpoint_every > 0) options.checkpoint_path = dir.checkpoint_path();
        sim::Sampler sampler(sim::Simulation(model, initial, seed), options);
        return run_in(dir, sampler);
      },
      py::arg("out"), py::arg("model"), py::arg("phi"), py::arg("start"), py::arg("options"), py::arg("seed"),
      py::arg("checkpoint_every"));
  m.def(
      "_resume_directory",
      [](const std::string& path) {
        auto dir = workflows::RunDirectory::open(path, "path");
        if (dir.finished())
          return sample_result_dict(nlohmann::json::parse(granmix::read_file(dir.summary_path())), dir.read_series_and_profiles());
        sim::Sampler sampler = dir.resume("path");
        return run_in(dir, sampler);
      },
      py::arg("path"));

  // ---- DSMC (docs/dsmc.md): the homogeneous Boltzmann/Enskog equation without positions ----
  py::class_<sim::DsmcOptions>(m, "DsmcOptions", "A DSMC run (docs/dsmc.md): the model, the Enskog factors chi_ij, run lengths.")
      .def(py::init([](const Mixture& mixture, const Restitution& restitution, const std::string& driving, double gamma,
                       double Tb, double phi, py::object chi, double delta, std::uint64_t N, double dt_factor,
                       double equilibrate, double time, int blocks, int sample_every, std::uint64_t seed) {
             sim::DsmcOptions o;
             // "delta": the Delta model on the Langevin bath, as `granmix dsmc --driving delta` (delta > 0 required).
             if (driving == "delta" && !(delta > 0))
               throw ParameterError("delta", delta, "(0, 1e6] with driving = 'delta'");
             o.mixture = mixture, o.restitution = restitution;
             o.driving = sim::parse_dsmc_driving(driving == "delta" ? "langevin" : driving);
             o.gamma = gamma, o.bath_temperature = Tb, o.area_fraction = phi, o.delta = delta;
             if (py::isinstance<ContactValues>(chi)) {
               const auto c = chi.cast<ContactValues>();
               o.chi = {c.SS, c.LS, c.LL};
             } else {
               o.chi = per_pair(chi, "chi", false);
             }
             o.particles = N, o.time_step_factor = dt_factor, o.equilibrate = equilibrate, o.time = time;
             o.blocks = blocks, o.sample_every = sample_every, o.seed = seed;
             o.validate();  // ParameterError (ValueError) naming the option, as the CLI's flag
             return o;
           }),
           py::arg("mixture") = Mixture{}, py::arg("restitution") = Restitution::uniform(0.94),
           py::arg("driving") = "langevin", py::arg("gamma") = 1.0, py::arg("Tb") = 25.0, py::arg("phi") = 0.1,
           py::arg("chi") = py::make_tuple(1.0, 1.0, 1.0), py::arg("delta") = 0.0, py::arg("N") = 20000,
           py::arg("dt_factor") = 0.1, py::arg("equilibrate") = 10.0, py::arg("time") = 50.0, py::arg("blocks") = 20,
           py::arg("sample_every") = 5, py::arg("seed") = 1,
           "driving: langevin | white-noise | cooling | delta (the Delta model, delta > 0, on the Langevin bath); "
           "chi: (SS, LS, LL) or a ContactValues (a chi model's "
           "evaluate(mixture, phi)); the same run as `granmix dsmc` with these flags (bit for bit)")
      .def_readonly("chi", &sim::DsmcOptions::chi)
      .def_readonly("seed", &sim::DsmcOptions::seed)
      .def_readonly("particles", &sim::DsmcOptions::particles)
      .def("parameters", [](const sim::DsmcOptions& o) { return summary_dict(workflows::dsmc_parameters(o)); },
           "every option as `granmix dsmc` records it in its provenance");
  py::class_<sim::Dsmc>(m, "Dsmc", "Compute object: Dsmc(options); run() returns a DsmcResult (docs/dsmc.md §4).")
      .def(py::init<const sim::DsmcOptions&>(), py::arg("options"))
      .def_static("resume", &sim::Dsmc::resume, py::arg("checkpoint_path"), "continues a checkpointed run bit for bit")
      .def("set_checkpoint", &sim::Dsmc::set_checkpoint, py::arg("path"), py::arg("every_steps"),
           "checkpoint atomically to `path` every `every_steps` steps (0: never)")
      .def("options", &sim::Dsmc::options)
      .def("time_step", &sim::Dsmc::time_step)
      .def("total_steps", &sim::Dsmc::total_steps)
      .def(
          "run",
          [](sim::Dsmc& engine) {
            sim::DsmcResult r;
            {
              const ExclusiveUse busy(&engine, "Dsmc.run()");
              py::gil_scoped_release release;
              r = engine.run();
            }
            const nlohmann::json j = workflows::dsmc_summary(r);  // granmix dsmc's summary.json numbers
            py::dict d = summary_dict(j);
            py::dict warnings;  // the same warnings, gathered as key -> message (as SampleResult.warnings)
            for (const char* key : workflows::kDiagnosticKeys)
              if (j.contains(key)) warnings[key] = j[key].get<std::string>();
            d["warnings"] = warnings;
            return d;
          },
          "runs to the end; the numbers of `granmix dsmc`'s summary.json (results.py wraps them in a DsmcResult)");

  m.def(
      "bond_order",
      [](const sim::Configuration& c, double rc) {
        const auto b = sim::bond_order(c, rc);
        return py::dict(py::arg("q4") = b.q4, py::arg("q6") = b.q6, py::arg("F_S1") = b.F_S1, py::arg("q4_local") = b.q4_local);
      },
      py::arg("configuration"), py::arg("rc") = 1.25, "q4, q6 (large disks, r < rc), F_S1 and q4 per particle");

  // ---- fitting ----
  using namespace granmix::fitting;
  py::enum_<Branch>(m, "Branch").value("fluid", Branch::fluid).value("s1", Branch::s1);
  py::class_<ChiBranchModel>(m, "ChiBranchModel", "Fitted chi_ij(phi) of one branch (Eqs. F1, F2).")
      .def_readonly("branch", &ChiBranchModel::branch)
      .def_readonly("divergence", &ChiBranchModel::divergence)
      .def("chi", &ChiBranchModel::chi, py::arg("pair"), py::arg("phi"))
      .def("chi_error", &ChiBranchModel::chi_error, py::arg("pair"), py::arg("phi"))
      .def("evaluate", &ChiBranchModel::evaluate, py::arg("phi"))
      .def("parameters", [](const ChiBranchModel& b, int pair) { return b.pairs.at(pair).parameters; }, py::arg("pair"))
      .def("errors", [](const ChiBranchModel& b, int pair) {
        return std::array<double, 2>{b.pairs.at(pair).error(0), b.pairs.at(pair).error(1)};
      }, py::arg("pair"))
      .def("fitted", [](const ChiBranchModel& b, int pair) { return b.pairs.at(pair).fitted; }, py::arg("pair"))
      .def("reduced_chi2", [](const ChiBranchModel& b, int pair) { return b.pairs.at(pair).reduced_chi2(); }, py::arg("pair"))
      .def("p_value", [](const ChiBranchModel& b, int pair) { return b.pairs.at(pair).p_value; }, py::arg("pair"),
           "P(chi2 >= observed | the form holds)")
      .def_property_readonly("rejected", [](const ChiBranchModel& b) {
        return b.pairs[0].rejected || b.pairs[1].rejected || b.pairs[2].rejected;
      }, "some pair's form is rejected by the data (p < 1e-3): the fit says so, do not trust its curve")
      .def("to_dict", [](const ChiBranchModel& b) { return summary_dict(workflows::chi_branch_model_record(b)); },
           "`granmix fit chi`'s model JSON: per pair form, parameters, errors, covariance, chi2, p_value, rejected");
  m.def(
      "fit_chi_branch",
      [](py::array_t<double> phi, py::array_t<double, py::array::c_style | py::array::forcecast> chi,
         py::array_t<double, py::array::c_style | py::array::forcecast> err, Branch branch, const Mixture& mixture,
         double divergence) {
        if (chi.ndim() != 2 || chi.shape(1) != 3 || err.ndim() != 2 || err.shape(1) != 3 || chi.shape(0) != phi.size() ||
            err.shape(0) != phi.size())
          throw ParameterError("chi", "arrays of the wrong shape", "(chi and err of shape (len(phi), 3): SS, LS, LL)");
        const auto p = to_vector<double>(phi);
        std::vector<ChiPoint> data;
        for (size_t k = 0; k < p.size(); ++k)
          data.push_back({p[k], {chi.at(k, 0), chi.at(k, 1), chi.at(k, 2)}, {err.at(k, 0), err.at(k, 1), err.at(k, 2)}});
        const auto s = fit_chi_branch(data, mixture, {branch, divergence});
        return py::make_tuple(s.model, s.ill_conditioned, s.warning);
      },
      py::arg("phi"), py::arg("chi"), py::arg("err"), py::arg("branch"), py::arg("mixture") = Mixture{},
      py::arg("divergence") = 0.0,
      "Weighted fit of the branch model; returns (model, ill_conditioned, warning): the warning is non-empty when "
      "the data reject a pair's form (model.rejected, model.p_value(pair)) or the fit is ill-conditioned.");
  auto curve_dict = [](const std::vector<CurvePoint>& c) {
    std::vector<double> phi, T_S, T_L, T, eS, eL, e;
    for (const auto& p : c)
      phi.push_back(p.phi), T_S.push_back(p.T_S), T_L.push_back(p.T_L), T.push_back(p.T), eS.push_back(p.T_S_err),
          eL.push_back(p.T_L_err), e.push_back(p.T_err);
    return py::dict(py::arg("phi") = phi, py::arg("T_S") = T_S, py::arg("T_L") = T_L, py::arg("T") = T,
                    py::arg("T_S_err") = eS, py::arg("T_L_err") = eL, py::arg("T_err") = e);
  };
  m.def(
      "temperature_curve",
      [curve_dict](const ChiBranchModel& model, const Mixture& mix, const Restitution& r, const Driving& d,
                   const std::vector<double>& phis) { return curve_dict(temperature_curve(model, mix, r, d, phis)); },
      py::arg("model"), py::arg("mixture"), py::arg("restitution"), py::arg("driving"), py::arg("phi"),
      "T(phi) with the fitted chi and propagated errors (docs/fitting.md §3)");
  m.def(
      "coexistence_temperatures",
      [](const ChiBranchModel& fluid, const ChiBranchModel& s1, const Mixture& mix, const Restitution& r,
         const Driving& d, double phi_liq, double phi_sol) {
        const auto c = coexistence_temperatures(fluid, s1, mix, r, d, phi_liq, phi_sol);
        return py::dict(py::arg("T_liquid") = c.liquid.T, py::arg("T_liquid_err") = c.liquid.T_err,
                        py::arg("T_crystal") = c.crystal.T, py::arg("T_crystal_err") = c.crystal.T_err,
                        py::arg("difference") = c.difference, py::arg("difference_err") = c.difference_err,
                        py::arg("hotter") = c.hotter);
      },
      py::arg("fluid"), py::arg("s1"), py::arg("mixture"), py::arg("restitution"), py::arg("driving"),
      py::arg("phi_liq"), py::arg("phi_sol"),
      "T of the fluid at phi_liq and the S1 crystal at phi_sol from the fitted branch models, with propagated "
      "errors (docs/fitting.md §4): dict T_liquid, T_crystal, difference (crystal - liquid) with _err, hotter");
  m.def(
      "fit_temperatures",
      [](const std::vector<double>& phi, const std::vector<std::array<double, 3>>& chi, const std::vector<double>& T_S,
         const std::vector<double>& T_S_err, const std::vector<double>& T_L, const std::vector<double>& T_L_err,
         const Mixture& mix, const Restitution& r, const Driving& d, const std::vector<std::string>& free) {
        const size_t n = phi.size();
        if (chi.size() != n || T_S.size() != n || T_S_err.size() != n || T_L.size() != n || T_L_err.size() != n)
          throw ParameterError("temperatures", "arrays of different lengths", "(one value per phi)");
        std::vector<MeasuredPoint> pts;
        for (size_t k = 0; k < n; ++k) {
          const double T = mix.number_fraction(0) * T_S[k] + mix.number_fraction(1) * T_L[k];
          pts.push_back({"fluid", phi[k], {chi[k][0], chi[k][1], chi[k][2]}, T_S[k], T_S_err[k], T_L[k], T_L_err[k], T,
                         std::hypot(mix.number_fraction(0) * T_S_err[k], mix.number_fraction(1) * T_L_err[k])});
        }
        std::vector<FreeParameter> fp;
        for (const auto& f : free) fp.push_back(parse_free_parameter(f));
        return fit_temperatures(pts, mix, r, d, fp);  // a TemperatureFitSummary
      },
      py::arg("phi"), py::arg("chi"), py::arg("T_S"), py::arg("T_S_err"), py::arg("T_L"), py::arg("T_L_err"),
      py::arg("mixture"), py::arg("restitution"), py::arg("driving"), py::arg("free") = std::vector<std::string>{"alpha"},
      "Fit alpha (and gamma or Tb) to measured T_S, T_L at measured chi (docs/fitting.md §5).");
  py::class_<ProfileFit>(m, "ProfileFit", "Two-tanh fit of an area-fraction profile (docs/fitting.md, Eq. F6)")
      .def_readonly("phi_liq", &ProfileFit::phi_liq, "liquid plateau (area fraction)")
      .def_readonly("phi_liq_err", &ProfileFit::phi_liq_err)
      .def_readonly("phi_sol", &ProfileFit::phi_sol, "crystal plateau (area fraction)")
      .def_readonly("phi_sol_err", &ProfileFit::phi_sol_err)
      .def_readonly("x1", &ProfileFit::x1, "first interface, in the input's x (sigma_L)")
      .def_readonly("x2", &ProfileFit::x2, "second interface (sigma_L)")
      .def_readonly("width", &ProfileFit::width, "interface width (sigma_L)")
      .def_readonly("width_err", &ProfileFit::width_err)
      .def_readonly("reduced_chi2", &ProfileFit::reduced_chi2)
      .def_readonly("weighted", &ProfileFit::weighted)
      .def_readonly("width_undetermined", &ProfileFit::width_undetermined)
      .def_readonly("rejected", &ProfileFit::rejected)
      .def_property_readonly("converged", &ProfileFit::converged)
      .def_property_readonly("termination", [](const ProfileFit& f) { return to_string(f.termination); })
      .def_readonly("warning", &ProfileFit::warning)
      .def("to_dict", [](const ProfileFit& p) { return summary_dict(workflows::profile_fit_record(p)); },
           "`granmix fit profile`'s JSON without provenance (same keys, same numbers)")
      .def("__repr__", &ProfileFit::BriefReport);
  m.def(
      "fit_tanh_profile",
      [](const std::vector<double>& x, const std::vector<double>& phi, const std::vector<double>& err, double L) {
        return fit_tanh_profile(x, phi, err, L);
      },
      py::arg("x"), py::arg("phi"), py::arg("phi_err") = std::vector<double>{}, py::arg("box_length") = 0.0,
      "Two tanh interfaces, Eq. (F6)");

  // ---- workflows (scan, coexistence, table fits) ----
  bind_workflows(m);
}
