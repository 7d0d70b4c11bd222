"""Plain parameter dataclasses of the DEM ballast bed and the DEM proxy (SI-named fields)."""

from __future__ import annotations

import hashlib
import json
import math
from dataclasses import asdict, dataclass, field
from pathlib import Path

from ..errors import ConfigError, Problem
from .timestep import dem_step_limit_s

#: Chinese special-grade ballast (TB/T 2140), sieve sizes and mass fraction passing
#: (mid-band values of the specification).
SPECIAL_GRADE_SIEVES_M = (0.0224, 0.0315, 0.040, 0.050, 0.063)
SPECIAL_GRADE_PASSING = (0.0, 0.13, 0.475, 0.845, 1.0)

#: Version of the bed-preparation procedure; part of the cache key.
BED_RECIPE_VERSION = 4


@dataclass(frozen=True)
class MaterialParams:
    """Contact law and material of ballast, walls and sleeper.

    ``youngs_modulus_Pa`` may be softened with respect to ``youngs_modulus_real_Pa``
    (recorded as :attr:`softened`); the step limit follows the value used.
    """

    density_kg_m3: float = 2600.0
    youngs_modulus_Pa: float = 5.0e8
    youngs_modulus_real_Pa: float = 5.5e10
    poisson: float = 0.25
    friction: float = 0.6
    wall_friction: float = 0.5
    restitution: float = 0.5
    rolling_friction: float = 0.1
    rolling_model: str = "epsd2"
    tangential_damping: bool = True

    @property
    def softened(self) -> bool:
        """True when the modulus used is below the real one."""
        return self.youngs_modulus_Pa < self.youngs_modulus_real_Pa


@dataclass(frozen=True)
class BedParams:
    """Ballast bed geometry, grading and preparation (insertion, settling, tamping, seating).

    Geometry: x along the track over ``n_bays * sleeper_spacing_m`` (``lengthwise``
    ``periodic`` or ``walls``), the cross-section is a trapezoid of depth ``depth_m``
    with top half-width ``sleeper_length_m / 2 + shoulder_width_m`` and slopes of
    ``slope_h_per_v`` horizontal per vertical; the bottom plane is z = 0, the sleeper
    bottom rests on the bed top. ``compaction_stages`` are ``(pressure_Pa, duration_s)``
    of a plate pressed on the bed top (tamping replica).
    """

    sieves_m: tuple[float, ...] = SPECIAL_GRADE_SIEVES_M
    passing: tuple[float, ...] = SPECIAL_GRADE_PASSING
    size_scale: float = 1.0
    depth_m: float = 0.35
    shoulder_width_m: float = 0.5
    slope_h_per_v: float = 1.75
    sleeper_length_m: float = 2.6
    sleeper_width_m: float = 0.3
    sleeper_height_m: float = 0.2
    sleeper_spacing_m: float = 0.6
    n_bays: int = 1
    lengthwise: str = "periodic"
    solid_fraction: float = 0.52
    settle_friction: float = 0.05
    settle_time_s: float = 0.25
    compaction_stages: tuple[tuple[float, float], ...] = ((2.0e4, 0.04), (5.0e4, 0.04))
    seating_force_N: float = 3000.0
    impact_speed_m_s: float = 2.0
    rayleigh_fraction: float = 0.2
    dem_dt_s: float | None = None
    seed: int = 1
    material: MaterialParams = field(default_factory=MaterialParams)

    # ------------------------------------------------------------ derived
    def size_classes(self) -> list[tuple[float, float]]:
        """``(diameter_m, mass_fraction)`` per grading class (geometric-mean diameter)."""
        out = []
        for i in range(1, len(self.sieves_m)):
            frac = self.passing[i] - self.passing[i - 1]
            if frac > 0:
                d = math.sqrt(self.sieves_m[i] * self.sieves_m[i - 1]) * self.size_scale
                out.append((d, frac / (self.passing[-1] - self.passing[0])))
        return out

    @property
    def min_radius_m(self) -> float:
        """Radius of the smallest sphere."""
        return min(d for d, _ in self.size_classes()) / 2.0

    @property
    def max_radius_m(self) -> float:
        """Radius of the largest sphere."""
        return max(d for d, _ in self.size_classes()) / 2.0

    @property
    def length_m(self) -> float:
        """Bed length along x."""
        return self.n_bays * self.sleeper_spacing_m

    @property
    def sleeper_x_m(self) -> float:
        """x of the DEM sleeper: centre of bay ``n_bays // 2`` (the middle bay when odd)."""
        return (self.n_bays // 2 + 0.5) * self.sleeper_spacing_m

    @property
    def top_half_width_m(self) -> float:
        """Half-width of the bed top (sleeper end + shoulder)."""
        return self.sleeper_length_m / 2.0 + self.shoulder_width_m

    @property
    def bottom_half_width_m(self) -> float:
        """Half-width of the bed bottom."""
        return self.top_half_width_m + self.slope_h_per_v * self.depth_m

    def dt_limit_s(self) -> float:
        """Rayleigh/Hertz step limit of the smallest sphere."""
        m = self.material
        return dem_step_limit_s(
            self.min_radius_m, m.density_kg_m3, m.youngs_modulus_Pa, m.poisson,
            self.impact_speed_m_s, self.rayleigh_fraction,
        )

    def dem_dt(self) -> float:
        """DEM step used: ``dem_dt_s`` if given (checked), else the limit."""
        return self.dt_limit_s() if self.dem_dt_s is None else float(self.dem_dt_s)

    def cache_key(self) -> str:
        """Hash of every parameter and the recipe/template version (cache file name)."""
        blob = json.dumps({"p": asdict(self), "v": BED_RECIPE_VERSION, "t": _template_digest()},
                          sort_keys=True, default=str)
        return hashlib.sha256(blob.encode()).hexdigest()[:20]

    def validate(self) -> None:
        """Raise :class:`ConfigError` listing every invalid field."""
        p: list[Problem] = []
        m = self.material
        if len(self.sieves_m) != len(self.passing) or len(self.sieves_m) < 2:
            p.append(Problem("dem.bed.passing", self.passing, "same length as sieves_m, >= 2 entries"))
        elif any(b < a for a, b in zip(self.passing, self.passing[1:], strict=False)) or any(
                b <= a for a, b in zip(self.sieves_m, self.sieves_m[1:], strict=False)):
            p.append(Problem("dem.bed.sieves_m", self.sieves_m, "increasing sieves, non-decreasing passing"))
        for key in ("size_scale", "depth_m", "sleeper_length_m", "sleeper_width_m", "sleeper_height_m",
                    "sleeper_spacing_m", "settle_time_s", "impact_speed_m_s", "rayleigh_fraction"):
            if not getattr(self, key) > 0:
                p.append(Problem(f"dem.bed.{key}", getattr(self, key), "a number > 0"))
        if self.shoulder_width_m < 0 or self.slope_h_per_v < 0:
            p.append(Problem("dem.bed.shoulder_width_m", self.shoulder_width_m, ">= 0 (and slope >= 0)"))
        if self.lengthwise not in ("periodic", "walls"):
            p.append(Problem("dem.bed.lengthwise", self.lengthwise, "one of periodic, walls"))
        if not 0.3 <= self.solid_fraction <= 0.7:
            p.append(Problem("dem.bed.solid_fraction", self.solid_fraction, "between 0.3 and 0.7"))
        if self.n_bays < 1:
            p.append(Problem("dem.bed.n_bays", self.n_bays, "an integer >= 1"))
        if self.sleeper_width_m >= self.sleeper_spacing_m:
            p.append(Problem("dem.bed.sleeper_width_m", self.sleeper_width_m, "< sleeper_spacing_m"))
        if m.rolling_model not in ("epsd2", "cdt", "off"):
            p.append(Problem("dem.material.rolling_model", m.rolling_model, "one of epsd2, cdt, off"))
        for key in ("density_kg_m3", "youngs_modulus_Pa"):
            if not getattr(m, key) > 0:
                p.append(Problem(f"dem.material.{key}", getattr(m, key), "a number > 0"))
        if not 0 <= m.poisson < 0.5:
            p.append(Problem("dem.material.poisson", m.poisson, "0 <= poisson < 0.5"))
        if not 0 < m.restitution <= 1:
            p.append(Problem("dem.material.restitution", m.restitution, "0 < e <= 1"))
        if not p and self.dem_dt_s is not None and self.dem_dt_s > self.dt_limit_s():
            p.append(Problem("dem.bed.dem_dt_s", self.dem_dt_s,
                             f"<= {self.dt_limit_s():.4g} s (Rayleigh/Hertz limit of the smallest sphere)"))
        if not p and 2 * self.max_radius_m > self.depth_m:
            p.append(Problem("dem.bed.depth_m", self.depth_m, "> the largest particle diameter"))
        if p:
            raise ConfigError(p)


#: Templates that shape the prepared bed (their text is part of the cache key).
PREP_TEMPLATES = ("box", "restart", "settings", "insert", "plate")


def _template_digest() -> str:
    h = hashlib.sha256()
    for name in PREP_TEMPLATES:
        h.update((template_dir() / f"{name}.in").read_bytes())
    return h.hexdigest()[:16]


def template_dir() -> Path:
    """Folder of the LIGGGHTS input templates (``liggghts_inputs/`` of the repository)."""
    return Path(__file__).resolve().parents[2] / "liggghts_inputs"


def bed_from_dict(d: dict) -> BedParams:
    """Rebuild :class:`BedParams` from ``dataclasses.asdict`` output (JSON round trip)."""
    d = dict(d)
    mat = MaterialParams(**d.pop("material", {}))
    for key in ("sieves_m", "passing"):
        if key in d:
            d[key] = tuple(d[key])
    if "compaction_stages" in d:
        d["compaction_stages"] = tuple(tuple(s) for s in d["compaction_stages"])
    return BedParams(material=mat, **d)


def smoke_bed() -> BedParams:
    """Coarse CI smoke bed: full cross-section, one bay, grading x1.6 (43-90 mm, ~4.2k spheres)."""
    return BedParams(size_scale=1.6)


def paper_bed() -> BedParams:
    """Paper-like bed: special-grade 22.4-63 mm, one bay (~17k spheres)."""
    return BedParams()
