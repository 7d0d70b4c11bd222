"""Participants wrapping the standalone :mod:`fdm` bodies (sleeper, subgrade).

Both sub-cycle inside :meth:`advance` at the FDM solver's own stable step,
so their :attr:`critical_dt` is ``inf`` for the coupling scheme; the FDM
limit itself is :attr:`fdm_critical_dt_s`. Forces are those exerted ON the
FDM body, global axes (x along track, y lateral to the left, z up), N.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from fdm import SleeperBody, SubgradeBlock

from ...core.participant import Participant


class _FdmParticipant(Participant):
    """Shared plumbing: input/output groups mapped to patch groups of a body."""

    #: input name -> patch group; output name -> (patch group, "displacement" | "velocity")
    _inputs: dict[str, str] = {}
    _outputs: dict[str, tuple[str, str]] = {}

    def __init__(self, name: str, body):
        super().__init__(name)
        self.body = body
        self.input_names = tuple(self._inputs)
        self.output_names = tuple(self._outputs)
        self.substeps = 0

    @property
    def fdm_critical_dt_s(self) -> float:
        """CFL limit of the FDM body's explicit step, s (sub-cycled internally)."""
        return self.body.critical_dt

    def _set_inputs(self, inputs: Mapping[str, Any]) -> None:
        for key, value in inputs.items():
            group = self._inputs[key]
            n = len(self.body.groups[group])
            force = np.asarray(value, float)
            if force.shape != (n, 3):
                raise ValueError(f"{self.name}: input {key} must have shape ({n}, 3) in N, got {force.shape}")
            self.body.set_forces(group, force)

    def _advance(self, dt_s: float) -> None:
        self.substeps += self.body.advance(dt_s)

    def _get_outputs(self) -> dict[str, Any]:
        out = {}
        for key, (group, kind) in self._outputs.items():
            fn = self.body.mean_displacement if kind == "displacement" else self.body.mean_velocity
            out[key] = fn(group)
        return out

    def _save_state(self) -> Any:
        return self.body.solver.save_state()

    def _restore_state(self, state: Any) -> None:
        self.body.solver.restore_state(state)

    def _state_arrays(self) -> tuple[np.ndarray, ...]:
        return self.body.solver.state_arrays()


class FdmSleeperParticipant(_FdmParticipant):
    """One or ``n_sleepers`` FDM concrete sleepers (sharing one grid, see :class:`fdm.SleeperBody`).

    Rows are sleeper-major: sleeper ``k`` owns rows ``2k, 2k+1`` of the rail
    seats (left rail +y first) and rows ``k*n_bottom_strips ...`` of the
    bottom strips (leftmost strip first).

    Inputs
    ------
    rail_seat_force_N : (2 * n_sleepers, 3)
        Fastener forces on the rail seats, N.
    bottom_force_N : (n_sleepers * n_bottom_strips, 3)
        Ballast forces on the bottom strips, N.

    Outputs
    -------
    rail_seat_displacement_m, rail_seat_velocity_m_s : (2 * n_sleepers, 3)
        Patch-mean displacement (m) and velocity (m/s) of the rail seats.
    bottom_displacement_m, bottom_velocity_m_s : (n_sleepers * n_bottom_strips, 3)
        Patch-mean displacement (m) and velocity (m/s) of the bottom strips.

    Parameters
    ----------
    name : str
        Participant name.
    body : fdm.SleeperBody, optional
        A ready body; otherwise one is built from ``body_kwargs``.
    **body_kwargs
        Passed to :class:`fdm.SleeperBody` (``length_m``, ``spacing_m``, ``n_sleepers``, ...).
    """

    _inputs = {"rail_seat_force_N": "rail_seats", "bottom_force_N": "bottom"}
    _outputs = {"rail_seat_displacement_m": ("rail_seats", "displacement"),
                "rail_seat_velocity_m_s": ("rail_seats", "velocity"),
                "bottom_displacement_m": ("bottom", "displacement"),
                "bottom_velocity_m_s": ("bottom", "velocity")}

    def __init__(self, name: str = "fdm_sleeper", body: SleeperBody | None = None, **body_kwargs):
        super().__init__(name, body if body is not None else SleeperBody(**body_kwargs))


class FdmSubgradeParticipant(_FdmParticipant):
    """An FDM subgrade block loaded through one top patch per sleeper.

    Inputs
    ------
    patch_force_N : (n_patches, 3)
        Forces of the ballast on the patches under the sleepers, N.

    Outputs
    -------
    patch_displacement_m, patch_velocity_m_s : (n_patches, 3)
        Patch-mean displacement (m) and velocity (m/s).

    Parameters
    ----------
    name : str
        Participant name.
    body : fdm.SubgradeBlock, optional
        A ready block; otherwise one is built from ``body_kwargs``.
    **body_kwargs
        Passed to :class:`fdm.SubgradeBlock` (``x_range_m``, ``sleeper_x_m``, ``layers``, ...).
    """

    _inputs = {"patch_force_N": "sleepers"}
    _outputs = {"patch_displacement_m": ("sleepers", "displacement"),
                "patch_velocity_m_s": ("sleepers", "velocity")}

    def __init__(self, name: str = "fdm_subgrade", body: SubgradeBlock | None = None, **body_kwargs):
        super().__init__(name, body if body is not None else SubgradeBlock(**body_kwargs))
