"""granmix: kinetic theory of driven binary granular mixtures.

Units: sigma_L = m_L = 1 and an energy unit epsilon (temperatures are energies,
k_B = 1); time in sigma_L sqrt(m_L/epsilon). Equation numbers refer to
docs/kinetic-theory.md (Eq. n), docs/sampler.md (Eq. Sn) and docs/fitting.md (Eq. Fn).

Theory:   Mixture, Restitution, Driving, ContactValues, EnergyBalance, steady_state,
          chi models (henderson, jenkins_mancini, constant_chi, table_chi, read_chi_table),
          integrate_temperatures, homogeneous_cooling_state, haff_temperature.
Sampler:  ModelParameters, Configuration, Simulation, Sampler, SampleOptions, make_fluid,
          make_s1_crystal, make_slab, make_hex_patches, read_xyz, write_xyz.
Fitting:  fit_chi_branch, ChiBranchModel, temperature_curve, coexistence_temperatures,
          compare_temperatures, fit_temperatures, fit_tanh_profile.
Errors:   ParameterError (bad parameter: name, value, allowed range; a ValueError),
          InputError (bad file; a ValueError), FileError (an output not written; an
          OSError), NoSolution (no steady state, no convergence; a RuntimeError; also
          named NoSteadyState) and its subclass SimulationError (overlap, collapse, jamming).
"""
from ._granmix import *  # noqa: F401,F403
from ._granmix import __version__, git_revision  # noqa: F401
