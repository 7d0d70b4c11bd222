"""``--set key.path=value`` overrides applied to a raw scene mapping."""

from __future__ import annotations

import re
from dataclasses import replace

from ..errors import ConfigError, Problem
from .yamlread import parse_yaml

_TOKEN = re.compile(r"([^.\[\]]+)|\[(\d+)\]")


def parse_path(path: str) -> list:
    """Split ``track.zones[1].ballast`` (or ``track.zones.1.ballast``) into keys and indices."""
    parts: list = []
    for name, index in _TOKEN.findall(path):
        if index:
            parts.append(int(index))
        elif name.isdigit():
            parts.append(int(name))
        else:
            parts.append(name)
    return parts


def apply_overrides(raw: dict, assignments: list[str]) -> list[Problem]:
    """Apply ``KEY=VALUE`` strings in place; values are parsed as YAML.

    Returns the problems found (malformed assignments, bad list indices).
    """
    problems = []
    for text in assignments:
        if "=" not in text:
            problems.append(Problem("--set", text, "expected KEY=VALUE, e.g. speed_kmh=350"))
            continue
        key, value = text.split("=", 1)
        parts = parse_path(key.strip())
        if not parts:
            problems.append(Problem("--set", text, "expected KEY=VALUE with a dotted key path, e.g. speed_kmh=350"))
            continue
        try:
            parsed = parse_yaml(value, key.strip())
        except ConfigError as exc:
            problems += [replace(p, allowed=p.allowed + "; --set values are YAML: 350, true, [1, 2], or text")
                         for p in exc.problems]
            continue
        try:
            node = raw
            for p in parts[:-1]:
                if isinstance(p, int):
                    node = node[p]
                else:
                    node = node.setdefault(p, {})
            last = parts[-1]
            node[last] = parsed
        except (IndexError, KeyError, TypeError, AttributeError):
            problems.append(Problem(key, value, "the key path does not exist in the scene (lists need an index "
                                    "within range, e.g. track.zones[0].sleepers)"))
    return problems
