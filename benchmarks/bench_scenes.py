"""Benchmark: wall seconds per simulated second of the shipped scenes, measured in one run.

Short slices of each scene (the cost per simulated second is steady after the set-up, which is reported
separately). Needs LIGGGHTS for the DEM scenes (their prepared beds are cached after the first run).

Usage: python benchmarks/bench_scenes.py
"""

from __future__ import annotations

import tempfile
import time
from pathlib import Path

from cosim.run import run
from cosim.scene.load import load_scene

ROOT = Path(__file__).resolve().parent.parent
SCENES = [
    ("moving loads, 132 m lumped track, 300 km/h", "moving_load.yaml", ["duration_s=0.2"]),
    ("coach on 132 m lumped track, 350 km/h, dt 1e-4", "vehicle_track.yaml", ["duration_s=0.1", "speed_kmh=350"]),
    ("CI smoke: DEM (4.2k spheres) under 1 sleeper", "smoke.yaml", ["duration_s=0.04"]),
    ("paper scene: coach + DEM (17k spheres), dt 1e-4", "paper_300kmh.yaml", ["duration_s=0.02"]),
    ("core zone: 20 FDM sleepers + FDM subgrade", "core_fdm.yaml", ["duration_s=0.01"]),
]


def main() -> None:
    lines = ["### Scenes: wall time per simulated second", "",
             "| scene | simulated s | set-up s | stepping s | wall s per simulated s |", "|---|---|---|---|---|"]
    with tempfile.TemporaryDirectory() as d:
        for label, cfg, ov in SCENES:
            scene = load_scene(ROOT / "configs" / cfg, ov)
            # set-up cost: the same scene for two steps, run first so that a DEM bed is prepared (and cached)
            # before either timing; the first-ever preparation is reported by bench_dem / docs/dem.md
            run(load_scene(ROOT / "configs" / cfg, [*ov, f"duration_s={2 * scene.cfg.dt_s}"]),
                Path(d) / f"{cfg}.warm.h5", progress=False)
            t1 = time.perf_counter()
            run(load_scene(ROOT / "configs" / cfg, [*ov, f"duration_s={2 * scene.cfg.dt_s}"]),
                Path(d) / f"{cfg}.setup.h5", progress=False)
            setup = time.perf_counter() - t1
            t0 = time.perf_counter()
            s = run(scene, Path(d) / f"{cfg}.h5", progress=False)
            wall = time.perf_counter() - t0
            step_wall = max(wall - setup, 1e-9)
            lines.append(f"| {label} | {s.simulated_s:.3f} | {setup:.1f} | {step_wall:.1f} | "
                         f"{step_wall / s.simulated_s:.1f} |")
            print(lines[-1], flush=True)
    print("\n".join(lines))


if __name__ == "__main__":
    main()
