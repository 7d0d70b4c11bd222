"""Error hierarchy of cosim.

Only :mod:`cosim.cli` turns these into exit codes: :class:`ConfigError` gives
exit code 2, every other :class:`CosimError` gives exit code 1.
"""

from __future__ import annotations

from dataclasses import dataclass


class CosimError(Exception):
    """Base class of every error raised on purpose by cosim."""


@dataclass(frozen=True)
class Problem:
    """One problem found while validating a scene.

    Attributes
    ----------
    key : str
        Dotted key path, e.g. ``track.zones[1].sleepers``.
    value : object
        The offending value (``None`` when the key is missing).
    allowed : str
        What would have been accepted.
    """

    key: str
    value: object
    allowed: str

    def __str__(self) -> str:
        return f"{str(self.key)[:MAX_ECHO_CHARS]}: got {short_repr(self.value)}; {self.allowed}"


#: longest echo of a value in a message (a YAML alias bomb once made a 63 MB one)
MAX_ECHO_CHARS = 300


def short_repr(value: object, limit: int = MAX_ECHO_CHARS) -> str:
    """``repr(value)``, abbreviated inside nested containers and capped at ``limit`` characters."""
    import reprlib

    r = reprlib.Repr()
    r.maxlevel, r.maxlist, r.maxtuple, r.maxdict, r.maxset = 3, 8, 8, 8, 8
    r.maxstring = r.maxother = r.maxlong = limit
    text = r.repr(value)
    return text if len(text) <= limit else text[:limit] + "..."


class ConfigError(CosimError):
    """A scene is invalid. Carries *every* problem found, not just the first."""

    def __init__(self, problems: list[Problem]):
        self.problems = list(problems)
        lines = "\n".join(f"  - {p}" for p in self.problems)
        super().__init__(f"{len(self.problems)} problem(s) in the scene:\n{lines}")


class ParticipantError(CosimError):
    """A participant failed while advancing.

    Parameters
    ----------
    participant : str
        Name of the participant.
    step : int
        Index of the step that failed (0-based: the step being taken).
    time_s : float
        Simulated time at the start of the failed step, in seconds.
    message : str
        What went wrong.
    """

    def __init__(self, participant: str, step: int, time_s: float, message: str):
        self.participant = participant
        self.step = step
        self.time_s = time_s
        self.message = message
        super().__init__(f"{participant} failed at step {step} (t = {time_s:.6g} s): {message}")


class NonFiniteError(ParticipantError):
    """NaN or inf appeared in a participant's state after a step."""


class StabilityError(CosimError):
    """A requested time step exceeds a solver's stability limit."""

    def __init__(self, solver: str, dt_s: float, critical_dt_s: float):
        self.solver = solver
        self.dt_s = dt_s
        self.critical_dt_s = critical_dt_s
        super().__init__(
            f"{solver}: time step {dt_s:.4g} s exceeds the stability limit "
            f"{critical_dt_s:.4g} s; use dt_s <= {critical_dt_s:.4g}"
        )


class CouplingError(CosimError):
    """A coupling scheme could not complete a step."""


class DemWorkerError(CosimError):
    """The DEM worker died, hung or replied with an error.

    Attributes
    ----------
    liggghts_error : str or None
        LIGGGHTS' own last ``ERROR:`` line from the worker log, if any.
    """

    def __init__(self, message: str, liggghts_error: str | None = None):
        self.liggghts_error = liggghts_error
        text = message if liggghts_error is None else f"{message}\n  LIGGGHTS: {liggghts_error}"
        super().__init__(text)


class DiskFullError(CosimError):
    """The disk filled while writing results or a checkpoint.

    Everything flushed before stays readable in the results file, whose
    ``status`` is ``failed``.

    Parameters
    ----------
    path : path-like
        The results file.
    step : int or None
        Master step being recorded (``None`` if not known yet).
    what : str
        What was being written.
    """

    def __init__(self, path, step: int | None, what: str):
        self.path, self.step, self.what = str(path), step, what
        at = "" if step is None else f" at step {step}"
        super().__init__(f"disk full{at} ({what}): {self.path} keeps every row flushed before, status failed")
