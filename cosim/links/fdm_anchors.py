"""FDM continua in a scene: ``sleeper: fdm`` and ``subgrade: fdm`` zones.

The track anchors its DOFs to points of the FDM bodies with its own
spring-dampers (see :class:`cosim.models.track.assembly.Anchors`): rail seats to the
FDM sleeper's seat patches (the fastener), ballast blocks to the FDM sleeper's
bottom strips (the sleeper-ballast spring), ballast blocks to the FDM
subgrade's top patches (an interface spring-damper). :class:`FdmZone` maps the
anchors to the bodies' patches (patch-mean motion in, the spring forces out,
spread with the same weights) and re-evaluates the springs in every FDM
sub-step. Vertically: fasteners, sleeper-ballast springs and the subgrade
interface. Laterally (when the scene loads the track laterally): the lateral
fasteners to the FDM rail seats. The lateral ballast resistance under lumped
FDM sleepers and the DEM bed under an FDM sleeper act on the bottom strips
through :class:`cosim.links.fdm_sleeper_bottom.SleeperBottom`.
"""

from __future__ import annotations

import numpy as np

from ..config.schema import Key, ListOf, Section
from ..core.coupling import Exchange
from ..core.participant import Participant
from ..errors import ConfigError, Problem
from .fdm_sleeper_bottom import DEM_KINEMATICS, SleeperBottom, patch_operator

F = float
POS = {"min": 0.0, "min_open": True}

LAYER = Section("layer", (
    Key("thickness_m", F, unit="m", doc="layer thickness (the last layer extends to the bottom)", **POS),
    Key("E_Pa", F, unit="Pa", doc="Young's modulus", **POS),
    Key("nu", F, unit="-", doc="Poisson's ratio", min=-1.0, max=0.5, min_open=True, max_open=True),
    Key("rho_kg_m3", F, unit="kg/m^3", doc="density", **POS),
), doc="a subgrade layer, top to bottom")

_BODY_KEYS = (
    Key("alpha_damping_1_s", F, 0.0, "1/s", min=0.0, doc="mass-proportional damping"),
    Key("f_max_Hz", F, None, "Hz", nullable=True, **POS,
        doc="highest frequency to resolve: refused below 5, warned below 10 points per wavelength"),
)

FDM_SECTION = Section("fdm", optional=True, doc="finite-difference sleepers and subgrade", keys=(
    Section("sleeper", (
        Key("width_m", F, 0.3, "m", **POS, doc="sleeper width along the track"),
        Key("height_m", F, 0.2, "m", **POS, doc="sleeper height"),
        Key("spacing_m", F, 0.05, "m", **POS, doc="FDM cell size"),
        Key("E_Pa", F, 3.6e10, "Pa", **POS, doc="prestressed concrete modulus"),
        Key("nu", F, 0.2, "-", min=-1.0, max=0.5, min_open=True, max_open=True, doc="Poisson's ratio"),
        Key("rho_kg_m3", F, 2500.0, "kg/m^3", **POS, doc="density"),
        Key("n_bottom_strips", int, 5, "-", min=1, doc="lateral strips of the bottom face"),
        *_BODY_KEYS,
    ), doc="FDM concrete sleeper (length = track.sleeper.length_m)"),
    Section("subgrade", (
        Key("width_m", F, 8.0, "m", **POS, doc="block width across the track"),
        Key("depth_m", F, 6.0, "m", **POS, doc="block depth"),
        Key("spacing_m", F, 0.25, "m", **POS, doc="FDM cell size"),
        Key("margin_m", F, 3.0, "m", min=0.0, doc="block length beyond the zone at each end"),
        Key("patch_width_m", F, 3.0, "m", **POS, doc="lateral size of each sleeper's loading patch"),
        ListOf("layers", LAYER, min_len=1, default=[
            {"thickness_m": 3.0, "E_Pa": 1.5e8, "nu": 0.3, "rho_kg_m3": 1950.0},
            {"thickness_m": 1.0, "E_Pa": 8.0e7, "nu": 0.35, "rho_kg_m3": 1850.0}],
            doc="embankment over natural ground, top to bottom"),
        Key("interface_k_N_m", F, 6.5e8, "N/m", **POS, doc="ballast block-subgrade interface stiffness"),
        Key("interface_c_Ns_m", F, 0.0, "N s/m", min=0.0, doc="interface damping"),
        *_BODY_KEYS,
    ), doc="FDM subgrade block under the subgrade: fdm sleepers (viscoelastic sides and bottom)"),
))


def fdm_problems(r: dict) -> list[Problem]:
    """Scene-level FDM checks: contiguous subgrade zone that fits under the track, valid bodies."""
    zones = r["track"]["zones"]
    sub = [k for z in zones for k in [z["subgrade"]] * z["sleepers"]]
    slp = [k for z in zones for k in [z["sleeper"]] * z["sleepers"]]
    if "fdm" not in sub and "fdm" not in slp:
        return []
    out = []
    idx = np.flatnonzero(np.array(sub) == "fdm")
    if len(idx) and np.any(np.diff(idx) != 1):
        out.append(Problem("track.zones", "subgrade: fdm in separate ranges", "one contiguous range of sleepers"))
    if len(idx):
        a, s = r["track"]["sleeper_spacing_m"], r["fdm"]["subgrade"]
        x0, x1 = idx[0] * a - s["margin_m"], (idx[-1] + 1) * a + s["margin_m"]
        if x0 < 0 or x1 > len(sub) * a:
            out.append(Problem("fdm.subgrade.margin_m", s["margin_m"],
                               f"the block ({x0:g} to {x1:g} m) must fit under the track (0 to {len(sub) * a:g} m): "
                               "reduce the margin or move the zone"))
    try:
        build_bodies(r, probe=True)
    except ConfigError as exc:
        out += exc.problems
    return out


def _bodies_kwargs(r: dict):
    zones = r["track"]["zones"]
    slp = [k for z in zones for k in [z["sleeper"]] * z["sleepers"]]
    sub = [k for z in zones for k in [z["subgrade"]] * z["sleepers"]]
    a = r["track"]["sleeper_spacing_m"]
    s, g = r["fdm"]["sleeper"], r["fdm"]["subgrade"]
    n_fdm = slp.count("fdm")
    sleeper = None if not n_fdm else dict(
        length_m=r["track"]["sleeper"]["length_m"], width_m=s["width_m"], height_m=s["height_m"],
        spacing_m=s["spacing_m"], E_Pa=s["E_Pa"], nu=s["nu"], rho_kg_m3=s["rho_kg_m3"],
        rail_seat_half_spacing_m=r["track"]["rail"]["half_spacing_m"], n_bottom_strips=s["n_bottom_strips"],
        alpha_damping_1_s=s["alpha_damping_1_s"], f_max_Hz=s["f_max_Hz"], n_sleepers=n_fdm)
    idx = np.flatnonzero(np.array(sub) == "fdm")
    subgrade = None if not len(idx) else dict(
        x_range_m=(idx[0] * a - g["margin_m"], (idx[-1] + 1) * a + g["margin_m"]), width_m=g["width_m"],
        depth_m=g["depth_m"], spacing_m=g["spacing_m"], layers=[dict(x) for x in g["layers"]],
        sleeper_x_m=tuple((idx + 0.5) * a), patch_size_m=(a, g["patch_width_m"]),
        alpha_damping_1_s=g["alpha_damping_1_s"], f_max_Hz=g["f_max_Hz"])
    return sleeper, subgrade


def build_bodies(r: dict, probe: bool = False):
    """The FDM participants of a resolved scene; FDM input errors become :class:`ConfigError` (fdm.* keys)."""
    from fdm import FdmInputError

    from ..models.fdm_bodies.participant import FdmSleeperParticipant, FdmSubgradeParticipant

    sk, gk = _bodies_kwargs(r)
    out, problems = [], []
    for kind, kw, cls in (("sleeper", sk, FdmSleeperParticipant), ("subgrade", gk, FdmSubgradeParticipant)):
        if kw is None:
            continue
        if probe:  # validate cheaply: a one-sleeper / coarse copy is enough to check the inputs
            kw = dict(kw, n_sleepers=1) if kind == "sleeper" else kw
        try:
            out.append(cls(f"fdm_{kind}", **kw))
        except FdmInputError as exc:
            problems += [Problem(f"fdm.{kind}.{k}", v, a) for k, v, a in exc.problems]
    if problems:
        raise ConfigError(problems)
    return out


class FdmZone(Participant):
    """The FDM bodies of a scene, anchored to the track.

    Inputs ``anchor_u_m``, ``anchor_v_m_s`` (n_anchors,): the track-side ends of the anchor springs at the end of
    the step. In every FDM sub-step the spring forces are re-evaluated against the bodies' current patch motion,
    ``f = k (u - w) + c (v - w')``, so the stiff springs on the light FDM patches stay stable (the track holds
    the same springs implicitly in its stiffness matrix). Outputs ``anchor_z_m``, ``anchor_vz_m_s``: the bodies'
    ends of the springs; ``anchor_force_N``: the spring forces on the bodies (up +), mean over the step.

    Parameters
    ----------
    anchors : cosim.models.track.assembly.Anchors
    parts : list of (body, group, kind)
        FDM bodies and the patch group each anchor kind attaches to.
    fdm_sleepers, fdm_subgrade : ndarray of int
        Track sleeper indices with FDM sleepers / FDM subgrade patches.
    strip_y_m : ndarray
        Lateral centres of the FDM sleeper's bottom strips.
    """

    input_names = ("anchor_u_m", "anchor_v_m_s", "dem_reaction_N", "dem_reaction_torque_Nm")
    output_names = ("anchor_z_m", "anchor_vz_m_s", "anchor_force_N", *DEM_KINEMATICS)

    def __init__(self, anchors, parts, fdm_sleepers, fdm_subgrade, strip_y_m, bottom=None, name="fdm"):
        super().__init__(name)
        self.bottom = bottom
        self.k, self.c = anchors.k_N_m, anchors.c_Ns_m
        self.n = len(anchors)
        ks = {j: i for i, j in enumerate(fdm_sleepers)}
        kp = {j: i for i, j in enumerate(fdm_subgrade)}
        side = np.stack([np.where(strip_y_m > 1e-9, 1.0, np.where(strip_y_m < -1e-9, 0.0, 0.5)),
                         np.where(strip_y_m < -1e-9, 1.0, np.where(strip_y_m > 1e-9, 0.0, 0.5))])
        side /= side.sum(axis=1, keepdims=True)
        ns = len(strip_y_m)
        self.parts = []  # (body, [(group, W)]) with W (n_anchors, n_patches of the group)
        for body, groups in parts:
            entries = []
            for group, kind, axis in groups:
                W = np.zeros((self.n, len(body.groups[group])))
                for i, (kd, j, r) in enumerate(anchors.labels):
                    if kd != kind:
                        continue
                    if kind in ("seat", "seat_y"):
                        W[i, 2 * ks[j] + r] = 1.0
                    elif kind == "bottom":
                        W[i, ks[j] * ns:(ks[j] + 1) * ns] = side[r]
                    else:
                        W[i, kp[j]] = 1.0
                if W.any():
                    entries.append((group, W, patch_operator(body, group), axis))
            self.parts.append((body, entries))
        self.u, self.v = np.zeros(self.n), np.zeros(self.n)
        self.mean_force = np.zeros(self.n)
        self.substeps = 0

    def _set_inputs(self, inputs):
        if "anchor_u_m" in inputs:
            self.u = np.array(inputs["anchor_u_m"], dtype=float)
        if "anchor_v_m_s" in inputs:
            self.v = np.array(inputs["anchor_v_m_s"], dtype=float)
        if self.bottom is not None:
            self.bottom.set_reaction(inputs.get("dem_reaction_N"), inputs.get("dem_reaction_torque_Nm"))

    def _body_ends(self, body, entries):
        """Anchor-end vertical displacement and velocity on one body (patch means through sparse operators)."""
        w, vw = np.zeros(self.n), np.zeros(self.n)
        for _group, W, (face, P), axis in entries:
            w += W @ (P @ body.solver._face_u[face][axis].ravel())
            vw += W @ (P @ body.solver.face_cell_velocity(face)[axis].ravel())
        return w, vw

    def _advance(self, dt_s):
        total = np.zeros(self.n)
        for body, entries in self.parts:
            n_sub = max(1, int(np.ceil(dt_s / body.solver.stable_dt - 1e-9)))
            h = dt_s / n_sub
            for _ in range(n_sub):
                w, vw = self._body_ends(body, entries)
                f = self.k * (self.u - w) + self.c * (self.v - vw)
                forces = {}
                for group, W, _, axis in entries:
                    forces.setdefault(group, np.zeros((W.shape[1], 3)))[:, axis] += W.T @ f
                    total += (W.sum(axis=1) > 0) * f / n_sub
                if self.bottom is not None and body is self.bottom.body:
                    bf = self.bottom.forces()
                    forces["bottom"] = forces.get("bottom", 0.0) + bf
                for group, force in forces.items():
                    body.set_forces(group, force)
                body.solver.step(h)
            self.substeps += n_sub
        self.mean_force = total

    def _get_outputs(self):
        w, vw = np.zeros(self.n), np.zeros(self.n)
        for body, entries in self.parts:
            a, b = self._body_ends(body, entries)
            w, vw = w + a, vw + b
        out = {"anchor_z_m": w, "anchor_vz_m_s": vw, "anchor_force_N": self.mean_force.copy()}
        if self.bottom is not None and self.bottom.n_dem:
            out.update(self.bottom.kinematics())
        return out

    def _save_state(self):
        return [body.solver.save_state() for body, _ in self.parts], self.u.copy(), self.v.copy()

    def _restore_state(self, state):
        bodies, u, v = state
        self.u, self.v = u.copy(), v.copy()
        for (body, _), st in zip(self.parts, bodies, strict=True):
            body.solver.restore_state(st)

    def _state_arrays(self):
        return tuple(a for body, _ in self.parts for a in body.solver.state_arrays())


def make_fdm(scene, track):
    """The FDM zone participant (sleeper and/or subgrade bodies) and its exchanges with the track."""
    r = scene.resolved
    if r.get("fdm") is None:
        return [], []
    bodies = {p.name: p.body for p in build_bodies(r)}
    parts = []
    if "fdm_sleeper" in bodies:
        parts.append((bodies["fdm_sleeper"], [("rail_seats", "seat", 2), ("rail_seats", "seat_y", 1),
                                              ("bottom", "bottom", 2)]))
    if "fdm_subgrade" in bodies:
        parts.append((bodies["fdm_subgrade"], [("sleepers", "subgrade", 2)]))
    slp = np.array(scene.zone_of_sleeper("sleeper"))
    sub = np.array(scene.zone_of_sleeper("subgrade"))
    strip_y = bodies["fdm_sleeper"].bottom_strip_y_m if "fdm_sleeper" in bodies else np.zeros(1)
    bottom = None
    if "fdm_sleeper" in bodies:
        ts = scene.cfg.track.sleeper
        on_dem = np.array(scene.zone_of_sleeper("ballast"))[slp == "fdm"] == "dem"
        bottom = SleeperBottom(bodies["fdm_sleeper"], on_dem, strip_y, ts.lateral_k_N_m, ts.lateral_c_Ns_m,
                               r["fdm"]["sleeper"]["height_m"])
    zone = FdmZone(track.anchors, parts, np.flatnonzero(slp == "fdm"), np.flatnonzero(sub == "fdm"), strip_y,
                   bottom)
    ex = [Exchange("track", k, "fdm", k) for k in ("anchor_u_m", "anchor_v_m_s")]
    ex += [Exchange("fdm", k, "track", k) for k in ("anchor_z_m", "anchor_vz_m_s")]
    return [zone], ex
