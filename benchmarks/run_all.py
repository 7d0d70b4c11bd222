"""Run every benchmark (benchmarks/bench_*.py) and collect their markdown into one report.

Usage: python benchmarks/run_all.py [--out runs/bench] [--only track,fdm]
Each benchmark module exposes ``main(argv) -> str``. The report, with the machine description, is written to
``<out>/report.md``; copy the figures you keep into docs/performance.md.
"""

from __future__ import annotations

import argparse
import importlib.util
import os
import platform
import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent


def machine() -> str:
    """One line describing this machine."""
    cpu = "unknown CPU"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    try:
        osname = subprocess.run(["sh", "-c", ". /etc/os-release && echo $PRETTY_NAME"], capture_output=True,
                                text=True).stdout.strip()
    except OSError:
        osname = platform.platform()
    return f"{cpu}, {os.cpu_count()} cores, {osname}, Python {platform.python_version()}"


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--out", default="runs/bench")
    ap.add_argument("--only", default="", help="comma-separated benchmark names (track, vehicle, fdm, dem)")
    args = ap.parse_args()
    only = {s for s in args.only.split(",") if s}
    parts = [f"# Benchmark report — {time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}", "",
             f"Machine: {machine()}", "", f"Command: `{' '.join([Path(sys.executable).name, *sys.argv])}`", ""]
    for path in sorted(HERE.glob("bench_*.py")):
        name = path.stem.removeprefix("bench_")
        if only and name not in only:
            continue
        spec = importlib.util.spec_from_file_location(path.stem, path)
        mod = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(mod)
        print(f"== {name}", flush=True)
        t0 = time.perf_counter()
        try:
            text = mod.main([])
        except SystemExit as exc:  # a benchmark that cannot run here (e.g. no LIGGGHTS) says why
            text = f"### {name}\n\nnot run: {exc}"
        parts += [text or "", "", f"_{name}: {time.perf_counter() - t0:.0f} s_", ""]
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "report.md").write_text("\n".join(parts))
    print(f"\nreport written to {out / 'report.md'}")


if __name__ == "__main__":
    main()
