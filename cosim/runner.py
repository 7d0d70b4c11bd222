"""Build a simulation from a scene and run it, recording to HDF5.

Only what the scene names is built: the lateral track subsystem only when
something loads it laterally, a DEM worker only when a zone has
``ballast: dem``, and only the requested outputs are recorded.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .checkpoint import clear_checkpoint, read_checkpoint, restore, write_checkpoint
from .coupling import make_scheme
from .dem_link import MicroRecorder, dead_load_N, kinematics_source, lumped_support_N_m, make_dem, record_bed
from .errors import ConfigError, Problem, StabilityError
from .fdm_scene import make_fdm
from .progress import Progress
from .provenance import metadata
from .recorder import Recorder
from .sources import VEHICLE_CHANNELS, make_source, settle
from .track.participant import TrackParticipant
from .track.probes import TrackProbes


@dataclass
class RunSummary:
    """What a finished run reports."""

    steps: int
    simulated_s: float
    wall_s: float
    path: str
    measures: dict = field(default_factory=dict)
    notes: list = field(default_factory=list)

    @property
    def wall_per_simulated_s(self) -> float:
        return self.wall_s / self.simulated_s if self.simulated_s else float("nan")


class Simulation:
    """Participants, coupling scheme and probes of one scene (nothing written yet).

    Parameters
    ----------
    scene : Scene
    """

    def __init__(self, scene, run_dir=None):
        self.scene = scene
        cfg = scene.cfg
        src = make_source(scene)
        self.source, self.is_vehicle = src.participant, src.is_vehicle
        self.contact_rails = src.contact_rails
        fdm = cfg.fdm.subgrade if cfg.fdm is not None else None
        self.track = TrackParticipant(cfg.track, scene.zone_of_sleeper("ballast"), src.contact_rails,
                                      cfg.dt_s, cfg.integrator, lateral=src.lateral,
                                      sleeper_kind=scene.zone_of_sleeper("sleeper"),
                                      subgrade_kind=scene.zone_of_sleeper("subgrade"),
                                      interface=(fdm.interface_k_N_m, fdm.interface_c_Ns_m) if fdm else (0.0, 0.0),
                                      contact_newton=cfg.coupling.contact_newton)
        self.participants = [self.source, self.track]
        self.exchanges = list(src.exchanges)
        iterated = list(src.iterated or [])
        dem_parts, dem_ex, dem_iter = make_dem(scene, run_dir or "runs/validate.dem")
        self.dem = next((p for p in dem_parts if p.name == "dem"), None)
        self.base = next((p for p in dem_parts if p.name == "base"), None)
        if dem_parts:
            self.track.dem_static_k_N_m = lumped_support_N_m(scene, int(self.track.dem_sleepers[0])) \
                if len(self.track.dem_sleepers) else 0.0
            self.participants += dem_parts
            self.exchanges += dem_ex
            iterated = dem_iter  # the paper's iteration (Eq. 3) is on the ballast reaction
        fdm_parts, fdm_ex = make_fdm(scene, self.track)
        self.fdm = fdm_parts[0] if fdm_parts else None
        self.fdm_moves_dem = bool(dem_parts) and kinematics_source(scene) == "fdm"
        if self.fdm_moves_dem:  # the FDM sleeper moves the DEM mesh: it goes first
            self.participants[2:2] = fdm_parts
        else:
            self.participants += fdm_parts
        self.exchanges += fdm_ex
        self.scheme = make_scheme(cfg.coupling, self.participants, self.exchanges, iterated=iterated,
                                  init_order=[p.name for p in dem_parts + fdm_parts if p is not self.base]
                                  + ([self.base.name] if self.base is not None else []))  # the base reads the bed
        self.probes = TrackProbes(self.track, cfg.outputs.observe, cfg.outputs.histories)
        self._check_steps()

    def _check_steps(self) -> None:
        """Refuse a master step above any participant's stability limit (before anything runs)."""
        dt = self.scene.cfg.dt_s  # the vehicle-track limit is a scene check (cosim.config.checks)
        for p in self.participants:
            if dt > p.critical_dt:
                err = StabilityError(p.name, dt, p.critical_dt)
                raise ConfigError([Problem("dt_s", dt, f"{err}; or choose an implicit integrator "
                                                       "(integrator.method: wilson or newmark)")])

    def initialize(self) -> None:
        """Static equilibrium of track and source together, then every other participant."""
        settle(self.track, self.source, self.exchanges)
        if self.dem is not None and len(self.track.dem_sleepers) and self.scene.cfg.dem.seat_static:
            self.dem.seat_force_N = dead_load_N(self.scene.cfg.track) + float(self.track.dem_static_force_N[0])
        self.scheme.initialize(0.0)

    def declare(self, rec: Recorder) -> None:
        """Create the datasets this simulation fills."""
        rec.channel("time_s", (), "s", "simulated time")
        n = len(self.contact_rails)
        rec.channel("load/x_m", (n,), "m", "position of each load / wheel contact along the track")
        rec.write("load/rail", self.contact_rails, "-", "rail of each contact (0 left, 1 right)")
        rec.channel("load/wheel_load_N", (n,), "N", "vertical wheel-rail force, compression +")
        if self.is_vehicle:
            out = self.source.get_outputs()
            for name, (units, desc) in VEHICLE_CHANNELS.items():
                rec.channel(f"vehicle/{name}", np.shape(out[name]), units, desc)
        else:
            rec.write("load/offset_m", self.source.offsets_m, "m", "distance behind the leading load")
        for name, units, desc in self.probes.channels():
            rec.channel(f"observe/{name}", (len(self.probes.names),), units, desc)
        if self.probes.names:
            rec.set_attrs("observe", {"points": np.array(self.probes.names, dtype="S"),
                                      "x_m": [o.x_m for o in self.scene.cfg.outputs.observe]})
        if self.scene.cfg.outputs.snapshot_every_steps:
            nn = self.track.layout.n_nodes
            rec.write("snapshots/x_m", self.track.layout.node_x_m, "m", "rail node positions")
            rec.channel("snapshots/time_s", (), "s", "time of each snapshot")
            rec.channel("snapshots/rail_z_m", (2, nn), "m", "vertical deflection of both rails (left, right)")
        if self.dem is not None:
            rec.channel("dem/reaction_change_N", (3,), "N", "ballast force on the DEM sleeper minus its seated "
                                                            "value (mean over the step)")
            rec.channel("dem/reaction_torque_change_Nm", (3,), "N m", "ballast torque on the DEM sleeper minus its "
                                                                    "seated value")
            rec.channel("dem/sleeper_displacement_m", (3,), "m", "DEM sleeper displacement from static equilibrium")
            rec.channel("dem/base_load_change_N", (), "N", "particles' push on the bed's base minus its "
                                                          "seated value: the change of the bed's load on the subgrade")
            if self.base is not None:
                rec.channel("dem/base_z_m", (), "m", "displacement of the bed's base (the subgrade top under it, up +)")
        if self.fdm is not None:
            n = len(self.track.anchors)
            rec.channel("fdm/anchor_z_m", (n,), "m", "FDM body displacement where the track is anchored (up +)")
            rec.channel("fdm/anchor_force_N", (n,), "N", "anchor spring force on the FDM body, mean over the step")
            rec.write("fdm/anchor_kind", np.array([k for k, _, _ in self.track.anchors.labels], dtype="S"), "-",
                      "seat (FDM sleeper rail seat), bottom (FDM sleeper bottom, one side) or subgrade (patch)")
            rec.write("fdm/anchor_sleeper", np.array([j for _, j, _ in self.track.anchors.labels]), "-",
                      "track sleeper index of each anchor")
            rec.write("fdm/anchor_side", np.array([r for _, _, r in self.track.anchors.labels]), "-",
                      "rail / side of each anchor (0 left, 1 right)")
        if self.scene.cfg.coupling.scheme == "implicit":
            rec.channel("coupling/iterations", (), "-", "coupling iterations per step", dtype=np.int32)
            rec.channel("coupling/residual", (), "N", "final coupling residual per step")

    def row(self, info) -> dict:
        """One row of every time-history channel."""
        out = self.source.get_outputs()
        row = {"time_s": self.track.t_s, "load/x_m": out["contact_x_m"], "load/wheel_load_N": out["wheel_load_N"]}
        if self.is_vehicle:
            row.update({f"vehicle/{k}": out[k] for k in VEHICLE_CHANNELS})
        row.update({f"observe/{k}": v for k, v in self.probes.sample().items()})
        fo = self.fdm.get_outputs() if self.fdm is not None else None
        if fo is not None:
            row["fdm/anchor_z_m"], row["fdm/anchor_force_N"] = fo["anchor_z_m"], fo["anchor_force_N"]
        if self.dem is not None:
            d = self.dem.get_outputs()
            row["dem/reaction_change_N"] = d["reaction_change_N"]
            row["dem/reaction_torque_change_Nm"] = d["reaction_torque_change_Nm"]
            row["dem/base_load_change_N"] = float(d["base_load_change_N"][0])
            if self.base is not None:
                row["dem/base_z_m"] = float(self.base.get_outputs()["base_z_m"][0])
            owner = fo if self.fdm_moves_dem else self.track.dem_sleeper_kinematics()
            row["dem/sleeper_displacement_m"] = owner["dem_sleeper_displacement_m"][0]
        if self.scene.cfg.coupling.scheme == "implicit":
            row["coupling/iterations"], row["coupling/residual"] = (0, 0.0) if info is None else (info.iterations,
                                                                                               info.residual)
        return row

    def measures(self, rec: Recorder) -> dict:
        """Derived per-run measures of a vehicle run, written to ``measures/``; ``{}`` for moving loads."""
        if not self.is_vehicle:
            return {}
        from .vehicle.measures import run_measures, summary_table

        rec.flush()
        f = rec.file
        every = self.scene.cfg.outputs.record_every_steps
        m = run_measures(f["load/wheel_load_N"][:], f["vehicle/lateral_force_N"][:],
                         f["vehicle/carbody_acc_m_s2"][:], self.scene.cfg.dt_s * every,
                         self.source.static_wheel_loads_N())
        _write_measures(rec, m)
        table = summary_table(m)
        rec.set_attrs("measures", {"summary_table": table})
        return {**m, "table": table}

    def snapshot(self) -> dict:
        V = self.track.integrators["vertical"]
        w = V.u[self.track.vertical.rail_dofs[:, :, 0]]
        return {"snapshots/time_s": self.track.t_s, "snapshots/rail_z_m": w}


def is_complete(path, scene) -> bool:
    """True if ``path`` holds a complete run of exactly this resolved scene."""
    import h5py
    import yaml

    try:
        with h5py.File(path, "r") as f:
            return f.attrs.get("status") == "complete" and yaml.safe_load(f.attrs["config_yaml"]) == scene.resolved
    except (OSError, KeyError):
        return False


def run(scene, out_path, progress: bool = True, resume: bool = False) -> RunSummary:
    """Run ``scene`` and write results to ``out_path`` (or continue it from its checkpoint if ``resume``).

    Setup errors (:class:`ConfigError`) are raised before the file is
    created. If a step fails, everything recorded so far is flushed and the
    file's ``status`` attribute says ``failed``.
    """
    sim = Simulation(scene, run_dir=Path(str(out_path) + ".dem"))
    cfg = scene.cfg
    ckpt = read_checkpoint(out_path) if resume else None
    if ckpt is None:
        clear_checkpoint(out_path)
        rec = Recorder(out_path, metadata(scene), flush_every=cfg.outputs.flush_every_steps)
    else:
        rec = Recorder.reopen(out_path, ckpt["lengths"], ckpt["objects"], flush_every=cfg.outputs.flush_every_steps)
    t_wall = time.perf_counter()
    status = "failed"
    try:
        if ckpt is None:
            sim.declare(rec)
            rec.flush()  # the declared layout is on disk before a long set-up (DEM bed preparation)
        if sim.dem is not None:
            sim.dem.show_progress = progress  # the bed preparation's bar
        sim.initialize()
        notes = [record_bed(sim.dem, rec)] if sim.dem is not None else []
        micro = MicroRecorder(sim.dem, rec) if sim.dem is not None else None
        k0 = 0
        if ckpt is None:
            rec.record(sim.row(None))
        else:
            restore(sim, ckpt)
            k0 = ckpt["step"]
        n_steps, snap, every = scene.n_steps, cfg.outputs.snapshot_every_steps, cfg.outputs.record_every_steps
        ck_every = cfg.outputs.checkpoint_every_steps
        with Progress(n_steps - k0, cfg.dt_s, enabled=progress) as bar:
            for k in range(k0 + 1, n_steps + 1):
                rec.step = k
                info = sim.scheme.step(cfg.dt_s)
                if k % every == 0:
                    rec.record(sim.row(info))
                if snap and k % snap == 0:
                    rec.record(sim.snapshot(), count=False)
                if micro is not None:
                    micro.update()
                if ck_every and k % ck_every == 0:
                    write_checkpoint(sim, rec, k, micro.done if micro else 0)
                bar.update()
        status = "complete"
        measures = sim.measures(rec)
    finally:
        wall = time.perf_counter() - t_wall
        rec.set_attrs("/", {"wall_s": wall, "steps_done": sim.track.step})
        rec.close(status)
        sim.scheme.finalize()
    return RunSummary(sim.track.step, sim.track.t_s, wall, str(out_path), measures, notes)


MEASURE_UNITS = {"_N": "N", "_m": "m"}


def _write_measures(rec: Recorder, m: dict, prefix: str = "measures") -> None:
    for k, v in m.items():
        if isinstance(v, dict):
            _write_measures(rec, v, f"{prefix}/{k}")
            continue
        unit = next((u for suffix, u in MEASURE_UNITS.items() if k.endswith(suffix)), "-")
        rec.write(f"{prefix}/{k}", v, unit)
