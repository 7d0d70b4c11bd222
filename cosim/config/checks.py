"""Consistency checks across keys (geometry that must add up).

Each check reads the resolved dict and skips itself when a value it needs is
already invalid (``None``), so one bad key does not hide the others.
"""

from __future__ import annotations

from ..errors import Problem
from .scene_schema import HISTORY_CHOICES


def consistency_problems(r: dict) -> list[Problem]:
    """All cross-key problems of a resolved scene."""
    out: list[Problem] = []
    for check in (_track_length, _rail_extent_checks, _histories, _dt_vs_duration, _needs_load, _vehicle, _dem,
                  _fdm):
        try:
            out += check(r)
        except (TypeError, KeyError, AttributeError):
            continue  # an input of this check is already reported as invalid
    return out


def _n_sleepers(r):
    return sum(z["sleepers"] for z in r["track"]["zones"])


def _track_length(r):
    t = r["track"]
    total = _n_sleepers(r) * t["sleeper_spacing_m"]
    if t["length_m"] is not None and abs(total - t["length_m"]) > 1e-6 * max(total, 1.0):
        return [Problem("track.length_m", t["length_m"],
                        f"the zones give {_n_sleepers(r)} sleepers x {t['sleeper_spacing_m']} m = {total:g} m; "
                        "make the zones add up to the track length")]
    return []


def _rail_extent(r):
    a = r["track"]["sleeper_spacing_m"]
    return 0.5 * a, (_n_sleepers(r) - 0.5) * a


def _rail_extent_checks(r):
    lo, hi = _rail_extent(r)
    out = []
    for i, ob in enumerate(r["outputs"]["observe"]):
        if ob["x_m"] is not None and not lo <= ob["x_m"] <= hi:
            out.append(Problem(f"outputs.observe[{i}].x_m", ob["x_m"],
                               f"expected a position on the rails, {lo:g} to {hi:g} m"))
    loads = r.get("loads")
    if loads:
        x0 = loads["start_x_m"]
        if not lo <= x0 <= hi:
            out.append(Problem("loads.start_x_m", x0, f"expected a position on the rails, {lo:g} to {hi:g} m"))
        tail = max((w["offset_m"] for w in loads["wheels"]), default=0.0)
        if x0 - tail < lo:
            out.append(Problem("loads.wheels", f"last wheel {tail:g} m behind",
                               f"all wheels must start on the rails: start_x_m ({x0:g}) minus the largest "
                               f"offset must be >= {lo:g} m"))
        out += _run_end(r, x0, hi, "leading load")
    return out


def _run_end(r, x0: float, hi: float, what: str) -> list[Problem]:
    """The leading load / wheelset must stay on the rails until the end of the run."""
    by_length = r["duration_s"] is None
    end = x0 + (r["run_length_m"] if by_length else r["duration_s"] * r["speed_kmh"] / 3.6)
    if end <= hi:
        return []
    return [Problem("run_length_m" if by_length else "duration_s", r["run_length_m" if by_length else "duration_s"],
                    f"the {what} would run off the rails (reaches {end:.2f} m, rails end at {hi:g} m)")]


def _histories(r):
    bad = [h for h in r["outputs"]["histories"] if h not in HISTORY_CHOICES]
    if bad:
        return [Problem("outputs.histories", bad, "expected items from " + ", ".join(HISTORY_CHOICES))]
    return []


def _dt_vs_duration(r):
    dur = r["duration_s"] if r["duration_s"] is not None else r["run_length_m"] / (r["speed_kmh"] / 3.6)
    if r["dt_s"] >= dur:
        return [Problem("dt_s", r["dt_s"], f"expected a step shorter than the simulated time ({dur:g} s)")]
    return []


def _needs_load(r):
    if not r.get("loads") and not r.get("vehicle"):
        return [Problem("loads", None, "a scene needs moving loads (loads:) or a vehicle (vehicle:)")]
    if r.get("loads") and r.get("vehicle"):
        return [Problem("loads", "loads and vehicle", "give either moving loads or a vehicle, not both")]
    return []


def _vehicle(r):
    v = r.get("vehicle")
    if not v:
        return []
    from ..vehicle.schema import validate_vehicle_section

    lo, hi = _rail_extent(r)
    out = validate_vehicle_section(v, track_length_m=hi - lo, check_keys=False)
    x0 = v["x_lead0_m"]
    length = _vehicle_axle_span(v)
    if x0 is not None and length is not None and not (lo <= x0 - length and x0 <= hi):
        out.append(Problem("vehicle.x_lead0_m", x0, f"all wheelsets must start on the rails ({lo:g} to {hi:g} m); "
                                                    f"the last one is {length:g} m behind the first"))
    if x0 is not None:
        out += _run_end(r, x0, hi, "leading wheelset")
    return out


def _vehicle_axle_span(v):
    from ..vehicle.params import load_vehicle_file

    try:
        p = load_vehicle_file(str(v["parameters_file"]),
                              {k: x for k, x in (v.get("parameters") or {}).items() if x is not None} or None)
    except Exception:  # noqa: BLE001 - a bad file is reported by validate_vehicle_section
        return None
    return 2 * (p.half_bogie_distance_m + p.half_wheelbase_m)


def _dem(r):
    zones = r["track"]["zones"]
    n_dem = sum(z["sleepers"] for z in zones if z["ballast"] == "dem")
    out = []
    if n_dem > 1:
        out.append(Problem("track.zones", f"{n_dem} sleepers with ballast: dem",
                           "at most one DEM-supported sleeper per scene in this build (a zone of 1 sleeper)"))
    fdm_dem = [i for i, z in enumerate(zones) if z["ballast"] == "dem" and z["sleeper"] == "fdm"]
    for i in fdm_dem:
        out += _fdm_on_dem(r, i)
    if n_dem and r.get("dem"):
        from ..dem.schema import bed_params
        from ..errors import ConfigError

        try:
            bed_params(r["dem"], r["seed"]).validate()
        except ConfigError as exc:
            out += exc.problems
    return out


def _fdm_on_dem(r, i):
    """An FDM sleeper on the DEM bed: the bed's (rigid) sleeper mesh must have the FDM sleeper's size, and
    the block coupling needs the track's rigid DEM sleeper."""
    from ..dem.params import BedParams
    from ..dem.schema import bed_params

    out = []
    d, s = r.get("dem") or {}, (r.get("fdm") or {}).get("sleeper") or {}
    bed = bed_params(d, r["seed"]) if d else BedParams()
    for key, mine, theirs in (("fdm.sleeper.width_m", s.get("width_m"), bed.sleeper_width_m),
                              ("fdm.sleeper.height_m", s.get("height_m"), bed.sleeper_height_m),
                              ("track.sleeper.length_m", r["track"]["sleeper"]["length_m"], bed.sleeper_length_m)):
        if mine is not None and abs(mine - theirs) > 1e-3:
            out.append(Problem(key, mine, f"{theirs} m, the DEM bed's sleeper mesh (FDM sleeper on ballast: dem)"))
    if d.get("block_coupling"):
        out.append(Problem("dem.block_coupling", True, f"false with sleeper: fdm on ballast: dem "
                                                        f"(track.zones[{i}]) in this build"))
    return out


def _fdm(r):
    from ..fdm_scene import fdm_problems

    return fdm_problems(r) if r.get("fdm") else []
