"""Scene schema fragment of the ``vehicle`` section, its validation and the builder.

Example scene fragment::

    vehicle:
      parameters_file: crh380a        # name in configs/vehicles or a path
      x_lead0_m: 30
      contact_geometry: conical
      saturation: true
      parameters: {conicity: 0.05}    # optional overrides of single parameters
      irregularity:
        source: spectrum              # spectrum | csv | none
        spectrum: german_low
        wavelength_min_m: 1.0
        wavelength_max_m: 80.0
        seed: 1
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import fields
from pathlib import Path

from cosim.config.schema import Key, Section
from cosim.errors import ConfigError, Problem

from .contact import hertz_g_conical, hertz_g_worn
from .params import VehicleParams, load_vehicle_file, read_vehicle_mapping, validate_params

IRREGULARITY_SECTION = Section("irregularity", doc="Track irregularity seen by the vehicle", keys=(
    Key("source", str, "spectrum", choices=("spectrum", "csv", "none"), doc="where the irregularity comes from"),
    Key("spectrum", str, "german_low", doc="german_low, german_high, china, fra1..fra6"),
    Key("wavelength_min_m", float, 1.0, unit="m", min=0.0, min_open=True, doc="shortest wavelength"),
    Key("wavelength_max_m", float, 80.0, unit="m", min=0.0, min_open=True, doc="longest wavelength"),
    Key("seed", int, 1, min=0, doc="seed of numpy PCG64"),
    Key("dx_m", float, 0.05, unit="m", min=0.0, min_open=True, doc="sampling step of the generated track"),
    Key("length_m", float, 2000.0, unit="m", min=0.0, min_open=True, doc="length of the generated sample"),
    Key("csv_file", str, "", nullable=True, doc="measured irregularity CSV (source = csv)"),
))

def _unit(name: str) -> str:
    for suffix, unit in (("_kg_m2", "kg m^2"), ("_kg", "kg"), ("_N_s_m", "N s/m"), ("_N_m_rad", "N m/rad"),
                         ("_N_m", "N/m"), ("_m_N23", "m/N^(2/3)"), ("_rad_m", "rad/m"), ("_rad", "rad"),
                         ("_Pa", "Pa"), ("_m", "m")):
        if name.endswith(suffix):
            return unit
    return "-"


#: optional overrides of single parameters of the vehicle file (all numbers, SI, unit in the name)
PARAMETER_OVERRIDES = Section("parameters", optional=True, doc="overrides of single vehicle parameters", keys=tuple(
    Key(f.name, float, None, unit=_unit(f.name), nullable=True, doc="override (see configs/vehicles/*.yaml)")
    for f in fields(VehicleParams)))

VEHICLE_SECTION = Section("vehicle", doc="38-DOF high-speed coach", keys=(
    Key("parameters_file", str, "crh380a", doc="vehicle YAML: name in configs/vehicles or a path"),
    Key("x_lead0_m", float, 30.0, unit="m", doc="position of the leading wheelset at t = 0"),
    Key("contact_geometry", str, "conical", choices=("conical", "table"),
        doc="conical (equivalent conicity) or table (precomputed from wheel and rail profiles)"),
    Key("wheel_profile", str, "s1002",
        doc="'s1002' (EN 13715, built from its published sections) or a wheel profile file (y z in mm, "
            "see cosim.vehicle.profiles); used by contact_geometry table"),
    Key("back_to_back_mm", float, None, unit="mm", nullable=True, min=1300.0, max=1400.0,
        doc="wheelset back-to-back distance; null: 1360 for s1002 (UIC wheelsets), 1353 for a profile file "
            "(Chinese wheelsets, LMA)"),
    Key("rail_profile", str, "chn60", doc="'chn60' (built from its arcs) or a rail profile file (y z in mm)"),
    Key("rail_cant", float, 0.025, min=0.0, max=0.1, doc="rail inclination (1:40 = 0.025)"),
    Key("saturation", bool, True, doc="Shen-Hedrick-Elkins creep saturation"),
    Key("hertz_tread", str, "parameter", choices=("parameter", "worn", "conical"),
        doc="Hertz G: the parameter file's hertz_G_m_N23, or Zhai's worn / conical tread formula"),
    Key("subcycle", bool, True, doc="sub-cycle the vehicle's explicit integrator inside a coupling step"),
    PARAMETER_OVERRIDES,
    IRREGULARITY_SECTION,
))


def _key_problems(section: Section, data: Mapping, prefix: str) -> list[Problem]:
    problems = []
    known = {k.name for k in section.keys}
    for name in sorted(set(data) - known):
        problems.append(Problem(f"{prefix}.{name}", data[name], "no such key"))
    for key in section.keys:
        if isinstance(key, Section) or key.name not in data:
            continue
        val = data[key.name]
        if val is None and key.nullable:
            continue
        types = key.type if isinstance(key.type, tuple) else (key.type,)
        if float in types:
            types = types + (int,)
        bad_type = isinstance(val, bool) and bool not in types
        if bad_type or not isinstance(val, types):
            problems.append(Problem(f"{prefix}.{key.name}", val, key.allowed()))
            continue
        lo_bad = key.min is not None and (val <= key.min if key.min_open else val < key.min)
        hi_bad = key.max is not None and (val >= key.max if key.max_open else val > key.max)
        if lo_bad or hi_bad or (key.choices and val not in key.choices):
            problems.append(Problem(f"{prefix}.{key.name}", val, key.allowed()))
    return problems


def with_defaults(section: Section, data: Mapping | None) -> dict:
    """Fill the defaults of ``section`` (one level) into a copy of ``data``."""
    out = {k.name: k.default for k in section.keys if isinstance(k, Key)}
    out.update(data or {})
    return out


def validate_vehicle_section(data: Mapping, track_length_m: float | None = None,
                             check_keys: bool = True) -> list[Problem]:
    """Every problem of a scene's ``vehicle`` section (all collected, none raised).

    ``check_keys=False`` skips the per-key type and range checks (the scene
    validator has done them) and keeps the cross-checks: files, parameter
    values, spectrum band, vehicle length.
    """
    from cosim.irregularity import get_spectrum

    data = with_defaults(VEHICLE_SECTION, data)
    if isinstance(data.get("parameters"), Mapping):
        data["parameters"] = {k: v for k, v in data["parameters"].items() if v is not None}
    nested = ("irregularity", "parameters")
    problems = (_key_problems(VEHICLE_SECTION, {k: v for k, v in data.items() if k not in nested}, "vehicle")
                if check_keys else [])
    for name in nested:
        if data.get(name) is not None and not isinstance(data[name], Mapping):
            problems.append(Problem(f"vehicle.{name}", data[name], "expected a mapping"))
            data[name] = None
    try:
        mapping = read_vehicle_mapping(str(data["parameters_file"]))
    except ConfigError as exc:
        problems += exc.problems
    else:
        mapping.update(data.get("parameters") or {})
        problems += validate_params(mapping)
        length = mapping.get("vehicle_length_m")
        if track_length_m is not None and isinstance(length, (int, float)) and length >= track_length_m:
            problems.append(Problem("vehicle.parameters.vehicle_length_m", length,
                                    f"a vehicle shorter than the track ({track_length_m} m)"))
    wp = data.get("wheel_profile", "s1002")
    if wp != "s1002" and not (isinstance(wp, str) and Path(wp).is_file()):
        problems.append(Problem("vehicle.wheel_profile", wp, "'s1002' or an existing wheel profile file"))
    rp = data.get("rail_profile")
    if rp != "chn60" and not (isinstance(rp, str) and Path(rp).is_file()):
        problems.append(Problem("vehicle.rail_profile", rp, "'chn60' or an existing rail profile file"))
    irr = with_defaults(IRREGULARITY_SECTION, data.get("irregularity"))
    if check_keys:
        problems += _key_problems(IRREGULARITY_SECTION, irr, "vehicle.irregularity")
    if irr["source"] == "spectrum":
        try:
            spec = get_spectrum(irr["spectrum"])
            msg = spec.check_band(float(irr["wavelength_min_m"]), float(irr["wavelength_max_m"]))
            if msg:
                problems.append(Problem("vehicle.irregularity.wavelength_min_m/max_m",
                                        [irr["wavelength_min_m"], irr["wavelength_max_m"]], msg))
        except ValueError as exc:
            problems.append(Problem("vehicle.irregularity.spectrum", irr["spectrum"], str(exc).split("; ")[-1]))
        except TypeError:
            pass  # already reported as a type problem
    elif irr["source"] == "csv" and not (irr["csv_file"] and Path(irr["csv_file"]).is_file()):
        problems.append(Problem("vehicle.irregularity.csv_file", irr["csv_file"], "an existing CSV file"))
    return problems


def build_irregularity(irr: Mapping | None):
    """Irregularity object from a validated ``vehicle.irregularity`` mapping (``None`` for source none)."""
    from cosim.irregularity import Irregularity

    irr = with_defaults(IRREGULARITY_SECTION, irr)
    if irr["source"] == "none":
        return None
    if irr["source"] == "csv":
        return Irregularity.from_csv(irr["csv_file"])
    return Irregularity.from_spectrum(irr["spectrum"], irr["length_m"], irr["wavelength_min_m"],
                                      irr["wavelength_max_m"], seed=irr["seed"], dx_m=irr["dx_m"])


def build_vehicle(data: Mapping, speed_kmh: float, irregularity=None, name: str = "vehicle",
                  track_length_m: float | None = None):
    """Validate a ``vehicle`` section and build the :class:`VehicleParticipant` running at ``speed_kmh``.

    ``irregularity`` overrides the section's own irregularity when given.
    """
    from .participant import VehicleParticipant

    problems = validate_vehicle_section(data, track_length_m)
    if problems:
        raise ConfigError(problems)
    data = with_defaults(VEHICLE_SECTION, data)
    overrides = {k: v for k, v in (data.get("parameters") or {}).items() if v is not None}
    params = load_vehicle_file(str(data["parameters_file"]), overrides or None)
    geometry = None
    if data["hertz_tread"] != "parameter":
        g_fun = hertz_g_worn if data["hertz_tread"] == "worn" else hertz_g_conical
        params = params.replace(hertz_G_m_N23=g_fun(params.wheel_radius_m))
    if data["contact_geometry"] == "table":
        params, geometry = table_geometry(params, data["wheel_profile"], data["rail_profile"],
                                          data["rail_cant"], data["back_to_back_mm"])
    if irregularity is None:
        irregularity = build_irregularity(data.get("irregularity"))
    return VehicleParticipant(params, speed_kmh, irregularity, x_lead0_m=data["x_lead0_m"],
                              geometry=geometry, saturation=data["saturation"], subcycle=data["subcycle"],
                              name=name)


def table_geometry(params, wheel_profile: str = "s1002", rail_profile: str = "chn60", cant: float = 0.025,
                   back_to_back_mm: float | None = None):
    """Contact table from profiles; returns ``(params, geometry)`` with the centred rolling radius,
    contact distance and contact angle of the table copied into the parameters.

    ``wheel_profile``/``rail_profile``: built-in names (``'s1002'``, ``'chn60'``) or profile files;
    ``back_to_back_mm`` None picks 1360 mm for S1002 and 1353 mm otherwise.
    """
    from .profiles import chn60_rail_mm, contact_table, read_profile, wheel_profile_mm

    rail = chn60_rail_mm() if rail_profile == "chn60" else read_profile(rail_profile)
    b2b = back_to_back_mm or (1360.0 if wheel_profile == "s1002" else 1353.0)
    table = contact_table(wheel_profile_mm(wheel_profile), rail, params.wheel_radius_m, cant=cant,
                          back_to_back_mm=b2b)
    params = params.replace(wheel_radius_m=table.rolling_radius_centred_m,
                            half_contact_distance_m=table.half_contact_distance_m,
                            contact_angle_rad=table.contact_angle_centred_rad)
    return params, table.geometry
