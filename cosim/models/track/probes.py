"""Observation points: histories of rail, fastener, sleeper and ballast response.

Each requested quantity becomes one dataset of shape (n_steps, n_points) in
``observe/``; the point names are in the dataset attribute ``points``.
"""

from __future__ import annotations

import numpy as np

from .assembly import RAIL_Y_SIGN
from .interp import RailPoints

#: quantity -> [(dataset name, units, description)]
CHANNELS = {
    "rail_displacement": [("rail_z_m", "m", "rail vertical displacement (up +)"),
                          ("rail_y_m", "m", "rail head lateral displacement (left +)")],
    "rail_velocity": [("rail_vz_m_s", "m/s", "rail vertical velocity")],
    "rail_acceleration": [("rail_az_m_s2", "m/s^2", "rail vertical acceleration")],
    "fastener_force": [("fastener_compression_N", "N", "vertical fastener force at the nearest rail seat, "
                                                       "compression +")],
    "sleeper_displacement": [("sleeper_z_m", "m", "vertical displacement of the nearest sleeper under the "
                                                  "observed rail (up +)")],
    "ballast_displacement": [("ballast_z_m", "m", "vertical displacement of the ballast block under the "
                                                  "observed rail side (up +; NaN under DEM)")],
}


class TrackProbes:
    """Samples the track at observation points.

    Parameters
    ----------
    track : TrackParticipant
    observe : sequence of frozen config
        ``outputs.observe`` entries (name, x_m, rail).
    histories : sequence of str
        Requested quantities (keys of :data:`CHANNELS`).
    """

    def __init__(self, track, observe, histories):
        self.track = track
        self.names = [o.name for o in observe]
        x = np.array([o.x_m for o in observe], dtype=float)
        self.rails = np.array([0 if o.rail == "left" else 1 for o in observe], dtype=int)
        V = track.vertical
        self.pv = RailPoints(track.layout, V.rail_dofs, V.phi, x, self.rails)
        self.pl = (RailPoints(track.layout, track.lateral.rail_dofs, track.lateral.phi, x, self.rails)
                   if track.lateral is not None else None)
        self.sleeper = np.array([track.layout.nearest_sleeper(xi) for xi in x], dtype=int)
        seat_nodes = track.layout.seat_node(self.sleeper)
        self.seat_w = V.rail_dofs[self.rails, seat_nodes, 0]
        self.y_rail = RAIL_Y_SIGN[self.rails] * track.track_cfg.rail.half_spacing_m
        self.zs, self.roll = V.sleeper_dofs["z"][self.sleeper], V.sleeper_dofs["roll"][self.sleeper]
        self.block = V.block_dofs[self.rails, self.sleeper]
        self.histories = [h for h in histories if len(self.names)]

    def channels(self):
        """(name, units, description) of every dataset this probe fills."""
        out = []
        for h in self.histories:
            for name, units, desc in CHANNELS[h]:
                if name == "rail_y_m" and self.pl is None:
                    continue
                out.append((name, units, desc))
        return out

    def sample(self) -> dict:
        """Current values of every channel, each an array (n_points,)."""
        V = self.track.integrators["vertical"]
        out = {}
        h = set(self.histories)
        if "rail_displacement" in h:
            out["rail_z_m"] = self.pv.bending(V.u)
            if self.pl is not None:
                L = self.track.integrators["lateral"]
                out["rail_y_m"] = self.pl.bending(L.u) - self.track.hr_m * self.pl.torsion(L.u)
        if "rail_velocity" in h:
            out["rail_vz_m_s"] = self.pv.bending(V.v)
        if "rail_acceleration" in h:
            out["rail_az_m_s2"] = self.pv.bending(V.a)
        if "fastener_force" in h:
            f = self.track.track_cfg.fastener
            zs, roll = np.maximum(self.zs, 0), np.maximum(self.roll, 0)
            d = V.u[self.seat_w] - V.u[zs] - self.y_rail * V.u[roll]
            dv = V.v[self.seat_w] - V.v[zs] - self.y_rail * V.v[roll]
            out["fastener_compression_N"] = np.where(self.zs >= 0, -(f.kz_N_m * d + f.cz_Ns_m * dv), np.nan)
        if "sleeper_displacement" in h:  # NaN for FDM sleepers (their response is in fdm/)
            z = V.u[np.maximum(self.zs, 0)] + self.y_rail * V.u[np.maximum(self.roll, 0)]
            out["sleeper_z_m"] = np.where(self.zs >= 0, z, np.nan)
        if "ballast_displacement" in h:
            out["ballast_z_m"] = np.where(self.block >= 0, V.u[np.maximum(self.block, 0)], np.nan)
        return out
