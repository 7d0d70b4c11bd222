"""Sparse assembly helper: collect element contributions, build CSR once."""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp


class SparseBuilder:
    """Accumulates (rows, cols, values) triplets for M, C and K.

    Parameters
    ----------
    n : int
        Number of DOFs.
    """

    def __init__(self, n: int):
        self.n = n
        self._t = {"M": ([], [], []), "C": ([], [], []), "K": ([], [], [])}

    def add(self, which: str, dofs, block) -> None:
        """Add a dense element block on ``dofs`` to matrix ``which``.

        ``dofs`` has shape (d,) for one element or (n_el, d) for many with
        ``block`` of shape (d, d) or (n_el, d, d).
        """
        dofs = np.atleast_2d(np.asarray(dofs))
        block = np.broadcast_to(block, (dofs.shape[0],) + (dofs.shape[1],) * 2)
        rows = np.repeat(dofs[:, :, None], dofs.shape[1], axis=2)
        cols = np.repeat(dofs[:, None, :], dofs.shape[1], axis=1)
        r, c, v = self._t[which]
        r.append(rows.ravel())
        c.append(cols.ravel())
        v.append(np.asarray(block, dtype=float).ravel())

    def spring(self, dofs, coeffs, k: float, c: float = 0.0) -> None:
        """Add spring-dampers acting on the relative motion ``coeffs . u[dofs]``.

        ``dofs`` is (n_el, d) and ``coeffs`` (d,) or (n_el, d): force
        ``f = k (b.u) + c (b.v)`` with ``b = coeffs``.
        """
        dofs = np.atleast_2d(np.asarray(dofs))
        b = np.broadcast_to(np.asarray(coeffs, dtype=float), dofs.shape)
        bb = b[:, :, None] * b[:, None, :]
        if k:
            self.add("K", dofs, k * bb)
        if c:
            self.add("C", dofs, c * bb)

    def diagonal(self, which: str, dofs, values) -> None:
        """Add values on the diagonal at ``dofs``."""
        dofs = np.asarray(dofs).ravel()
        values = np.broadcast_to(np.asarray(values, dtype=float), dofs.shape)
        r, c, v = self._t[which]
        r.append(dofs)
        c.append(dofs)
        v.append(values.ravel())

    def build(self, which: str) -> sp.csr_matrix:
        """Return the assembled matrix as CSR (duplicates summed)."""
        r, c, v = self._t[which]
        if not r:
            return sp.csr_matrix((self.n, self.n))
        A = sp.coo_matrix((np.concatenate(v), (np.concatenate(r), np.concatenate(c))), shape=(self.n, self.n))
        return A.tocsr()
