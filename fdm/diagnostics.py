"""Energy, cell-centred fields, planes and state snapshots of :class:`ElasticSolver`."""

from __future__ import annotations

import numpy as np

from .boundary import cell_average


def _end_weights(n_nodes: int) -> np.ndarray:
    """1 inside, 1/2 on the two end nodes (volume share of boundary nodes)."""
    w = np.ones(n_nodes)
    w[0] = w[-1] = 0.5
    return w


def _safe_div(num: np.ndarray, den: np.ndarray) -> np.ndarray:
    """``num/den`` with 0 where ``den`` is 0 (void edges carry no stress)."""
    return np.where(den > 0, num / np.where(den > 0, den, 1.0), 0.0)


def _along(w: np.ndarray, axis: int, ndim: int) -> np.ndarray:
    shape = [1] * ndim
    shape[axis] = w.size
    return w.reshape(shape)


class DiagnosticsMixin:
    """Read-out helpers; every returned array is a copy."""

    def energy(self) -> dict:
        """Kinetic and strain energy (J; J/m in 2D).

        Velocities live at half steps: the kinetic energy is the leapfrog
        form ``1/2 m v(n-1/2) . v(n+1/2)`` (the next half-step velocity is
        computed without changing the state), which makes the total exactly
        conserved by the undamped scheme in a closed (free/fixed) domain.
        Before the first step ``1/2 m v^2`` is used.

        Returns
        -------
        dict
            ``kinetic_J``, ``strain_J``, ``total_J``.
        """
        nd, vol, m = self.ndim, self.grid.cell_volume_m3, self.material
        v_next = self._peek_next_velocity()
        kin = 0.0
        for a in range(nd):
            w = _along(_end_weights(self.grid.shape[a] + 1), a, nd)
            kin += 0.5 * vol * float(np.sum(self._rho_face[a] * w * self.v[a] * v_next[a]))
        sn = [s.astype(float) for s in self.sn]
        tr = sum(sn)
        sq = sum(s**2 for s in sn)
        solid, mu = m.solid, np.where(m.solid, m.mu_Pa, 1.0)
        dens = (sq - m.lam_Pa / (2 * mu + nd * m.lam_Pa) * tr**2) / (4 * mu)
        strain = vol * float(np.sum(dens[solid]))
        for p in self._pairs:
            w = _along(_end_weights(self.grid.shape[p[0]] + 1), p[0], nd) * \
                _along(_end_weights(self.grid.shape[p[1]] + 1), p[1], nd)
            rim = [slice(None)] * nd
            for ia in (0, 1):  # rim lines between two traction faces: counted per face role below
                for ib in (0, 1):
                    fa, fb = self._faces[2 * p[0] + ia], self._faces[2 * p[1] + ib]
                    if self._split_rim(fa, fb):
                        rim[p[0]], rim[p[1]] = -ia, -ib
                        w[tuple(rim)] = 0.0
            strain += 0.5 * vol * float(np.sum(_safe_div(w * self.ss[p].astype(float) ** 2, self._mu_edge[p])))
        strain += self._rim_role_energy()
        return {"kinetic_J": kin, "strain_J": strain, "total_J": kin + strain}

    def _rim_role_energy(self) -> float:
        """Strain energy of rims between two traction faces: each face's own edge shear, quarter cell."""
        vol, out = self.grid.cell_volume_m3, 0.0
        for face, per_axis in self._edge_private.items():
            a, _, fs = self._face_info[face]
            for b, arr in per_axis.items():
                p = (min(a, b), max(a, b))
                mu = self._mu_edge[p][fs]
                w = 0.25  # quarter cell; the third axis (3D) is cell-centred for sigma_ab
                for line, other in self._rim_lines(face, b):
                    if not self._split_rim(face, other):
                        continue  # shared rim: counted with the shared array
                    out += 0.5 * vol * float(np.sum(_safe_div(w * arr[line] ** 2, mu[line])))
        return out

    def _peek_next_velocity(self):
        if self._coef is None:
            return [a.astype(float) for a in self.v]
        if self._assemble_loads():  # what the next sub-step would do first anyway
            self._apply_edge_loads()
        saved = [a.copy() for a in self.v]
        self._update_velocity(self._coef)
        nxt = [a.astype(float) for a in self.v]
        for dst, src in zip(self.v, saved, strict=True):
            dst[...] = src
        return nxt

    def cell_velocity(self) -> np.ndarray:
        """Velocity averaged to cell centres, shape ``(ndim, *cells)``, m/s."""
        return np.stack([cell_average(self.v[a], a) for a in range(self.ndim)]).astype(float)

    def cell_displacement(self) -> np.ndarray:
        """Displacement at cell centres (needs ``track_displacement=True``), m."""
        if self.u is None:
            raise RuntimeError("construct the solver with track_displacement=True for displacement fields")
        return np.stack([cell_average(self.u[a], a) for a in range(self.ndim)]).astype(float)

    def cell_stress(self) -> np.ndarray:
        """Stress at cell centres in Voigt order, Pa.

        Returns
        -------
        ndarray
            3D: ``(6, *cells)`` as xx, yy, zz, yz, xz, xy; 2D: ``(3, *cells)``
            as xx, zz, xz.
        """
        out = [s.astype(float) for s in self.sn]
        for p in reversed(self._pairs):
            out.append(cell_average(cell_average(self.ss[p], p[0]), p[1]).astype(float))
        return np.stack(out)

    def plane(self, axis: int, coord_m: float) -> dict:
        """Cell-centred fields on the cell layer containing ``coord_m`` along ``axis``.

        Returns
        -------
        dict
            ``coord_m`` (centre of the layer), ``velocity_m_s`` and
            ``stress_Pa`` (layer of :meth:`cell_velocity`/:meth:`cell_stress`),
            and ``displacement_m`` if the full field is tracked.
        """
        k = self.grid.cell_index(axis, coord_m)
        take = lambda f: np.take(f, k, axis=axis + 1)  # noqa: E731 - tiny local helper
        out = {"coord_m": float(self.grid.cell_centres(axis)[k]),
               "velocity_m_s": take(self.cell_velocity()), "stress_Pa": take(self.cell_stress())}
        if self.u is not None:
            out["displacement_m"] = take(self.cell_displacement())
        return out

    def point_stress(self, coords_m) -> np.ndarray:
        """Cell-centred stress (Voigt order, Pa) in the cell containing ``coords_m``."""
        idx = tuple(self.grid.cell_index(a, c) for a, c in enumerate(coords_m))
        return self.cell_stress()[(slice(None), *idx)]

    # --------------------------------------------------------------- state
    def state_arrays(self) -> tuple:
        """All arrays that make up the dynamic state (for NaN checks)."""
        arrs = [*self.v, *self.sn, *self.ss.values(), *self._face_u.values(), self._point_u]
        arrs += [e for per_axis in self._edge_private.values() for e in per_axis.values()]
        for store in (self._surface_u, self._edge_load_prev):
            arrs += [u for per_axis in store.values() for u in per_axis.values()]
        return tuple(arrs + (list(self.u) if self.u is not None else []))

    def save_state(self) -> dict:
        """Deep copy of the dynamic state (fields, integrated displacements, time, loads)."""
        return {"arrays": [a.copy() for a in self.state_arrays()], "time_s": self.time_s, "steps": self.steps,
                "tractions": {n: p.traction_Pa.copy() for n, p in self.patches.items()}}

    def restore_state(self, state: dict) -> None:
        """Restore a snapshot from :meth:`save_state` (in place, arrays copied)."""
        for dst, src in zip(self.state_arrays(), state["arrays"], strict=True):
            dst[...] = src
        self.time_s, self.steps = state["time_s"], state["steps"]
        for n, t in state["tractions"].items():
            self.set_patch_traction(n, t)
