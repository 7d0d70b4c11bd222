"""Fill the LIGGGHTS input templates of ``liggghts_inputs/`` from parameters."""

from __future__ import annotations

from pathlib import Path

from .params import BedParams, MaterialParams, template_dir
from .stl import write_slopes


def _prime(k: int, seed: int) -> int:
    """The k-th prime above ``10000 + 1000 * seed`` (LIGGGHTS wants distinct primes > 10000)."""
    n, found = 10000 + 1000 * seed, -1
    while True:
        n += 1
        if all(n % q for q in range(2, int(n**0.5) + 1)):
            found += 1
            if found == k:
                return n


def render(name: str, **values) -> list[str]:
    """Lines of template ``liggghts_inputs/<name>.in`` with ``{key}`` filled from ``values``."""
    text = (template_dir() / f"{name}.in").read_text()
    return text.format_map(values).splitlines()


def rolling_word(m: MaterialParams) -> str:
    """Rolling-resistance model name of LIGGGHTS (``epsd2``, ``cdt`` or ``off``)."""
    return m.rolling_model


def box_lines(bed: BedParams) -> list[str]:
    """Commands creating the empty simulation box of the bed."""
    margin = 2.0 * bed.max_radius_m
    return render(
        "box", xbound="p" if bed.lengthwise == "periodic" else "f",
        xlo_m=0.0, xhi_m=bed.length_m, ylo_m=-bed.bottom_half_width_m - margin,
        yhi_m=bed.bottom_half_width_m + margin, zlo_m=-margin, zhi_m=box_top_m(bed),
    )


def box_top_m(bed: BedParams) -> float:
    """Top of the simulation box (above the insertion block and the seated sleeper)."""
    margin = 2.0 * bed.max_radius_m
    return max(_insert_height_m(bed) + 3 * margin, 1.5 * bed.depth_m + bed.sleeper_height_m + margin)


def settings_lines(bed: BedParams, workdir: Path, friction: float | None = None,
                   dt_s: float | None = None) -> list[str]:
    """Materials, contact law, gravity, walls, integrator (re-issued after each restart)."""
    m = bed.material
    slopes = workdir / "slopes.stl"
    eps = 1e-6 * bed.length_m
    write_slopes(slopes, (eps, bed.length_m - eps), bed.top_half_width_m,
                 bed.bottom_half_width_m, bed.depth_m, box_top_m(bed) - 1e-3)
    xwalls = ""
    if bed.lengthwise == "walls":
        r = rolling_word(m)
        xwalls = "\n".join(
            f"fix wx{i} all wall/gran model hertz tangential history rolling_friction {r} "
            f"primitive type 2 xplane {x}" for i, x in enumerate((0.0, bed.length_m)))
    mu = m.friction if friction is None else friction
    tang = "" if m.tangential_damping else "tangential_damping off"
    return render(
        "settings", skin_m=0.5 * bed.min_radius_m, youngs_Pa=m.youngs_modulus_Pa, poisson=m.poisson,
        e=m.restitution, mu=mu, mu_w=min(mu, m.wall_friction), mu_r=m.rolling_friction,
        rolling=rolling_word(m), tangential_opts=tang, dt_s=bed.dem_dt() if dt_s is None else dt_s,
        slopes_stl=slopes, xwalls=xwalls,
    )


def bed_mass_kg(bed: BedParams) -> float:
    """Ballast mass that fills the trapezoid to ``depth_m`` at ``solid_fraction``."""
    area = (bed.top_half_width_m + bed.bottom_half_width_m) * bed.depth_m
    return area * bed.length_m * bed.solid_fraction * bed.material.density_kg_m3


def _insert_height_m(bed: BedParams) -> float:
    """Height of the insertion block that holds the bed mass at a loose 25 % solid fraction."""
    vol = bed_mass_kg(bed) / (0.25 * bed.material.density_kg_m3)
    return vol / (bed.length_m * 2.0 * bed.top_half_width_m)


def insert_lines(bed: BedParams) -> list[str]:
    """Particle templates, the mass-based size distribution and one insert/pack."""
    classes = bed.size_classes()
    tmpl, dist = [], []
    for i, (d, frac) in enumerate(classes):
        tmpl.append(f"fix pts{i} all particletemplate/sphere {_prime(2 + i, bed.seed)} atom_type 1 "
                    f"density constant {bed.material.density_kg_m3} radius constant {d / 2.0}")
        dist.append(f"pts{i} {frac}")
    r = bed.max_radius_m
    w = bed.top_half_width_m
    return render(
        "insert", templates="\n".join(tmpl), seed_dist=_prime(0, bed.seed),
        n_classes=len(classes), distribution=" ".join(dist), xlo_m=0.0, xhi_m=bed.length_m,
        ylo_ins_m=-w, yhi_ins_m=w, zlo_ins_m=r, zhi_ins_m=r + _insert_height_m(bed),
        seed_ins=_prime(1, bed.seed), mass_kg=bed_mass_kg(bed),
    )


def wall_lines(bed: BedParams, meshes: tuple[str, ...]) -> list[str]:
    """The single mesh ``wall/gran`` fix over ``meshes`` (this build allows only one)."""
    r = rolling_word(bed.material)
    return [f"fix wmesh all wall/gran model hertz tangential history rolling_friction {r} "
            f"mesh n_meshes {len(meshes)} meshes {' '.join(meshes)}"]
