"""Wire format of the DEM bridge: a MAC frame, a versioned JSON header, raw float64 buffers.

No pickle. A message is a list of ZeroMQ frames::

    frame 0   32 bytes: HMAC-SHA256, under the run's MAC key (cosim.models.dem.auth), of the kind
              (b"Q" request, b"R" reply) and of every later frame with its 8-byte length
    frame 1   UTF-8 JSON header {"v": PROTOCOL_VERSION, "id": int, "step": int,
              "cmd" | "status": str, "args" | "result": {...},
              "arrays": [{"name": str, "shape": [..], "dtype": "<f8"}, ...]}
    frame 2.. the arrays' bytes, C order, little-endian float64, in header order

:func:`decode` checks the MAC (size first, then ``hmac.compare_digest``) before it looks at anything else,
then the header's size before parsing it. A reply has ``status`` ``ok`` (with ``result`` and arrays) or
``error`` (with ``message``).
"""

from __future__ import annotations

import hashlib
import hmac
import json
import struct
from collections.abc import Mapping

import numpy as np

PROTOCOL_VERSION = 2
DTYPE = "<f8"
MAC_BYTES = 32
MAX_HEADER_BYTES = 1 << 20
MAX_ARRAYS = 64
REQUEST, REPLY = b"Q", b"R"


class ProtocolError(ValueError):
    """A message does not follow the wire format."""


class AuthError(ProtocolError):
    """A message does not carry a valid MAC of the run's secret."""


def mac(key: bytes, kind: bytes, frames) -> bytes:
    """HMAC-SHA256 of ``kind`` and the length-prefixed ``frames`` (all frames after the MAC frame)."""
    h = hmac.new(key, b"cosim-dem/%d/" % PROTOCOL_VERSION + kind, hashlib.sha256)
    for f in frames:
        buf = memoryview(f)
        h.update(struct.pack("<Q", buf.nbytes))
        h.update(buf)
    return h.digest()


def encode(header: dict, arrays: Mapping[str, np.ndarray] | None = None, *, key: bytes, kind: bytes) -> list[bytes]:
    """Frames of one message: the MAC, the header with array descriptors, then the raw buffers."""
    arrays = arrays or {}
    descr, bufs = [], []
    for name, a in arrays.items():
        arr = np.ascontiguousarray(a, dtype=DTYPE)
        descr.append({"name": name, "shape": list(arr.shape), "dtype": DTYPE})
        bufs.append(arr.tobytes())
    head = {"v": PROTOCOL_VERSION, **header, "arrays": descr}
    body = [json.dumps(head, separators=(",", ":")).encode(), *bufs]
    return [mac(key, kind, body), *body]


def authenticate(frames: list, key: bytes, kind: bytes) -> None:
    """Check frame 0 against the MAC of the rest; nothing else of the message is read.

    Raises
    ------
    AuthError
        On a missing, mis-sized or wrong MAC.
    """
    if len(frames) < 2 or len(frames[0]) != MAC_BYTES:
        raise AuthError("unauthorised")
    if not hmac.compare_digest(bytes(frames[0]), mac(key, kind, frames[1:])):
        raise AuthError("unauthorised")


def decode(frames: list, *, key: bytes, kind: bytes) -> tuple[dict, dict[str, np.ndarray]]:
    """Header and arrays of an authenticated message.

    Raises
    ------
    AuthError
        If the MAC is missing or wrong (checked first).
    ProtocolError
        On an oversized header, bad JSON, a version mismatch, a wrong frame count, a dtype other than
        ``<f8`` or a buffer size mismatch.
    """
    authenticate(frames, key, kind)
    if len(frames[1]) > MAX_HEADER_BYTES:
        raise ProtocolError(f"header of {len(frames[1])} bytes exceeds {MAX_HEADER_BYTES}")
    try:
        head = json.loads(bytes(frames[1]).decode())
    except (UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise ProtocolError(f"header is not JSON: {exc}") from exc
    if not isinstance(head, dict) or head.get("v") != PROTOCOL_VERSION:
        raise ProtocolError(f"protocol version {head.get('v') if isinstance(head, dict) else None!r}, "
                            f"expected {PROTOCOL_VERSION}")
    descr = head.get("arrays", [])
    if not isinstance(descr, list) or len(descr) > MAX_ARRAYS or len(descr) != len(frames) - 2:
        raise ProtocolError(f"header lists {len(descr)} arrays but {len(frames) - 2} buffers came "
                            f"(at most {MAX_ARRAYS})")
    out = {}
    for d, buf in zip(descr, frames[2:], strict=True):
        if d.get("dtype") != DTYPE:
            raise ProtocolError(f"array {d.get('name')!r}: dtype {d.get('dtype')!r}, only {DTYPE}")
        shape = tuple(int(s) for s in d["shape"])
        arr = np.frombuffer(bytes(buf), dtype=DTYPE)
        if arr.size != int(np.prod(shape)):
            raise ProtocolError(f"array {d['name']!r}: {arr.size} values for shape {shape}")
        out[d["name"]] = arr.reshape(shape)
    return head, out


def request(msg_id: int, step: int, cmd: str, args: dict | None = None,
            arrays: Mapping[str, np.ndarray] | None = None, *, key: bytes) -> list[bytes]:
    """Frames of a request."""
    return encode({"id": msg_id, "step": step, "cmd": cmd, "args": args or {}}, arrays, key=key, kind=REQUEST)


def reply_ok(msg_id: int, step: int, result: dict | None = None,
             arrays: Mapping[str, np.ndarray] | None = None, *, key: bytes) -> list[bytes]:
    """Frames of a successful reply."""
    return encode({"id": msg_id, "step": step, "status": "ok", "result": result or {}}, arrays, key=key, kind=REPLY)


def reply_error(msg_id: int, step: int, message: str, *, key: bytes) -> list[bytes]:
    """Frames of an error reply carrying the remote message."""
    return encode({"id": msg_id, "step": step, "status": "error", "message": message}, key=key, kind=REPLY)


def size(frames: list) -> int:
    """Largest frame of a message in bytes (what ZeroMQ's ``MAXMSGSIZE`` limits)."""
    return max(len(memoryview(f).cast("B")) for f in frames)
