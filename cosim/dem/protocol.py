"""Wire format of the DEM bridge: a versioned JSON header plus raw float64 buffers.

No pickle. A message is a list of ZeroMQ frames::

    frame 0   UTF-8 JSON header {"v": PROTOCOL_VERSION, "id": int, "step": int,
              "cmd" | "status": str, "args" | "result": {...},
              "arrays": [{"name": str, "shape": [..], "dtype": "<f8"}, ...], "token": str?}
    frame 1.. the arrays' bytes, C order, little-endian float64, in header order

A reply has ``status`` ``ok`` (with ``result`` and arrays) or ``error`` (with ``message``).
"""

from __future__ import annotations

import json
from collections.abc import Mapping

import numpy as np

PROTOCOL_VERSION = 1
DTYPE = "<f8"


class ProtocolError(ValueError):
    """A message does not follow the wire format."""


def encode(header: dict, arrays: Mapping[str, np.ndarray] | None = None) -> list[bytes]:
    """Frames of one message: the header with array descriptors, then the raw buffers."""
    arrays = arrays or {}
    descr, bufs = [], []
    for name, a in arrays.items():
        arr = np.ascontiguousarray(a, dtype=DTYPE)
        descr.append({"name": name, "shape": list(arr.shape), "dtype": DTYPE})
        bufs.append(arr.tobytes())
    head = {"v": PROTOCOL_VERSION, **header, "arrays": descr}
    return [json.dumps(head, separators=(",", ":")).encode(), *bufs]


def decode(frames: list[bytes]) -> tuple[dict, dict[str, np.ndarray]]:
    """Header and arrays of a message.

    Raises
    ------
    ProtocolError
        On a version mismatch, bad JSON, a wrong frame count or a buffer size mismatch.
    """
    if not frames:
        raise ProtocolError("empty message")
    try:
        head = json.loads(bytes(frames[0]).decode())
    except (UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise ProtocolError(f"header is not JSON: {exc}") from exc
    if not isinstance(head, dict) or head.get("v") != PROTOCOL_VERSION:
        raise ProtocolError(f"protocol version {head.get('v') if isinstance(head, dict) else None!r}, "
                            f"expected {PROTOCOL_VERSION}")
    descr = head.get("arrays", [])
    if len(descr) != len(frames) - 1:
        raise ProtocolError(f"header lists {len(descr)} arrays but {len(frames) - 1} buffers came")
    out = {}
    for d, buf in zip(descr, frames[1:], strict=False):
        if d.get("dtype") != DTYPE:
            raise ProtocolError(f"array {d.get('name')!r}: dtype {d.get('dtype')!r}, only {DTYPE}")
        shape = tuple(int(s) for s in d["shape"])
        arr = np.frombuffer(bytes(buf), dtype=DTYPE)
        if arr.size != int(np.prod(shape)):
            raise ProtocolError(f"array {d['name']!r}: {arr.size} values for shape {shape}")
        out[d["name"]] = arr.reshape(shape)
    return head, out


def request(msg_id: int, step: int, cmd: str, args: dict | None = None,
            arrays: Mapping[str, np.ndarray] | None = None, token: str | None = None) -> list[bytes]:
    """Frames of a request."""
    head = {"id": msg_id, "step": step, "cmd": cmd, "args": args or {}}
    if token is not None:
        head["token"] = token
    return encode(head, arrays)


def reply_ok(msg_id: int, step: int, result: dict | None = None,
             arrays: Mapping[str, np.ndarray] | None = None) -> list[bytes]:
    """Frames of a successful reply."""
    return encode({"id": msg_id, "step": step, "status": "ok", "result": result or {}}, arrays)


def reply_error(msg_id: int, step: int, message: str) -> list[bytes]:
    """Frames of an error reply carrying the remote message."""
    return encode({"id": msg_id, "step": step, "status": "error", "message": message})
