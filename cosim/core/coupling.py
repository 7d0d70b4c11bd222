"""Coupling schemes: how participants exchange data within a master step.

A scheme drives participants only through the participant protocol; no
participant knows which scheme runs it (preCICE's separation).

``ExplicitScheme``
    Staggered (Gauss–Seidel) order, one exchange per step. Data from a
    participant later in the order arrives one step late.
``ImplicitScheme``
    Fixed-point iteration on selected exchanges: every iteration restores all
    participants to the step's checkpoint and re-runs the step with the
    relaxed data ``x_new = x + mu (x_tilde - x)`` (Eq. 3 of the paper), with a
    constant ``mu`` or Aitken's dynamic relaxation, until ``max|x_tilde - x|``
    is below the tolerance or the iteration limit is hit. Other data that
    flows backwards in the execution order is taken from the previous
    iterate.

After a step both schemes feed the participants that take data from a later
one in the order (what the next step would feed them first anyway), so the
outputs read between steps belong to one time level: a vehicle's wheel loads
are those of its end-of-step position on the end-of-step rail.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np

from .participant import Participant


@dataclass(frozen=True)
class Exchange:
    """Data flowing from ``source.output`` to ``target.input`` each step."""

    source: str
    output: str
    target: str
    input: str


@dataclass(frozen=True)
class StepInfo:
    """What a coupling step did: iterations, final residual (data units), convergence."""

    iterations: int
    residual: float
    converged: bool


class CouplingScheme:
    """Base: participants in execution order and the exchanges between them."""

    def __init__(self, participants: list[Participant], exchanges: list[Exchange], init_order=None):
        self.participants = list(participants)
        self.by_name = {p.name: p for p in self.participants}
        self.exchanges = list(exchanges)
        self.init_order = [p.name for p in self.participants] if init_order is None else list(init_order)
        self.steps = 0
        self._order = order = {p.name: i for i, p in enumerate(self.participants)}
        late = {e.target for e in self.exchanges if order[e.source] > order[e.target]}
        self._late = [p for p in self.participants if p.name in late]  # fed again after each step (_sync)

    def feed(self, target: Participant, override: dict | None = None) -> None:
        """Set ``target``'s inputs from its sources' current outputs."""
        inputs, outputs = {}, {}  # each source's outputs are computed once per feed
        for ex in self.exchanges:
            if ex.target != target.name:
                continue
            if override is not None and ex in override:
                inputs[ex.input] = override[ex]
            else:
                if ex.source not in outputs:
                    outputs[ex.source] = self.by_name[ex.source].get_outputs()
                inputs[ex.input] = outputs[ex.source][ex.output]
        if inputs:
            target.set_inputs(inputs)

    def initialize(self, t0_s: float = 0.0) -> None:
        """Feed and initialise participants in ``init_order`` (each starts in equilibrium with its inputs)."""
        for name in self.init_order:
            p = self.by_name[name]
            self.feed(p)
            p.initialize(t0_s)

    def _sweep(self, dt_s: float, override: dict | None = None) -> None:
        for p in self.participants:
            self.feed(p, override)
            p.advance(dt_s)

    def _sync(self) -> None:
        """Feed every participant that takes data from a later one in the execution order."""
        for p in self._late:
            self.feed(p)

    def step(self, dt_s: float) -> StepInfo:  # pragma: no cover - abstract
        raise NotImplementedError

    def finalize(self) -> None:
        """Finalize every participant, even if one of them fails."""
        errors = []
        for p in self.participants:
            try:
                p.finalize()
            except Exception as exc:  # noqa: BLE001 - collected, first re-raised
                errors.append(exc)
        if errors:
            raise errors[0]


class ExplicitScheme(CouplingScheme):
    """Staggered explicit coupling: one pass per step."""

    def step(self, dt_s: float) -> StepInfo:
        self._sweep(dt_s)
        self._sync()
        self.steps += 1
        return StepInfo(1, 0.0, True)


class ConstantRelaxation:
    """``x + mu r`` with a fixed ``mu``."""

    def __init__(self, omega: float):
        self.omega = omega

    def start(self) -> None:
        pass

    def update(self, x: np.ndarray, r: np.ndarray) -> np.ndarray:
        return x + self.omega * r


class AitkenRelaxation(ConstantRelaxation):
    """Aitken's dynamic relaxation (Küttler & Wall 2008), restarted each step at ``omega``."""

    def start(self) -> None:
        self._r_prev, self._w = None, self.omega

    def update(self, x, r):
        if self._r_prev is not None:
            dr = r - self._r_prev
            denom = float(dr @ dr)
            if denom > 0:
                self._w = -self._w * float(self._r_prev @ dr) / denom
        self._r_prev = r.copy()
        return x + self._w * r


class ImplicitScheme(CouplingScheme):
    """Fixed-point iteration with relaxation on the ``iterated`` exchanges.

    Parameters
    ----------
    iterated : list of Exchange
        Exchanges whose data is relaxed and checked for convergence.
    relaxation : ConstantRelaxation or AitkenRelaxation
    tolerance : float
        Convergence tolerance on ``max|x_tilde - x|``, in the data's units.
    max_iterations : int
    """

    def __init__(self, participants, exchanges, iterated, relaxation, tolerance, max_iterations, init_order=None):
        super().__init__(participants, exchanges, init_order)
        self.iterated = list(iterated)
        self.relaxation = relaxation
        self.tolerance = tolerance
        self.max_iterations = max_iterations
        self.unconverged_steps = 0

    def _current(self) -> list[np.ndarray]:
        return [np.array(self.by_name[e.source].get_outputs()[e.output], dtype=float) for e in self.iterated]

    def step(self, dt_s: float) -> StepInfo:
        if not self.iterated:
            self._sweep(dt_s)
            self._sync()
            self.steps += 1
            return StepInfo(1, 0.0, True)
        saved = [p.save_state() for p in self.participants]
        order = self._order
        backward = [e for e in self.exchanges if order[e.source] > order[e.target] and e not in self.iterated]
        parts = self._current()
        shapes = [a.shape for a in parts]
        x = np.concatenate([a.ravel() for a in parts])
        self.relaxation.start()
        residual = np.inf
        latest: dict = {}
        for k in range(1, self.max_iterations + 1):
            if k > 1:
                # data flowing backwards in the execution order comes from the previous iterate, not from the
                # restored start of the step (otherwise the first participant never sees the others' update)
                latest = {e: np.array(self.by_name[e.source].get_outputs()[e.output]) for e in backward}
                for p, s in zip(self.participants, saved, strict=True):
                    p.restore_state(s)
            self._sweep(dt_s, {**latest, **self._split(x, shapes)})
            r = np.concatenate([a.ravel() for a in self._current()]) - x
            residual = float(np.abs(r).max()) if r.size else 0.0
            if residual <= self.tolerance:
                break
            x = self.relaxation.update(x, r)
        self._sync()
        self.steps += 1
        converged = residual <= self.tolerance
        if not converged:
            self.unconverged_steps += 1
            if self.unconverged_steps == 1:  # once; the count is reported at the end of the run
                warnings.warn(f"implicit coupling hit max_iterations={self.max_iterations} at step {self.steps} "
                              f"(residual {residual:.3g}); further occurrences are counted, not shown",
                              RuntimeWarning, stacklevel=2)
        return StepInfo(k, residual, converged)

    def _split(self, x, shapes) -> dict:
        out, i = {}, 0
        for ex, shp in zip(self.iterated, shapes, strict=True):
            n = int(np.prod(shp))
            out[ex] = x[i:i + n].reshape(shp)
            i += n
        return out


def make_scheme(cfg, participants, exchanges, iterated, init_order=None) -> CouplingScheme:
    """Build the scheme named by the scene's ``coupling`` section."""
    if cfg.scheme == "explicit":
        return ExplicitScheme(participants, exchanges, init_order)
    relax = (AitkenRelaxation if cfg.relaxation == "aitken" else ConstantRelaxation)(cfg.omega)
    return ImplicitScheme(participants, exchanges, iterated, relax, cfg.tolerance_N, cfg.max_iterations,
                          init_order)
