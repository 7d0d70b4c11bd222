"""Run every benchmark (benchmarks/bench_*.py) and collect their markdown into one report.

Usage: python benchmarks/run_all.py [--out runs/bench] [--only track,fdm]
Each benchmark script runs in its own process and prints markdown. The report, with the machine description, is
written to ``<out>/report.md``; the figures kept are copied into docs/performance.md.
"""

from __future__ import annotations

import argparse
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
    ap.add_argument("--only", default="", help="comma-separated benchmark names (track, vehicle, fdm, dem, scenes)")
    args = ap.parse_args()
    only = {s for s in args.only.split(",") if s}
    parts = [f"# Benchmark report — {time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}", "",
             f"Machine: {machine()}", "", "Command: `make bench` (python benchmarks/run_all.py)", ""]
    for path in sorted(HERE.glob("bench_*.py")):
        name = path.stem.removeprefix("bench_")
        if only and name not in only:
            continue
        print(f"== {name}", flush=True)
        t0 = time.perf_counter()
        r = subprocess.run([sys.executable, str(path)], capture_output=True, text=True)
        text = r.stdout if r.returncode == 0 else f"{r.stdout}\n\nFAILED (exit {r.returncode}):\n{r.stderr[-2000:]}"
        print(text, flush=True)
        parts += [f"## {name}", "", text, "", f"_{name}: {time.perf_counter() - t0:.0f} s_", ""]
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "report.md").write_text("\n".join(parts))
    print(f"\nreport written to {out / 'report.md'}")


if __name__ == "__main__":
    main()
