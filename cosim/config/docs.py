"""Render the scene schema as text or markdown (``cosim schema``, ``docs/config.md``)."""

from __future__ import annotations

from .schema import REQUIRED, Key, ListOf, Section


def _rows(section: Section, prefix: str = ""):
    for spec in section.keys:
        path = f"{prefix}{spec.name}"
        if isinstance(spec, Key):
            default = "(required)" if spec.default is REQUIRED else repr(spec.default)
            yield path, spec.unit, default, spec.allowed().removeprefix("expected "), spec.doc
        elif isinstance(spec, Section):
            yield path, "", "(optional section)" if spec.optional else "(section)", "", spec.doc
            yield from _rows(spec, path + ".")
        elif isinstance(spec, ListOf):
            yield path, "", "(list)", f"list of {spec.item.name}", spec.doc
            yield from _rows(spec.item, path + "[i].")


def render(section: Section, fmt: str = "text") -> str:
    """All keys of ``section`` (the scene: :data:`cosim.scene.schema.SCENE`) with unit, default, allowed values
    and meaning."""
    rows = list(_rows(section))
    if fmt == "markdown":
        lines = ["| key | unit | default | allowed | meaning |", "|---|---|---|---|---|"]
        lines += ["| `" + r[0] + "` | " + " | ".join(str(x).replace("|", "/") for x in r[1:]) + " |" for r in rows]
        return "\n".join(lines)
    w = max(len(r[0]) for r in rows)
    return "\n".join(f"{r[0]:<{w}}  [{r[1] or '-'}]  default {r[2]}; {r[3]}. {r[4]}" for r in rows)
