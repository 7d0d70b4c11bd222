"""The particle modulus as a knob: what softening the bed changes, against the real-modulus run.

Usage::

    python benchmarks/bench_modulus.py [--scene configs/smoke.yaml] [--moduli 5.5e10,5.5e9,5.5e8]
        [--out runs/bench/modulus] [--set KEY=VALUE ...]

Runs the scene once per modulus (``--set dem.youngs_modulus_Pa=E``; each modulus is its own prepared bed,
cached) and reports per run: the DEM step, the wall time per simulated second, the DEM sleeper's peak
reaction change and peak displacement, the peak sliding fraction (Eq. 5) and the mean and max particle
speed (over the micro samples), each also as a ratio to the first (real-modulus) run. Existing complete
results are reused (``--skip-complete``), so a second call only prints.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
from pathlib import Path

import h5py
import numpy as np


def run(scene: str, youngs: float, out: Path, extra: list[str]) -> Path:
    """Run the scene at modulus ``youngs`` into ``out`` (skipped when already complete)."""
    path = out / f"{Path(scene).stem}_E{youngs:.3g}.h5"
    cmd = [sys.executable, "-m", "cosim.cli", "run", scene, "--out", str(path), "--quiet", "--skip-complete",
           "--set", f"dem.youngs_modulus_Pa={youngs}", *sum((["--set", s] for s in extra), [])]
    subprocess.run(cmd, check=True)
    return path


def figures(path: Path) -> dict:
    """The compared figures of one results file."""
    with h5py.File(path) as f:
        t = f["time_s"][:]
        bed = f["dem/bed"].attrs
        prep = 0.0 if bed["cached"] else float(bed["prepare_wall_s"])  # the run's own time, without the bed
        return {
            "dem_dt_s": float(bed["dt_s"]),
            "wall_per_sim_s": (float(f.attrs["wall_s"]) - prep) / float(t[-1]),
            "reaction_peak_N": float(f["dem/reaction_change_N"][:, 2].max()),
            "displacement_peak_mm": float(-f["dem/sleeper_displacement_m"][:, 2].min() * 1e3),
            "sliding_peak": float(f["micro/sliding_fraction"][:].max()),
            "speed_mean_m_s": float(np.mean(f["micro/speed_mean_m_s"][:])),
            "speed_max_m_s": float(np.max(f["micro/speed_max_m_s"][:])),
            "seat_fastener_peak_N": float(f["observe/fastener_compression_N"][:, 0].max()),
        }


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--scene", default="configs/smoke.yaml")
    ap.add_argument("--moduli", default="5.5e10,5.5e9,5.5e8")
    ap.add_argument("--out", default="runs/bench/modulus")
    ap.add_argument("--set", action="append", default=[])
    a = ap.parse_args()
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    rows = [(float(e), figures(run(a.scene, float(e), out, a.set))) for e in a.moduli.split(",")]
    ref = rows[0][1]
    keys = list(ref)
    print(f"### Particle modulus knob ({a.scene}; ratios to E = {rows[0][0]:.3g} Pa)\n")
    print("| E (Pa) | " + " | ".join(keys) + " |")
    print("|---" * (len(keys) + 1) + "|")
    for e, fig in rows:
        cells = [f"{fig[k]:.4g}" + ("" if fig is ref else f" ({fig[k] / ref[k]:.2f})") for k in keys]
        print(f"| {e:.3g} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
