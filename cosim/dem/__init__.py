"""Ballast as real LIGGGHTS DEM behind a socket bridge (the master never loads LIGGGHTS).

Modules: :mod:`.lammps` (ctypes layer, worker only), :mod:`.protocol` (wire format),
:mod:`.transport` (ZeroMQ sockets and address policy), :mod:`.worker`/:mod:`.cli`
(``dem-worker``), :mod:`.client` (spawn/connect, fault detection), :mod:`.params`,
:mod:`.bed`, :mod:`.session` (LIGGGHTS side), :mod:`.proxy` (``DemParticipant``).
"""

from .params import BedParams, MaterialParams
from .proxy import DemParticipant, DemProxyParams

__all__ = ["BedParams", "MaterialParams", "DemParticipant", "DemProxyParams"]
