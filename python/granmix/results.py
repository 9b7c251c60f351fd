"""Result classes of the sampler's Python face (freud's style: read-only attributes with units).

``Sampler.run()`` returns a :class:`SampleResult`. Every average is an :class:`Estimate`
(``.mean``, ``.error``: the standard error from the blocks, docs/sampler.md §6). Both are
read-only dicts, so the access of earlier versions (``r["T_S"]["mean"]``, iteration, ``json``
of the averages, pickling) works unchanged and reads the same numbers.
"""

_UNITS = {
    "T_S": "energy", "T_L": "energy", "T": "energy",
    "T_S_snapshot": "energy", "T_L_snapshot": "energy", "T_snapshot": "energy",
    "chi_SS": "1 (collision route, Eq. S4)", "chi_LS": "1 (collision route, Eq. S4)",
    "chi_LL": "1 (collision route, Eq. S4)", "chi_SS_contact": "1 (g_ij at contact)",
    "chi_LS_contact": "1 (g_ij at contact)", "chi_LL_contact": "1 (g_ij at contact)",
    "Z": "1 (p / n T)", "q4": "1", "q6": "1", "F_S1": "1", "psi6": "1",
    "kurtosis_S": "1", "kurtosis_L": "1", "a2_S": "1", "a2_L": "1",
    "chi_SS_route_difference": "1", "chi_LS_route_difference": "1", "chi_LL_route_difference": "1",
    "collision_frequency": "1 / time", "energy_loss_per_collision": "energy", "T_ratio": "1",
}


def _read_only(self, *args, **kwargs):
    raise TypeError(f"a {type(self).__name__} is read-only")


class _ReadOnlyDict(dict):
    """A dict that cannot be changed (results are what the run measured), copyable and picklable."""

    __slots__ = ()
    __setitem__ = __delitem__ = update = pop = popitem = clear = setdefault = __ior__ = _read_only

    @classmethod
    def _rebuild(cls, d):
        return cls(d)

    def __reduce__(self):
        return (type(self)._rebuild, (dict(self),))

    def __copy__(self):
        return self

    def __deepcopy__(self, memo):
        return self


class Estimate(_ReadOnlyDict):
    """A mean and its standard error: ``e.mean``, ``e.error``, and ``e["mean"]`` as before."""

    __slots__ = ()

    def __init__(self, mean, error):
        dict.__init__(self, mean=float(mean), error=float(error))

    @classmethod
    def _rebuild(cls, d):
        return cls(d["mean"], d["error"])

    mean = property(lambda self: dict.__getitem__(self, "mean"), doc="the mean")
    error = property(lambda self: dict.__getitem__(self, "error"), doc="its standard error")

    def __float__(self):
        return self.mean

    def __repr__(self):
        return f"{self.mean:.6g} ± {self.error:.2g}"


class TargetReport(_ReadOnlyDict):
    """What the stopping rule of a targeted run saw at its end (docs/sampler.md §6a)."""

    __slots__ = ()

    reached = property(lambda self: self["reached"], doc="every target met (else max_time ended the run)")
    termination = property(lambda self: self["termination"], doc="'converged' or 'no_convergence' (max_time)")
    equilibration_time = property(lambda self: self["equilibration_time"], doc="detected, from production start (time)")
    blocks_used = property(lambda self: self["blocks_used"])
    production_time = property(lambda self: self["production_time"], doc="time")
    targets = property(lambda self: self["keys"],
                       doc="per key: target, relative_error, correlation_time (time), effective_samples")

    def __repr__(self):
        return (f"<granmix.TargetReport reached={self.reached}, equilibration {self.equilibration_time:.4g}, "
                f"production {self.production_time:.4g}>")


class _Record(_ReadOnlyDict):
    """A run's record: summary.json's numbers, {mean, error} pairs as Estimates, read-only attributes."""

    __slots__ = ()
    _absent_attributes = ()  # names that read as None when the record lacks them

    def __init__(self, raw):
        dict.__init__(self, {k: self._wrap(k, v) for k, v in dict(raw).items()})

    @staticmethod
    def _wrap(key, value):
        if isinstance(value, dict) and set(value) == {"mean", "error"}:
            return Estimate(value["mean"], value["error"])
        return value

    def __getattr__(self, name):
        if name in self:
            return dict.__getitem__(self, name)
        if name in self._absent_attributes:
            return None
        if name.startswith("__"):
            raise AttributeError(name)
        raise AttributeError(f"{type(self).__name__} has no {name!r}; it has {', '.join(sorted(self))}")

    def __setattr__(self, name, value):
        raise AttributeError(f"a {type(self).__name__} is read-only")

    def units(self, key):
        """The unit of an average (sigma_L = m_L = 1, energies in epsilon)."""
        return _UNITS.get(key, "")


class SampleResult(_Record):
    """The averages of one sampler run: the numbers of ``granmix sample``'s summary.json.

    Built by the function that writes summary.json (workflows::sample_summary), so every key of
    that file is here with the same number; ``<key>`` with ``<key>_err`` there is one
    :class:`Estimate` here. Estimates (mean, error): T_S, T_L, T (time averages; energy),
    T_*_snapshot, chi_SS, chi_LS, chi_LL (collision route: what the theory consumes),
    chi_*_contact, chi_*_route_difference, Z, q4, q6, F_S1, psi6, kurtosis_S, kurtosis_L, a2_S,
    a2_L. Per ordered pair (dicts SS, SL, LS, LL of mean, error): collision_frequency,
    energy_loss_per_collision. Plain values: phi, N, N_S, N_L, Lx, Ly, collisions,
    collisions_per_second, blocks, ``timeseries`` (per temperature: equilibration_time,
    correlation_time, effective_samples, ...); ``series`` (NumPy array, columns t, T_S, T_L, T, q4,
    F_S1, T_S_time_average, T_L_time_average), ``profiles`` (dict of arrays along x), ``target`` (a
    TargetReport, or None for a fixed run), ``stationary`` (False for free cooling) and
    ``warnings`` (summary.json's warning keys -> message; empty when the run has nothing to say).
    Also a read-only dict: ``r["T_S"]["mean"]``, ``r.items()``.
    """

    __slots__ = ()

    _absent_attributes = ("target",)  # a fixed run has no target report

    @staticmethod
    def _wrap(key, value):
        if key == "target" and not isinstance(value, TargetReport):
            return TargetReport(value)
        return _Record._wrap(key, value)

    def __repr__(self):
        shown = ", ".join(f"{k} = {self[k]!r}" for k in ("T_S", "T_L", "chi_LL") if k in self)  # one component: fewer
        return (f"<granmix.SampleResult phi = {self['phi']:.4g}, N = {self['N']}: {shown}, "
                f"{self['collisions']} collisions>")


class DsmcResult(_Record):
    """The averages of one DSMC run (docs/dsmc.md §4): the numbers of ``granmix dsmc``'s summary.json.

    Estimates (mean, error): T_S, T_L, T (energy), T_ratio, a2_S, a2_L. Per ordered pair (dicts
    SS, SL, LS, LL of mean, error): collision_frequency, energy_loss_per_collision. Plain values:
    N_S, N_L, time_step, steps, collisions, collisions_per_second, block_time, ``timeseries`` (per
    temperature: correlation_time, effective_samples) and ``warnings`` (summary.json's warning keys ->
    message: ``error_warning`` when the blocks are too short for honest errors). A read-only dict as well.
    """

    __slots__ = ()

    def __repr__(self):
        shown = ", ".join(f"{k} = {self[k]!r}" for k in ("T_S", "T_L", "a2_S", "a2_L") if k in self)
        return f"<granmix.DsmcResult {shown}, {self['collisions']} collisions>"
