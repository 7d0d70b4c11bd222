"""Benchmark: the 38-DOF coach alone on a rigid track at 350 km/h, dt = 1e-4 s.

Prints wall seconds per simulated second and a cProfile summary of where the time goes.
Run: ``python benchmarks/bench_vehicle.py [--seconds 1.0]``.
"""

from __future__ import annotations

import argparse
import cProfile
import io
import pstats
import time

from cosim.models.irregularity import Irregularity
from cosim.models.vehicle import VehicleParticipant, load_vehicle_file


def run(sim_seconds: float, dt_s: float = 1e-4) -> float:
    """Simulate ``sim_seconds`` and return wall seconds per simulated second."""
    irr = Irregularity.from_spectrum("german_low", 500.0, 1.0, 80.0, seed=1)
    veh = VehicleParticipant(load_vehicle_file("crh380a"), 350.0, irr, x_lead0_m=30.0)
    veh.initialize()
    n = int(round(sim_seconds / dt_s))
    t0 = time.perf_counter()
    for _ in range(n):
        veh.set_inputs({"rail_z_m": [0.0] * 8})
        veh.advance(dt_s)
        veh.get_outputs()
    return (time.perf_counter() - t0) / sim_seconds


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--seconds", type=float, default=1.0, help="simulated seconds per repeat")
    ap.add_argument("--repeats", type=int, default=3, help="repeats (best and mean are printed)")
    args = ap.parse_args()
    ratios = [run(args.seconds) for _ in range(args.repeats)]
    print(f"vehicle alone, rigid track, 350 km/h, dt 1e-4 s: best {min(ratios):.3f}, "
          f"mean {sum(ratios) / len(ratios):.3f} wall s per simulated s ({args.repeats} x {args.seconds} s; "
          f"the machine may be shared: the best run is the least disturbed)")
    prof = cProfile.Profile()
    prof.enable()
    run(min(args.seconds, 0.2))
    prof.disable()
    out = io.StringIO()
    pstats.Stats(prof, stream=out).sort_stats("tottime").print_stats(12)
    print(out.getvalue())


if __name__ == "__main__":
    main()
