// Python bindings of granmix::workflows: what the CLI's scan, coexist, coexist-scan and
// fit temperature do, as compute calls returning classes (docs/sampler.md §7,
// docs/coexistence.md, docs/fitting.md). The long runs release the GIL.
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "granmix/core/csv.hpp"
#include "granmix/core/errors.hpp"
#include "granmix/sim/trajectory.hpp"
#include "granmix/workflows/analyze.hpp"
#include "granmix/workflows/chi_table.hpp"
#include "granmix/workflows/coexistence.hpp"
#include "granmix/workflows/records.hpp"
#include "granmix/workflows/scan.hpp"
#include "granmix/workflows/table_fits.hpp"

namespace py = pybind11;
using namespace granmix;
using namespace granmix::workflows;

namespace {

// One scan point's result with its place in the grid.
struct PyScanPoint {
  ScanPoint point;
  ScanPointResult result;
  std::string provenance;  // JSON of the scan (model, run, grid), as `granmix scan` records it
};

// Column name -> value of a chi-table row (numbers as floats, the branch as text).
py::dict row_values(const std::string& row) {
  py::dict d;
  if (row.empty()) return d;
  const auto fields = split_csv_line(row.substr(0, row.find_last_not_of('\n') + 1));
  const auto& columns = chi_table_columns();
  for (size_t k = 0; k < fields.size() && k < columns.size(); ++k) {
    if (columns[k] == "branch") d[py::str(columns[k])] = fields[k];
    else d[py::str(columns[k])] = parse_number(fields[k]).value_or(std::nan(""));
  }
  return d;
}

// (mean, error, replicas); error None for one replica (no spread to estimate it from).
py::object average(const std::optional<ReplicaAverage>& a) {
  if (!a) return py::none();
  return py::make_tuple(a->value.mean, a->replicas >= 2 ? py::object(py::float_(a->value.error)) : py::object(py::none()),
                        a->replicas);
}

py::dict profile_dict(const sim::Profiles& p) {
  return py::dict(py::arg("x") = p.x, py::arg("phi") = p.phi, py::arg("x_S") = p.x_S, py::arg("q4") = p.q4,
                  py::arg("T_S") = p.T_S, py::arg("T_L") = p.T_L);
}

// A granmix table keeps the model it was made with: the theory at another model is refused (as
// `granmix fit temperature` refuses contradicting flags), unless override_table_model.
void check_table_model(const fitting::ScanTable& t, const theory::Mixture& mix, const theory::Restitution& r,
                       const theory::Driving& d, const std::vector<std::string>& free, bool override_table_model) {
  if (override_table_model) return;
  if (const auto o = chi_table_origin(t.source())) theory::check_table_model(*o, mix, r, d, free);
}

}  // namespace

void bind_workflows(py::module_& m) {
  py::class_<StartSpec>(m, "StartSpec", "An initial state by name: fluid | s1 | hex-patches | slab | an XYZ path.")
      .def(py::init([](std::string kind, std::optional<std::size_t> N, std::optional<double> xs, double aspect,
                       double temperature, double a_x, double a_y, double crystal_phi) {
             StartSpec s;
             s.kind = std::move(kind), s.aspect = aspect, s.temperature = temperature;
             // None: 4000 and 0.5 for a generated start, the file's for a file start; a given value
             // must agree with the file (check_file_start, as the CLI's --N and --xs).
             s.N_given = N.has_value(), s.xs_given = xs.has_value();
             if (N) s.N = *N;
             if (xs) s.small_fraction = *xs;
             s.a_x = a_x, s.a_y = a_y, s.crystal_phi = crystal_phi;
             s.validate();  // ParameterError naming the field, not a failed point later
             return s;
           }),
           py::arg("kind") = "fluid", py::arg("N") = py::none(), py::arg("xs") = py::none(), py::arg("aspect") = 1.0,
           py::arg("temperature") = 25.0, py::arg("a_x") = 0.0, py::arg("a_y") = 0.0, py::arg("crystal_phi") = 0.86,
           "N (default 4000) and xs (default 0.5) of a generated start; a file start (kind = a path) has the "
           "file's, and N or xs given with it must agree (ParameterError otherwise).")
      .def_readonly("kind", &StartSpec::kind)
      .def_readonly("N", &StartSpec::N)
      .def_readonly("xs", &StartSpec::small_fraction)
      .def_readonly("aspect", &StartSpec::aspect)
      .def_readonly("temperature", &StartSpec::temperature, "of the initial Maxwellian velocities (epsilon)")
      .def("__repr__", [](const StartSpec& s) {
        return "StartSpec(kind='" + s.kind + "', N=" + std::to_string(s.N) + ", xs=" + format_number(s.small_fraction) +
               ", aspect=" + format_number(s.aspect) + ", temperature=" + format_number(s.temperature) + ")";
      });
  m.def(
      "make_start",
      [](const sim::ModelParameters& model, const StartSpec& start, std::optional<double> phi, std::uint64_t seed) {
        return make_checked_start(model, start, phi, seed, "the start file " + start.kind);
      },
      py::arg("model"), py::arg("start"), py::arg("phi"), py::arg("seed"),
      "The configuration `start` names at area fraction phi (None for a file start: the file's; a given phi "
      "must be the file's, as N and xs given to StartSpec).");

  // ---- scan ----
  py::class_<PyScanPoint>(m, "ScanPointResult", "One point of run_scan: its grid place, the chi-table row or why it failed.")
      .def_property_readonly("index", [](const PyScanPoint& p) { return p.point.index; })
      .def_property_readonly("branch", [](const PyScanPoint& p) { return p.point.branch; })
      .def_property_readonly("phi", [](const PyScanPoint& p) { return p.point.phi; })
      .def_property_readonly("ok", [](const PyScanPoint& p) { return p.result.ok; })
      .def_property_readonly("resumed", [](const PyScanPoint& p) { return p.result.resumed; },
                             "read from the work directory (finished by an earlier run)")
      .def_property_readonly("message", [](const PyScanPoint& p) { return p.result.message; })
      .def_property_readonly("row", [](const PyScanPoint& p) { return p.result.row; }, "the chi-table row (CSV)")
      .def_property_readonly("provenance", [](const PyScanPoint& p) { return p.provenance; },
                             "the scan's provenance (JSON text: version, git revision, every parameter, seed rule)")
      .def_property_readonly("values", [](const PyScanPoint& p) { return row_values(p.result.row); },
                             "column -> value of the row (chi_table_columns())")
      .def("__repr__", [](const PyScanPoint& p) {
        return "ScanPointResult(" + p.point.branch + ", phi=" + format_number(p.point.phi) +
               (p.result.ok ? ", ok" : ", failed: " + p.result.message) + ")";
      });
  m.def("chi_table_columns", &chi_table_columns, "The columns of a granmix chi table (docs/fitting.md §0).");
  m.def(
      "run_scan",
      [](const sim::ModelParameters& model, const std::vector<double>& phis, const std::string& branch,
         const StartSpec& start, const sim::SampleOptions& sampling, std::uint64_t seed, unsigned jobs,
         const std::string& work_dir) {
        ScanSetup setup;
        setup.model = model, setup.start = start, setup.sampling = sampling, setup.seed = seed;
        // Every parameter in each point's key, as the CLI's flags are: a work directory resumed
        // with another model, start or sampling recomputes its points instead of reusing them.
        nlohmann::json parameters = sample_parameters(model, start, sampling, seed);
        setup.identity = parameters.dump();
        const auto points = scan_points(phis, branch);
        ScanOptions o;
        o.jobs = jobs, o.work_dir = work_dir;
        ScanSummary s;
        {
          py::gil_scoped_release release;
          s = run_scan(setup, points, o);
        }
        parameters.update({{"branch", branch}, {"phi", phis}, {"seed_rule", "point k uses seed + k"}});
        const std::string provenance = provenance_record("scan", parameters).dump();
        std::vector<PyScanPoint> out;
        for (const auto& p : points) out.push_back({p, s.results[p.index], provenance});
        return out;
      },
      py::arg("model"), py::arg("phi"), py::arg("branch") = "auto", py::arg("start") = StartSpec{},
      py::arg("sampling") = sim::SampleOptions{}, py::arg("seed") = 1, py::arg("jobs") = 0, py::arg("work_dir") = "",
      "The sampler over phi on the fluid and/or S1 branch (point k: seed + k), on `jobs` threads; with work_dir, "
      "resumable. branch: 'auto' (each phi once: fluid start up to 0.82, S1 start above), 'fluid', 's1' or "
      "'both' (S1 at every phi, fluid where a fluid start exists). "
      "The same rows as `granmix scan` with these inputs.");
  m.def(
      "chi_table",
      [](const std::vector<PyScanPoint>& results) {
        // The model line first, as `granmix scan` writes it: the table keeps its model (chi_table_model).
        // Scans of one model and run (e.g. one per branch) make one table, their grids merged.
        std::optional<nlohmann::json> merged;
        for (const auto& r : results) {
          if (r.provenance.empty()) continue;
          nlohmann::json p = nlohmann::json::parse(r.provenance);
          if (!merged) {
            merged = p;
            (*merged)["parameters"]["branch"] = nlohmann::json::array();
            (*merged)["parameters"]["phi"] = nlohmann::json::array();
          }
          nlohmann::json a = p["parameters"], b = (*merged)["parameters"];
          for (const char* grid : {"branch", "phi"}) a.erase(grid), b.erase(grid);
          if (a != b)
            throw InputError("chi_table: the results come from scans of different models or runs: one table per model");
          auto& branches = (*merged)["parameters"]["branch"];
          if (std::find(branches.begin(), branches.end(), r.point.branch) == branches.end()) branches.push_back(r.point.branch);
          (*merged)["parameters"]["phi"].push_back(r.point.phi);
        }
        std::vector<std::string> rows;
        for (const auto& r : results)
          if (r.result.ok) rows.push_back(r.result.row);
        const auto table = scan_chi_table(merged ? *merged : nlohmann::json(), rows);
        for (const auto& note : table.notes)  // what `granmix scan` notes about the same rows, as warnings
          if (PyErr_WarnEx(PyExc_UserWarning, note.substr(note.find(": ") + 2).c_str(), 1) != 0)
            throw py::error_already_set();
        const std::string& text = table.text;
        return text;
      },
      py::arg("results"),
      "The CSV text of a chi table (the scan's model line, header, the rows that ran), as `granmix scan` writes it "
      "and ScanTable.read, read_chi_table and chi_table_model read it.");

  // ---- table fits ----
  py::class_<fitting::ScanTable>(m, "ScanTable", "A CSV with named columns (a granmix chi table or your own).")
      .def_static("read", &fitting::ScanTable::read, py::arg("path"))
      .def("has_column", &fitting::ScanTable::has_column)
      .def_property_readonly("source", &fitting::ScanTable::source)
      .def("__len__", [](const fitting::ScanTable& t) { return t.rows().size(); });
  py::class_<fitting::PointComparison>(m, "PointComparison", "A measured point beside the theory at its measured chi.")
      .def_property_readonly("branch", [](const fitting::PointComparison& c) { return c.measured.branch; })
      .def_property_readonly("phi", [](const fitting::PointComparison& c) { return c.measured.phi; })
      .def_property_readonly("chi", [](const fitting::PointComparison& c) { return c.measured.chi; })
      .def_property_readonly("T", [](const fitting::PointComparison& c) { return c.measured.T; })
      .def_property_readonly("T_err", [](const fitting::PointComparison& c) { return c.measured.T_err; })
      .def_property_readonly("T_S", [](const fitting::PointComparison& c) { return c.measured.T_S; })
      .def_property_readonly("T_L", [](const fitting::PointComparison& c) { return c.measured.T_L; })
      .def_readonly("T_theory", &fitting::PointComparison::T_theory)
      .def_readonly("T_S_theory", &fitting::PointComparison::T_S_theory)
      .def_readonly("T_L_theory", &fitting::PointComparison::T_L_theory)
      .def_readonly("relative_error", &fitting::PointComparison::relative_error, "(T_measured - T_theory) / T_theory")
      .def("to_dict", [](const fitting::PointComparison& c) {
        return py::module_::import("json").attr("loads")(point_comparison_record(c).dump());
      }, "a point of `granmix fit temperature`'s JSON (same keys, same numbers)");
  m.def(
      "compare_table_temperatures",
      [](const fitting::ScanTable& t, const theory::Mixture& mix, const theory::Restitution& r,
         const theory::Driving& d, const std::string& branch, const std::string& chi_model, bool override_table_model) {
        check_table_model(t, mix, r, d, {}, override_table_model);
        const bool measured = chi_model.empty();
        return fitting::compare_temperatures(measured_points(t, branch, {}, measured), mix, r, d,
                                             measured ? fitting::ChiProvider{} : theory_chi(chi_model, mix));
      },
      py::arg("table"), py::arg("mixture"), py::arg("restitution"), py::arg("driving"), py::arg("branch") = "",
      py::arg("chi_model") = "", py::arg("override_table_model") = false,
      "The theory at each row's measured chi (or, with chi_model, the theory's chi) beside its measured T "
      "(as `granmix fit temperature [--chi-model]`). A granmix table's own model (chi_table_model) must be the one "
      "given: InputError names what differs, unless override_table_model=True.");
  py::class_<fitting::TemperatureFitSummary>(m, "TemperatureFitSummary",
                                             "alpha (gamma, Tb) fitted to measured temperatures, with its quality.")
      .def_property_readonly("parameters",
                             [](const fitting::TemperatureFitSummary& s) {
                               py::dict d;
                               for (const auto& p : s.parameters) d[py::str(p.name)] = py::make_tuple(p.value, p.error);
                               return d;
                             }, "name -> (value, error); errors scaled by error_scale")
      .def_readonly("chi2", &fitting::TemperatureFitSummary::chi2)
      .def_readonly("dof", &fitting::TemperatureFitSummary::dof)
      .def_readonly("reduced_chi2", &fitting::TemperatureFitSummary::reduced_chi2)
      .def_readonly("p_value", &fitting::TemperatureFitSummary::p_value)
      .def_readonly("error_scale", &fitting::TemperatureFitSummary::error_scale)
      .def_readonly("rejected", &fitting::TemperatureFitSummary::rejected, "p < 1e-3: the theory does not describe the data")
      .def_property_readonly("converged", &fitting::TemperatureFitSummary::converged)
      .def_property_readonly("termination", [](const fitting::TemperatureFitSummary& s) { return to_string(s.termination); })
      .def_readonly("ill_conditioned", &fitting::TemperatureFitSummary::ill_conditioned)
      .def_readonly("warning", &fitting::TemperatureFitSummary::warning)
      .def_readonly("points", &fitting::TemperatureFitSummary::points)
      .def("to_dict", [](const fitting::TemperatureFitSummary& s) {
        nlohmann::json j = temperature_fit_record(s);
        j["points"] = nlohmann::json::array();
        for (const auto& p : s.points) j["points"].push_back(point_comparison_record(p));
        return py::module_::import("json").attr("loads")(j.dump());
      }, "`granmix fit temperature --free`'s \"fit\" JSON (same keys, same numbers), with its points")
      .def("__repr__", &fitting::TemperatureFitSummary::BriefReport);
  m.def(
      "fit_table_temperatures",
      [](const fitting::ScanTable& t, const theory::Mixture& mix, const theory::Restitution& r,
         const theory::Driving& d, const std::vector<std::string>& free, const std::string& branch,
         const std::string& chi_model, bool override_table_model) {
        check_table_model(t, mix, r, d, free, override_table_model);  // the fitted ones are starting guesses
        const bool measured = chi_model.empty();
        std::vector<fitting::FreeParameter> fp;
        for (const auto& f : free) fp.push_back(fitting::parse_free_parameter(f));
        return fitting::fit_temperatures(measured_points(t, branch, {}, measured), mix, r, d, fp,
                                         measured ? fitting::ChiProvider{} : theory_chi(chi_model, mix));
      },
      py::arg("table"), py::arg("mixture"), py::arg("restitution"), py::arg("driving"),
      py::arg("free") = std::vector<std::string>{"alpha"}, py::arg("branch") = "", py::arg("chi_model") = "",
      py::arg("override_table_model") = false,
      "`granmix fit temperature --free ... [--chi-model NAME]`: the restitution and driving are starting guesses "
      "for the free parameters; the rest of the model must be the table's own (InputError, unless "
      "override_table_model=True).");
  py::class_<BranchCurve>(m, "BranchCurve", "One branch's chi fit and T(phi) across its data.")
      .def_readonly("branch", &BranchCurve::branch)
      .def_property_readonly("model", [](const BranchCurve& c) { return c.fit.model; })
      .def_property_readonly("rejected", [](const BranchCurve& c) { return c.fit.rejected; })
      .def_property_readonly("warning", [](const BranchCurve& c) { return c.fit.warning; })
      .def_readonly("phi_min", &BranchCurve::phi_min)
      .def_readonly("phi_max", &BranchCurve::phi_max)
      .def_readonly("melted_phi", &BranchCurve::melted_phi, "S1 rows left out: the crystal melted (F_S1 < 0.5)")
      .def_property_readonly("curve", [](const BranchCurve& c) {
        std::vector<double> phi, T, T_err, T_S, T_L;
        for (const auto& p : c.curve)
          phi.push_back(p.phi), T.push_back(p.T), T_err.push_back(p.T_err), T_S.push_back(p.T_S), T_L.push_back(p.T_L);
        return py::dict(py::arg("phi") = phi, py::arg("T") = T, py::arg("T_err") = T_err, py::arg("T_S") = T_S,
                        py::arg("T_L") = T_L);
      });
  m.def(
      "branch_curves",
      [](const fitting::ScanTable& t, const theory::Mixture& mix, const theory::Restitution& r,
         const theory::Driving& d, const std::string& branch, int points, bool override_table_model) {
        check_table_model(t, mix, r, d, {}, override_table_model);
        return branch_curves(t, branch, {}, mix, r, d, points);
      },
      py::arg("table"), py::arg("mixture"), py::arg("restitution"), py::arg("driving"), py::arg("branch") = "",
      py::arg("points") = 50, py::arg("override_table_model") = false,
      "Per branch: the chi fit (melted S1 rows left out) and T(phi) with bands (the table's own model, as above).");

  py::class_<PhaseEstimate>(m, "PhaseEstimate", "One coexisting phase's temperatures from a table's branch curve.")
      .def_readonly("phi", &PhaseEstimate::phi)
      .def_readonly("T", &PhaseEstimate::T)
      .def_readonly("T_err", &PhaseEstimate::T_err)
      .def_readonly("T_S", &PhaseEstimate::T_S)
      .def_readonly("T_L", &PhaseEstimate::T_L)
      .def_readonly("from_fit", &PhaseEstimate::from_fit, "the fitted branch curve (inside its data), else the theory's chi model")
      .def_readonly("chi_source", &PhaseEstimate::chi_source)
      .def_readonly("chi_warning", &PhaseEstimate::chi_warning, "the theory model's caveat at phi ('' where validated)");
  py::class_<TableCoexistence>(m, "TableCoexistence", "Two coexisting phases and T_crystal - T_liquid with its error.")
      .def_readonly("liquid", &TableCoexistence::liquid)
      .def_readonly("crystal", &TableCoexistence::crystal)
      .def_readonly("difference", &TableCoexistence::difference, "T_crystal - T_liquid")
      .def_readonly("difference_err", &TableCoexistence::difference_err)
      .def_readonly("hotter", &TableCoexistence::hotter);
  py::class_<TemperatureTableFit>(m, "TemperatureTableFit",
                                  "`granmix fit temperature` whole: points, optional fit, branch curves, coexistence.")
      .def_readonly("fit", &TemperatureTableFit::fit, "TemperatureFitSummary with free parameters, else None")
      .def_readonly("points", &TemperatureTableFit::points)
      .def_readonly("curves", &TemperatureTableFit::curves)
      .def_readonly("coexistence", &TemperatureTableFit::coexistence, "TableCoexistence, or None")
      .def_readonly("messages", &TemperatureTableFit::messages, "the CLI's stderr lines: 'warning: ...', 'note: ...'")
      .def_readonly("warned", &TemperatureTableFit::warned, "a quality warning (the CLI's --strict exits 3)")
      .def("to_dict", [](const TemperatureTableFit& f) {
        return py::module_::import("json").attr("loads")(temperature_table_record(f).dump());
      }, "`granmix fit temperature`'s JSON without provenance (same keys, same numbers)")
      .def("__repr__", [](const TemperatureTableFit& f) {
        std::string s = "TemperatureTableFit(" + std::to_string(f.points.size()) + " points, " +
                        std::to_string(f.curves.size()) + " branch curves";
        if (f.fit) s += ", fit: " + f.fit->BriefReport();
        if (f.coexistence) s += ", coexistence: " + f.coexistence->hotter + " hotter";
        return s + (f.warned ? ", WARNED)" : ")");
      });
  m.def(
      "fit_temperature_table",
      [](const fitting::ScanTable& t, const theory::Mixture& mix, const theory::Restitution& r,
         const theory::Driving& d, const std::vector<std::string>& free, const std::string& branch,
         const std::string& chi_model, int curve_points, std::optional<std::array<double, 2>> coexistence,
         const std::string& coexistence_profile, bool override_table_model) {
        TemperatureTableOptions o;
        o.free = free, o.branch = branch, o.chi_model = chi_model, o.curve_points = curve_points;
        o.coexistence = coexistence, o.coexistence_profile = coexistence_profile;
        o.validate();
        check_table_model(t, mix, r, d, free, override_table_model);
        TemperatureTableFit f = fit_temperature_table(t, mix, r, d, o);
        for (const auto& message : f.messages)  // the CLI's stderr warnings, as Python warnings
          if (message.rfind("warning: ", 0) == 0 &&
              PyErr_WarnEx(PyExc_UserWarning, message.substr(9).c_str(), 1) != 0)
            throw py::error_already_set();
        return f;
      },
      py::arg("table"), py::arg("mixture"), py::arg("restitution"), py::arg("driving"),
      py::arg("free") = std::vector<std::string>{}, py::arg("branch") = "", py::arg("chi_model") = "",
      py::arg("curve_points") = 50, py::arg("coexistence") = py::none(), py::arg("coexistence_profile") = "",
      py::arg("override_table_model") = false,
      "`granmix fit temperature` (docs/fitting.md §2): the theory beside each row (free: fit alpha, gamma, Tb), "
      "T(phi) per branch from the fitted chi_ij(phi), and with coexistence=(phi_liq, phi_sol) (or a phi(x) CSV "
      "coexistence_profile) the two phases' temperatures. Its warnings are Python UserWarnings.");

  // ---- trajectories and their analysis ----
  m.def("read_xyz_frames", &sim::read_xyz_frames, py::arg("path"), py::arg("drop_truncated_tail") = false,
        "Every frame of an extended-XYZ file (docs/sampler.md §8) as Configurations.");
  py::class_<TrajectoryAnalysis>(m, "TrajectoryAnalysis", "Block averages over a trajectory's frames as (mean, error).")
      .def("to_dict", [](const TrajectoryAnalysis& a) {
        return py::module_::import("json").attr("loads")(analysis_record(a).dump());
      }, "`granmix analyze --format json`'s result for one file (without file and branch): same keys, same numbers")
      .def_readonly("frames", &TrajectoryAnalysis::frames)
      .def_readonly("N", &TrajectoryAnalysis::N)
      .def_readonly("phi", &TrajectoryAnalysis::phi)
      .def_property_readonly("T_S", [](const TrajectoryAnalysis& a) { return py::make_tuple(a.T_S.mean, a.T_S.error); })
      .def_property_readonly("T_L", [](const TrajectoryAnalysis& a) { return py::make_tuple(a.T_L.mean, a.T_L.error); })
      .def_property_readonly("T", [](const TrajectoryAnalysis& a) { return py::make_tuple(a.T.mean, a.T.error); })
      .def_property_readonly("q4", [](const TrajectoryAnalysis& a) { return py::make_tuple(a.q4.mean, a.q4.error); })
      .def_property_readonly("F_S1", [](const TrajectoryAnalysis& a) { return py::make_tuple(a.F_S1.mean, a.F_S1.error); })
      .def_property_readonly("chi_contact", [](const TrajectoryAnalysis& a) {
        py::list l;
        for (const auto& e : a.chi_contact) l.append(py::make_tuple(e.mean, e.error));
        return l;
      }, "g_ij at contact (SS, LS, LL), each (mean, error)")
      .def_property_readonly("chi", [](const TrajectoryAnalysis& a) -> py::object {
        if (!has_collision_route(a)) return py::none();
        py::list l;
        for (const auto& e : a.chi) l.append(py::make_tuple(e.mean, e.error));
        return l;
      }, "collision-route chi_ij (SS, LS, LL) from the frames' velocities (docs/sampler.md Eq. S6), each (mean, error); None without velocities")
      .def_readonly("approach_horizon", &TrajectoryAnalysis::approach_horizon)
      .def_property_readonly("profiles", [](const TrajectoryAnalysis& a) { return profile_dict(a.profiles); },
                             "with profile_bin > 0: x, phi, x_S, q4, T_S, T_L along x (lists)")
      .def_property_readonly("rdf", [](const TrajectoryAnalysis& a) {
        py::dict d;
        d["r"] = a.rdf_r;
        const char* names[3] = {"SS", "LS", "LL"};
        for (int p = 0; p < 3; ++p) {
          std::vector<double> g, e;
          for (const auto& x : a.rdf[p]) g.push_back(x.mean), e.push_back(x.error);
          d[py::str(std::string("g_") + names[p])] = g;
          d[py::str(std::string("g_") + names[p] + "_err")] = e;
        }
        return d;
      }, "with rdf_max > 0: r and g_SS, g_LS, g_LL with errors (lists)")
      .def("__repr__", &TrajectoryAnalysis::BriefReport);
  py::class_<sim::GsdReader>(m, "GsdReader", "A GSD trajectory read frame by frame (docs/sampler.md §8-9).")
      .def(py::init<const std::string&, const std::string&, double>(), py::arg("path"), py::arg("types") = "",
           py::arg("timestep") = 1.0)
      .def_property_readonly("frames", &sim::GsdReader::frames)
      .def("read", [](sim::GsdReader& r, std::uint64_t frame) {
        sim::Configuration c;
        r.read(frame, c);
        return c;
      }, py::arg("frame"), "frame `frame` as a Configuration");
  m.def(
      "analyze_frames",
      [](const std::vector<sim::Configuration>& frames, const sim::ModelParameters& model, int blocks,
         std::size_t skip, double rc, double profile_bin, double rdf_max, double rdf_bin) {
        AnalyzeOptions o;
        o.blocks = blocks, o.skip = skip, o.rc = rc, o.profile_bin = profile_bin, o.rdf_max = rdf_max, o.rdf_bin = rdf_bin;
        py::gil_scoped_release release;
        return analyze_frames(frames, model, o);
      },
      py::arg("frames"), py::arg("model"), py::arg("blocks") = 10, py::arg("skip") = 0, py::arg("rc") = 1.25,
      py::arg("profile_bin") = 0.0, py::arg("rdf_max") = 0.0, py::arg("rdf_bin") = 0.02,
      "`granmix analyze`: the sampler's snapshot observables over frames, block-averaged with errors.");

  m.def(
      "read_trajectory",
      [](const std::string& path, const std::string& format, const std::string& species, double timestep,
         const std::string& h5md_group) {
        return read_trajectory(path, {format, species, timestep, h5md_group});
      },
      py::arg("path"), py::arg("input_format") = "auto", py::arg("species") = "1=S,2=L", py::arg("timestep") = 1.0,
      py::arg("h5md_group") = "",
      "Every frame of a trajectory as Configurations, whatever its format (docs/sampler.md §9): extended XYZ, "
      "LAMMPS text dump, GSD, H5MD; input_format 'auto' goes by the extension, as `granmix analyze --input-format`.");
  m.def(
      "analyze_trajectory",
      [](const std::string& path, const sim::ModelParameters& model, int blocks, std::size_t skip, double rc,
         double profile_bin, double rdf_max, double rdf_bin, const std::string& format, const std::string& species,
         double timestep, const std::string& h5md_group) {
        AnalyzeOptions o;
        o.blocks = blocks, o.skip = skip, o.rc = rc, o.profile_bin = profile_bin, o.rdf_max = rdf_max, o.rdf_bin = rdf_bin;
        o.validate();
        py::gil_scoped_release release;
        return analyze_trajectory(path, model, o, {format, species, timestep, h5md_group});
      },
      py::arg("path"), py::arg("model"), py::arg("blocks") = 10, py::arg("skip") = 0, py::arg("rc") = 1.25,
      py::arg("profile_bin") = 0.0, py::arg("rdf_max") = 0.0, py::arg("rdf_bin") = 0.02, py::arg("input_format") = "auto",
      py::arg("species") = "1=S,2=L", py::arg("timestep") = 1.0, py::arg("h5md_group") = "",
      "`granmix analyze FILE` for one file of any format (GSD streamed frame by frame): a TrajectoryAnalysis.");
  m.def("analysis_branch", &analysis_branch, py::arg("analysis"),
        "'s1' when most large disks sit in S1 order (F_S1 >= 0.5), else 'fluid': `granmix analyze --branch auto`");

  // ---- coexistence ----
  py::class_<CoexistenceOptions>(m, "CoexistenceOptions", "Direct coexistence (docs/coexistence.md).")
      .def(py::init([](double phi, std::size_t N, double aspect, int replicas, double crystal_phi, double q4_solid,
                       double q4_liquid, bool calibrate, unsigned jobs) {
             CoexistenceOptions o;
             o.phi = phi, o.N = N, o.aspect = aspect, o.replicas = replicas, o.crystal_phi = crystal_phi;
             o.q4_solid = q4_solid, o.q4_liquid = q4_liquid, o.calibrate = calibrate, o.jobs = jobs;
             o.validate();
             return o;
           }),
           py::arg("phi") = 0.85, py::arg("N") = 2000, py::arg("aspect") = 3.0, py::arg("replicas") = 3,
           py::arg("crystal_phi") = 0.86, py::arg("q4_solid") = 0.96, py::arg("q4_liquid") = 0.5,
           py::arg("calibrate") = false, py::arg("jobs") = 0)
      .def_readonly("phi", &CoexistenceOptions::phi)
      .def_readonly("N", &CoexistenceOptions::N)
      .def_readonly("replicas", &CoexistenceOptions::replicas);
  py::class_<CoexistenceReplica>(m, "CoexistenceReplica",
                                 "One replica of a direct-coexistence run: its seed, outcome, phases and profile")
      .def_readonly("seed", &CoexistenceReplica::seed)
      .def_readonly("error", &CoexistenceReplica::error)
      .def_readonly("outcome", &CoexistenceReplica::outcome)
      .def_readonly("crystal_fraction", &CoexistenceReplica::crystal_fraction)
      .def_property_readonly("profile", [](const CoexistenceReplica& r) { return profile_dict(r.profile); },
                             "x (slab centred), phi, x_S, q4, T_S, T_L per bin");
  py::class_<CoexistenceSummary>(m, "CoexistenceSummary",
                                 "Averages over the coexisting replicas as (mean, error, replicas), or None.")
      .def_readonly("outcome", &CoexistenceSummary::outcome)
      .def_readonly("hotter", &CoexistenceSummary::hotter)
      .def_readonly("replicas", &CoexistenceSummary::replicas)
      .def_readonly("failed_replicas", &CoexistenceSummary::failed_replicas)
      .def_property_readonly("phi_liq", [](const CoexistenceSummary& s) { return average(s.phi_liq); })
      .def_property_readonly("phi_sol", [](const CoexistenceSummary& s) { return average(s.phi_sol); })
      .def_property_readonly("T_liquid", [](const CoexistenceSummary& s) { return average(s.T_liquid); })
      .def_property_readonly("T_crystal", [](const CoexistenceSummary& s) { return average(s.T_crystal); })
      .def_property_readonly("T_crystal_minus_liquid",
                             [](const CoexistenceSummary& s) { return average(s.T_crystal_minus_liquid); })
      .def("to_json", &CoexistenceSummary::to_json, "the JSON `granmix coexist` writes (without provenance)")
      .def("__repr__", &CoexistenceSummary::BriefReport);
  m.def(
      "run_coexistence",
      [](const sim::ModelParameters& model, const sim::SampleOptions& sampling, const CoexistenceOptions& options,
         std::uint64_t seed) {
        py::gil_scoped_release release;
        return run_coexistence(model, sampling, options, seed);
      },
      py::arg("model"), py::arg("sampling"), py::arg("options"), py::arg("seed") = 1,
      "The replicas of `granmix coexist` (replica k: seed + k) and their averages.");
  py::class_<CoexistenceScanPoint>(m, "CoexistenceScanPoint",
                                   "One (alpha, T_b) point of run_coexistence_scan: its CoexistenceSummary")
      .def_readonly("index", &CoexistenceScanPoint::index)
      .def_readonly("alpha", &CoexistenceScanPoint::alpha)
      .def_readonly("Tb", &CoexistenceScanPoint::Tb);
  m.def(
      "run_coexistence_scan",
      [](const sim::ModelParameters& model, const sim::SampleOptions& sampling, const CoexistenceOptions& options,
         const std::vector<double>& alphas, const std::vector<double>& Tbs, std::uint64_t seed,
         const std::string& work_dir) {
        CoexistenceScanSetup setup;
        setup.model = model, setup.sampling = sampling, setup.coexistence = options, setup.seed = seed;
        const auto points = coexistence_scan_points(alphas, Tbs);
        CoexistenceScanOptions o;
        o.work_dir = work_dir;
        std::vector<CoexistenceScanResult> results;
        {
          py::gil_scoped_release release;
          results = run_coexistence_scan(setup, points, o);
        }
        std::string table = coexistence_scan_header();
        for (const auto& p : points) table += coexistence_scan_row(p, results[p.index].json);
        return py::make_tuple(points, table);
      },
      py::arg("model"), py::arg("sampling"), py::arg("options"), py::arg("alphas"), py::arg("Tbs"),
      py::arg("seed") = 1, py::arg("work_dir") = "",
      "`granmix coexist-scan`: run_coexistence over alphas x Tbs (alpha = 1 added; point k: seed + 1000 k). "
      "Returns (points, the phase-diagram CSV text).");
}
