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
        return f"{self.key}: got {self.value!r}; {self.allowed}"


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
