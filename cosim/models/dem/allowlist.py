"""Allow-list of the raw LIGGGHTS lines a ``commands`` request may carry.

LIGGGHTS executes what it is given: ``shell`` runs a shell, ``include``/``read_*`` read files, ``log``,
``write_*``, ``dump``, ``print``, ``fix print`` and ``fix ave/* file`` write them, ``run ... every`` and ``if``
run other commands, and ``${v}``/``$x``/``$(..)`` substitution happens BEFORE the command word is read (so
``${c} ...`` with ``variable c string shell`` would be a ``shell`` line). A line therefore passes only if

* it uses nothing but letters, digits, blanks and ``_ . , : + - * / = < > ( ) [ ] ^ ! |`` (no ``$``, no
  quotes, no ``#``, no ``&`` continuation, no ``;``, no control characters), at most ``MAX_LINE`` long,
* no word is ``file``, ``append``, ``screen`` or ``universe``,
* its command word is one of :data:`COMMANDS`, and for ``fix``, ``compute``, ``region``, ``pair_style``,
  ``variable`` and ``run`` its style/arguments pass the extra rule listed there.

Anything else is refused with :class:`CommandRefused` naming the line and the command.
"""

from __future__ import annotations

import re

MAX_LINE = 10_000
SAFE = re.compile(r"[A-Za-z0-9_ \t.,:+\-*/=<>()\[\]^!|]*")
FORBIDDEN_WORDS = frozenset({"file", "append", "screen", "universe"})

PLAIN = frozenset({
    "atom_style", "atom_modify", "units", "boundary", "dimension", "newton", "communicate", "comm_modify",
    "neighbor", "neigh_modify", "lattice", "create_box", "create_atoms", "mass", "timestep", "reset_timestep",
    "velocity", "displace_atoms", "delete_atoms", "set", "group", "unfix", "uncompute", "thermo",
    "thermo_style", "thermo_modify", "pair_coeff", "hard_particles", "soft_particles",
})
FIX_STYLES = frozenset({
    "nve/sphere", "nve", "nve/limit", "gravity", "wall/gran", "property/global", "property/atom", "freeze",
    "setforce", "addforce", "viscous", "momentum", "enforce2d", "check/timestep/gran",
})
COMPUTE_STYLES = frozenset({
    "reduce", "ke", "erotate/sphere", "com", "property/atom", "contact/atom", "pair/gran/local",
    "wall/gran/local", "temp", "pe",
})
REGION_STYLES = frozenset({"block", "sphere", "cylinder", "cone", "plane", "prism"})
VARIABLE_STYLES = frozenset({"equal", "atom", "delete"})
RUN_WORDS = frozenset({"upto", "start", "stop", "pre", "post", "yes", "no"})
#: every allowed command word
COMMANDS = PLAIN | {"fix", "compute", "region", "pair_style", "variable", "run"}


class CommandRefused(ValueError):
    """A ``commands`` line is not on the allow-list."""


def check_line(line: str, index: int = 0) -> list[str]:
    """The words of ``line`` if it is allowed.

    Raises
    ------
    CommandRefused
        Naming the line number ``index``, the command and the rule it broke.
    """
    where = f"LIGGGHTS line {index}"
    if len(line) > MAX_LINE:
        raise CommandRefused(f"{where}: longer than {MAX_LINE} characters")
    bad = SAFE.fullmatch(line) is None
    words = line.split()
    head = words[0] if words else ""
    if bad:
        ch = next(c for c in line if SAFE.fullmatch(c) is None)
        raise CommandRefused(f"{where} ({head[:40]!r}): character {ch!r} is not allowed (variable substitution, "
                             "quotes, comments, continuations and control characters are refused)")
    if head not in COMMANDS:
        raise CommandRefused(f"{where}: command {head[:40]!r} is not allowed over the bridge "
                             f"(allowed: {', '.join(sorted(COMMANDS))})")
    word = next((w for w in words if w in FORBIDDEN_WORDS), None)
    if word:
        raise CommandRefused(f"{where}: {head} with the keyword {word!r} is not allowed (no file output)")
    _check_style(where, head, words)
    return words


def _check_style(where: str, head: str, words: list[str]) -> None:
    w = [*words, "", "", "", ""]
    if head == "fix":
        _need(where, "fix style", w[3], FIX_STYLES)
        if w[3] == "wall/gran" and ("primitive" not in words or {"mesh", "meshes"} & set(words)):
            raise CommandRefused(f"{where}: fix wall/gran is allowed with primitive walls only")
    elif head == "compute":
        _need(where, "compute style", w[3], COMPUTE_STYLES)
    elif head == "region":
        _need(where, "region style", w[2], REGION_STYLES)
    elif head == "pair_style":
        _need(where, "pair style", w[1], {"gran"})
    elif head == "variable":
        _need(where, "variable style", w[2], VARIABLE_STYLES)
    elif head == "run":
        extra = [w for w in words[2:] if w not in RUN_WORDS and not w.isdigit()]
        if not w[1].isdigit() or extra:
            raise CommandRefused(f"{where}: run takes N [upto] [start/stop N] [pre/post yes/no] only "
                                 f"(got {' '.join(words[1:])[:60]!r}; 'every' is refused)")


def _need(where: str, what: str, got: str, allowed) -> None:
    if got not in allowed:
        raise CommandRefused(f"{where}: {what} {got[:40]!r} is not allowed (allowed: {', '.join(sorted(allowed))})")


def check_lines(lines) -> list[str]:
    """The lines to execute (blank and ``#`` comment lines dropped), each checked by :func:`check_line`.

    Raises
    ------
    CommandRefused
        On the first line that is not allowed (nothing is executed then).
    TypeError
        If ``lines`` is not a list of strings.
    """
    if not isinstance(lines, list) or not all(isinstance(s, str) for s in lines):
        raise TypeError("commands: 'lines' must be a list of strings")
    out = []
    for i, raw in enumerate(lines):
        s = raw.strip()
        if s and not s.startswith("#"):
            check_line(s, i)
            out.append(s)
    return out


def check_path(path: str, what: str = "path") -> str:
    """``path`` if it can be put into a LIGGGHTS line as one word (no blanks, ``$``, quotes, ``#`` or ``&``).

    Raises
    ------
    CommandRefused
        Otherwise.
    """
    if not isinstance(path, str) or not path or not re.fullmatch(r"[\w./+\-=:,@%~]+", path):
        raise CommandRefused(f"{what} {str(path)[:80]!r}: only letters, digits and _ . / + - = : , @ % ~ are "
                             "allowed (no blanks, quotes or $)")
    return path
