"""DEM bridge benchmark: standalone LIGGGHTS vs the coupled proxy run on the same bed.

Usage::

    python benchmarks/bench_dem.py [--scale 1.6] [--exchanges 200] [--substeps 50] [--cache DIR]

Reports particle-steps/s of (a) ``/usr/bin/liggghts`` running its own input script
(same prepared bed, same fixes, same number of steps, loop time from its log) and
(b) :class:`DemParticipant` driven by a master loop (wall time of all ``advance``
calls, i.e. LIGGGHTS + bridge + master), in interleaved rounds (best and worst of each:
the machine is shared). Also the round-trip latency of an empty
exchange and the cost of ``save_state``/``restore_state``, and the coupled throughput with the worker on
1 vs 2 MPI ranks (``dem.ranks``, LIGGGHTS' domain decomposition) on the same bed
(``--ranks-only`` runs only that comparison).
"""

from __future__ import annotations

import argparse
import json
import re
import shutil
import subprocess
import tempfile
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

from cosim.models.dem import BedParams, DemParticipant, DemProxyParams
from cosim.models.dem.bed import cache_paths, default_cache_dir
from cosim.models.dem.scripts import render, settings_lines, wall_lines
from cosim.models.dem.session import WALL_ID_COL
from cosim.models.dem.stl import write_box


def standalone(bed: BedParams, meta: dict, cache: Path, steps: int, substeps: int, work: Path) -> float:
    """Loop seconds of /usr/bin/liggghts over ``steps`` on the prepared bed."""
    restart, _ = cache_paths(bed, cache)
    c = meta["sleeper_center_m"]
    stl = write_box(work / "sleeper.stl", c, (bed.sleeper_width_m, bed.sleeper_length_m, bed.sleeper_height_m))
    lines = render("restart", restart_file=restart) + settings_lines(bed, work)
    lines += render("coupling", sleeper_stl=stl, cx_m=c[0], cy_m=c[1], cz_m=c[2])
    lines += wall_lines(bed, ("S",)) + render("computes", wall_id_col=WALL_ID_COL)
    lines += [f"fix avS all ave/time 1 {substeps} {substeps} " + " ".join(
                  [f"f_S[{i}]" for i in range(1, 7)] + [f"f_base[{i}]" for i in range(1, 4)]),
              f"run {steps}"]
    script, log = work / "standalone.in", work / "standalone.log"
    script.write_text("\n".join(lines) + "\n")
    subprocess.run(["/usr/bin/liggghts", "-in", str(script), "-log", str(log), "-screen", "/dev/null",
                    "-nocite"], check=True, capture_output=True)
    m = re.findall(r"Loop time of ([0-9.eE+-]+) on \d+ procs for (\d+) steps", log.read_text())
    return float(m[-1][0])


def coupled(p: DemParticipant, exchanges: int, substeps: int) -> tuple[float, list[float], float]:
    """Wall seconds of ``exchanges`` master steps, per-exchange wall times, summed LIGGGHTS run time."""
    dt = substeps * p.dem_dt_s
    zeros = {"sleeper_velocity_m_s": np.zeros(3), "sleeper_omega_rad_s": np.zeros(3),
             "boundary_force_N": np.zeros((p.params.n_groups, 3))}
    p.set_inputs(zeros)
    p.advance(dt)  # first exchange does the LIGGGHTS set-up (pre yes); not timed
    times, run = [], 0.0
    t0 = time.perf_counter()
    for _ in range(exchanges):
        t = time.perf_counter()
        p.set_inputs(zeros)
        p.advance(dt)
        p.get_outputs()
        times.append(time.perf_counter() - t)
        run += p.last_run_wall_s
    return time.perf_counter() - t0, times, run


def latency(p: DemParticipant, n: int = 200) -> np.ndarray:
    """Round-trip seconds of an empty request (hello)."""
    out = []
    for _ in range(n):
        t = time.perf_counter()
        p.client.request("hello")
        out.append(time.perf_counter() - t)
    return np.array(out)


def checkpoint_cost(p: DemParticipant, n: int = 10) -> tuple[float, float]:
    """Median seconds of save_state and of restore_state (the re-set-up is paid by the next step)."""
    save, restore = [], []
    for _ in range(n):
        t = time.perf_counter()
        s = p.save_state()
        save.append(time.perf_counter() - t)
        t = time.perf_counter()
        p.restore_state(s)
        restore.append(time.perf_counter() - t)
    return float(np.median(save)), float(np.median(restore))


def ranks_comparison(bed: BedParams, cache: Path, exchanges: int, substeps: int, rounds: int,
                     ranks: tuple[int, ...] = (1, 2)) -> dict[str, float]:
    """Coupled particle-steps/s per worker rank count, rank counts interleaved over ``rounds``.

    Returns ``coupled_pss_<N>ranks_best|worst`` (wall time of the master loop) and
    ``liggghts_pss_<N>ranks_best|worst`` (the worker's own ``run`` time) for each N in ``ranks``; empty if
    ``mpirun`` is missing. Best and worst, because the machine may be shared.
    """
    if shutil.which("mpirun") is None:
        return {}
    walls: dict[int, list[float]] = {n: [] for n in ranks}
    runs: dict[int, list[float]] = {n: [] for n in ranks}
    natoms = 0
    with tempfile.TemporaryDirectory() as tmp:
        for i in range(rounds):
            for n in ranks:
                p = DemParticipant("dem", DemProxyParams(bed=bed, run_dir=str(Path(tmp) / f"r{n}_{i}"),
                                                         cache_dir=str(cache), ranks=n))
                p.initialize()
                natoms = p.handshake["natoms"]
                wall, _, run = coupled(p, exchanges, substeps)
                p.finalize()
                walls[n].append(wall)
                runs[n].append(run)
    steps = exchanges * substeps
    res: dict[str, float] = {"ranks_natoms": natoms, "ranks_steps": steps}
    for n in ranks:
        for name, times in (("coupled", walls[n]), ("liggghts", runs[n])):
            res[f"{name}_pss_{n}ranks_best"] = natoms * steps / min(times)
            res[f"{name}_pss_{n}ranks_worst"] = natoms * steps / max(times)
    return res


def _print(res: dict) -> None:
    for k, v in res.items():
        print(f"{k:42s} {v:.4g}" if isinstance(v, float) else f"{k:42s} {v}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scale", type=float, default=1.6, help="grading size scale (1 = special grade)")
    ap.add_argument("--exchanges", type=int, default=200)
    ap.add_argument("--substeps", type=int, default=50, help="DEM steps per exchange")
    ap.add_argument("--rounds", type=int, default=3, help="interleaved standalone/coupled rounds")
    ap.add_argument("--cache", default=None, help="bed cache dir (default ~/.cache/cosim/beds)")
    ap.add_argument("--json", default=None, help="write the figures to this file")
    ap.add_argument("--ranks-only", action="store_true", help="only the 1- vs 2-rank worker comparison")
    a = ap.parse_args()
    bed = replace(BedParams(), size_scale=a.scale)
    cache = Path(a.cache) if a.cache else default_cache_dir()
    if a.ranks_only:
        res = ranks_comparison(bed, cache, a.exchanges, a.substeps, a.rounds)
        _print(res)
        if a.json:
            Path(a.json).write_text(json.dumps(res, indent=1))
        return
    with tempfile.TemporaryDirectory() as tmp:
        work = Path(tmp)
        p = DemParticipant("dem", DemProxyParams(bed=bed, run_dir=str(work / "run"), cache_dir=str(cache)))
        t = time.perf_counter()
        p.initialize()
        init_s = time.perf_counter() - t
        n = p.handshake["natoms"]
        steps = a.exchanges * a.substeps
        # the machine is shared: interleave standalone and coupled rounds, keep the best of each
        loops, walls = [], []
        for _ in range(a.rounds):
            loops.append(standalone(bed, p.bed_meta, cache, steps, a.substeps, work))
            w, per, run = coupled(p, a.exchanges, a.substeps)
            walls.append((w, per, run))
        wall, per, run = min(walls, key=lambda x: x[0])
        lat = latency(p)
        save_s, restore_s = checkpoint_cost(p)
        p.finalize()
        loop = min(loops)
    res = {
        "natoms": n, "dem_dt_s": p.dem_dt_s, "substeps": a.substeps, "exchanges": a.exchanges,
        "initialize_s": init_s, "bed_cached": p.bed_meta.get("cached"),
        "rounds": a.rounds,
        "standalone_particle_steps_per_s_best": n * steps / loop,
        "standalone_particle_steps_per_s_worst": n * steps / max(loops),
        "coupled_particle_steps_per_s_best": n * steps / wall,
        "coupled_particle_steps_per_s_worst": n * steps / max(w[0] for w in walls),
        "overhead_vs_best_standalone": wall / loop - 1.0,
        "overhead_bridge_master_vs_worker_run": wall / run - 1.0,
        "exchange_wall_median_s": float(np.median(per)),
        "coupled_wall_per_simulated_s": wall / (steps * p.dem_dt_s),
        "empty_roundtrip_median_s": float(np.median(lat)), "empty_roundtrip_p99_s": float(np.percentile(lat, 99)),
        "save_state_median_s": save_s, "restore_state_median_s": restore_s,
        **ranks_comparison(bed, cache, a.exchanges, a.substeps, a.rounds),
    }
    _print(res)
    if a.json:
        Path(a.json).write_text(json.dumps(res, indent=1))


if __name__ == "__main__":
    main()
