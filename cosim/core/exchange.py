"""Exchanges: data flowing from one participant's output to another's input, checked when they are wired.

Like mosaik's ``World.connect``, :func:`exchange_problems` checks every exchange against the participants'
declared :attr:`~cosim.core.participant.Participant.input_names` and ``output_names`` before anything runs, and
collects every mistake (a misspelt name would otherwise surface as a ``KeyError`` at the first feed, after a DEM
bed has been prepared).
"""

from __future__ import annotations

from dataclasses import dataclass

from ..errors import ConfigError, Problem


@dataclass(frozen=True)
class Exchange:
    """Data flowing from ``source.output`` to ``target.input`` each step."""

    source: str
    output: str
    target: str
    input: str

    def __str__(self) -> str:
        return f"{self.source}.{self.output} -> {self.target}.{self.input}"


@dataclass(frozen=True)
class StepInfo:
    """What a coupling step did.

    Attributes
    ----------
    iterations : int
        Passes over the participants (1 for an explicit step).
    residual : float
        The largest final residual of the iterated quantities, each in units of its own tolerance (converged:
        ``<= 1``); 0 for an explicit step.
    converged : bool
    residuals : tuple of float
        The final residual of each iterated quantity, in its own units (empty for an explicit step).
    """

    iterations: int
    residual: float
    converged: bool
    residuals: tuple = ()


#: a step of one pass with nothing iterated
ONE_PASS = StepInfo(1, 0.0, True)


def exchange_problems(participants, exchanges, iterated=()) -> list[Problem]:
    """Every wiring mistake: unknown participants, undeclared outputs or inputs, iterated data not exchanged.

    Parameters
    ----------
    participants : list of Participant
    exchanges : list of Exchange
    iterated : list of Exchange
        Exchanges an implicit scheme iterates on; each must be one of ``exchanges``.
    """
    by_name = {p.name: p for p in participants}
    out = []
    for ex in exchanges:
        for who, name, kind in ((ex.source, ex.output, "output"), (ex.target, ex.input, "input")):
            p = by_name.get(who)
            if p is None:
                out.append(Problem(f"exchange {ex}", who, "a participant of the scene: " + ", ".join(by_name)))
                continue
            declared = p.output_names if kind == "output" else p.input_names
            if name not in declared:
                out.append(Problem(f"exchange {ex}", name, f"an {kind} of {who}: " + ", ".join(declared)))
    known = set(exchanges)
    out += [Problem(f"iterated {ex}", str(ex), "one of the scene's exchanges") for ex in iterated if ex not in known]
    return out


def check_exchanges(participants, exchanges, iterated=()) -> None:
    """Raise :class:`~cosim.errors.ConfigError` with every problem of :func:`exchange_problems`."""
    problems = exchange_problems(participants, exchanges, iterated)
    if problems:
        raise ConfigError(problems)
