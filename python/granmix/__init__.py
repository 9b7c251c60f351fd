"""granmix: kinetic theory of driven binary granular mixtures.

Units: sigma_L = m_L = 1 and an energy unit epsilon (temperatures are energies,
k_B = 1); time in sigma_L sqrt(m_L/epsilon). Equation numbers refer to
docs/kinetic-theory.md (Eq. n), docs/sampler.md (Eq. Sn) and docs/fitting.md (Eq. Fn).

Theory:   Mixture, Restitution, Driving, ContactValues, EnergyBalance, steady_state,
          predict (T_S, T_L over a NumPy array of phi -> Prediction, what `granmix predict` runs),
          chi models (lens_fluid, s1_cell, jenkins_mancini, henderson, constant_chi, table_chi,
          read_chi_table, chi_table_model: the model a granmix table was made with),
          integrate_temperatures, homogeneous_cooling_state, haff_temperature.
Sampler:  ModelParameters, Configuration, Simulation, Sampler, SampleOptions, make_fluid,
          make_s1_crystal, make_slab, make_hex_patches, read_xyz, write_xyz,
          run_in_directory / resume_directory (`granmix sample --out / --resume` directories),
          read_trajectory / analyze_trajectory (any file `granmix analyze` reads: XYZ, LAMMPS, GSD, H5MD).
Fitting:  fit_chi_branch, ChiBranchModel, temperature_curve, coexistence_temperatures,
          fit_temperatures, fit_tanh_profile.
Workflows: run_scan (-> ScanPointResult, chi_table), ScanTable, compare_table_temperatures,
          branch_curves, fit_temperature_table (-> TemperatureTableFit: `granmix fit temperature` whole), run_coexistence (-> CoexistenceSummary), run_coexistence_scan,
          StartSpec, make_start: what `granmix scan / coexist / coexist-scan / fit` run.
Errors:   ParameterError (bad parameter: name, value, allowed range; a ValueError),
          InputError (bad file; a ValueError), FileError (an output not written; an
          OSError), NoSolution (no steady state, no convergence; a RuntimeError; also
          named NoSteadyState) and its subclass SimulationError (overlap, collapse, jamming).
"""
import sys as _sys

try:  # the module hands results to NumPy: say which interpreter lacks it, before the first array
    import numpy as _numpy  # noqa: F401
except ImportError as _error:
    raise ImportError(
        f"granmix needs NumPy, which {_sys.executable} cannot import ({_error}). granmix is built for "
        "Debian's /usr/bin/python3 (apt-get install python3-numpy); a pyenv or other python3 earlier "
        "on PATH is another interpreter: run /usr/bin/python3, or a venv made with "
        "`/usr/bin/python3 -m venv --system-site-packages`.") from None

from ._granmix import *  # noqa: E402,F401,F403
from ._granmix import __version__, git_revision  # noqa: E402,F401
from ._granmix import _resume_directory, _run_in_directory  # noqa: E402

from .results import DsmcResult, Estimate, SampleResult, TargetReport  # noqa: E402

_sampler_run = Sampler.run  # noqa: F405


def _run(self):
    """Runs the sampler; returns a SampleResult (attributes; r["T_S"]["mean"] works too)."""
    return SampleResult(_sampler_run(self))


Sampler.run = _run  # noqa: F405

_dsmc_run = Dsmc.run  # noqa: F405


def _run_dsmc(self):
    """Runs the DSMC to the end; returns a DsmcResult (attributes; r["T_S"]["mean"] works too)."""
    return DsmcResult(_dsmc_run(self))


Dsmc.run = _run_dsmc  # noqa: F405


def run_in_directory(out, model, phi, start, options, seed, checkpoint_every=0.0):
    """`granmix sample --out OUT` from Python: the start `start` (StartSpec) at area fraction `phi`
    (None for a file start: the file's; a phi, N or xs that contradicts the file is a ParameterError),
    sampled with `options` (SampleOptions) and `seed`, checkpointed every `checkpoint_every` time
    units to OUT/checkpoint.bin (0: never; --checkpoint-every), bit for bit the CLI's run. OUT gets
    run.json first and, at the end, timeseries.csv, profiles.csv, chi_table.csv, final.xyz and summary.json (docs/sampler.md §5, §7); either the CLI
    (`granmix sample --resume OUT`) or resume_directory(OUT) continues it. Returns a SampleResult
    (with the run's provenance)."""
    return SampleResult(_run_in_directory(out, model, phi, start, options, seed, checkpoint_every))


def resume_directory(path):
    """`granmix sample --resume PATH`: continues the run checkpointed in PATH (written by the CLI or
    run_in_directory) bit for bit and writes its results there; a finished run's results are read
    back. Returns a SampleResult."""
    return SampleResult(_resume_directory(path))


def _item(self, key):
    """Read an attribute by name, as the dict these functions returned before (``pf["phi_liq"]``)."""
    try:
        return getattr(self, key)
    except AttributeError:
        raise KeyError(key) from None


ProfileFit.__getitem__ = _item  # noqa: F405
TemperatureFitSummary.__getitem__ = _item  # noqa: F405

# The exception classes come from the C++ module without docstrings: say what each means.
ParameterError.__doc__ = "A parameter outside its allowed range; the message names it, its value and the range (a ValueError)."  # noqa: F405
InputError.__doc__ = "A malformed input file; the message names the file, line and column (a ValueError)."  # noqa: F405
FileError.__doc__ = "An output that could not be written (full disk, permissions); nothing partial is left (an OSError)."  # noqa: F405
NoSolution.__doc__ = "No steady state, no convergence, or a run that cannot finish (a RuntimeError; also NoSteadyState)."  # noqa: F405
SimulationError.__doc__ = "A sampler run that failed: overlapping disks, inelastic collapse, jamming (a NoSolution)."  # noqa: F405
