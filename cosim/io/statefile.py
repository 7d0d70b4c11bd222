"""Pickle-free storage of participant states: a JSON tree plus the arrays in an ``.npz``.

A state (what :meth:`cosim.core.participant.Participant.save_state` returns) is a
tree of dicts with string keys, tuples, lists, numbers, strings, ``None`` and
NumPy arrays. :func:`save_tree` writes the tree to ``<stem>.json`` with each
array replaced by a reference into ``<stem>.npz``; :func:`load_tree` reads it
back with ``json`` and ``numpy.load(allow_pickle=False)``, neither of which can
execute code from the file. Floats are written by ``repr`` (shortest exact
round trip), so a state reloads bit for bit.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

_ARRAY, _TUPLE, _DICT = "__array__", "__tuple__", "__dict__"


def encode(obj, arrays: dict):
    """The JSON-able form of ``obj``; arrays are moved into ``arrays`` (name -> ndarray)."""
    if obj is None or isinstance(obj, (bool, str)):
        return obj
    if isinstance(obj, (int, float, np.integer, np.floating, np.bool_)):
        return obj.item() if isinstance(obj, np.generic) else obj
    if isinstance(obj, np.ndarray):
        if obj.dtype.hasobject:
            raise TypeError("object arrays cannot be stored without pickle")
        name = f"a{len(arrays)}"
        arrays[name] = obj
        return {_ARRAY: name}
    if isinstance(obj, tuple):
        return {_TUPLE: [encode(v, arrays) for v in obj]}
    if isinstance(obj, list):
        return [encode(v, arrays) for v in obj]
    if isinstance(obj, dict):
        if not all(isinstance(k, str) for k in obj):
            raise TypeError(f"state dict keys must be strings: {list(obj)[:5]}")
        return {_DICT: {k: encode(v, arrays) for k, v in obj.items()}}
    raise TypeError(f"cannot store a {type(obj).__name__} in a checkpoint")


def decode(obj, arrays):
    """Inverse of :func:`encode`."""
    if isinstance(obj, list):
        return [decode(v, arrays) for v in obj]
    if not isinstance(obj, dict):
        return obj
    if _ARRAY in obj:
        return np.array(arrays[obj[_ARRAY]])
    if _TUPLE in obj:
        return tuple(decode(v, arrays) for v in obj[_TUPLE])
    return {k: decode(v, arrays) for k, v in obj[_DICT].items()}


def save_tree(tree, stem: Path) -> None:
    """Write ``tree`` to ``stem.json`` and ``stem.npz``."""
    arrays: dict = {}
    doc = encode(tree, arrays)
    with open(stem.with_suffix(".npz"), "wb") as fh:
        np.savez(fh, **arrays)
    stem.with_suffix(".json").write_text(json.dumps(doc))


def load_tree(stem: Path):
    """Read a tree written by :func:`save_tree` (no pickle is ever loaded)."""
    doc = json.loads(stem.with_suffix(".json").read_text())
    with np.load(stem.with_suffix(".npz"), allow_pickle=False) as arrays:
        return decode(doc, arrays)
