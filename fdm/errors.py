"""Exceptions and warnings of the :mod:`fdm` package (independent of cosim)."""

from __future__ import annotations


class FdmError(Exception):
    """Base class of every error raised on purpose by :mod:`fdm`."""


class FdmInputError(FdmError, ValueError):
    """Invalid material, grid or body input. Carries *every* problem found.

    Parameters
    ----------
    problems : list of tuple
        ``(key, value, allowed)`` triples; ``key`` names the offending input.
    """

    def __init__(self, problems):
        self.problems = [tuple(p) for p in problems]
        lines = "\n".join(f"  - {k}: got {v!r}; {a}" for k, v, a in self.problems)
        super().__init__(f"{len(self.problems)} problem(s) in the FDM input:\n{lines}")

    @property
    def keys(self) -> list[str]:
        """Keys of all problems, in order."""
        return [p[0] for p in self.problems]


class FdmStabilityError(FdmError):
    """A fixed explicit step exceeds the CFL stability limit.

    Attributes
    ----------
    dt_s, critical_dt_s : float
        Requested step and stability limit, seconds.
    """

    def __init__(self, dt_s: float, critical_dt_s: float):
        self.dt_s = float(dt_s)
        self.critical_dt_s = float(critical_dt_s)
        super().__init__(
            f"FDM step dt_s={dt_s:.6g} s exceeds the CFL stability limit "
            f"critical_dt_s={critical_dt_s:.6g} s; use advance() to sub-cycle or dt_s <= {critical_dt_s:.6g}"
        )


class FdmResolutionWarning(UserWarning):
    """The grid resolves the requested maximum frequency only coarsely."""
