"""Ballast bed preparation in the worker: insertion, settling, staged compaction, sleeper seating.

The prepared bed is cached as a LIGGGHTS restart file named by a hash of its
parameters (:meth:`BedParams.cache_key`), with a JSON sidecar of measured facts
(particle count, bed top, seated sleeper position), so a speed sweep prepares it once.
"""

from __future__ import annotations

import json
import os
import time
from dataclasses import asdict
from pathlib import Path

import numpy as np

from .params import BedParams
from .scripts import box_lines, insert_lines, render, settings_lines, wall_lines
from .stl import write_box, write_rectangle_z

CHUNK_STEPS = 25
PLATE_SPEED_M_S = 0.1


def default_cache_dir() -> Path:
    """``$COSIM_BED_CACHE`` or ``~/.cache/cosim/beds``."""
    return Path(os.environ.get("COSIM_BED_CACHE", Path.home() / ".cache" / "cosim" / "beds"))


def cache_paths(bed: BedParams, cache_dir: Path) -> tuple[Path, Path]:
    """Restart file and JSON sidecar of a bed in ``cache_dir``."""
    key = bed.cache_key()
    return cache_dir / f"bed_{key}.restart", cache_dir / f"bed_{key}.json"


def reload(lmp, bed: BedParams, workdir: Path, restart: Path, friction: float | None = None) -> None:
    """``clear``, read a restart and re-issue materials, contact law and walls."""
    lmp.command("clear")
    lmp.commands(render("restart", restart_file=restart))
    lmp.commands(settings_lines(bed, workdir, friction=friction))


def prepare_bed(lmp, bed: BedParams, cache_dir: Path, workdir: Path) -> dict:
    """Return the metadata of the prepared bed, preparing and caching it if needed."""
    cache_dir, workdir = Path(cache_dir), Path(workdir)
    restart, meta_path = cache_paths(bed, cache_dir)
    if lmp.comm.bcast_flag(restart.exists() and meta_path.exists()):  # all ranks follow rank 0's view
        meta = json.loads(meta_path.read_text())
        return {**meta, "cached": True}
    cache_dir.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    dt = bed.dem_dt()
    lmp.command("clear")
    lmp.commands(box_lines(bed))
    lmp.commands(settings_lines(bed, workdir, friction=bed.settle_friction))
    lmp.commands(wall_lines(bed, ("slopes",)))
    lmp.commands(insert_lines(bed))
    _settle(lmp, bed.settle_time_s, dt)
    stage_file = workdir / "bed_settled.restart"
    lmp.command(f"write_restart {stage_file}")
    reload(lmp, bed, workdir, stage_file)
    _compact(lmp, bed, workdir, dt)
    lmp.command(f"write_restart {stage_file}")
    reload(lmp, bed, workdir, stage_file)
    center = _seat_sleeper(lmp, bed, workdir, dt)
    tmp = restart.with_suffix(f".tmp{os.getpid()}")
    lmp.commands(["reset_timestep 0", "run 0 pre yes post no"])  # coupled runs start at step 0
    lmp.command(f"write_restart {tmp}")
    meta = _meta(lmp, bed, center, time.perf_counter() - t0)
    if lmp.rank == 0:  # LIGGGHTS' rank 0 wrote the restart (under its own pid's name)
        meta_path.write_text(json.dumps(meta, indent=1))
        os.replace(tmp, restart)
    return {**meta, "cached": False}


def _meta(lmp, bed: BedParams, center: np.ndarray, wall_s: float) -> dict:
    mass = lmp.all_atoms("rmass", 1)
    x, r = lmp.all_atoms("x", 3), lmp.all_atoms("radius", 1)
    return {
        "key": bed.cache_key(), "natoms": lmp.get_natoms(), "mass_kg": float(mass.sum()),
        "dt_s": bed.dem_dt(), "dt_limit_s": bed.dt_limit_s(),
        "bed_top_z_m": float(np.percentile(x[:, 2] + r, 99)),
        "sleeper_center_m": [float(c) for c in center],
        "youngs_modulus_Pa": bed.material.youngs_modulus_Pa,
        "youngs_modulus_softened": bed.material.softened,
        "prepare_wall_s": wall_s, "params": asdict(bed),
    }


def _run(lmp, n: int, pre: bool) -> None:
    lmp.command(f"run {n} pre {'yes' if pre else 'no'} post no")


def _max_speed(lmp) -> float:
    v = lmp.all_atoms("v", 3)
    return float(np.sqrt((v * v).sum(axis=1)).max()) if len(v) else 0.0


def _settle(lmp, settle_time_s: float, dt: float, v_rest_m_s: float = 0.05) -> None:
    """Run ``settle_time_s``, then on until the fastest particle is slower than ``v_rest_m_s``."""
    _run(lmp, max(1, round(settle_time_s / dt)), pre=True)
    chunk = max(1, round(0.02 / dt))
    for _ in range(int(2 * settle_time_s / 0.02)):
        if _max_speed(lmp) < v_rest_m_s:
            break
        _run(lmp, chunk, pre=False)


def _drive(lmp, fix: str, var: str, target_N: float, duration_s: float, dt: float,
           approach_s: float) -> None:
    """P-controlled downward motion of a mesh until it carries ``target_N``, held ``duration_s``."""
    t_hold, t_all, first = 0.0, 0.0, True
    while t_hold < duration_s and t_all < approach_s + duration_s:
        force = 0.0 if first else lmp.extract_fix_vector(fix, 3)[2]
        v = -PLATE_SPEED_M_S * float(np.clip(1.0 - force / target_N, -1.0, 1.0))
        lmp.command(f"variable {var} equal {v:.9g}")
        _run(lmp, CHUNK_STEPS, pre=first)
        first = False
        t_all += CHUNK_STEPS * dt
        if force >= 0.5 * target_N:
            t_hold += CHUNK_STEPS * dt


def _lift(lmp, var: str, height_m: float, dt: float) -> None:
    lmp.command(f"variable {var} equal {PLATE_SPEED_M_S}")
    _run(lmp, max(1, round(height_m / PLATE_SPEED_M_S / dt)), pre=False)
    lmp.command(f"variable {var} equal 0")


def _top_z(lmp, x_range=None, y_half=None) -> float:
    x, r = lmp.all_atoms("x", 3), lmp.all_atoms("radius", 1)
    sel = np.ones(len(x), bool)
    if x_range is not None:
        sel &= (x[:, 0] > x_range[0]) & (x[:, 0] < x_range[1]) & (np.abs(x[:, 1]) < y_half)
    return float((x[sel, 2] + r[sel]).max()) if sel.any() else 0.0


def _compact(lmp, bed: BedParams, workdir: Path, dt: float) -> None:
    """Tamping replica: a plate over the bed top pressed at each stage's pressure, then lifted."""
    if not bed.compaction_stages:
        return
    w = bed.top_half_width_m
    z0 = _top_z(lmp) + 1e-3
    eps = 1e-6 * bed.length_m
    stl = write_rectangle_z(workdir / "plate.stl", (eps, bed.length_m - eps), (-w, w), z0)
    lmp.commands(render("plate", plate_stl=stl, z_m=z0))
    lmp.commands(wall_lines(bed, ("slopes", "plate")))
    area = bed.length_m * 2.0 * w
    approach = 2.0 * bed.max_radius_m / PLATE_SPEED_M_S + 0.05
    for pressure_Pa, duration_s in bed.compaction_stages:
        _drive(lmp, "plate", "cmd_pvz", pressure_Pa * area, duration_s, dt, approach)
        _lift(lmp, "cmd_pvz", 2.0 * bed.max_radius_m, dt)
    _run(lmp, max(1, round(0.02 / dt)), pre=False)


def _seat_sleeper(lmp, bed: BedParams, workdir: Path, dt: float) -> np.ndarray:
    """Lower the sleeper box onto the bed until it carries ``seating_force_N``; return its centre."""
    xc = bed.sleeper_x_m
    hw, hl = bed.sleeper_width_m / 2.0, bed.sleeper_length_m / 2.0
    zb = _top_z(lmp, (xc - hw - bed.max_radius_m, xc + hw + bed.max_radius_m), hl) + 1e-3
    center = np.array([xc, 0.0, zb + bed.sleeper_height_m / 2.0])
    size = (bed.sleeper_width_m, bed.sleeper_length_m, bed.sleeper_height_m)
    stl = write_box(workdir / "sleeper_seat.stl", center, size)
    lmp.commands([
        "variable svz equal v_cmd_svz",
        "variable s0 equal 0",
        f"fix Sseat all mesh/surface/stress file {stl} type 2 reference_point {center[0]} {center[1]} {center[2]}",
        *wall_lines(bed, ("slopes", "Sseat")),
        "fix mseat all move/mesh mesh Sseat linear/variable v_s0 v_s0 v_svz",
        "variable cmd_svz equal 0",
    ])
    approach = 2.0 * bed.max_radius_m / PLATE_SPEED_M_S + 0.05
    _drive(lmp, "Sseat", "cmd_svz", bed.seating_force_N, 0.02, dt, approach)
    lmp.command("variable cmd_svz equal 0")
    _run(lmp, max(1, round(0.01 / dt)), pre=False)
    return lmp.extract_fix_vector("Sseat", 9)[6:9]
