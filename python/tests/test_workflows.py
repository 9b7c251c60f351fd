"""Tests of the workflow bindings (scan, coexistence, table fits): each Python call gives
what the CLI gives on the same inputs, and its results are consistent with themselves."""
import json
import warnings
import re
import os
import subprocess

import pytest

import granmix as g

CLI = os.environ.get("GRANMIX_CLI", "granmix")

TINY = dict(equilibrate=0.5, time=1.0, sample_interval=0.1, blocks=2)


def test_run_scan_gives_the_cli_rows_bit_for_bit(tmp_path):
    model = g.ModelParameters(alpha=0.9, Tb=1.0)
    results = g.run_scan(model, [0.3, 0.6], "fluid", g.StartSpec(N=64, temperature=1.0), g.SampleOptions(**TINY),
                         seed=11, jobs=2)
    assert [r.phi for r in results] == [0.3, 0.6] and all(r.ok for r in results)
    out = tmp_path / "scan.csv"
    subprocess.run([CLI, "scan", "--alpha", "0.9", "--Tb", "1", "--N", "64", "--equilibrate", "0.5", "--time", "1",
                    "--sample-interval", "0.1", "--blocks", "2", "--seed", "11", "--phi", "0.3,0.6", "--branch", "fluid",
                    "--out", str(out)], check=True, capture_output=True)
    cli_rows = [line + "\n" for line in out.read_text().splitlines()[2:]]  # minus the model line and header
    assert [r.row for r in results] == cli_rows
    v = results[0].values
    assert v["branch"] == "fluid" and set(g.chi_table_columns()) == set(v)
    assert v["T_S"] > 0 and v["T_S_err"] >= 0
    # The table text reads back as a ScanTable and feeds the table fits.
    path = tmp_path / "py.csv"
    path.write_text(g.chi_table(results))
    t = g.ScanTable.read(str(path))
    assert len(t) == 2 and t.has_column("chi_LL_contact")


def test_a_resumed_python_scan_reads_its_work_directory(tmp_path):
    model = g.ModelParameters(alpha=0.9, Tb=1.0)
    args = dict(model=model, phi=[0.4], branch="fluid", start=g.StartSpec(N=64, temperature=1.0),
                sampling=g.SampleOptions(**TINY), seed=3, work_dir=str(tmp_path / "work"))
    first = g.run_scan(**args)
    again = g.run_scan(**args)
    assert not first[0].resumed and again[0].resumed and again[0].row == first[0].row


def small_scan_table(tmp_path):
    """A three-point fluid scan (alpha 0.9, T_b 1) written as a chi table: the table fits' input."""
    results = g.run_scan(g.ModelParameters(alpha=0.9, Tb=1.0), [0.2, 0.4, 0.6], "fluid",
                         g.StartSpec(N=100, temperature=1.0), g.SampleOptions(**TINY), seed=2)
    table = tmp_path / "t.csv"
    table.write_text(g.chi_table(results))
    return table


def test_table_temperatures_and_curves_match_fit_temperature(tmp_path):
    table = small_scan_table(tmp_path)
    mix, r, d = g.Mixture(), g.Restitution(0.9), g.Driving(gamma=1.0, Tb=1.0)
    t = g.ScanTable.read(str(table))
    points = g.compare_table_temperatures(t, mix, r, d)
    curves = g.branch_curves(t, mix, r, d, points=7)
    j = json.loads(subprocess.run([CLI, "fit", "temperature", "--table", str(table), "--alpha", "0.9", "--Tb", "1",
                                   "--curve-points", "7"], check=True, capture_output=True, text=True).stdout)
    assert len(points) == len(j["points"]) == 3
    for p, q in zip(points, j["points"]):
        assert p.phi == q["phi"] and abs(p.T_theory - q["T_theory"]) <= 1e-12 * q["T_theory"]
        assert abs(p.relative_error - (p.T - p.T_theory) / p.T_theory) <= 1e-12
    assert [c.branch for c in curves] == ["fluid"]
    assert curves[0].curve["T"] == [v["T"] for v in j["curves"]["fluid"]["curve"]]


def test_fit_temperature_table_is_the_cli_fit_temperature(tmp_path):
    # One workflow behind both: the whole JSON of `granmix fit temperature --free alpha --coexistence`
    # (points, fit, curves, the two phases) equals Python's to_dict() key for key, number for number.
    table = small_scan_table(tmp_path)
    mix, r, d = g.Mixture(), g.Restitution(0.85), g.Driving(gamma=1.0, Tb=1.0)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        f = g.fit_temperature_table(g.ScanTable.read(str(table)), mix, r, d, free=["alpha"], curve_points=7,
                                    coexistence=(0.5, 0.86), override_table_model=True)
    p = subprocess.run([CLI, "fit", "temperature", "--table", str(table), "--alpha", "0.85", "--Tb", "1",
                        "--free", "alpha", "--curve-points", "7", "--coexistence", "0.5,0.86",
                        "--override-table-model"], check=True, capture_output=True, text=True)
    j = json.loads(p.stdout)
    del j["provenance"]
    assert f.to_dict() == j
    assert f.fit is not None and f.coexistence.crystal.phi == 0.86 and not f.coexistence.crystal.from_fit
    assert f.coexistence.liquid.from_fit and f.coexistence.hotter == j["coexistence"]["hotter"]
    assert [c.branch for c in f.curves] == ["fluid"] and "TemperatureTableFit(3 points" in repr(f)
    # The CLI's stderr lines are the result's messages; its warnings are Python warnings.
    assert p.stderr.splitlines() == ["granmix fit temperature: " + m for m in f.messages] and caught
    assert any(m.startswith("note: crystal at no fitted s1 branch") for m in f.messages)
    assert [str(w.message) for w in caught] == [m[len("warning: "):] for m in f.messages if m.startswith("warning: ")]
    with pytest.raises(g.ParameterError, match="curve_points = 1"):
        g.fit_temperature_table(g.ScanTable.read(str(table)), mix, r, d, curve_points=1)
    with pytest.raises(g.ParameterError, match="not together with --coexistence-profile"):
        g.fit_temperature_table(g.ScanTable.read(str(table)), mix, r, d, coexistence=(0.5, 0.86),
                                coexistence_profile=str(table))


def test_run_coexistence_averages_its_replicas():
    model = g.ModelParameters(alpha=0.9, Tb=1.0)
    s = g.run_coexistence(model, g.SampleOptions(equilibrate=2, time=2, sample_interval=0.2, blocks=2),
                          g.CoexistenceOptions(phi=0.8, N=400, aspect=3, replicas=2, jobs=2), seed=5)
    assert [r.seed for r in s.replicas] == [5, 6]
    assert all(r.error == "" for r in s.replicas)
    diffs = []
    for r in s.replicas:
        if r.outcome == "coexistence":
            rep = json.loads(s.to_json())["replicas"][s.replicas.index(r)]
            diffs.append(rep["crystal"]["T"] - rep["liquid"]["T"])
    if diffs:
        mean, err, n = s.T_crystal_minus_liquid
        assert n == len(diffs) and abs(mean - sum(diffs) / n) <= 1e-12 * max(1.0, abs(mean))
    assert len(s.replicas[0].profile["x"]) == len(s.replicas[0].profile["q4"]) > 0
    assert "coexistence" in repr(s) or s.outcome in repr(s)
    with pytest.raises(g.ParameterError, match="replicas = 0"):
        g.CoexistenceOptions(replicas=0)


def test_fit_table_temperatures_with_a_chi_model_matches_the_cli(tmp_path):
    model = g.ModelParameters(alpha=0.9, Tb=25.0)
    results = g.run_scan(model, [0.1, 0.2, 0.3], "fluid", g.StartSpec(N=300, temperature=25.0),
                         g.SampleOptions(equilibrate=2, time=5, blocks=4), seed=7)
    cols = ["branch", "phi", "T_S", "T_S_err", "T_L", "T_L_err", "T", "T_err"]
    table = tmp_path / "T_only.csv"
    with open(table, "w") as out:
        out.write(",".join(cols) + "\n")
        for r in results:
            out.write(",".join(str(r.values[c]) for c in cols) + "\n")
    t = g.ScanTable.read(str(table))
    s = g.fit_table_temperatures(t, g.Mixture(), g.Restitution(0.8), g.Driving(gamma=1.0, Tb=25.0), ["alpha"],
                                 chi_model="lens")
    j = json.loads(subprocess.run([CLI, "fit", "temperature", "--table", str(table), "--chi-model", "lens", "--free",
                                   "alpha", "--alpha", "0.8", "--Tb", "25"], check=True, capture_output=True,
                                  text=True).stdout)
    assert abs(s.parameters["alpha"][0] - j["fit"]["parameters"]["alpha"]["value"]) <= 1e-9
    assert s.dof == j["fit"]["dof"] and s.rejected == j["fit"]["rejected"]
    assert 0.85 < s.parameters["alpha"][0] < 0.95
    with pytest.raises(g.InputError, match="chi_SS"):
        g.compare_table_temperatures(t, g.Mixture(), g.Restitution(0.9), g.Driving(gamma=1.0, Tb=25.0))


def test_analyze_frames_reproduces_the_cli(tmp_path):
    traj = tmp_path / "t.xyz"
    subprocess.run([CLI, "sample", "--N", "200", "--phi", "0.4", "--alpha", "0.9", "--Tb", "1", "--equilibrate", "0.5",
                    "--time", "2", "--sample-interval", "0.1", "--blocks", "4", "--trajectory", str(traj)],
                   check=True, capture_output=True)
    frames = g.read_xyz_frames(str(traj))
    assert len(frames) == 20 and frames[0].size() == 200 if callable(getattr(frames[0], "size", None)) else True
    a = g.analyze_frames(frames, g.ModelParameters(), blocks=4)
    j = json.loads(subprocess.run([CLI, "analyze", str(traj), "--blocks", "4", "--format", "json"], check=True,
                                  capture_output=True, text=True).stdout)["results"][0]
    assert a.frames == j["frames"] == 20
    assert a.T_S[0] == j["T_S"]["mean"] and a.chi_contact[2][0] == j["chi_LL_contact"]["mean"]
    # The collision route from the frames' velocities: the same numbers as the CLI's.
    assert a.chi is not None and a.chi[1][0] == j["chi_LS"]["mean"] and a.approach_horizon == j["approach_horizon"]
    # The whole record (one builder, workflows::analysis_record): the CLI's keys and numbers.
    mine = a.to_dict()
    assert mine == {k: v for k, v in j.items() if k not in ("file", "branch")}


def test_gsd_reader_streams_the_frames_the_whole_file_reader_gives(tmp_path):
    traj = tmp_path / "t.gsd"
    subprocess.run([CLI, "sample", "--N", "200", "--phi", "0.4", "--time", "1", "--sample-interval", "0.1", "--blocks", "2",
                    "--trajectory", str(traj)], check=True, capture_output=True)
    reader = g.GsdReader(str(traj))
    assert reader.frames == 10
    last = reader.read(reader.frames - 1)
    again = reader.read(0)
    assert list(again.x) != list(last.x)  # a fresh Configuration per call in Python
    a = g.analyze_frames([reader.read(k) for k in range(reader.frames)], g.ModelParameters(), blocks=2)
    j = json.loads(subprocess.run([CLI, "analyze", str(traj), "--blocks", "2", "--format", "json"], check=True,
                                  capture_output=True, text=True).stdout)["results"][0]
    assert a.T_L[0] == j["T_L"]["mean"] and a.chi_contact[0][0] == j["chi_SS_contact"]["mean"]
    with pytest.raises(Exception, match="frame"):
        reader.read(10)


def test_analyze_frames_profiles_and_rdf_match_the_cli(tmp_path):
    traj = tmp_path / "t.gsd"
    subprocess.run([CLI, "sample", "--N", "300", "--phi", "0.5", "--time", "2", "--sample-interval", "0.1", "--blocks", "4",
                    "--trajectory", str(traj)], check=True, capture_output=True)
    reader = g.GsdReader(str(traj))
    a = g.analyze_frames([reader.read(k) for k in range(reader.frames)], g.ModelParameters(), blocks=4,
                         profile_bin=2.2, rdf_max=3.0, rdf_bin=0.05)
    subprocess.run([CLI, "analyze", str(traj), "--blocks", "4", "--profile", str(tmp_path / "p.csv"), "--rdf",
                    str(tmp_path / "r.csv"), "--rdf-max", "3", "--rdf-bin", "0.05", "-o", str(tmp_path / "a.csv")],
                   check=True, capture_output=True)
    rows = (tmp_path / "r.csv").read_text().splitlines()[1:]
    assert len(rows) == len(a.rdf["r"]) == 60
    assert [float(x) for x in rows[30].split(",")[5:7]] == pytest.approx([a.rdf["g_LL"][30], a.rdf["g_LL_err"][30]], rel=1e-12)
    prow = (tmp_path / "p.csv").read_text().splitlines()[1:]
    assert len(prow) == len(a.profiles["x"]) and float(prow[0].split(",")[1]) == pytest.approx(a.profiles["phi"][0], rel=1e-12)


def test_a_default_scan_places_each_phi_on_the_branch_its_start_can_hold():
    # branch="auto" (the default, as in `granmix scan`): a fluid start up to 0.82, the S1 crystal above.
    model = g.ModelParameters(alpha=0.9, Tb=1.0)
    results = g.run_scan(model, [0.3, 0.86], start=g.StartSpec(N=64, temperature=1.0), sampling=g.SampleOptions(**TINY))
    assert [(r.branch, r.phi, r.ok) for r in results] == [("fluid", 0.3, True), ("s1", 0.86, True)]


def test_a_table_written_from_python_keeps_its_model(tmp_path):
    # chi_table(run_scan(...)) starts with the scan's model line, as `granmix scan` writes it.
    model = g.ModelParameters(q=0.5, alpha=(0.9, 0.9, 0.9), Tb=2.0)
    results = g.run_scan(model, [0.3, 0.5], "fluid", g.StartSpec(N=100, temperature=2.0), g.SampleOptions(**TINY))
    path = tmp_path / "t.csv"
    path.write_text(g.chi_table(results))
    mix, r, d = g.chi_table_model(str(path))
    assert (mix.size_ratio, r.LS, d.bath_temperature, d.gamma) == (0.5, 0.9, 2.0, 1.0)
    assert abs(mix.contact_distance(0, 1) - 0.5 ** 0.5) < 1e-15
    chi = g.read_chi_table(str(path), "fluid")
    g.predict(mix, [0.4], r, d, chi)
    with pytest.raises(g.InputError, match="alpha_SS = 0.9"):
        g.predict(mix, [0.4], g.Restitution(0.94), d, chi)


def test_scans_of_one_model_make_one_table_and_of_two_models_none():
    model = g.ModelParameters(alpha=(0.9, 0.9, 0.9), Tb=2.0)
    start, sampling = g.StartSpec(N=64, temperature=2.0), g.SampleOptions(**TINY)
    both = g.run_scan(model, [0.3], "fluid", start, sampling) + g.run_scan(model, [0.86], "s1", start, sampling)
    line = g.chi_table(both).splitlines()[0]
    assert line.startswith("# granmix-chi-table 2 ")
    p = json.loads(line.split(" ", 3)[3])["parameters"]
    assert p["branch"] == ["fluid", "s1"] and p["phi"] == [0.3, 0.86]
    other = g.run_scan(g.ModelParameters(alpha=(0.8, 0.8, 0.8), Tb=2.0), [0.3], "fluid", start, sampling)
    with pytest.raises(g.InputError, match="different models"):
        g.chi_table(both + other)


def test_bad_scan_inputs_are_refused_before_anything_runs():
    model = g.ModelParameters(alpha=0.9, Tb=1.0)
    for make, needle in [(lambda: g.StartSpec(N=0), "N = 0"), (lambda: g.StartSpec(kind="foo"), "init = foo"),
                         (lambda: g.StartSpec(temperature=-1), "temperature = -1")]:
        with pytest.raises(g.ParameterError, match=re.escape(needle)):
            make()
    for phi in (-0.1, 1.2):
        with pytest.raises(g.ParameterError, match=re.escape(f"phi = {phi:g}")):
            g.run_scan(model, [0.3, phi], "fluid", g.StartSpec(N=64, temperature=1.0), g.SampleOptions(**TINY))


def test_a_temperature_fit_record_is_the_cli_json(tmp_path):
    table = str(tmp_path / "t.csv")
    subprocess.run([CLI, "scan", "--alpha", "0.9", "--Tb", "2", "--N", "200", "--time", "1", "--equilibrate", "0.5",
                    "--blocks", "4", "--phi", "0.2,0.4,0.6", "--branch", "fluid", "--seed", "4", "--out", table],
                   check=True, capture_output=True)
    mix, _, d = g.chi_table_model(table)
    # The CLI starts a free alpha at its flag's default, 0.94 (the table's 0.9 is what is fitted).
    s = g.fit_table_temperatures(g.ScanTable.read(table), mix, g.Restitution(0.94), d, free=["alpha"])
    j = json.loads(subprocess.run([CLI, "fit", "temperature", "--table", table, "--free", "alpha"], capture_output=True,
                                  text=True).stdout)
    mine = s.to_dict()
    points = mine.pop("points")
    assert mine == j["fit"]
    for p, q in zip(points, j["points"]):
        assert all(p[k] == q[k] for k in p), (p, q)


def test_one_coexistence_replica_reports_no_error_rather_than_zero():
    # One replica has no spread: its errors are unknown (None; the JSON says so), never an exact-looking 0.
    model = g.ModelParameters(alpha=0.94, Tb=25.0)
    s = g.run_coexistence(model, g.SampleOptions(equilibrate=2, time=2, sample_interval=0.2, blocks=2),
                          g.CoexistenceOptions(phi=0.82, N=800, aspect=3, replicas=1), seed=5)
    j = json.loads(s.to_json())
    assert j["outcome"] == "coexistence"
    measured = [k for k, v in j.items() if isinstance(v, dict) and "replicas" in v]
    assert measured
    for k in measured:
        assert "error" not in j[k] and "no error estimate" in j[k]["error_note"], k
    assert s.phi_liq is None or s.phi_liq[1] is None
    assert "one replica: no error" in repr(s) or "+-" not in repr(s)


def test_analyze_trajectory_reads_every_format_the_cli_reads(tmp_path):
    # One reader by format (workflows::read_trajectory / analyze_trajectory) behind `granmix analyze` and
    # Python: a LAMMPS dump (atoms shuffled) and an H5MD file written from granmix's XYZ frames give the
    # XYZ's numbers, and each file's analysis is the CLI's record for it.
    h5py = pytest.importorskip("h5py")
    import numpy as np
    traj = tmp_path / "t.xyz"
    subprocess.run([CLI, "sample", "--N", "200", "--phi", "0.5", "--alpha", "0.9", "--Tb", "2", "--equilibrate", "0.5",
                    "--time", "2", "--sample-interval", "0.1", "--blocks", "4", "--seed", "4", "--trajectory", str(traj)],
                   check=True, capture_output=True)
    frames = g.read_trajectory(str(traj))
    rng = np.random.default_rng(1)
    with open(tmp_path / "t.dump", "w") as f:
        for k, c in enumerate(frames):
            order = rng.permutation(len(c.x))
            f.write(f"ITEM: TIMESTEP\n{k}\nITEM: TIME\n{c.time!r}\nITEM: NUMBER OF ATOMS\n{len(order)}\n")
            f.write(f"ITEM: BOX BOUNDS pp pp pp\n0 {c.Lx!r}\n0 {c.Ly!r}\n-0.5 0.5\nITEM: ATOMS id type x y vx vy\n")
            for i in order:
                f.write(f"{i + 1} {c.species[i] + 1} {c.x[i]!r} {c.y[i]!r} {c.vx[i]!r} {c.vy[i]!r}\n")
    with h5py.File(tmp_path / "t.h5md", "w") as f:
        f.create_group("h5md").attrs["version"] = np.array([1, 1], dtype=np.int32)
        p = f.create_group("particles/all")
        b = p.create_group("box")
        b.attrs["dimension"] = np.int32(2)
        b.attrs["boundary"] = np.array([b"periodic", b"periodic"])
        b.create_dataset("edges", data=np.array([frames[0].Lx, frames[0].Ly]))
        for name, data in (("position", [np.column_stack([c.x, c.y]) for c in frames]),
                           ("velocity", [np.column_stack([c.vx, c.vy]) for c in frames])):
            grp = p.create_group(name)
            grp.create_dataset("value", data=np.array(data))
            grp.create_dataset("step", data=np.arange(len(frames)))
            grp.create_dataset("time", data=np.array([c.time for c in frames]))
        p.create_dataset("species", data=np.array(frames[0].species, dtype=np.int32) + 1)
    m = g.ModelParameters()
    ref = g.analyze_trajectory(str(traj), m, blocks=4)
    assert ref.frames == 20 and g.analysis_branch(ref) == "fluid"
    for name in ("t.dump", "t.h5md"):
        a = g.analyze_trajectory(str(tmp_path / name), m, blocks=4)
        assert abs(a.T_S[0] - ref.T_S[0]) <= 1e-12 * ref.T_S[0] and abs(a.chi[1][0] - ref.chi[1][0]) <= 1e-9
        j = json.loads(subprocess.run([CLI, "analyze", str(tmp_path / name), "--blocks", "4", "--format", "json"],
                                      check=True, capture_output=True, text=True).stdout)["results"][0]
        assert a.to_dict() == {k: v for k, v in j.items() if k not in ("file", "branch")} and j["branch"] == "fluid"
    with pytest.raises(g.ParameterError, match="input_format = auto for .*t.txt"):
        g.read_trajectory(str(tmp_path / "t.txt"))


def test_chi_table_warns_as_granmix_scan_notes():
    # The notes `granmix scan` prints about its rows (a melted S1 start, a target missed at max_time)
    # come with Python's chi_table too.
    model = g.ModelParameters(alpha=0.9, Tb=1.0)
    melted = g.run_scan(model, [0.5], "s1", g.StartSpec(N=64, temperature=1.0),
                        g.SampleOptions(equilibrate=1, time=1, sample_interval=0.1, blocks=2), seed=2)
    assert melted[0].values["F_S1"] < 0.5
    with pytest.warns(UserWarning, match=r"the S1 crystal melted at phi = 0.5 \(F_S1 < 0.5\)"):
        g.chi_table(melted)
    missed = g.run_scan(model, [0.4], "fluid", g.StartSpec(N=64, temperature=1.0),
                        g.SampleOptions(equilibrate=0.5, time=1, sample_interval=0.1, blocks=4, target_error=1e-6,
                                        max_time=1.5), seed=2)
    with pytest.warns(UserWarning, match=r"1 of 1 points reached the production limit \(--max-time, max_time\) before their target errors"):
        g.chi_table(missed)
