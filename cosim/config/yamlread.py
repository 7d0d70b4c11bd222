"""Strict, bounded YAML reading for scenes, vehicle files, ``--set`` values and stored configs.

PyYAML's ``safe_load`` accepts things a scene must not contain and fails on
others with exceptions that are not :class:`~cosim.errors.ConfigError`. The
reader here refuses, each as a :class:`~cosim.errors.Problem` naming the key:

* files that are not UTF-8 text (binary, other encodings) or larger than
  :data:`MAX_FILE_BYTES`;
* duplicate keys (PyYAML silently keeps the last one);
* keys that are not strings (``1: x``, ``true:``, ``null:``);
* nesting deeper than :data:`MAX_DEPTH` (PyYAML's composer recurses and
  raises ``RecursionError``);
* documents that expand to more than :data:`MAX_NODES` nodes once aliases
  are followed (alias bombs: a few lines that expand to billions of values).
"""

from __future__ import annotations

from pathlib import Path

import yaml

from ..errors import ConfigError, Problem

MAX_FILE_BYTES = 4 * 1024 * 1024  #: larger scene / vehicle files are refused
MAX_DEPTH = 64  #: deepest nesting of mappings and lists
MAX_NODES = 200_000  #: most YAML nodes after following aliases

_STR_TAG = "tag:yaml.org,2002:str"
_MERGE_TAG = "tag:yaml.org,2002:merge"


class _TooDeep(yaml.YAMLError):
    pass


class _BoundedLoader(yaml.SafeLoader):
    """SafeLoader whose composer stops at :data:`MAX_DEPTH` levels instead of recursing without bound."""

    _depth = 0

    def compose_node(self, parent, index):
        self._depth += 1
        try:
            if self._depth > MAX_DEPTH:
                mark = self.peek_event().start_mark
                raise _TooDeep(f"nesting deeper than {MAX_DEPTH} levels (line {mark.line + 1})")
            return super().compose_node(parent, index)
        finally:
            self._depth -= 1


def read_yaml(path: str | Path, key: str = "CONFIG", root: str = "") -> object:
    """Read a YAML file strictly (see the module doc); empty files give ``{}``.

    Parameters
    ----------
    path : path-like
        The file.
    key : str
        What the file is, for the problem raised (``CONFIG``, ``vehicle.parameters_file``).
    root : str
        Key path that the file's own keys are named under (``""`` for a scene file).

    Raises
    ------
    ConfigError
        If the file cannot be read, is not UTF-8 text or is not a strict YAML document.
    """
    path = Path(path)
    try:
        size = path.stat().st_size
        if not path.is_file():
            raise IsADirectoryError(21, "not a regular file")
        if size > MAX_FILE_BYTES:
            raise ConfigError([Problem(key, str(path), f"a YAML file of at most {MAX_FILE_BYTES // 2**20} MB "
                                                       f"(this one has {size} bytes)")])
        data = path.read_bytes()
    except OSError as exc:
        raise ConfigError([Problem(key, str(path), f"a readable YAML file ({exc.strerror or exc})")]) from None
    if b"\0" in data:
        raise ConfigError([Problem(key, str(path), "a UTF-8 text YAML file (this one is binary: it holds NUL bytes)")])
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise ConfigError([Problem(key, str(path), f"a UTF-8 text YAML file (byte 0x{data[exc.start]:02x} at "
                                                   f"offset {exc.start} is not UTF-8)")]) from None
    out = parse_yaml(text, key, what=str(path), root=root)
    return {} if out is None else out


def parse_yaml(text: str, key: str, what: str | None = None, root: str | None = None) -> object:
    """Parse one YAML document strictly; problems are reported under ``key``.

    ``what`` is echoed as the value of a syntax problem (default: ``text`` itself); keys inside the
    document are named under ``root`` (default ``key``; ``""``: at the top level; ending in a space:
    ``root + name``).
    """
    loader = _BoundedLoader(text)
    try:
        node = loader.get_single_node()
        if node is None:
            return None
        problems = _tree_problems(node, key, key if root is None else root)
        if problems:
            raise ConfigError(problems)
        return loader.construct_document(node)
    except _TooDeep as exc:
        raise ConfigError([Problem(key, _short(what or text), f"YAML nested at most {MAX_DEPTH} levels deep "
                                                              f"({exc})")]) from None
    except yaml.YAMLError as exc:
        raise ConfigError([Problem(key, _short(what or text), f"valid YAML ({_one_line(exc)})")]) from None
    finally:
        loader.dispose()


def _tree_problems(top, key: str, root: str) -> list[Problem]:
    """Duplicate and non-string keys (with their key paths) and the alias-expanded size of a node tree."""
    problems: list[Problem] = []
    sizes: dict[int, int] = {}
    seen: set[int] = set()

    def walk(node, path: str, depth: int = 0) -> int:
        if id(node) in sizes:
            return sizes[id(node)]
        if depth > MAX_DEPTH:
            return MAX_NODES + 1  # aliases nest deeper than the composer allowed: treat as a bomb
        sizes[id(node)] = 1  # an alias cycle counts once
        total = 1
        if isinstance(node, yaml.MappingNode):
            first: dict[str, int] = {}
            for knode, vnode in node.value:
                name = _key_name(knode, path, problems, first, id(node) in seen)
                total += walk(vnode, _join(path, name), depth + 1)
                if total > MAX_NODES:
                    break
        elif isinstance(node, yaml.SequenceNode):
            for i, item in enumerate(node.value):
                total += walk(item, f"{path}[{i}]", depth + 1)
                if total > MAX_NODES:
                    break
        seen.add(id(node))
        sizes[id(node)] = total
        return total

    if walk(top, root) > MAX_NODES:
        problems.append(Problem(key, "<document>", f"a YAML document of at most {MAX_NODES} values once aliases "
                                                   "are expanded (this one is larger: an alias bomb?)"))
    return problems


def _key_name(knode, path: str, problems: list, first: dict, reported: bool) -> str:
    line = knode.start_mark.line + 1
    if knode.tag == _MERGE_TAG:
        return "<<"
    if not isinstance(knode, yaml.ScalarNode) or knode.tag != _STR_TAG:
        text = knode.value if isinstance(knode, yaml.ScalarNode) else f"<{type(knode).__name__}>"
        if not reported:
            problems.append(Problem(_join(path, str(text)), _short(str(text)),
                                    f"keys must be text (line {line}: a {knode.tag.rsplit(':', 1)[-1]} key); "
                                    f"quote it if it is meant as a name"))
        return str(text)
    name = knode.value
    if name in first and not reported:
        problems.append(Problem(_join(path, name), "given twice", f"each key once (lines {first[name]} and {line})"))
    first.setdefault(name, line)
    return name


def _join(path: str, name: str) -> str:
    return path + name if not path or path.endswith(" ") else f"{path}.{name}"


def _one_line(exc: Exception) -> str:
    return _short(" ".join(str(exc).split()), 300)


def _short(text: str, limit: int = 200) -> str:
    return text if len(text) <= limit else text[:limit] + f"... ({len(text)} characters)"
