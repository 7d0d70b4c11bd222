"""Shared test helpers (not tests)."""

from __future__ import annotations

import numpy as np

from cosim.scene.load import scene_from_dict


def scene(sleepers=(50, 20, 150), overrides=(), **top):
    """A validated moving-load scene on the paper's zone layout (overridable)."""
    raw = {
        "track": {"zones": [{"name": f"z{i}", "sleepers": n} for i, n in enumerate(sleepers)]},
        "loads": {"start_x_m": 9.0, "wheels": [{"offset_m": 0.0, "vertical_N": 7.0e4}]},
        "run_length_m": 1.0,
    }
    raw.update(top)
    return scene_from_dict(raw, list(overrides))


#: Overrides that make the smoke scene a soft bed as prepared (E = 5e8 Pa, one quick preparation, ~10x
#: cheaper steps, no consolidation, no seating servo, which amplifies round-off): for tests of the bridge's
#: plumbing (ranks, checkpoints, faults, VTK), not of the bed's physics, which run the real-modulus smoke
#: scene (tests/test_dem_coupled.py).
SOFT_SMOKE = ["dem.youngs_modulus_Pa=5e8", "dem.consolidation_cycles=0", "dem.seat_static=false"]


def cli_sets(overrides) -> list[str]:
    """``--set`` arguments of ``overrides``."""
    return [a for o in overrides for a in ("--set", o)]


def fit_order(h, err) -> float:
    """Slope of log(err) against log(h) by least squares."""
    return float(np.polyfit(np.log(h), np.log(err), 1)[0])


def liggghts_available() -> bool:
    """True if the Debian LIGGGHTS library can be found."""
    import ctypes.util
    from pathlib import Path

    if ctypes.util.find_library("liggghts"):
        return True
    return any(Path(d, "libliggghts.so.3").exists() for d in ("/usr/lib/x86_64-linux-gnu", "/usr/lib",
                                                               "/usr/lib/aarch64-linux-gnu"))
