"""Benchmark: stability of the lateral wheel-rail exchange on a smooth track (issue 14; input to issue 12's map).

Each cell runs ``configs/vehicle_track.yaml`` on a smooth track with the contact angle set to 0 (the exact lateral
forces are zero, the seed is round-off) and prints the damper number (``sources.lateral_damper_number``), the
peak |lateral force| and its growth rate (slope of log|Y| between 1e-12 and 1e2 N after 2 ms). ``--lagged``
forces the lagged lateral exchange even above the limit (measurement only: such scenes are refused).
Run: ``OMP_NUM_THREADS=1 python benchmarks/bench_lateral_stability.py [--lagged] EPB,DT,METHOD,KMH ...``,
e.g. ``4,1e-4,newmark,300``. Table of measurements: docs/vehicle.md, "Lateral exchange stability".
"""

from __future__ import annotations

import argparse

import numpy as np

import cosim.scene.source as sources
from cosim.scene.load import load_scene
from cosim.scene.simulation import Simulation


def cell(epb: int, dt_s: float, method: str, speed_kmh: float, lagged: bool, duration_s: float = 0.04):
    """Run one cell; returns (damper number, peak |Y| in N, growth rate in 1/s or nan)."""
    scene = load_scene("configs/vehicle_track.yaml", [
        "vehicle.irregularity.source=none", "vehicle.parameters.contact_angle_rad=0",
        f"track.elements_per_bay={epb}", f"dt_s={dt_s}", f"integrator.method={method}", f"speed_kmh={speed_kmh}",
        f"duration_s={duration_s}", "max_steps=10000000", *(["coupling.lateral_jacobian=false"] if lagged else [])])
    sim = Simulation(scene)
    sim.initialize()
    number = sources.lateral_damper_number(sim.source, scene.cfg.track, dt_s)
    peak = np.empty(scene.n_steps)
    for k in range(scene.n_steps):
        sim.scheme.step(dt_s)
        peak[k] = np.abs(sim.source.get_outputs()["lateral_force_N"]).max()
    t = dt_s * np.arange(1, scene.n_steps + 1)
    fit = (peak > 1e-12) & (peak < 1e2) & (t > 2e-3)
    rate = np.polyfit(t[fit], np.log(peak[fit]), 1)[0] if fit.sum() > 20 else float("nan")
    return number, float(peak.max()), float(rate)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("cells", nargs="+", help="EPB,DT,METHOD,KMH")
    ap.add_argument("--lagged", action="store_true", help="force the lagged lateral exchange (beyond the limit)")
    args = ap.parse_args()
    if args.lagged:
        sources.LATERAL_LAGGED_NUMBER_MAX = float("inf")  # measurement only: lift the refusal
    print("| elements per bay | dt s | integrator | km/h | damper number | max abs Y (N) | growth 1/s |")
    print("|---|---|---|---|---|---|---|")
    for spec in args.cells:
        epb, dt, method, kmh = spec.split(",")
        number, peak, rate = cell(int(epb), float(dt), method, float(kmh), args.lagged)
        print(f"| {epb} | {dt} | {method} | {kmh} | {number:.2f} | {peak:.3g} | {rate:.0f} |", flush=True)


if __name__ == "__main__":
    main()
