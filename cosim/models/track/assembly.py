"""Assemble the linear track: rails on discrete fasteners, sleepers, ballast, subgrade.

The track decouples into two linear subsystems that are built only when a scene
loads them:

``vertical``
    per rail node, for each rail: deflection ``w`` and rotation; per sleeper:
    vertical ``z`` and roll; per sleeper side: a ballast block ``z`` (Zhai's
    model: sleeper-ballast spring-dampers, shear spring-dampers between
    adjacent blocks, subgrade spring-dampers to the ground).
``lateral``
    per rail node, for each rail: lateral deflection ``v``, rotation and
    torsion ``phi``; per sleeper: lateral ``y`` on the ballast's lateral
    spring-damper.

Assumptions (documented in ``docs/track.md``): the lateral fastener force acts
through the sleeper's centre (no lateral–roll coupling of the sleeper), and
the rail pad's torsional restraint ``kz * bb^2`` acts against the ground.
DOFs are numbered by position along the track, which keeps the matrices
banded. Sleepers whose zone has ``ballast: dem`` have no ballast springs or
blocks: the DEM reaction enters as an external force.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp

from .beam import BeamSection, bar_matrices, element_matrices, lumped_mass
from .builder import SparseBuilder
from .layout import Layout

RAIL_Y_SIGN = np.array([1.0, -1.0])  # rail 0 = left (y > 0), rail 1 = right


@dataclass
class Subsystem:
    """One assembled linear subsystem.

    Attributes
    ----------
    name : str
        ``vertical`` or ``lateral``.
    M, C, K : scipy.sparse.csr_matrix
        Consistent mass, damping and stiffness.
    M_lumped : scipy.sparse.csr_matrix
        Diagonal (HRZ) mass for explicit integration.
    rail_dofs : ndarray of int, shape (2, n_nodes, n_per_node)
        DOF indices per rail and node (vertical: w, rotation;
        lateral: v, rotation, torsion).
    phi : float
        Shear parameter of the rail elements (0 for Euler–Bernoulli).
    sleeper_dofs : dict of str to ndarray
        Per-sleeper DOF indices (``z``, ``roll`` or ``y``).
    block_dofs : ndarray of int, shape (2, n_sleepers)
        Ballast block DOFs per side (-1 where there is none).
    """

    name: str
    M: sp.csr_matrix
    C: sp.csr_matrix
    K: sp.csr_matrix
    M_lumped: sp.csr_matrix
    rail_dofs: np.ndarray
    phi: float
    sleeper_dofs: dict = field(default_factory=dict)
    block_dofs: np.ndarray | None = None
    anchors: object = None

    @property
    def n_dofs(self) -> int:
        return self.M.shape[0]


def rail_sections(rail) -> tuple[BeamSection, BeamSection]:
    """Vertical and lateral beam sections of one rail from the ``track.rail`` config."""
    timo = rail.model == "timoshenko"
    rho = rail.mass_kg_m / rail.area_m2

    def sec(inertia, kappa):
        return BeamSection(rail.E_Pa * inertia, rail.mass_kg_m, rho * inertia if timo else 0.0,
                           kappa * rail.G_Pa * rail.area_m2 if timo else float("inf"))

    return sec(rail.Iy_m4, rail.kappa_vertical), sec(rail.Iz_m4, rail.kappa_lateral)


def _number(layout: Layout, per_node: int, per_seat: np.ndarray) -> tuple[np.ndarray, np.ndarray, int]:
    """Interleaved DOF numbering: node offsets and seat offsets."""
    counts = np.full(layout.n_nodes, per_node)
    counts[layout.seat_node(np.arange(layout.n_sleepers))] += per_seat
    start = np.concatenate([[0], np.cumsum(counts)[:-1]])
    seat_start = start[layout.seat_node(np.arange(layout.n_sleepers))] + per_node
    return start, seat_start, int(counts.sum())


def _rail_block(b: SparseBuilder, layout: Layout, dofs2: np.ndarray, section: BeamSection, lumped: list):
    K, M = element_matrices(section, layout.element_length_m)
    ML = lumped_mass(section, layout.element_length_m)
    for r in range(2):
        d = dofs2[r]
        el = np.column_stack([d[:-1, 0], d[:-1, 1], d[1:, 0], d[1:, 1]])
        b.add("K", el, K)
        b.add("M", el, M)
        lumped.append((el, ML))


def _sponge(layout: Layout, ends) -> np.ndarray:
    """Mass-proportional damping rate (1/s) per rail node for absorbing ends."""
    if ends.type != "absorbing":
        return np.zeros(layout.n_nodes)
    x = layout.node_x_m
    zone = ends.absorbing_bays * layout.spacing_m
    d = np.minimum(x - x[0], x[-1] - x)
    s = np.clip(1.0 - d / zone, 0.0, 1.0)
    return ends.absorbing_alpha_1_s * s**2


def _finish(name, b, lumped, rail_dofs, phi, sleeper_dofs, blocks, ends, layout, sponge_dofs):
    M, K = b.build("M"), b.build("K")
    ML = SparseBuilder(b.n)
    for el, m in lumped:
        ML.add("M", el, m)
    rail_mask = np.zeros(b.n, bool)
    rail_mask[rail_dofs.ravel()] = True  # other DOFs (sleepers, blocks) are diagonal in M already
    ML_diag = np.where(rail_mask, ML.build("M").diagonal(), M.diagonal())
    alpha = _sponge(layout, ends)
    for dofs in sponge_dofs:  # graded viscous damping near both rail ends
        b.diagonal("C", dofs, alpha * ML_diag[dofs])
    if ends.type == "clamped":
        end_dofs = rail_dofs[:, [0, -1], :].ravel()
        b.diagonal("K", end_dofs, 1e6 * K.diagonal().max())
        K = b.build("K")
    return Subsystem(name, M, b.build("C"), K, sp.diags(ML_diag).tocsr(), rail_dofs, phi, sleeper_dofs, blocks)


@dataclass
class Anchors:
    """Spring-dampers from track DOFs to points of external bodies (FDM sleepers, FDM subgrade).

    Anchor ``i`` acts on ``u_i = coeffs[i] . u[dofs[i]]`` (one or two track DOFs) against the external point's
    motion ``w_i`` along axis ``axis[i]`` (1 lateral, 2 vertical): force ``k (u_i - w_i) + c (u_i' - w_i')`` on the
    external body, its opposite on the track. The stiffness sits in the track's K (implicit on the track side);
    the external motion enters as a load ``b (k w + c w')``. ``labels`` are ``(kind, sleeper, index)`` with kind
    ``seat`` (index = rail), ``seat_y`` (lateral fastener, index = rail), ``bottom`` (index = side) or
    ``subgrade`` (index = side).
    """

    dofs: np.ndarray
    coeffs: np.ndarray
    k_N_m: np.ndarray
    c_Ns_m: np.ndarray
    axis: np.ndarray
    labels: list

    def __len__(self) -> int:
        return len(self.labels)

    @classmethod
    def from_list(cls, a: dict) -> Anchors:
        n = len(a["labels"])
        return cls(np.array(a["dofs"], dtype=int).reshape(n, 2), np.array(a["coeffs"], dtype=float).reshape(n, 2),
                   np.array(a["k"], dtype=float), np.array(a["c"], dtype=float), np.array(a["axis"], dtype=int),
                   a["labels"])

    def track_side(self, u: np.ndarray) -> np.ndarray:
        """Track-side end ``coeffs . u[dofs]`` of every anchor."""
        return (self.coeffs * u[self.dofs]).sum(axis=1)

    def add_to(self, b) -> None:
        """Put the anchor springs into the track matrices."""
        if len(self):
            for k_or_c, which in ((self.k_N_m, "K"), (self.c_Ns_m, "C")):
                bb = self.coeffs[:, :, None] * self.coeffs[:, None, :] * k_or_c[:, None, None]
                b.add(which, self.dofs, bb)

    def load(self, F: np.ndarray, w: np.ndarray, vw: np.ndarray) -> None:
        """Add the external points' pull ``b (k w + c w')`` to the load vector."""
        np.add.at(F, self.dofs, self.coeffs * (self.k_N_m * w + self.c_Ns_m * vw)[:, None])

    @classmethod
    def concat(cls, parts) -> Anchors:
        parts = [p for p in parts if p is not None]
        return cls(np.concatenate([p.dofs for p in parts]).reshape(-1, 2),
                   np.concatenate([p.coeffs for p in parts]).reshape(-1, 2),
                   np.concatenate([p.k_N_m for p in parts]), np.concatenate([p.c_Ns_m for p in parts]),
                   np.concatenate([p.axis for p in parts]).astype(int), [x for p in parts for x in p.labels])


def _anchor_list():
    return {"dofs": [], "coeffs": [], "k": [], "c": [], "axis": [], "labels": []}


def _anchor(a, dof, k, c, label, axis=2, dof2=None, coeff2=0.0):
    a["dofs"].append((dof, dof if dof2 is None else dof2))
    a["coeffs"].append((1.0, coeff2))
    a["k"].append(k)
    a["c"].append(c)
    a["axis"].append(axis)
    a["labels"].append(label)


def build_vertical(layout: Layout, track, ballast_kind: list[str], sleeper_kind: list[str] | None = None,
                   subgrade_kind: list[str] | None = None, interface=(0.0, 0.0)) -> Subsystem:
    """Assemble the vertical subsystem from the ``track`` config.

    Per sleeper: ``sleeper_kind`` rigid (z and roll DOFs) or fdm (no DOFs: the rail seats are anchored to the
    FDM sleeper's seat patches, the ballast blocks to its bottom); ``subgrade_kind`` lumped (spring to the
    ground) or fdm (the blocks are anchored to the FDM subgrade's patch by the ``interface`` spring-damper).
    """
    n_sl = layout.n_sleepers
    sleeper_kind = sleeper_kind or ["rigid"] * n_sl
    subgrade_kind = subgrade_kind or ["lumped"] * n_sl
    lumped_ballast = np.array([k == "lumped" for k in ballast_kind])
    rigid = np.array([k == "rigid" for k in sleeper_kind])
    start, seat, n = _number(layout, 4, 2 * rigid + 2 * lumped_ballast)
    rail = np.stack([np.column_stack([start + 2 * r, start + 2 * r + 1]) for r in range(2)])
    zs, roll = np.where(rigid, seat, -1), np.where(rigid, seat + 1, -1)
    blocks = np.full((2, n_sl), -1)
    first_block = seat + 2 * rigid
    blocks[0, lumped_ballast] = first_block[lumped_ballast]
    blocks[1, lumped_ballast] = first_block[lumped_ballast] + 1
    b, lumped, anchors = SparseBuilder(n), [], _anchor_list()
    sec_v, _ = rail_sections(track.rail)
    _rail_block(b, layout, rail, sec_v, lumped)
    f, s, bl, sg = track.fastener, track.sleeper, track.ballast, track.subgrade
    seats = rail[:, layout.seat_node(np.arange(n_sl)), 0]
    for r in range(2):
        y = RAIL_Y_SIGN[r] * track.rail.half_spacing_m
        b.spring(np.column_stack([seats[r, rigid], zs[rigid], roll[rigid]]), [1.0, -1.0, -y], f.kz_N_m, f.cz_Ns_m)
        for j in np.flatnonzero(~rigid):
            _anchor(anchors, seats[r, j], f.kz_N_m, f.cz_Ns_m, ("seat", j, r))
    b.diagonal("M", zs[rigid], s.mass_kg)
    b.diagonal("M", roll[rigid], s.roll_inertia_kg_m2)
    fdm_sub = np.array([k == "fdm" for k in subgrade_kind])
    for side in range(2):
        ok = lumped_ballast
        y = RAIL_Y_SIGN[side] * s.support_half_distance_m
        on_rigid = ok & rigid
        b.spring(np.column_stack([zs[on_rigid], roll[on_rigid], blocks[side, on_rigid]]), [1.0, y, -1.0],
                 bl.kz_N_m, bl.cz_Ns_m)
        for j in np.flatnonzero(ok & ~rigid):
            _anchor(anchors, blocks[side, j], bl.kz_N_m, bl.cz_Ns_m, ("bottom", j, side))
        b.diagonal("M", blocks[side, ok], bl.block_mass_kg)
        to_ground = ok & ~fdm_sub
        b.diagonal("K", blocks[side, to_ground], sg.kz_N_m)
        b.diagonal("C", blocks[side, to_ground], sg.cz_Ns_m)
        for j in np.flatnonzero(ok & fdm_sub):
            _anchor(anchors, blocks[side, j], interface[0], interface[1], ("subgrade", j, side))
        pair = ok[:-1] & ok[1:]
        b.spring(np.column_stack([blocks[side, :-1][pair], blocks[side, 1:][pair]]), [1.0, -1.0],
                 bl.shear_k_N_m, bl.shear_c_Ns_m)
    anc = Anchors.from_list(anchors)
    anc.add_to(b)
    sub = _finish("vertical", b, lumped, rail, sec_v.phi(layout.element_length_m), {"z": zs, "roll": roll},
                  blocks, track.ends, layout, [rail[r, :, i] for r in range(2) for i in range(2)])
    sub.anchors = anc
    return sub


def build_lateral(layout: Layout, track, ballast_kind: list[str] | None = None,
                  sleeper_kind: list[str] | None = None) -> Subsystem:
    """Assemble the lateral–torsional subsystem from the ``track`` config.

    Sleepers with ``ballast: dem`` get no lateral ballast spring (the DEM reaction replaces it). FDM sleepers
    have no lateral DOF here: the lateral fasteners are anchored to their rail-seat patches (the lateral
    ballast resistance acts on the FDM body's bottom).
    """
    rigid = np.array([k == "rigid" for k in (sleeper_kind or ["rigid"] * layout.n_sleepers)])
    start, seat, n = _number(layout, 6, rigid.astype(int))
    rail = np.stack([np.column_stack([start + 3 * r, start + 3 * r + 1, start + 3 * r + 2]) for r in range(2)])
    ys = np.where(rigid, seat, -1)
    b, lumped, anchors = SparseBuilder(n), [], _anchor_list()
    _, sec_l = rail_sections(track.rail)
    _rail_block(b, layout, rail[:, :, :2], sec_l, lumped)
    rl = track.rail
    kt, mt = bar_matrices(rl.GJ_Nm2, rl.torsional_inertia_kg_m, layout.element_length_m)
    for r in range(2):
        el = np.column_stack([rail[r, :-1, 2], rail[r, 1:, 2]])
        b.add("K", el, kt)
        b.add("M", el, mt)
        lumped.append((el, np.diag(mt.sum(axis=1))))
    f, s = track.fastener, track.sleeper
    seat_nodes = layout.seat_node(np.arange(layout.n_sleepers))
    aa = rl.foot_below_shear_centre_m
    for r in range(2):
        v, ph = rail[r, seat_nodes, 0], rail[r, seat_nodes, 2]
        b.spring(np.column_stack([v[rigid], ys[rigid], ph[rigid]]), [1.0, -1.0, -aa], f.ky_N_m, f.cy_Ns_m)
        for j in np.flatnonzero(~rigid):
            _anchor(anchors, v[j], f.ky_N_m, f.cy_Ns_m, ("seat_y", j, r), axis=1, dof2=ph[j], coeff2=-aa)
        b.diagonal("K", ph, f.kz_N_m * rl.pad_half_width_m**2)
        b.diagonal("C", ph, f.cz_Ns_m * rl.pad_half_width_m**2)
    b.diagonal("M", ys[rigid], s.mass_kg)
    on_ballast = rigid & np.array([k != "dem" for k in (ballast_kind or ["lumped"] * layout.n_sleepers)])
    b.diagonal("K", ys[on_ballast], s.lateral_k_N_m)
    b.diagonal("C", ys[on_ballast], s.lateral_c_Ns_m)
    anc = Anchors.from_list(anchors)
    anc.add_to(b)
    sub = _finish("lateral", b, lumped, rail, sec_l.phi(layout.element_length_m), {"y": ys}, None,
                  track.ends, layout, [rail[r, :, i] for r in range(2) for i in range(3)])
    sub.anchors = anc
    return sub
