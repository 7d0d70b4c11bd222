"""The participant protocol every sub-model implements.

Modelled on mosaik/preCICE participants and on scipy's ``OdeSolver``: the
base class owns time, step index, status and counters; subclasses implement
the physics in the underscore hooks. Coupling schemes only ever call the
public methods.

Life cycle::

    p.initialize(t0_s)
    loop:  p.set_inputs({...}); p.advance(dt_s); out = p.get_outputs()
           (implicit schemes: s = p.save_state(); ...; p.restore_state(s))
    p.finalize()
"""

from __future__ import annotations

import time
from abc import ABC, abstractmethod
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..errors import CosimError, NonFiniteError, ParticipantError, StabilityError

CREATED, RUNNING, FAILED, FINISHED = "created", "running", "failed", "finished"


@dataclass(frozen=True)
class Channel:
    """A time history a participant records: one row of ``shape`` per recorded step.

    Attributes
    ----------
    name : str
        Dataset path in the results (``dem/reaction_change_N``).
    shape : tuple
        Shape of one row.
    units, doc : str
    value : object, optional
        Given: a constant written once (``shape`` is then ignored), not a time history.
    """

    name: str
    shape: tuple
    units: str
    doc: str = ""
    value: Any = None


class Participant(ABC):
    """Base class of all coupled sub-models.

    Attributes
    ----------
    name : str
        Participant name used in messages and results.
    t_s : float
        Current simulated time, seconds.
    step : int
        Number of completed steps.
    status : str
        One of ``created``, ``running``, ``failed``, ``finished``.
    counters : dict
        ``advance_calls`` (incl. repeated implicit iterations) and
        ``advance_wall_s`` (wall seconds spent in ``_advance``).
    input_names, output_names : tuple of str
        Names accepted by :meth:`set_inputs` and returned by :meth:`get_outputs`.
    """

    input_names: tuple[str, ...] = ()
    output_names: tuple[str, ...] = ()

    def __init__(self, name: str):
        self.name = name
        self.t_s = 0.0
        self.step = 0
        self.status = CREATED
        self.counters = {"advance_calls": 0, "advance_wall_s": 0.0}

    # ------------------------------------------------------------------ API
    @property
    def critical_dt(self) -> float:
        """Largest stable step in seconds (``inf`` for unconditionally stable)."""
        return float("inf")

    def initialize(self, t0_s: float = 0.0) -> None:
        """Prepare the participant; state is the initial (equilibrium) state."""
        self.t_s = float(t0_s)
        self._guard(self._initialize)
        self.status = RUNNING

    def set_inputs(self, inputs: Mapping[str, Any]) -> None:
        """Set coupling inputs for the next :meth:`advance`.

        Raises
        ------
        KeyError
            If a name is not in :attr:`input_names` (a programming error).
        """
        unknown = set(inputs) - set(self.input_names)
        if unknown:
            raise KeyError(f"{self.name}: unknown inputs {sorted(unknown)}; accepts {self.input_names}")
        self._set_inputs(inputs)

    def advance(self, dt_s: float) -> None:
        """Advance by ``dt_s`` seconds.

        Raises
        ------
        ParticipantError
            If the participant already failed or finished, or the step failed.
        StabilityError
            If ``dt_s`` exceeds :attr:`critical_dt`.
        NonFiniteError
            If the state contains NaN or inf after the step.
        """
        if self.status != RUNNING:
            raise ParticipantError(self.name, self.step, self.t_s, f"cannot advance: status is {self.status}")
        if dt_s > self.critical_dt:
            raise StabilityError(self.name, dt_s, self.critical_dt)
        t0 = time.perf_counter()
        self.counters["advance_calls"] += 1
        self._guard(self._advance, dt_s)
        self.counters["advance_wall_s"] += time.perf_counter() - t0
        if not self._state_is_finite():
            self.status = FAILED
            raise NonFiniteError(self.name, self.step, self.t_s, "NaN or inf in the state")
        self.t_s += dt_s
        self.step += 1

    def get_outputs(self) -> dict[str, Any]:
        """Return the coupling outputs of the current state."""
        return self._get_outputs()

    def save_state(self) -> Any:
        """Return an opaque snapshot for :meth:`restore_state`."""
        return (self.t_s, self.step, self._save_state())

    def restore_state(self, state: Any) -> None:
        """Go back to a snapshot taken by :meth:`save_state`."""
        self.t_s, self.step, inner = state
        self._restore_state(inner)

    def record_channels(self) -> list[Channel]:
        """What this participant records in the results: time histories and constants (default: nothing).

        Called once, after construction; :meth:`record_row` fills the time histories.
        """
        return []

    def record_row(self) -> dict[str, Any]:
        """One row of every time-history channel of :meth:`record_channels` (``name -> value``)."""
        return {}

    def run_measures(self, results, record_dt_s: float) -> tuple[dict, str]:
        """Derived per-run measures from the recorded ``results`` (an open HDF5 file) and a summary table.

        ``record_dt_s`` is the time between recorded rows. Default: none, ``({}, "")``.
        """
        return {}, ""

    def export_state(self, state: Any, folder) -> Any:
        """``state`` (from :meth:`save_state`) as a checkpoint in ``folder`` keeps it.

        A state that names files copies them into ``folder`` and names them relative to it, so that the
        checkpoint is one movable unit; the default returns ``state`` as it is.
        """
        return state

    def import_state(self, state: Any, folder) -> Any:
        """The inverse of :meth:`export_state` for a checkpoint read from ``folder``."""
        return state

    def cache_state(self) -> Any:
        """Caches whose content depends on the run's history (``None`` if there are none).

        Not state: a rebuilt cache holds the same values, up to round-off that depends on how they were
        computed (e.g. columns of an inverse solved in other batches). Checkpoints store them so that a
        resumed run is bit-identical; implicit coupling iterations do not restore them.
        """
        return None

    def restore_cache(self, state: Any) -> None:
        """Restore :meth:`cache_state`."""

    def finalize(self) -> None:
        """Release resources. Safe to call twice and after a failure."""
        if self.status == FINISHED:
            return
        try:
            self._finalize()
        finally:
            if self.status != FAILED:
                self.status = FINISHED

    # ---------------------------------------------------------------- hooks
    def _initialize(self) -> None:  # pragma: no cover - optional hook
        pass

    def _set_inputs(self, inputs: Mapping[str, Any]) -> None:  # pragma: no cover
        pass

    @abstractmethod
    def _advance(self, dt_s: float) -> None:
        """Physics of one step (time is advanced by the base class)."""

    def _get_outputs(self) -> dict[str, Any]:
        return {}

    @abstractmethod
    def _save_state(self) -> Any:
        """Snapshot of the physical state."""

    @abstractmethod
    def _restore_state(self, state: Any) -> None:
        """Restore a snapshot from :meth:`_save_state`."""

    def _finalize(self) -> None:
        pass

    def _state_arrays(self) -> tuple[np.ndarray, ...]:
        """Arrays checked for NaN/inf after each step (override)."""
        return ()

    # -------------------------------------------------------------- helpers
    def _state_is_finite(self) -> bool:
        return all(np.isfinite(a).all() for a in self._state_arrays())

    def _guard(self, fn, *args):
        try:
            return fn(*args)
        except CosimError:  # already says what failed (a DEM worker's death names its own step and time)
            self.status = FAILED
            raise
        except Exception as exc:  # noqa: BLE001 - re-raised with context
            self.status = FAILED
            raise ParticipantError(self.name, self.step, self.t_s, f"{type(exc).__name__}: {exc}") from exc
