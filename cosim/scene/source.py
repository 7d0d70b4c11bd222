"""What loads the track: moving constant loads or the 38-DOF vehicle.

Both are participants with the same coupling outputs (``contact_x_m``,
``contact_force_N``); the vehicle also takes the rail state back and, with
``coupling.contact_jacobian`` (default), hands the track the tangent stiffness
of its Hertz springs so that the track integrates the contact implicitly (with
``coupling.lateral_jacobian``, off by default, also the tangent of the lateral
force: a creep damper and a geometric spring per wheel).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..core.exchange import Exchange
from ..models.loads import MovingLoads
from ..models.track.participant import LATERAL_JACOBIAN

RAIL_STATE = ("rail_z_m", "rail_vz_m_s", "rail_y_m", "rail_vy_m_s")
VERTICAL = ("rail_z_m", "rail_vz_m_s")
#: the vehicle's interface Jacobian of its vertical contact force (the track integrates that spring implicitly)
CONTACT_JACOBIAN = ("contact_stiffness_N_m", "contact_reference_z_m")
# ... and of its lateral force (creep damper and geometric spring; ``coupling.lateral_jacobian``):
# LATERAL_JACOBIAN, the names the track accepts

#: Largest master step for the staggered vehicle-track coupling WITHOUT the contact Jacobian
#: (``coupling.contact_jacobian: false``), measured for the default CRH380A set on the default track
#: (docs/vehicle.md). Perfect track: flat load scatter at 6e-5 s, growing at 7e-5 s, divergent at 1e-4 s.
#: German low irregularity: wheel lift-off (numerical) at 5e-5 s, none at 3.5e-5 s.
VEHICLE_TRACK_LAGGED_DT_MAX_S = 4.0e-5
#: Largest master step with the contact Jacobian (the default), measured (docs/vehicle.md).
VEHICLE_TRACK_DT_MAX_S = 1.0e-4

@dataclass
class Source:
    """The loading participant and how it connects to the track."""

    participant: object
    contact_rails: np.ndarray
    lateral: bool
    exchanges: list
    is_vehicle: bool
    iterated: list = None  #: exchanges an implicit scheme iterates on


def make_source(scene) -> Source:
    """Build the scene's moving loads or vehicle."""
    cfg = scene.cfg
    to_track = [Exchange("source", "contact_x_m", "track", "contact_x_m"),
                Exchange("source", "contact_force_N", "track", "contact_force_N")]
    if cfg.vehicle is None:
        loads = MovingLoads(cfg.loads, scene.speed_m_s, name="source")
        return Source(loads, loads.contact_rails, loads.lateral, to_track, False)
    from ..models.vehicle.builder import build_vehicle

    veh = build_vehicle(scene.resolved["vehicle"], cfg.speed_kmh, name="source", checked=True)
    back = [Exchange("track", k, "source", k) for k in RAIL_STATE]
    declared = (CONTACT_JACOBIAN + (LATERAL_JACOBIAN if cfg.coupling.lateral_jacobian else ())
                if cfg.coupling.contact_jacobian else ())
    jacobian = [Exchange("source", k, "track", k) for k in declared]
    return Source(veh, np.tile([0, 1], veh.n_wheels // 2), True, to_track + jacobian + back, True,
                  iterated=[to_track[1]])


def vehicle_dt_max_s(contact_jacobian: bool) -> float:
    """Largest measured stable master step of the vehicle-track coupling (``coupling.contact_jacobian`` on/off)."""
    return VEHICLE_TRACK_DT_MAX_S if contact_jacobian else VEHICLE_TRACK_LAGGED_DT_MAX_S


def settle(track, source, exchanges, tol_N: float = 1.0, max_iter: int = 10) -> int:
    """Start the track and its source together in static equilibrium.

    The track is solved statically under the source's static wheel loads; a
    vehicle then finds its equilibrium on the vertically deflected (and
    irregular) rails; the track is re-solved under the resulting contact
    forces, and so on until the forces change by less than ``tol_N``. Returns
    the number of passes.

    Only the vertical rail state is fed back here: the vehicle's static solver
    does not converge with a laterally displaced rail, so the rails' static
    lateral deflection (~0.1 mm under the few-kN lateral contact forces of an
    irregular track) reaches the vehicle at the first step.
    """
    x = source.get_outputs()["contact_x_m"]
    force = np.zeros((len(x), 3))
    force[:, 2] = -np.asarray(source.static_wheel_loads_N() if hasattr(source, "static_wheel_loads_N")
                              else source.get_outputs()["wheel_load_N"])
    track.set_inputs({"contact_x_m": x, "contact_force_N": force})
    back = {e.output: e.input for e in exchanges if e.target == source.name and e.output in VERTICAL}
    for k in range(1, max_iter + 1):
        track.initialize(source.t_s)
        if not back:  # moving loads: nothing depends on the rails
            source.initialize(source.t_s)
            return k
        out = track.get_outputs()
        source.set_inputs({inp: out[o] for o, inp in back.items()})
        source.initialize(source.t_s)
        new = source.get_outputs()["contact_force_N"]
        change = float(np.abs(new - force).max())
        force = new
        track.set_inputs({"contact_force_N": force})
        if change < tol_N:
            track.initialize(source.t_s)
            return k
    return max_iter
