"""FDM participants inside cosim's coupling schemes."""

import numpy as np
import pytest

from cosim.core.acceleration import AitkenRelaxation
from cosim.core.coupling import Exchange, ExplicitScheme, ImplicitScheme
from cosim.core.participant import Participant
from cosim.models.fdm_bodies.participant import FdmSleeperParticipant

K_PA_M, C_PA_S_M, F_N = 1e8, 2e5, 5e4


class SpringBed(Participant):
    """Test-local ballast: per strip force -k A u - c A v on the sleeper bottom (stateless)."""

    input_names = ("bottom_displacement_m", "bottom_velocity_m_s")
    output_names = ("bottom_force_N",)

    def __init__(self, areas_m2):
        super().__init__("bed")
        self.areas = np.asarray(areas_m2)[:, None]
        self.u = self.v = np.zeros((len(areas_m2), 3))

    def _set_inputs(self, inputs):
        self.u = np.asarray(inputs.get("bottom_displacement_m", self.u))
        self.v = np.asarray(inputs.get("bottom_velocity_m_s", self.v))

    def _advance(self, dt_s):
        pass

    def _get_outputs(self):
        return {"bottom_force_N": -(K_PA_M * self.u + C_PA_S_M * self.v) * self.areas}

    def _save_state(self):
        return (self.u.copy(), self.v.copy())

    def _restore_state(self, state):
        self.u, self.v = (a.copy() for a in state)


def build(scheme):
    sleeper = FdmSleeperParticipant("sleeper", spacing_m=0.05, alpha_damping_1_s=300.0)
    areas = [sleeper.body.solver.patches[n].area_m2 for n in sleeper.body.groups["bottom"]]
    bed = SpringBed(areas)
    ex = [Exchange("bed", "bottom_force_N", "sleeper", "bottom_force_N"),
          Exchange("sleeper", "bottom_displacement_m", "bed", "bottom_displacement_m"),
          Exchange("sleeper", "bottom_velocity_m_s", "bed", "bottom_velocity_m_s")]
    if scheme == "explicit":
        s = ExplicitScheme([sleeper, bed], ex)
    else:
        s = ImplicitScheme([sleeper, bed], ex, [ex[0]], AitkenRelaxation(0.35), tolerance=100.0, max_iterations=20)
    s.initialize()
    sleeper.set_inputs({"rail_seat_force_N": np.array([[0.0, 0.0, -F_N]] * 2)})
    return s, sleeper, np.array(areas)


@pytest.mark.parametrize("scheme", ["explicit", "implicit"])
def test_sleeper_on_coupled_spring_bed_settles_to_the_static_value(scheme):
    # Static equilibrium of the sleeper on a coupled Winkler bed: the
    # area-weighted mean settlement is 2F/(k L W) exactly; 1 % covers the
    # residual motion after 0.04 s (damped) and the coupling lag.
    s, sleeper, areas = build(scheme)
    infos = [s.step(1e-4) for _ in range(400)]
    uz = sleeper.get_outputs()["bottom_displacement_m"][:, 2]
    assert np.sum(uz * areas) / areas.sum() == pytest.approx(-2 * F_N / (K_PA_M * 2.6 * 0.3), rel=0.01)
    assert all(i.converged for i in infos)
    if scheme == "implicit":
        assert max(i.iterations for i in infos) > 1  # the restore/re-run path was exercised
