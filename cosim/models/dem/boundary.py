"""Eq. (4) of the paper: spring-damper forces of a lumped ballast block on DEM boundary particles.

Applied MASTER-side: the master computes each group's total force with
:func:`eq4_group_force` from the relative displacement/velocity between the
group centroid (an output of :class:`~cosim.models.dem.proxy.DemParticipant`) and the
neighbouring lumped block, and passes it as ``boundary_force_N``; the worker
spreads it equally over the group's boundary particles.
"""

from __future__ import annotations

import numpy as np

BETA_3P = 1.14
BETA_3S = 1.18


def eq4_group_force(u_n_m, u_s_m, du_n_m_s, du_s_m_s, kn_N_m3, ks_N_m3, cn_Ns_m3, cs_Ns_m3,
                    d_b_m: float, beta_3p: float = BETA_3P, beta_3s: float = BETA_3S) -> np.ndarray:
    """Normal and shear force ``(F_n, F_s)`` on a group's boundary (Eq. 4).

    ``F = -D_b^2 (diag(beta_3p C_n, beta_3s C_s) du + diag(K_n, K_s) u)`` with
    ``D_b`` the boundary particle size, ``K``, ``C`` per unit area per length
    (N/m^3, N s/m^3) of the viscoelastic boundary, ``u`` the relative displacement
    (normal, shear) and ``du`` its rate. Arrays broadcast (one entry per group).

    Returns
    -------
    ndarray, shape (..., 2)
        ``F_n`` and ``F_s`` in N.
    """
    d2 = d_b_m**2
    fn = -d2 * (beta_3p * cn_Ns_m3 * np.asarray(du_n_m_s) + kn_N_m3 * np.asarray(u_n_m))
    fs = -d2 * (beta_3s * cs_Ns_m3 * np.asarray(du_s_m_s) + ks_N_m3 * np.asarray(u_s_m))
    return np.stack(np.broadcast_arrays(fn, fs), axis=-1)
