"""Point springs to the ground inside an implicit step: the interface stiffness a coupled partner provides.

:class:`PointSprings` holds ``m`` springs ``-U diag(k) U^T u`` (the linearised wheel-rail contact of the
vehicle, acting at the moving contact points through the beam shape functions); :func:`woodbury_solve` solves
the integrator's factorised system with them added (rank-``m`` Woodbury update).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from .linsolve import ColumnCache


@dataclass(frozen=True)
class PointSprings:
    """Springs between ``m`` points of the structure and fixed ground positions.

    Point ``i`` has displacement ``sum_j weights[i, j] u[dofs[i, j]]``
    (``U^T u``); the springs' force on the structure is
    ``-U diag(k) U^T u``. A spring's ground position and preload enter
    through the ordinary load vector.

    Parameters
    ----------
    dofs : ndarray of int, shape (m, p)
        DOFs each point interpolates.
    weights : ndarray, shape (m, p)
        Interpolation weights.
    k_N_m : ndarray, shape (m,)
        Spring stiffnesses (>= 0; zero switches a spring off).
    """

    dofs: np.ndarray
    weights: np.ndarray
    k_N_m: np.ndarray

    def gather(self, u: np.ndarray) -> np.ndarray:
        """Point displacements ``U^T u``, shape (m,) (or (m, r) for ``u`` of shape (n, r))."""
        return np.einsum("ij,ij...->i...", self.weights, u[self.dofs])

    def force(self, u: np.ndarray) -> np.ndarray:
        """Spring force on the DOFs at the displacement ``u``."""
        f = np.zeros_like(u)
        np.add.at(f, self.dofs, -self.weights * (self.k_N_m * self.gather(u))[:, None])
        return f

    def stiffness(self, n: int) -> sp.csr_matrix:
        """``U diag(k) U^T`` as a sparse (n, n) matrix."""
        cols = np.repeat(np.arange(len(self.dofs)), self.dofs.shape[1])
        U = sp.csr_matrix((self.weights.ravel(), (self.dofs.ravel(), cols)), shape=(n, len(self.dofs)))
        return (U @ sp.diags(self.k_N_m) @ U.T).tocsr()


def woodbury_solve(solve, columns: ColumnCache, b: np.ndarray, springs: PointSprings) -> np.ndarray:
    """Solve ``(A + U diag(k) U^T) x = b`` given ``solve(b) = A^-1 b``.

    ``x = y - A^-1 U (I + D G)^-1 D U^T y`` with ``y = A^-1 b``,
    ``G = U^T A^-1 U`` and ``D = diag(k)`` (zero stiffnesses allowed).
    ``A^-1 U`` comes from the cached columns of ``A^-1`` at the points' DOFs
    (``columns``), which change only when a moving point enters a new
    element: one solve per step plus, now and then, one per new DOF.

    Parameters
    ----------
    solve : callable
        ``solve(b) = A^-1 b`` (from :func:`cosim.linsolve.factorize`).
    columns : ColumnCache
        Cached columns of the same ``A^-1``.
    b : ndarray, shape (n,)
        Right-hand side.
    springs : PointSprings

    Returns
    -------
    ndarray, shape (n,)
    """
    used, local = np.unique(springs.dofs, return_inverse=True)
    slots = columns.slots(used)
    m = len(springs.dofs)
    w = np.zeros((len(used), m))  # U restricted to the DOFs in use
    np.add.at(w, (local.reshape(springs.dofs.shape), np.arange(m)[:, None]), springs.weights)
    G = w.T @ columns.store[used[:, None], slots[None, :]] @ w
    y = solve(b)
    D = springs.k_N_m
    c = np.linalg.solve(np.eye(m) + D[:, None] * G, D * springs.gather(y))
    coef = np.zeros(columns.store.shape[1])  # a product with the whole store: no gathered copy of its columns
    coef[slots] = w @ c
    return y - columns.store @ coef
