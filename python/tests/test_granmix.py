"""Tests of the Python bindings: every exposed function is called, numbers are
checked against the C++ command-line tool run on the same inputs (to 1e-12),
and bad input raises the documented exceptions. Run by ctest with PYTHONPATH
pointing at build/python and GRANMIX_CLI at build/bin/granmix."""
import json
import math
import os
import re
import subprocess
import time

import numpy as np
import pytest

import granmix as g

CLI = os.environ.get("GRANMIX_CLI", "granmix")


def cli(*args):
    out = subprocess.run([CLI, *args], check=True, capture_output=True, text=True).stdout
    return json.loads(out)


def close(a, b, rel=1e-12):
    return abs(a - b) <= rel * max(abs(a), abs(b), 1e-300)


@pytest.mark.parametrize("solver", [g.SolverKind.newton, g.SolverKind.gsl, g.SolverKind.kinsol])
def test_steady_state_matches_the_cli(solver):
    mix = g.Mixture(q=0.476, xs=0.5)
    chi = g.jenkins_mancini().evaluate(mix, 0.5)
    s = g.steady_state(g.EnergyBalance(mix, 0.5, g.Restitution(0.9), g.Driving(gamma=1.0, Tb=25.0), chi), solver)
    j = cli("predict", "--phi", "0.5", "--alpha", "0.9", "--Tb", "25", "--chi-model", "jenkins-mancini",
            "--solver", solver.name)
    assert s.converged
    assert close(s.T_S, j["T_S"], 1e-12) and close(s.T_L, j["T_L"], 1e-12)
    assert close(chi.LS, j["chi_LS"]) and close(s.mean_temperature, j["T"])


def test_energy_balance_pieces_and_chi_models():
    mix = g.Mixture()
    b = g.EnergyBalance(mix, 0.3, g.Restitution(1.0), g.Driving(), g.ContactValues(1.2, 1.3, 1.4))
    assert b.collisional_loss_rate(0, 1, (5.0, 5.0)) == 0.0  # elastic, equal temperatures
    F = b.time_derivative((25.0, 25.0))
    assert abs(F[0]) < 1e-12 and abs(F[1]) < 1e-12
    J = b.jacobian((10.0, 12.0))
    assert len(J) == 2 and J[0][0] < 0
    assert b.collision_frequency(1, 1, (1.0, 1.0)) > 0
    assert close(g.henderson().evaluate(mix, 0.4).LL, (1 - 7 * 0.4 / 16) / 0.36)
    assert g.constant_chi(g.ContactValues(0.0, 2.0, 3.0)).evaluate(mix, 0.9).SS == 0.0
    t = g.table_chi([0.1, 0.3, 0.6], [1.1, 1.5, 3.0], [1.2, 1.6, 3.4], [1.3, 1.8, 4.2])
    assert close(t.evaluate(mix, 0.3).LL, 1.8)
    assert g.jenkins_mancini().max_area_fraction(mix) == 0.84


def test_transient_and_cooling_match_the_cli_and_haff():
    mix = g.Mixture()
    cooling = g.EnergyBalance(mix, 0.2, g.Restitution(0.9), g.Driving(gamma=0.0), g.henderson().evaluate(mix, 0.2))
    hcs = g.homogeneous_cooling_state(cooling)
    j = cli("hcs", "--phi", "0.2", "--alpha", "0.9", "--chi-model", "henderson")
    assert close(hcs["T_ratio"], j["T_ratio"]) and close(hcs["cooling_coefficient"], j["cooling_coefficient"])
    T0 = (4.0 * hcs["T_ratio"], 4.0)
    zeta0 = hcs["cooling_coefficient"] * 2.0
    T = g.integrate_temperatures(cooling, T0, [0.0, 5.0, 50.0])
    assert T.shape == (3, 2)
    for k, t in enumerate([0.0, 5.0, 50.0]):
        assert T[k, 1] == pytest.approx(g.haff_temperature(4.0, zeta0, t), rel=1e-7)


def test_sampler_matches_the_cli_bit_for_bit(tmp_path):
    m = g.ModelParameters(alpha=0.94, Tb=25.0)
    c = g.make_s1_crystal(m, 200, 0.86, temperature=25.0, seed=3)
    r = g.Sampler(m, c, 3, g.SampleOptions(equilibrate=0.5, time=1.0, sample_interval=0.1, blocks=4)).run()
    j = cli("sample", "--N", "200", "--phi", "0.86", "--init", "s1", "--seed", "3", "--equilibrate", "0.5",
            "--time", "1", "--sample-interval", "0.1", "--blocks", "4")
    assert r["T_S"]["mean"] == j["T_S"] and r["T_L"]["error"] == j["T_L_err"]
    assert r["chi_LL"]["mean"] == j["chi_LL"] and r["chi_LL_contact"]["mean"] == j["chi_LL_contact"] and r["collisions"] == j["collisions"]
    assert r["series"].shape[1] == 8 and len(r["profiles"]["phi"]) > 0
    assert r["T_S_snapshot"]["mean"] == j["T_S_snapshot"] and "target" not in r
    # the same numbers as attributes of a result class (freud's style), read-only, with a repr
    assert isinstance(r, g.SampleResult) and isinstance(r.T_S, g.Estimate)
    assert r.T_S.mean == j["T_S"] and r.T_L.error == j["T_L_err"] and r.chi_LS.mean == j["chi_LS"]
    assert r.Z.mean == j["Z"] and r.N == 200 and r.target is None and r.units("T_S") == "energy"
    assert r.stationary is True and r.warnings == {k: j[k] for k in ("warning", "equilibration_warning", "error_warning", "target_warning") if k in j}
    assert "SampleResult" in repr(r) and "±" in repr(r.T_S) and float(r.T_S) == j["T_S"]
    with pytest.raises(AttributeError):
        r.T_S.mean = 0.0
    with pytest.raises(TypeError, match="read-only"):
        r["T_S"] = 1.0
    with pytest.raises(AttributeError, match="no 'chi_XY'"):
        r.chi_XY
    # still a dict for the code written against the old return value: iteration, JSON, pickling
    import copy
    import pickle
    assert set(r) >= {"T_S", "chi_LL", "series"} and len(r) == len(list(r.items()))
    assert json.loads(json.dumps(r["T_S"])) == {"mean": j["T_S"], "error": j["T_S_err"]}
    again = pickle.loads(pickle.dumps(r))
    assert isinstance(again, g.SampleResult) and again.T_L == r.T_L and copy.deepcopy(r) is r


def test_sample_result_has_every_number_of_summary_json(tmp_path):
    # One record for both faces (workflows::sample_summary): each summary.json key is in the
    # Python result with the same value (<key>, <key>_err -> an Estimate).
    m = g.ModelParameters(alpha=0.9, Tb=25.0)
    c = g.make_s1_crystal(m, 200, 0.86, temperature=25.0, seed=4)
    r = g.Sampler(m, c, 4, g.SampleOptions(equilibrate=0.5, time=2.0, sample_interval=0.1, blocks=4)).run()
    j = cli("sample", "--N", "200", "--phi", "0.86", "--init", "s1", "--alpha", "0.9", "--Tb", "25", "--seed", "4", "--equilibrate", "0.5",
            "--time", "2", "--sample-interval", "0.1", "--blocks", "4")
    cli_only = {"provenance", "production_wall_seconds", "collisions_per_second"}  # the run's own, not physics
    for key, value in j.items():
        if key in cli_only or (key.endswith("_err") and key[:-4] in j):
            continue
        assert key in r, key
        if key + "_err" in j:
            assert (r[key].mean, r[key].error) == (value, j[key + "_err"]), key
        else:
            assert r[key] == value, key
    assert r.a2_S.mean == j["a2_S"] and r.collision_frequency["LS"]["mean"] == j["collision_frequency"]["LS"]["mean"]
    assert r.timeseries["T"]["correlation_time"] == j["timeseries"]["T"]["correlation_time"]


def test_targeted_sampler_matches_the_cli(tmp_path):
    # docs/sampler.md §6a: the same stopping rule and the same numbers as `granmix sample --target`.
    m = g.ModelParameters(alpha=0.94, Tb=34.175)
    c = g.make_fluid(m, 300, 0.5, temperature=34.175, seed=4)
    opts = g.SampleOptions(equilibrate=0.5, time=2.0, sample_interval=0.05, blocks=4,
                           target_error={"T_S": 0.01, "T_L": 0.01, "chi_LL": 0.01}, max_time=40.0)
    r = g.Sampler(m, c, 4, opts).run()
    t = r["target"]
    assert r.target.reached and r.target.termination == "converged" and r.target.targets["chi_LL"]["relative_error"] <= 0.01 and "TargetReport" in repr(r.target)
    assert t["reached"] and t["keys"]["chi_LL"]["relative_error"] <= 0.01 and t["keys"]["chi_SS"]["target"] == 0
    assert t["production_time"] >= 2.0
    with pytest.raises(g.ParameterError, match="target_error"):
        g.SampleOptions(target_error={"chi_XX": 0.1})
    with pytest.raises(g.ParameterError, match="max_time"):
        g.SampleOptions(time=2.0, target_error=0.01, max_time=1.0)


def test_simulation_object_arrays_and_checkpoint(tmp_path):
    m = g.ModelParameters(alpha=1.0, gamma=0.0, Tb=1.0)
    c = g.make_fluid(m, 300, 0.5, temperature=1.0, seed=2)
    x = c.x
    assert isinstance(x, np.ndarray) and x.base is not None  # a view, not a copy
    x[0] = x[0]  # writable view of the configuration's memory
    sim = g.Simulation(m, c, 5)
    sim.run(1.0)
    sim.check_no_overlaps()
    conf = sim.configuration()
    energy = 0.5 * np.sum(np.where(conf.species == 0, m.mass(0), m.mass(1)) * (conf.vx ** 2 + conf.vy ** 2))
    assert energy / len(conf) == pytest.approx(1.0, rel=1e-10)  # elastic NVE conserves energy
    sim.resynchronize()  # a checkpoint: the state is exact from here on
    copy = g.Simulation.from_state(sim.state())
    sim.run(0.5)
    copy.run(0.5)
    assert np.array_equal(sim.configuration().x, copy.configuration().x)
    path = str(tmp_path / "final.xyz")
    g.write_xyz(path, conf, m)
    back = g.read_xyz(path, m)
    assert np.array_equal(back.y, conf.y)
    order = g.bond_order(g.make_s1_crystal(m, 200, 0.86, temperature=1.0, seed=1))
    assert order["q4"] == pytest.approx(1.0) and order["F_S1"] == 1.0
    assert len(g.make_slab(m, 400, 0.6, temperature=1.0)) == 400
    assert len(g.make_hex_patches(m, 400, 0.5, temperature=1.0)) == 400


def test_list_shell_is_a_speed_knob_not_physics():
    # A thick and a thin neighbour-list shell: the same elastic dynamics (energy
    # conserved, no overlap) with longer or shorter lists; a bad value is refused.
    m = g.ModelParameters(alpha=1.0, gamma=0.0, Tb=1.0)
    c = g.make_fluid(m, 400, 0.7, temperature=1.0, seed=3)
    lengths = []
    for shell in (0.05, 0.6):
        sim = g.Simulation(m, c, 1)
        sim.list_shell = shell
        assert sim.list_shell == pytest.approx(shell)
        sim.run(2.0)
        sim.check_no_overlaps()
        conf = sim.configuration()
        energy = 0.5 * np.sum(np.where(conf.species == 0, m.mass(0), m.mass(1)) * (conf.vx ** 2 + conf.vy ** 2))
        assert energy / len(conf) == pytest.approx(1.0, rel=1e-10)
        assert sim.statistics()["list_updates"] > 0
        lengths.append(sim.mean_list_length)
    assert lengths[1] > 2 * lengths[0]
    with pytest.raises(ValueError, match="list_shell"):
        g.Simulation(m, c, 1).list_shell = -1.0


def test_sampler_checkpoint_resume_and_chi_table_file(tmp_path):
    m = g.ModelParameters(alpha=0.9, Tb=10.0, dt=0.02, allow_large_dt=True)  # a coarse bath: only the resume is tested
    c = g.make_fluid(m, 300, 0.5, temperature=10.0, seed=8)
    ckpt = str(tmp_path / "run.ckpt")
    opts = g.SampleOptions(equilibrate=0.5, time=2.0, sample_interval=0.1, blocks=4, checkpoint_every=0.8,
                           checkpoint_path=ckpt)
    full = g.Sampler(m, c, 8, opts).run()
    resumed = g.Sampler.resume(ckpt)  # the last checkpoint (t = 2.4; the run ends at 2.5)
    assert resumed.simulation().time == pytest.approx(2.4)
    again = resumed.run()
    assert again["T_S"]["mean"] == full["T_S"]["mean"] and again["collisions"] == full["collisions"]
    sim = g.Simulation(m, c, 8)
    sim.run_until(0.3)
    assert sim.time == 0.3
    table = tmp_path / "chi.csv"
    table.write_text("phi,chi_SS,chi_LS,chi_LL\n0.1,1.1,1.2,1.3\n0.3,1.5,1.6,1.8\n")
    assert g.read_chi_table(str(table)).evaluate(g.Mixture(), 0.3).LS == pytest.approx(1.6)
    assert m.contact_distance(0, 1) == pytest.approx(0.476 ** 0.5)


def test_fits_match_the_cli(tmp_path):
    rng = np.random.default_rng(4)
    mix = g.Mixture()
    phi = np.array([0.1, 0.3, 0.5, 0.6, 0.7, 0.78])
    jm = g.jenkins_mancini()
    chi = np.array([[jm.evaluate(mix, p).SS, jm.evaluate(mix, p).LS, jm.evaluate(mix, p).LL] for p in phi])
    err = 0.02 * chi
    chi = chi + err * rng.standard_normal(chi.shape)
    model, ill, warning = g.fit_chi_branch(phi, chi, err, g.Branch.fluid, mix)
    table = tmp_path / "chi.csv"
    with open(table, "w") as f:
        f.write("branch,phi,chi_SS,chi_SS_err,chi_LS,chi_LS_err,chi_LL,chi_LL_err\n")
        for p, c, e in zip(phi, chi, err):
            f.write("fluid,%r,%r,%r,%r,%r,%r,%r\n" % (p, c[0], e[0], c[1], e[1], c[2], e[2]))
    j = cli("fit", "chi", "--table", str(table), "--branch", "fluid")
    for k, name in enumerate(["chi_SS", "chi_LS", "chi_LL"]):
        for a, b in zip(model.parameters(k), j["pairs"][name]["parameters"]):
            assert close(a, b, 1e-12)
    curve = g.temperature_curve(model, mix, g.Restitution(0.94), g.Driving(1.0, 34.175), [0.2, 0.5])
    assert len(curve["T"]) == 2 and all(e > 0 for e in curve["T_err"])
    s1, _, _ = g.fit_chi_branch(np.array([0.86, 0.88, 0.9]), np.array([[0, 4, 3], [0, 5.5, 4.5], [0, 8, 7]]),
                                np.array([[0, 0.1, 0.1], [0, 0.1, 0.1], [0, 0.2, 0.2]]), g.Branch.s1, mix)
    assert not s1.fitted(0)
    co = g.coexistence_temperatures(model, s1, mix, g.Restitution(0.94), g.Driving(1.0, 34.175), 0.78, 0.86)
    assert co["hotter"] in ("crystal", "liquid", "equal within errors")
    # alpha fit on exact synthetic data recovers alpha
    T = [g.steady_state(g.EnergyBalance(mix, p, g.Restitution(0.9), g.Driving(1.0, 34.175), jm.evaluate(mix, p)))
         for p in phi]
    fit = g.fit_temperatures(list(phi), [[jm.evaluate(mix, p).SS, jm.evaluate(mix, p).LS, jm.evaluate(mix, p).LL] for p in phi],
                             [t.T_S for t in T], [0.01 * t.T_S for t in T], [t.T_L for t in T], [0.01 * t.T_L for t in T],
                             mix, g.Restitution(0.97), g.Driving(1.0, 34.175), ["alpha"])
    assert fit.parameters["alpha"][0] == pytest.approx(0.9, abs=1e-6) and fit.converged and fit.termination == "converged"
    x = [(k + 0.5) * 2.2 for k in range(30)]
    prof = [0.826 + 0.0145 * (math.tanh((u - 20) / 1.5) - math.tanh((u - 45) / 1.5)) for u in x]
    pf = g.fit_tanh_profile(x, prof)
    with open(tmp_path / "p.csv", "w") as f:
        f.write("x,phi\n" + "".join("%r,%r\n" % (a, b) for a, b in zip(x, prof)))
    jp = cli("fit", "profile", "--profile", str(tmp_path / "p.csv"))
    assert close(pf.phi_sol, jp["phi_sol"], 1e-12) and pf.phi_liq == pytest.approx(0.826, abs=1e-6)
    assert pf.termination == jp["termination"] == "converged" and "CONVERGED" in repr(pf)
    assert pf["phi_sol"] == pf.phi_sol and fit["parameters"]["alpha"] == fit.parameters["alpha"]  # old dict access


def test_errors_are_python_exceptions_with_the_cli_messages():
    with pytest.raises(g.ParameterError, match=r"alpha = 1.5 is outside the allowed range \(0, 1\]"):
        g.Restitution(1.5)
    with pytest.raises(ValueError, match=r"q = 2"):
        g.Mixture(q=2.0)
    with pytest.raises(g.ParameterError, match=r"phi = 0.9 is outside the allowed range \(0, 0.84\)"):
        g.henderson().evaluate(g.Mixture(), 0.9)
    with pytest.raises(g.NoSteadyState, match="gamma = 0"):
        g.steady_state(g.EnergyBalance(g.Mixture(), 0.3, g.Restitution(0.9), g.Driving(gamma=0.0), g.ContactValues()))
    with pytest.raises(g.InputError, match="cannot open"):
        g.read_chi_table("/nonexistent/table.csv")
    overlapping = g.Configuration(10, 10, np.array([1, 1], dtype=np.uint8), np.array([1.0, 1.5]),
                                  np.array([1.0, 1.0]), np.zeros(2), np.zeros(2))
    # A configuration handed in with overlaps is bad input, not a failed run.
    with pytest.raises(g.InputError, match="overlapping disks"):
        g.Simulation(g.ModelParameters(), overlapping, 1)
    with pytest.raises(g.ParameterError, match="different lengths"):
        g.Configuration(10, 10, np.array([1], dtype=np.uint8), np.array([1.0, 2.0]), np.array([1.0]), np.zeros(1), np.zeros(1))
    with pytest.raises(g.ParameterError, match="N = 1"):
        g.make_fluid(g.ModelParameters(), 1, 0.3)


def test_default_chi_models_and_coexistence_match_the_cli():
    mix = g.Mixture(q=0.476, xs=0.5)
    r = g.Restitution(0.94)
    fluid = g.default_chi("fluid", mix, r)
    s1 = g.default_chi("s1", mix, r)
    assert fluid.name() == "lens" and s1.name() == "s1-cell"
    assert "validated" in s1.validity() or "within" in s1.validity()
    assert g.default_chi("fluid", g.Mixture(q=0.476, xs=0.5, contact_rule=g.ContactRule.additive)).name() == "jenkins-mancini"
    j = cli("predict", "--phi", "0.5", "--Tb", "34.175")
    chi = fluid.evaluate(mix, 0.5)
    assert close(chi.SS, j["chi_SS"]) and close(chi.LL, j["chi_LL"])
    assert j["provenance"]["parameters"]["chi_model"] == "lens"
    js = cli("predict", "--phi", "0.88", "--branch", "s1", "--Tb", "34.175")
    v = s1.evaluate(mix, 0.88)
    assert v.SS == 0 and close(v.LS, js["chi_LS"]) and close(v.LL, js["chi_LL"])
    c = g.predict_coexistence(mix, r, g.Driving(gamma=1, Tb=34.175), 0.8125, 0.857)
    jc = cli("predict", "--coexistence", "0.8125,0.857", "--Tb", "34.175")
    assert c.hotter == jc["hotter"] == "crystal"
    assert close(c.difference, jc["difference"]) and close(c.liquid.T, jc["liquid"]["T"])
    cp = g.s1_close_packing(mix)
    assert cp.limiting_pair == "LL" and abs(cp.area_fraction - 0.96335) < 1e-5
    c1 = g.first_order_chi_coefficients(g.Mixture(q=1.0))
    assert close(c1.LL, 8 / 3 - 2 * math.sqrt(3) / math.pi, 1e-13)
    d1 = g.second_order_chi_coefficients(g.Mixture(q=1.0))
    assert abs(d1.LL / (4 * (2 - 9 * math.sqrt(3) / (2 * math.pi) + 10 / math.pi**2)) - 1) < 1e-4
    with pytest.raises(g.ParameterError, match="xs = 0.6"):
        s1.evaluate(g.Mixture(q=0.476, xs=0.6), 0.88)
    with pytest.raises(ValueError, match="chi_model = carnahan"):
        g.chi_model("carnahan")


def test_misuse_raises_instead_of_crashing():
    # Issue 16: these segfaulted before.
    import threading
    m = g.ModelParameters()
    c = g.make_s1_crystal(m, 200, 0.86, temperature=25, seed=1)
    c.x[3] = float("nan")
    with pytest.raises(g.SimulationError, match="particle 3 at .* is outside the box"):
        g.bond_order(c)
    c.x[3] = 1e9
    with pytest.raises(g.SimulationError, match="outside the box"):
        g.bond_order(c)
    phi = np.array([0.3, 0.5, 0.6, 0.7])
    chi = np.array([[1.5, 1.6, 1.8], [2, 2.5, 3], [2.5, 3, 4], [3, 4, 5]])
    model, ill, warning = g.fit_chi_branch(phi, chi, chi * 0.01, g.Branch.fluid)
    with pytest.raises(g.ParameterError, match="pair = -100000"):
        model.chi_error(-100000, 0.5)
    with pytest.raises(g.ParameterError, match="phi = 0.9"):
        model.chi(0, 0.9)
    s = g.Sampler(m, g.make_s1_crystal(m, 800, 0.86, temperature=25, seed=1), 1, g.SampleOptions(time=3, equilibrate=0.5))
    errors = []

    def run():
        try:
            s.run()
        except RuntimeError as e:
            errors.append(str(e))

    threads = [threading.Thread(target=run) for _ in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert errors == ["Sampler.run() is already running on this object in another thread"]


def test_error_classes_form_one_hierarchy():
    # core/errors.hpp: a failed run is a NoSolution; bad values and files are ValueErrors.
    assert issubclass(g.SimulationError, g.NoSolution)
    assert g.NoSteadyState is g.NoSolution
    assert issubclass(g.NoSolution, RuntimeError)
    assert issubclass(g.ParameterError, ValueError) and issubclass(g.InputError, ValueError)
    assert issubclass(g.FileError, OSError)
    with pytest.raises(g.NoSolution, match="gamma = 0"):
        g.steady_state(g.EnergyBalance(g.Mixture(), 0.3, g.Restitution(0.9), g.Driving(gamma=0.0), g.ContactValues()))


def test_sonine_matches_the_cli_and_van_noije_ernst():
    # Steady state: library against `predict --sonine` (docs/kinetic-theory.md §8).
    mix = g.Mixture(q=0.476, xs=0.5)
    chi = g.lens_fluid().evaluate(mix, 0.3)
    b = g.EnergyBalance(mix, 0.3, g.Restitution(0.85), g.Driving(gamma=1.0, Tb=25.0), chi)
    s = g.sonine_steady_state(b)
    j = cli("predict", "--phi", "0.3", "--alpha", "0.85", "--Tb", "25", "--chi-model", "lens", "--sonine")
    assert s.converged and j["theory"] == "sonine"
    assert close(s.T_S, j["T_S"], 1e-12) and close(s.a2_L, j["a2_L"], 1e-12)
    assert close(s.maxwellian[0], j["maxwellian"]["T_S"], 1e-12)
    # HCS of one component (q = 1, equal masses): van Noije & Ernst (1998), d = 2.
    one = g.Mixture(q=1.0, xs=0.5, mass_ratio=1.0)
    alpha = 0.7
    c = g.sonine_homogeneous_cooling_state(
        g.EnergyBalance(one, 0.2, g.Restitution(alpha), g.Driving(gamma=0.0), g.ContactValues(1.3, 1.3, 1.3)))
    vne = 16 * (1 - alpha) * (1 - 2 * alpha**2) / (57 - 25 * alpha + 30 * alpha**2 * (1 - alpha))
    assert c.T_ratio == pytest.approx(1.0, rel=1e-10)
    assert c.cumulants[0] == pytest.approx(vne, rel=1e-9)
    assert "a2_S" in repr(c)
    jh = cli("hcs", "--phi", "0.2", "--alpha", "0.8", "--chi-model", "lens", "--sonine")
    mix_h = g.Mixture()
    ch = g.sonine_homogeneous_cooling_state(
        g.EnergyBalance(mix_h, 0.2, g.Restitution(0.8), g.Driving(gamma=0.0), g.lens_fluid().evaluate(mix_h, 0.2)))
    assert close(ch.T_ratio, jh["T_ratio"], 1e-12) and close(ch.cumulants[1], jh["a2_L"], 1e-12)


def test_theory_outputs_match_the_cli():
    # predict's JSON carries Z, collision frequencies, loss per collision and cooling rates (Eqs. 38-39).
    mix = g.Mixture()
    chi = g.lens_fluid().evaluate(mix, 0.4)
    b = g.EnergyBalance(mix, 0.4, g.Restitution(0.9), g.Driving(gamma=1.0, Tb=25.0), chi)
    s = g.steady_state(b)
    j = cli("predict", "--phi", "0.4", "--alpha", "0.9", "--Tb", "25", "--chi-model", "lens")
    T = s.temperatures
    assert close(b.compressibility_factor(T), j["Z"], 1e-12)
    assert close(b.collision_frequency(0, 1, T), j["collision_frequency"]["SL"], 1e-12)
    assert close(b.energy_loss_per_collision(1, 1, T), j["energy_loss_per_collision"]["LL"], 1e-12)
    assert close(b.cooling_rate(0, T), j["cooling_rate"]["S"], 1e-12)
    # The Sonine moments reduce to the Maxwellian ones at a = 0.
    sb = g.SonineBalance(b)
    assert close(sb.collisional_loss_rate(0, 1, T, (0.0, 0.0)), b.collisional_loss_rate(0, 1, T), 1e-11)
    a = sb.stationary_cumulants(T)
    assert len(a) == 2 and abs(a[0]) < 0.1


def test_vectorised_predict_matches_the_cli_and_point_solves():
    # granmix.predict over a NumPy array is `granmix predict --phi-range`: same chi, same T_i,
    # and each point the steady state of its own EnergyBalance.
    mix = g.Mixture(q=0.476, xs=0.5)
    phi = np.linspace(0.1, 0.7, 7)
    r, d = g.Restitution(0.9), g.Driving(gamma=1.0, Tb=34.175)
    p = g.predict(mix, phi, r, d)
    assert isinstance(p.T_S, np.ndarray) and p.T_S.shape == phi.shape and len(p) == 7
    assert p.converged and p.termination == "converged" and p.failed_point is None
    assert p.chi_model == g.lens_fluid().name() and "CONVERGED" in repr(p)
    rows = cli("predict", "--phi-range", "0.1:0.7:7", "--alpha", "0.9", "--Tb", "34.175")
    for k, row in enumerate(rows):
        assert close(p.phi[k], row["phi"]) and close(p.T_S[k], row["T_S"]) and close(p.T_L[k], row["T_L"])
        assert close(p.chi_LL[k], row["chi_LL"]) and close(p.Z[k], row["Z"])
        assert close(p.points[k].collision_frequency[0][1], row["collision_frequency"]["SL"])
        s = g.steady_state(g.EnergyBalance(mix, phi[k], r, d, g.lens_fluid().evaluate(mix, phi[k])))
        assert close(p.T_S[k], s.T_S) and close(p.T[k], s.mean_temperature)
    assert p.a2_S is None
    # the S1 branch's default model, the Sonine correction, a scalar phi
    s1 = g.predict(mix, 0.88, r, d, branch="s1", sonine=True)
    j = cli("predict", "--phi", "0.88", "--branch", "s1", "--alpha", "0.9", "--Tb", "34.175", "--sonine")
    assert close(s1.T_S[0], j["T_S"]) and close(s1.a2_L[0], j["a2_L"]) and s1.points[0].sonine is not None
    assert "phi = 0.88" in repr(s1.points[0])
    with pytest.raises(g.ParameterError, match="phi"):
        g.predict(mix, np.ones((2, 2)) * 0.3)
    with pytest.raises(g.ParameterError, match="phi"):
        g.predict(mix, [0.3, 0.95])  # past the fluid model's range


def test_every_public_name_is_documented():
    # Each public class, function and exception says what it is (beyond pybind's signature line).
    import inspect
    missing = []
    for name in (n for n in dir(g) if not n.startswith("_")):
        obj = getattr(g, name)
        if not (inspect.isclass(obj) or callable(obj)):
            continue
        doc = getattr(obj, "__doc__", None) or ""
        text = [line for line in doc.splitlines()
                if line.strip() and not line.strip().startswith(name + "(") and "->" not in line]
        if not text:
            missing.append(name)
    assert not missing, f"public names without a docstring: {missing}"


def test_run_diagnostics_match_the_cli(tmp_path):
    # Free cooling has no steady state: the Python result says so with the CLI's own words.
    m = g.ModelParameters(alpha=0.9, gamma=0.0, Tb=25.0)
    c = g.make_fluid(m, 200, 0.3, temperature=25.0, seed=2)
    r = g.Sampler(m, c, 2, g.SampleOptions(equilibrate=0.2, time=0.5, sample_interval=0.05, blocks=4)).run()
    j = cli("sample", "--N", "200", "--phi", "0.3", "--alpha", "0.9", "--gamma", "0", "--seed", "2",
            "--equilibrate", "0.2", "--time", "0.5", "--sample-interval", "0.05", "--blocks", "4")
    assert r.stationary is False and j["stationary"] is False
    assert r.warnings["warning"] == j["warning"] and "free cooling" in r.warnings["warning"]


def test_dsmc_matches_the_cli_bit_for_bit(tmp_path):
    # The DSMC's Python face runs the CLI's engine and reports its summary.json numbers.
    mix = g.Mixture(q=0.476, xs=0.5)
    o = g.DsmcOptions(mixture=mix, restitution=g.Restitution(0.9), Tb=25.0, phi=0.2, chi=(1.3, 1.4, 1.5),
                      N=2000, equilibrate=2.0, time=5.0, blocks=5, seed=7)
    r = g.Dsmc(o).run()
    j = cli("dsmc", "--alpha", "0.9", "--Tb", "25", "--phi", "0.2", "--chi", "1.3,1.4,1.5", "--N", "2000",
            "--equilibrate", "2", "--time", "5", "--blocks", "5", "--seed", "7")
    assert isinstance(r, g.DsmcResult) and isinstance(r.T_S, g.Estimate)
    for key, value in j.items():
        if key in ("provenance", "collisions_per_second") or (key.endswith("_err") and key[:-4] in j):
            continue
        if key + "_err" in j:
            assert (r[key].mean, r[key].error) == (value, j[key + "_err"]), key
        else:
            assert r[key] == value, key
    params = o.parameters()
    for key, value in params.items():
        assert j["provenance"]["parameters"][key] == value, key
    assert "DsmcResult" in repr(r) and r.units("T_S") == "energy"
    with pytest.raises(ValueError, match="phi"):
        g.DsmcOptions(phi=1.5)


def test_model_parameters_refuse_what_the_cli_refuses():
    # The physics checks live in sim::ModelParameters, not in the CLI: Python gets the same ones.
    with pytest.raises(ValueError, match=r"dt = 0\.5.*biases the bath"):
        g.ModelParameters(gamma=1.0, dt=0.5)
    assert g.ModelParameters(gamma=1.0, dt=0.5, allow_large_dt=True).bath_interval == 0.5
    assert g.ModelParameters(alpha=1.0, gamma=1.0, dt=0.5).bath_interval == 0.5  # elastic: exact for any dt
    with pytest.raises(ValueError, match="delta = 0.1.*grow without bound"):
        g.ModelParameters(alpha=1.0, gamma=0.0, delta=0.1)
    m = g.ModelParameters(alpha=(0.9, 0.8, 0.7), gamma=0.0, delta=0.1)  # a Delta-driven gas: fine
    assert m.alpha == [0.9, 0.8, 0.7] and m.delta == 0.1
    for flags in (["--dt", "0.5"], ["--alpha", "1", "--gamma", "0", "--driving", "delta", "--delta", "0.1"]):
        p = subprocess.run([CLI, "sample", "--N", "10", *flags], capture_output=True, text=True)
        assert p.returncode == 2 and ("biases the bath" in p.stderr or "grow without bound" in p.stderr), p.stderr


def test_sample_options_refuse_what_the_cli_refuses():
    # The run-length checks live in sim::SampleOptions::validate (one validation for the CLI and
    # Python): before, Python accepted a 1e12 production and 1e-9 snapshot intervals (1e21 rows).
    for kw, needle in ((dict(time=1e12), r"time = 1e\+12 .*\(0, 1e9\]"),
                       (dict(equilibrate=2e9), r"equilibrate = 2e\+09 .*\[0, 1e9\]"),
                       (dict(sample_interval=1e-9), r"sample_interval = 1e-09 .*\[1e-6, 20\]"),
                       (dict(time=1e9, sample_interval=1.0), r"sample_interval = 1 .*at most 1e8 snapshots"),
                       (dict(rc=float("inf")), r"rc = inf"), (dict(profile_bin=float("inf")), r"profile_bin = inf")):
        with pytest.raises(g.ParameterError, match=needle):
            g.SampleOptions(**kw)
    with pytest.raises(g.ParameterError, match=r"dt = 1e-09 .*\[1e-6, inf\)"):
        g.ModelParameters(gamma=1.0, dt=1e-9)
    for flags, needle in ((["--time", "1e12"], "--time = 1e+12 is outside the allowed range (0, 1e9]"),
                          (["--sample-interval", "1e-9"], "--sample-interval = 1e-09 is outside")):
        p = subprocess.run([CLI, "sample", "--N", "10", *flags], capture_output=True, text=True)
        assert p.returncode == 2 and needle in p.stderr and p.stderr.count("outside") == 1, p.stderr


def test_prediction_says_where_the_chi_model_was_not_validated():
    mix = g.Mixture(q=0.476, xs=0.5)
    p = g.predict(mix, [0.5, 0.8], g.Restitution(0.94), g.Driving(gamma=1, Tb=25))
    assert p.chi_warnings[0] == "" and "phi > 0.65" in p.chi_warnings[1]
    assert p.points[1].chi_warning == p.chi_warnings[1] and "1 point(s)" in repr(p)
    c = g.predict_coexistence(mix, g.Restitution(0.94), g.Driving(gamma=1, Tb=34.175), 0.8125, 0.857)
    assert "phi > 0.65" in c.liquid.chi_warning and c.crystal.chi_warning == ""


def test_one_component_results_leave_out_the_absent_species():
    # x_S = 0: no small disks, so no T_S or chi_SS (not a 0 that reads as a measurement).
    m = g.ModelParameters(alpha=0.9, Tb=25.0)
    c = g.make_fluid(m, 200, 0.4, xs=0.0, temperature=25.0, seed=2)
    r = g.Sampler(m, c, 2, g.SampleOptions(equilibrate=0.2, time=1.0, sample_interval=0.1, blocks=4)).run()
    assert r.absent_species == "S" and "T_S" not in r and "chi_LS" not in r and r.T_L.mean > 0
    assert "T_L" in repr(r) and "T_S" not in repr(r)
    with pytest.raises(ValueError, match="no small disk"):
        g.make_fluid(m, 200, 0.4, xs=0.001, temperature=25.0, seed=2)
    d = g.Dsmc(g.DsmcOptions(mixture=g.Mixture(q=0.476, xs=1.0), phi=0.1, N=500, equilibrate=1, time=2)).run()
    assert d.absent_species == "L" and "T_L" not in d and "T_ratio" not in d and "a2_S" in repr(d)


def test_a_granmix_chi_table_keeps_its_model_in_python_as_in_the_cli(tmp_path):
    # A table measured at alpha = 0.94, q = 0.476 describes that model only: the CLI adopts it and
    # refuses contradicting flags; Python used to take any mixture silently (T 13.7 % off at q = 0.3).
    table = str(tmp_path / "t.csv")
    subprocess.run([CLI, "scan", "--q", "0.476", "--alpha", "0.94", "--Tb", "34.175", "--N", "200", "--time", "1",
                    "--equilibrate", "0.5", "--blocks", "4", "--phi", "0.3,0.5", "--branch", "fluid", "--seed", "2",
                    "--out", table], check=True, capture_output=True)
    mix, r, d = g.chi_table_model(table)
    assert (mix.size_ratio, r.SS, d.bath_temperature) == (0.476, 0.94, 34.175)
    chi = g.read_chi_table(table, "fluid")
    # The table's own model: the CLI's numbers, to the last digit.
    p = g.predict(mix, np.array([0.4]), r, d, chi)
    j = cli("predict", "--chi-table", table, "--branch", "fluid", "--phi", "0.4")
    assert p.T_S[0] == j["T_S"] and p.T_L[0] == j["T_L"]
    # Another mixture, restitution or bath: refused, naming the quantity and both values.
    for args, needle in [((g.Mixture(q=0.3), np.array([0.4]), r, d), "q = 0.476, this use has q = 0.3"),
                         ((mix, np.array([0.4]), g.Restitution(0.7), d), "alpha_SS = 0.94, this use has alpha_SS = 0.7"),
                         ((mix, np.array([0.4]), r, g.Driving(Tb=25.0)), "Tb = 34.175, this use has Tb = 25")]:
        with pytest.raises(g.InputError, match=re.escape(needle)):
            g.predict(*args, chi)
    # override_table_model=True insists (the CLI's --override-table-model).
    g.predict(g.Mixture(q=0.3), np.array([0.4]), r, d, g.read_chi_table(table, "fluid", override_table_model=True))
    # The table functions likewise; a fitted parameter is a starting guess, not a contradiction.
    t = g.ScanTable.read(table)
    with pytest.raises(g.InputError, match="q = 0.476"):
        g.compare_table_temperatures(t, g.Mixture(q=0.3), r, d)
    with pytest.raises(g.InputError, match="q = 0.476"):
        g.fit_table_temperatures(t, g.Mixture(q=0.3), r, d, free=["alpha"])
    g.fit_table_temperatures(t, mix, g.Restitution(0.9), d, free=["alpha"])
    g.compare_table_temperatures(t, g.Mixture(q=0.3), r, d, override_table_model=True)
    # A table without a model line (your own) has nothing to compare.
    own = tmp_path / "own.csv"
    own.write_text("phi,chi_SS,chi_LS,chi_LL\n0.3,1.5,1.6,1.7\n0.5,2.1,2.7,2.9\n")
    assert g.chi_table_model(str(own)) is None
    g.predict(g.Mixture(q=0.3), np.array([0.4]), r, d, g.read_chi_table(str(own)))


def test_the_delta_model_is_reachable_from_python_as_from_the_cli():
    # docs/kinetic-theory.md Eq. (40): every collision adds 2 Delta to the normal relative velocity.
    d = g.Driving(gamma=0.0, Tb=1.0, delta=0.5)
    assert d.delta == 0.5 and d.Tb == 1.0 and "delta=0.5" in repr(d)
    p = g.predict(g.Mixture(), [0.3], g.Restitution(0.9), d)
    j = cli("predict", "--phi", "0.3", "--alpha", "0.9", "--driving", "delta", "--delta", "0.5", "--gamma", "0",
            "--Tb", "1")
    assert p.T_S[0] == j["T_S"] and p.T_L[0] == j["T_L"]
    o = g.DsmcOptions(driving="delta", delta=0.5, gamma=0.0, Tb=1.0, N=500, equilibrate=1, time=2, blocks=4)
    assert o.parameters()["driving"] == "delta"
    with pytest.raises(g.ParameterError, match="delta = 0"):
        g.DsmcOptions(driving="delta")


def test_per_pair_arguments_of_the_wrong_shape_name_the_argument():
    for call, needle in [(lambda: g.ModelParameters(alpha=(0.9, 0.9)), "alpha = (0.9, 0.9)"),
                         (lambda: g.DsmcOptions(chi=(1, 1)), "chi = (1, 1)"),
                         (lambda: g.DsmcOptions(chi="lens"), "chi = 'lens'")]:
        with pytest.raises(g.ParameterError, match=re.escape(needle)):
            call()
    assert g.ModelParameters(alpha=[0.9, 0.8, 0.7]).alpha == [0.9, 0.8, 0.7]


def test_the_cli_names_are_python_names_too():
    mix = g.Mixture(q=0.3, xs=0.25)
    assert (mix.q, mix.xs) == (mix.size_ratio, mix.small_fraction) == (0.3, 0.25) and "q=0.3" in repr(mix)
    s = g.steady_state(g.EnergyBalance(mix, 0.2, g.Restitution(0.9), g.Driving(), g.lens_fluid().evaluate(mix, 0.2)))
    j = cli("predict", "--q", "0.3", "--xs", "0.25", "--alpha", "0.9", "--phi", "0.2")
    assert s.T == s.mean_temperature and abs(s.T - j["T"]) < 1e-12 * j["T"] and s.residual == s.residual_norm


def test_prediction_records_are_the_cli_json():
    # One record builder (workflows::prediction_record) for `granmix predict` and Python.
    p = g.predict(g.Mixture(), [0.3, 0.5], g.Restitution(0.9), g.Driving(Tb=34.175), sonine=True)
    rows = p.to_dicts()
    j = json.loads(subprocess.run([CLI, "predict", "--phi-range", "0.3:0.5:2", "--alpha", "0.9", "--Tb", "34.175",
                                   "--sonine"], check=True, capture_output=True, text=True).stdout)
    for mine, theirs in zip(rows, j):
        theirs.pop("provenance")
        assert mine == theirs
    assert set(rows[0]["collision_frequency"]) == {"SS", "SL", "LS", "LL"} and rows[0] == p.points[0].to_dict()
    c = g.predict_coexistence(g.Mixture(), g.Restitution(0.94), g.Driving(Tb=34.175), 0.8125, 0.857)
    jc = cli("predict", "--coexistence", "0.8125,0.857", "--Tb", "34.175")
    jc.pop("provenance")
    assert c.to_dict() == jc and c.liquid.to_dict() == jc["liquid"]


def test_fit_records_and_their_quality_are_the_cli_json(tmp_path):
    # A fluid table from the branch form itself (F1) but with a kink the form cannot follow in chi_LL
    # and tiny errors: the CLI and Python both say the data reject that pair.
    phi = np.linspace(0.1, 0.7, 8)
    form = (1 + 0.5 * phi) / (1 - phi / 0.84) ** 2
    chi = np.column_stack([form, 1.1 * form, form * (1 + 0.3 * np.sin(12 * phi))])
    err = 1e-3 * chi
    path = tmp_path / "t.csv"
    with open(path, "w") as out:
        out.write("phi,chi_SS,chi_SS_err,chi_LS,chi_LS_err,chi_LL,chi_LL_err\n")
        for k in range(len(phi)):
            out.write(",".join(str(v) for v in (phi[k], chi[k, 0], err[k, 0], chi[k, 1], err[k, 1], chi[k, 2], err[k, 2])) + "\n")
    model, ill, warning = g.fit_chi_branch(phi, chi, err, g.Branch.fluid, g.Mixture())
    assert model.rejected and model.p_value(2) < 1e-3 and model.p_value(0) > 1e-3 and warning
    r = subprocess.run([CLI, "fit", "chi", "--table", str(path), "--branch", "fluid"], capture_output=True, text=True)
    j = json.loads(r.stdout)
    mine = model.to_dict()
    assert mine["pairs"]["chi_LL"]["rejected"] and j["pairs"]["chi_LL"]["rejected"]
    for pair in ("chi_SS", "chi_LS", "chi_LL"):
        for key in ("parameters", "p_value", "chi2", "rejected", "form"):
            assert mine["pairs"][pair][key] == j["pairs"][pair][key], (pair, key)
    # The profile fit likewise.
    x = np.linspace(0.5, 39.5, 40)
    prof = 0.8 + 0.03 * (np.tanh((x - 10) / 2) - np.tanh((x - 30) / 2))
    fit = g.fit_tanh_profile(list(x), list(prof))
    with open(tmp_path / "p.csv", "w") as out:
        out.write("x,phi\n" + "".join(f"{a!r},{b!r}\n" for a, b in zip(x, prof)))
    jp = json.loads(subprocess.run([CLI, "fit", "profile", "--profile", str(tmp_path / "p.csv")], capture_output=True,
                                   text=True).stdout)
    jp.pop("provenance")
    flat = {}  # Python's records pair <key>, <key>_err as {mean, error} (Estimate's convention)
    for key, value in fit.to_dict().items():
        if isinstance(value, dict) and set(value) == {"mean", "error"}:
            flat[key], flat[key + "_err"] = value["mean"], value["error"]
        else:
            flat[key] = value
    assert flat == jp


def test_run_directories_are_one_format_for_the_cli_and_python(tmp_path):
    # run_in_directory is `granmix sample --out` (workflows::RunDirectory behind both): same files,
    # the same trajectory bit for bit; a CLI run killed mid-way is finished by resume_directory
    # exactly as by `granmix sample --resume`.
    flags = ["--N", "300", "--phi", "0.5", "--alpha", "0.9", "--Tb", "2", "--equilibrate", "0.5", "--time", "2",
             "--sample-interval", "0.05", "--blocks", "4", "--seed", "5", "--checkpoint-every", "0.5"]
    subprocess.run([CLI, "sample", *flags, "--out", str(tmp_path / "cli")], check=True, capture_output=True)
    m = g.ModelParameters(alpha=0.9, Tb=2.0)
    opts = g.SampleOptions(equilibrate=0.5, time=2, sample_interval=0.05, blocks=4)
    r = g.run_in_directory(str(tmp_path / "py"), m, 0.5, g.StartSpec(N=300, temperature=2.0), opts, 5,
                           checkpoint_every=0.5)
    for name in ("final.xyz", "timeseries.csv", "profiles.csv"):
        assert (tmp_path / "cli" / name).read_bytes() == (tmp_path / "py" / name).read_bytes(), name
    rows = [(tmp_path / d / "chi_table.csv").read_text().splitlines()[1:] for d in ("cli", "py")]
    assert rows[0] == rows[1] and len(rows[0]) == 2
    a, b = (json.loads((tmp_path / d / "summary.json").read_text()) for d in ("cli", "py"))
    skip = {"provenance", "production_wall_seconds", "collisions_per_second"}
    assert {k: v for k, v in a.items() if k not in skip} == {k: v for k, v in b.items() if k not in skip}
    assert r.T_S.mean == a["T_S"] and r.provenance["parameters"]["seed"] == 5
    # The CLI resumes a Python directory (finished: it prints the summary) and Python reads it back.
    p = subprocess.run([CLI, "sample", "--resume", str(tmp_path / "py")], capture_output=True, text=True)
    assert p.returncode == 0 and json.loads(p.stdout)["T_S"] == a["T_S"]
    again = g.resume_directory(str(tmp_path / "py"))
    assert again.T_S.mean == a["T_S"] and (again.series == r.series).all()
    # Killed mid-way (kill -9 once a checkpoint exists), finished by Python: the uninterrupted run, bit for bit.
    long = ["--N", "1500", "--phi", "0.7", "--alpha", "0.9", "--Tb", "2", "--equilibrate", "1", "--time", "8",
            "--sample-interval", "0.05", "--blocks", "4", "--seed", "11", "--checkpoint-every", "0.25"]
    subprocess.run([CLI, "sample", *long, "--out", str(tmp_path / "ref")], check=True, capture_output=True)
    run = subprocess.Popen([CLI, "sample", *long, "--out", str(tmp_path / "killed")], stdout=subprocess.DEVNULL,
                           stderr=subprocess.DEVNULL)
    while not (tmp_path / "killed" / "checkpoint.bin").exists() and run.poll() is None:
        time.sleep(0.005)
    run.kill()
    run.wait()
    assert not (tmp_path / "killed" / "summary.json").exists(), "the run ended before the kill: lengthen it"
    done = g.resume_directory(str(tmp_path / "killed"))
    assert (tmp_path / "ref" / "final.xyz").read_bytes() == (tmp_path / "killed" / "final.xyz").read_bytes()
    ref = json.loads((tmp_path / "ref" / "summary.json").read_text())
    assert done.T_S.mean == ref["T_S"] and done.chi_LS.mean == ref["chi_LS"]
    with pytest.raises(g.ParameterError, match="path = .*run.json"):
        g.resume_directory(str(tmp_path / "nothing"))


def test_read_chi_table_picks_the_branch_spanning_phi():
    # One rule with `granmix predict` (theory::chi_table_branch_for): a table of both branches is
    # read on the branch whose rows span the phi asked for; neither is an error naming the ranges.
    two = os.path.join(os.path.dirname(__file__), "..", "..", "tests", "data", "chi_table_two_branches.csv")
    mix, r, d = g.Mixture(), g.Restitution(0.9), g.Driving(gamma=1.0, Tb=1.0)
    auto = g.predict(mix, np.array([0.4, 0.5]), r, d, chi=g.read_chi_table(two, phi=[0.4, 0.5]))
    fluid = g.predict(mix, np.array([0.4, 0.5]), r, d, chi=g.read_chi_table(two, "fluid"))
    assert (auto.T_S == fluid.T_S).all() and (auto.chi_LL == fluid.chi_LL).all()
    s1 = g.read_chi_table(two, phi=0.87).evaluate(mix, 0.87)
    assert s1.LS == g.read_chi_table(two, "s1").evaluate(mix, 0.87).LS and s1.SS == 0
    with pytest.raises(g.ParameterError, match=r"holds both branches \(fluid 0.1 .. 0.7; s1 0.86 .. 0.9\) and neither spans"):
        g.read_chi_table(two, phi=0.8)
    with pytest.raises(g.InputError, match="several branches"):
        g.read_chi_table(two)


def test_predict_coexistence_with_a_chi_table_is_the_cli():
    # `granmix predict --coexistence --chi-table T` reads T's fluid rows at phi_liq and its s1 rows at
    # phi_sol; Python passes those two models and gets the same numbers.
    two = os.path.join(os.path.dirname(__file__), "..", "..", "tests", "data", "chi_table_two_branches.csv")
    mix, r, d = g.Mixture(), g.Restitution(0.9), g.Driving(gamma=1.0, Tb=25.0)
    c = g.predict_coexistence(mix, r, d, 0.6, 0.88, fluid_chi=g.read_chi_table(two, "fluid"),
                              s1_chi=g.read_chi_table(two, "s1"))
    j = cli("predict", "--coexistence", "0.6,0.88", "--chi-table", two, "--alpha", "0.9")
    assert c.crystal.chi.LS == j["crystal"]["chi_LS"] == 5.5 and c.liquid.T == j["liquid"]["T"]
    assert c.difference == j["difference"] and c.hotter == j["hotter"]
    default = g.predict_coexistence(mix, r, d, 0.6, 0.88)
    assert default.crystal.chi.LS != c.crystal.chi.LS  # the table, not the default model, was used


def test_python_errors_name_the_python_parameter():
    # One parameter, its own spelling on each side: the CLI says --sample-interval, Python sample_interval.
    with pytest.raises(g.ParameterError) as e:
        g.SampleOptions(sample_interval=-1.0)
    assert str(e.value).startswith("sample_interval = -1 is outside the allowed range")
    p = subprocess.run([CLI, "sample", "--sample-interval", "-1"], capture_output=True, text=True)
    assert "--sample-interval = -1 is outside the allowed range" in p.stderr


def test_a_file_start_refuses_contradicting_N_xs_and_phi_as_the_cli_does(tmp_path):
    # A start file fixes N, x_S and phi (workflows::check_file_start): a value given with it that
    # says otherwise was silently ignored by run_in_directory and make_start; now it is a
    # ParameterError naming the parameter, and the CLI's --init refuses the same values.
    m = g.ModelParameters(alpha=0.9, Tb=2.0)
    opts = g.SampleOptions(equilibrate=0.2, time=0.5, sample_interval=0.05, blocks=2)
    g.run_in_directory(str(tmp_path / "first"), m, 0.5, g.StartSpec(N=200, temperature=2.0), opts, 3)
    start_file = str(tmp_path / "first" / "final.xyz")
    c = g.make_start(m, g.StartSpec(kind=start_file), None, 1)
    phi_file, n_file = c.area_fraction(m), len(c.x)
    assert n_file == 200 and abs(phi_file - 0.5) < 1e-9
    for start, phi, needle in [(g.StartSpec(kind=start_file, N=300), None, "N = 300 is outside the allowed range {200}"),
                               (g.StartSpec(kind=start_file, xs=0.3), None, "xs = 0.3 is outside the allowed range {0.5}"),
                               (g.StartSpec(kind=start_file), 0.6, "phi = 0.6 is outside the allowed range {0.4999")]:
        with pytest.raises(g.ParameterError, match=re.escape(needle)):
            g.run_in_directory(str(tmp_path / "bad"), m, phi, start, opts, 4)
        with pytest.raises(g.ParameterError, match=re.escape(needle)):
            g.make_start(m, start, phi, 4)
        assert not (tmp_path / "bad").exists()  # refused before the directory is made
    cli = subprocess.run([CLI, "sample", "--init", start_file, "--N", "300", "--time", "0.5"], capture_output=True, text=True)
    assert cli.returncode == 2 and "--N = 300 is outside the allowed range {200}" in cli.stderr
    # Given values that agree, or none: the file's system, recorded as such.
    r = g.run_in_directory(str(tmp_path / "ok"), m, None, g.StartSpec(kind=start_file, N=200, xs=0.5), opts, 4)
    assert r.provenance["parameters"]["N"] == 200 and r.provenance["parameters"]["phi_requested"] == phi_file
    with pytest.raises(g.ParameterError, match="only a file start has its own area fraction"):
        g.make_start(m, g.StartSpec(N=200), None, 1)


def test_the_kick_schedule_is_a_model_parameter_as_in_the_cli():
    # docs/sampler.md §3: staggered (default) or synchronous kicks, one name in both faces.
    with pytest.raises(g.ParameterError, match="kick_schedule = global.*staggered or synchronous"):
        g.ModelParameters(kick_schedule="global")
    m = g.ModelParameters(alpha=0.94, Tb=25.0, kick_schedule="synchronous")
    assert m.kick_schedule == "synchronous" and g.ModelParameters().kick_schedule == "staggered"
    with pytest.raises(g.ParameterError, match="kick_schedule = sometimes"):
        m.kick_schedule = "sometimes"
    c = g.make_s1_crystal(m, 200, 0.86, temperature=25.0, seed=3)
    r = g.Sampler(m, c, 3, g.SampleOptions(equilibrate=0.5, time=1.0, sample_interval=0.1, blocks=4)).run()
    j = cli("sample", "--N", "200", "--phi", "0.86", "--init", "s1", "--seed", "3", "--equilibrate", "0.5",
            "--time", "1", "--sample-interval", "0.1", "--blocks", "4", "--kick-schedule", "synchronous")
    assert r.T_S.mean == j["T_S"] and r.chi_LL.mean == j["chi_LL"] and r.collisions == j["collisions"]
    staggered = cli("sample", "--N", "200", "--phi", "0.86", "--init", "s1", "--seed", "3", "--equilibrate", "0.5",
                    "--time", "1", "--sample-interval", "0.1", "--blocks", "4")
    assert staggered["collisions"] != j["collisions"]  # another trajectory: the schedule was applied


def test_a_resumed_python_scan_reuses_only_points_of_the_same_run(tmp_path):
    # run_scan(work_dir=...) keys every point on all the run's parameters, as the CLI does: the same
    # call resumes every point; another model (here the kick schedule, or alpha) is refused loudly
    # instead of silently reusing points of another run (before, Python keyed on phi and seed only).
    opts = g.SampleOptions(equilibrate=0.2, time=0.5, sample_interval=0.1, blocks=2)
    start = g.StartSpec(N=200)
    args = dict(phi=[0.3, 0.5], branch="fluid", start=start, sampling=opts, seed=2, jobs=1, work_dir=str(tmp_path / "w"))
    first = g.run_scan(g.ModelParameters(alpha=0.9, Tb=25.0), **args)
    again = g.run_scan(g.ModelParameters(alpha=0.9, Tb=25.0), **args)
    assert all(p.ok for p in first) and not any(p.resumed for p in first)
    assert all(p.resumed for p in again) and [p.row for p in again] == [p.row for p in first]
    for other in (g.ModelParameters(alpha=0.9, Tb=25.0, kick_schedule="synchronous"), g.ModelParameters(alpha=0.8, Tb=25.0)):
        with pytest.raises(g.InputError, match="different scan"):
            g.run_scan(other, **args)
    fresh = g.run_scan(g.ModelParameters(alpha=0.9, Tb=25.0, kick_schedule="synchronous"),
                       **{**args, "work_dir": str(tmp_path / "w2")})
    assert all(p.ok for p in fresh) and [p.row for p in fresh] != [p.row for p in first]
