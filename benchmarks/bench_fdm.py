"""Benchmark of the fdm staggered-grid solver: cell-updates per second on one core.

Run: ``python benchmarks/bench_fdm.py`` (add ``--quick`` for a short run).
Prints markdown tables: throughput for 2D/3D grids in float64 and float32,
the memory-bandwidth bound (bytes moved per cell-update vs a measured numpy
streaming bandwidth), the fixed Python overhead per step, and the wall time
of the track bodies per simulated second.
"""

from __future__ import annotations

import argparse
import os
import platform
import time

import numpy as np

import fdm

# Array passes per cell-update (one read or write of one cell-sized array),
# counted from the kernels in fdm/solver.py (see docs/fdm.md).
PASSES = {2: 75, 3: 153}
# Distinct cell-sized arrays the kernels touch each step (fields, buffers, coefficients):
# the working set that decides which cache level feeds the step.
ARRAYS = {2: 19, 3: 33}


def stream_bandwidth_GB_s(n, dtype=np.float64, seconds=0.2):
    """Numpy ``a += b`` on arrays of ``n`` elements: 3 passes (2 reads, 1 write), per-call overhead included."""
    a, b = np.ones(n, dtype), np.ones(n, dtype)
    best = float("inf")
    t_end = time.perf_counter() + seconds
    reps = max(1, int(1e6 // n))
    while time.perf_counter() < t_end:
        t = time.perf_counter()
        for _ in range(reps):
            a += b
        best = min(best, (time.perf_counter() - t) / reps)
    return 3 * a.itemsize * n / best / 1e9


def time_solver(shape, dtype, seconds=1.5):
    """Best sustained cell-updates/s of an absorbing-boundary box with a load patch."""
    g = fdm.Grid(shape, 0.1)
    s = fdm.ElasticSolver(g, fdm.material_from_E_nu(shape, 1e8, 0.3, 2000.0), "absorbing", dtype=dtype)
    s.add_patch("p", "z+", [0.1] * (len(shape) - 1), [0.3] * (len(shape) - 1))
    s.set_patch_traction("p", [0.0] * (len(shape) - 1) + [-1e3])
    dt = s.stable_dt
    s.step(dt)
    n, t0 = 0, time.perf_counter()
    batch = max(1, int(2e6 // np.prod(shape)))
    while time.perf_counter() - t0 < seconds:
        for _ in range(batch):
            s.step(dt)
        n += batch
    wall = (time.perf_counter() - t0) / n
    return float(np.prod(shape)), wall


def body_cost(body, master_dt_s=1e-4, sim_s=0.02):
    """Wall seconds per simulated second when advanced in master steps."""
    t0 = time.perf_counter()
    subs = 0
    for _ in range(int(round(sim_s / master_dt_s))):
        subs += body.advance(master_dt_s)
    wall = time.perf_counter() - t0
    return wall / sim_s, subs / (sim_s / master_dt_s), np.prod(body.grid.shape)


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--quick", action="store_true", help="shorter timings, fewer grids")
    args = ap.parse_args()
    secs = 0.5 if args.quick else 1.5
    print(f"# fdm benchmark ({platform.processor() or platform.machine()}, {os.cpu_count()} cores visible, "
          f"numpy {np.__version__}, one thread)\n")
    print("numpy streaming bandwidth `a += b` (2 reads + 1 write), by array size:\n")
    print("| array MB | GB/s |")
    print("|---:|---:|")
    for n in (2**18, 2**21, 2**24, 2**26):
        print(f"| {8 * n / 2**20:.0f} | {stream_bandwidth_GB_s(n):.1f} |")
    print("\nbound = (numpy `a += b` bandwidth with the same total footprint as the kernel's working set) / "
          "(bytes per cell-update)\n")
    grids = [(64, 64), (256, 256), (1024, 1024), (16, 16, 16), (48, 48, 48), (96, 96, 96)]
    if args.quick:
        grids = [(64, 64), (512, 512), (16, 16, 16), (64, 64, 64)]
    print("| grid | dtype | cells | working set MB | ms/step | cell-updates/s | bytes/cell-update | "
          "bandwidth bound/s | of bound |")
    print("|---|---|---:|---:|---:|---:|---:|---:|---:|")
    for shape in grids:
        for dtype in (np.float64, np.float32):
            cells, wall = time_solver(shape, dtype, secs)
            nbytes = PASSES[len(shape)] * np.dtype(dtype).itemsize
            footprint = int(cells) * ARRAYS[len(shape)] // 2  # elements per array of the two-array stream
            bound = stream_bandwidth_GB_s(footprint, dtype) * 1e9 / nbytes
            rate = cells / wall
            mb = cells * ARRAYS[len(shape)] * np.dtype(dtype).itemsize / 2**20
            print(f"| {'x'.join(map(str, shape))} | {np.dtype(dtype).name} | {int(cells)} | {mb:.0f} | "
                  f"{wall * 1e3:.3f} | "
                  f"{rate:.3g} | {nbytes} | {bound:.3g} | {rate / bound:.0%} |")
    print("\nFixed Python overhead per step (tiny grids, time ~ independent of cells):\n")
    print("| grid | ms/step |")
    print("|---|---:|")
    for shape in [(4, 4), (4, 4, 4)]:
        _, wall = time_solver(shape, np.float64, 0.3)
        print(f"| {'x'.join(map(str, shape))} | {wall * 1e3:.3f} |")
    print("\nTrack bodies, master step 1e-4 s (sub-cycled), wall seconds per simulated second:\n")
    print("| body | cells | sub-steps per master step | wall s / simulated s |")
    print("|---|---:|---:|---:|")
    sub = fdm.SubgradeBlock(sleeper_x_m=np.arange(-5.7, 5.8, 0.6))
    sub.set_forces("sleepers", np.tile([0.0, 0.0, -5e4], (20, 1)))
    for name, body in (("SubgradeBlock default (12 x 8 x 6 m, h 0.25 m, 20 patches)", sub),
                       ("SleeperBody default (h 0.05 m)", fdm.SleeperBody())):
        cost, subs, cells = body_cost(body)
        print(f"| {name} | {cells} | {subs:.0f} | {cost:.1f} |")


if __name__ == "__main__":
    main()
