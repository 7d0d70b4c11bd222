"""The rail-fastener-sleeper coupling module (paper §2.2): the track's DEM sleeper on the LIGGGHTS bed.

The master integrates the sleeper (the track's rigid sleeper, or an FDM
sleeper through :mod:`cosim.fdm_support`); its displacement, rotation,
velocity and spin go to the DEM mesh; the ballast reaction (its change from the seated
state, mean over the step) comes back as an external force on the sleeper.
Microscopic measures the worker computes at ``dem.micro_every_steps`` are
recorded under ``micro/``.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .block_link import BlockLink
from .coupling import Exchange

TO_DEM = [(f"dem_sleeper_{q}", f"sleeper_{q}") for q in ("velocity_m_s", "omega_rad_s", "displacement_m",
                                                          "rotation_rad")]
FROM_DEM = [("reaction_change_N", "dem_reaction_N"), ("reaction_torque_change_Nm", "dem_reaction_torque_Nm")]

#: micro measure -> units (recorded per micro step; other keys are skipped)
MICRO_UNITS = {"speed_mean_m_s": "m/s", "speed_max_m_s": "m/s", "speed_max_over_mean": "-",
               "sliding_fraction": "-", "strong_contact_fraction": "-", "sleeper_load_share_strong": "-",
               "coordination_number": "-", "settlement_m": "m", "n_contacts": "-", "mesh_force_N": "N",
               "sleeper_contact_force_N": "N", "sliding_hist": "-", "t_s": "s"}


def make_dem(scene, run_dir: str | Path):
    """DEM participants ([proxy, block link]), their exchanges and the iterated ones; ``([], [], [])`` if no
    zone needs DEM."""
    if "dem" not in scene.zone_of_sleeper("ballast"):
        return [], [], []
    from .dem.proxy import DemParticipant
    from .dem.schema import proxy_params

    params = proxy_params(scene.resolved["dem"], scene.cfg.seed, run_dir, scene.cfg.track.sleeper_spacing_m)
    dem = DemParticipant("dem", params)
    sleeper = kinematics_source(scene)
    ex = [Exchange(sleeper, a, "dem", b) for a, b in TO_DEM]
    back = [Exchange("dem", a, sleeper, b) for a, b in FROM_DEM]
    parts = [dem]
    if scene.cfg.dem.block_coupling:
        bal = scene.cfg.track.ballast
        parts.append(BlockLink(params.n_groups, bal.shear_k_N_m, bal.shear_c_Ns_m, 2 * params.bed.max_radius_m,
                               scene.cfg.dem.beta_3s))
        ex += [Exchange("dem", "group_centroid_m", "blocks", "group_centroid_m"),
               Exchange("dem", "group_velocity_m_s", "blocks", "group_velocity_m_s"),
               Exchange("track", "dem_neighbour_block_z_m", "blocks", "block_z_m"),
               Exchange("track", "dem_neighbour_block_vz_m_s", "blocks", "block_vz_m_s"),
               Exchange("blocks", "boundary_force_N", "dem", "boundary_force_N"),
               Exchange("blocks", "block_force_N", "track", "dem_block_force_N")]
    return parts, ex + back, back


def kinematics_source(scene) -> str:
    """Participant that owns the DEM sleeper: ``"track"`` (rigid sleeper) or ``"fdm"`` (FDM sleeper)."""
    kinds = [s for s, b in zip(scene.zone_of_sleeper("sleeper"), scene.zone_of_sleeper("ballast"), strict=True)
             if b == "dem"]
    return "fdm" if "fdm" in kinds else "track"


class MicroRecorder:
    """Appends the DEM's microscopic measures to the results as they are computed."""

    def __init__(self, dem, rec):
        self.dem, self.rec, self.done = dem, rec, 0

    def update(self) -> None:
        """Record micro entries that appeared since the last call."""
        for entry in self.dem.micro_history[self.done:]:
            row = {f"micro/{k}": np.asarray(v, dtype=float) for k, v in entry.items() if k in MICRO_UNITS}
            for name, v in row.items():
                if not self.rec.has(name):
                    self.rec.channel(name, v.shape, MICRO_UNITS[name.split("/", 1)[1]])
            self.rec.record(row, count=False)
            if "positions_m" in entry:
                i = self.done
                self.rec.write(f"micro/snapshots/{i:05d}/positions_m", entry["positions_m"], "m")
                self.rec.write(f"micro/snapshots/{i:05d}/velocities_m_s", entry["velocities_m_s"], "m/s")
            self.done += 1
        if self.done and "micro/sliding_bins" not in self.rec.file:
            self.rec.write("micro/sliding_bins", self.dem.micro_history[0]["sliding_bins"], "-",
                           "bin edges of |ft|/(mu |fn|) for micro/sliding_hist")
