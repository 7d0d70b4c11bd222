"""Sub-cycling: how many equal sub-steps keep a participant's internal step at or below its stable limit."""

from __future__ import annotations

import math

#: a master step within this fraction of a sub-step of a multiple of the limit is not split once more
ROUND_OFF = 1e-9


def n_substeps(dt_s: float, limit_s: float) -> int:
    """The fewest equal sub-steps of ``dt_s`` no longer than ``limit_s`` (at least 1).

    Examples
    --------
    >>> n_substeps(1e-4, 3e-5), n_substeps(1e-4, 2.5e-5), n_substeps(1e-4, 1.0)
    (4, 4, 1)
    """
    return max(1, math.ceil(dt_s / limit_s - ROUND_OFF))
