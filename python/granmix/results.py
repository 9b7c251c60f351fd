"""Result classes of the sampler's Python face (freud's style: read-only attributes with units).

``Sampler.run()`` returns a :class:`SampleResult`. Every average is an :class:`Estimate`
(``.mean``, ``.error``: the standard error from the blocks, docs/sampler.md §6). The
dict-style access of earlier versions (``r["T_S"]["mean"]``) still works and reads the same
numbers.
"""

_UNITS = {
    "T_S": "energy", "T_L": "energy", "T": "energy",
    "T_S_snapshot": "energy", "T_L_snapshot": "energy", "T_snapshot": "energy",
    "chi_SS": "1 (collision route, Eq. S4)", "chi_LS": "1 (collision route, Eq. S4)",
    "chi_LL": "1 (collision route, Eq. S4)", "chi_SS_contact": "1 (g_ij at contact)",
    "chi_LS_contact": "1 (g_ij at contact)", "chi_LL_contact": "1 (g_ij at contact)",
    "Z": "1 (p / n T)", "q4": "1", "q6": "1", "F_S1": "1", "psi6": "1",
    "kurtosis_S": "1", "kurtosis_L": "1",
}


class Estimate:
    """A mean and its standard error. ``e.mean``, ``e.error``; ``e["mean"]`` as before."""

    __slots__ = ("mean", "error")

    def __init__(self, mean, error):
        object.__setattr__(self, "mean", float(mean))
        object.__setattr__(self, "error", float(error))

    def __setattr__(self, name, value):
        raise AttributeError("an Estimate is read-only")

    def __getitem__(self, key):
        if key in ("mean", 0):
            return self.mean
        if key in ("error", 1):
            return self.error
        raise KeyError(key)

    def __iter__(self):
        return iter((self.mean, self.error))

    def __float__(self):
        return self.mean

    def __eq__(self, other):
        return isinstance(other, Estimate) and (self.mean, self.error) == (other.mean, other.error)

    def __repr__(self):
        return f"{self.mean:.6g} ± {self.error:.2g}"


class TargetReport:
    """What the stopping rule of a targeted run saw at its end (docs/sampler.md §6a)."""

    def __init__(self, d):
        self._d = d

    reached = property(lambda self: self._d["reached"], doc="every target met (else max_time ended the run)")
    termination = property(lambda self: self._d["termination"], doc="'converged' or 'no_convergence' (max_time)")
    equilibration_time = property(lambda self: self._d["equilibration_time"], doc="detected, from production start (time)")
    blocks_used = property(lambda self: self._d["blocks_used"])
    production_time = property(lambda self: self._d["production_time"], doc="time")
    keys = property(lambda self: self._d["keys"],
                    doc="per key: target, relative_error, correlation_time (time), effective_samples")

    def __getitem__(self, key):
        return self._d[key]

    def __repr__(self):
        return (f"<granmix.TargetReport reached={self.reached}, equilibration {self.equilibration_time:.4g}, "
                f"production {self.production_time:.4g}>")


class SampleResult:
    """The averages of one sampler run: the numbers of ``granmix sample``'s summary.json.

    Estimates (mean, error): T_S, T_L, T (time averages; energy), T_*_snapshot, chi_SS, chi_LS,
    chi_LL (collision route: what the theory consumes), chi_*_contact, Z, q4, q6, F_S1, psi6,
    kurtosis_S, kurtosis_L. Plain values: phi, N, collisions, collisions_per_second; ``series``
    (NumPy array, columns t, T_S, T_L, T, q4, F_S1, T_S_time_average, T_L_time_average),
    ``profiles`` (dict of arrays along x), ``target`` (a TargetReport, or None for a fixed run),
    ``stationary`` (False for free cooling) and ``warnings`` (summary.json's warning keys -> message;
    empty when the run has nothing to say).
    """

    def __init__(self, raw):
        self._raw = dict(raw)
        self._values = {}
        for key, value in self._raw.items():
            if isinstance(value, dict) and set(value) == {"mean", "error"}:
                value = Estimate(value["mean"], value["error"])
            elif key == "target":
                value = TargetReport(value)
            self._values[key] = value

    def __getattr__(self, name):
        values = self.__dict__.get("_values", {})
        if name in values:
            return values[name]
        if name == "target":
            return None
        raise AttributeError(f"SampleResult has no {name!r}; it has {', '.join(sorted(values))}")

    def __getitem__(self, key):
        return self._values[key]

    def __contains__(self, key):
        return key in self._values

    def keys(self):
        return self._values.keys()

    def units(self, key):
        """The unit of an average (sigma_L = m_L = 1, energies in epsilon)."""
        return _UNITS.get(key, "")

    def __repr__(self):
        v = self._values
        return (f"<granmix.SampleResult phi = {v['phi']:.4g}, N = {v['N']}: T_S = {v['T_S']!r}, T_L = {v['T_L']!r}, "
                f"chi_LL = {v['chi_LL']!r}, {v['collisions']} collisions>")
