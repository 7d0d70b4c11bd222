"""Factorise a constant sparse matrix once and solve many times.

Symmetric positive definite matrices with a narrow band (the track, ordered by
position along it) use LAPACK banded Cholesky (``pbtrf``/``pbtrs``), which is
the fastest per-step solve here; anything else falls back to SuperLU.
"""

from __future__ import annotations

import numpy as np
import scipy.linalg as sla
import scipy.sparse as sp
import scipy.sparse.linalg as spla


def bandwidth(A) -> int:
    """Semi-bandwidth of a sparse matrix."""
    A = sp.coo_matrix(A)
    return int(np.abs(A.row - A.col).max()) if A.nnz else 0


def factorize(A, max_band_fraction: float = 0.2):
    """Return ``solve(b) -> x`` for the constant matrix ``A``.

    Parameters
    ----------
    A : sparse matrix
        Square system matrix.
    max_band_fraction : float
        Use the banded Cholesky path only if the semi-bandwidth is below this
        fraction of the size (otherwise SuperLU is cheaper).
    """
    A = sp.csr_matrix(A)
    n = A.shape[0]
    kd = bandwidth(A)
    symmetric = abs(A - A.T).max() <= 1e-12 * abs(A).max() if n else True
    if symmetric and kd < max(8, max_band_fraction * n):
        ab = _to_upper_banded(A, kd)
        pbtrf, pbtrs = sla.get_lapack_funcs(("pbtrf", "pbtrs"), (ab,))
        c, info = pbtrf(ab, lower=0)
        if info == 0:
            def solve(b):
                x, _ = pbtrs(c, b, lower=0)
                return x
            return solve
    lu = spla.splu(A.tocsc())
    return lu.solve


def _to_upper_banded(A, kd: int) -> np.ndarray:
    n = A.shape[0]
    ab = np.zeros((kd + 1, n))
    U = sp.triu(A).tocoo()
    ab[kd + U.row - U.col, U.col] = U.data
    return ab
