"""Toy problems of the coupling numerics (cosim.core), with known answers.

Two participants exchange data through linear maps, so the coupled fixed point, the convergence rate of
constant relaxation and the behaviour of Aitken's method are known in closed form.
"""

from __future__ import annotations

import numpy as np
import pytest

from cosim.core.acceleration import AitkenRelaxation, ConstantRelaxation
from cosim.core.convergence import AbsoluteMeasure
from cosim.core.coupling import ExplicitScheme, ImplicitScheme
from cosim.core.exchange import Exchange, exchange_problems
from cosim.core.participant import Participant
from cosim.errors import ConfigError


class Linear(Participant):
    """``out = M @ inp + b`` evaluated in each step (no dynamics): a participant of a linear fixed point."""

    def __init__(self, name, inp, out, M, b):
        super().__init__(name)
        self.input_names, self.output_names = (inp,), (out,)
        self.M, self.b = np.atleast_2d(M).astype(float), np.atleast_1d(b).astype(float)
        self.x = np.zeros(len(self.b))
        self.y = self.b.copy()

    def _set_inputs(self, inputs):
        self.x = np.array(inputs[self.input_names[0]], dtype=float)

    def _advance(self, dt_s):
        self.y = self.M @ self.x + self.b

    def _get_outputs(self):
        return {self.output_names[0]: self.y.copy()}

    def _save_state(self):
        return self.x.copy(), self.y.copy()

    def _restore_state(self, state):
        self.x, self.y = state[0].copy(), state[1].copy()


class Spy(AitkenRelaxation):
    """Aitken that records the residual norm and factor of every update."""

    def start(self):
        super().start()
        self.log = []

    def update(self, x, r):
        out = super().update(x, r)
        self.log.append((float(np.abs(r).max()), self._w))
        return out


def pair(a, b, c, d):
    """A: ``y = a x + b``; B: ``x = c y + d``. Fixed point ``x* = (c b + d) / (1 - c a)``."""
    A = Linear("A", "x", "y", a, b)
    B = Linear("B", "y", "x", c, d)
    forward = Exchange("A", "y", "B", "y")
    back = Exchange("B", "x", "A", "x")
    return [A, B], [forward, back], back


def solve(relax, a=0.5, b=1.0, c=-0.8, d=2.0, tol=1e-10, n=200):
    parts, ex, back = pair(a, b, c, d)
    s = ImplicitScheme(parts, ex, [back], relax, tol, n)
    s.initialize()
    info = s.step(1.0)
    return parts, info


def test_implicit_converges_to_the_known_fixed_point():
    a, b, c, d = 0.5, 1.0, -0.8, 2.0
    x_star = (c * b + d) / (1 - c * a)
    (A, B), info = solve(ConstantRelaxation(0.5))
    assert info.converged
    assert abs(B.get_outputs()["x"][0] - x_star) < 1e-9
    assert abs(A.get_outputs()["y"][0] - (a * x_star + b)) < 1e-9


def test_constant_relaxation_contracts_at_the_linear_rate():
    # x_{k+1} = x_k + w (g(x_k) - x_k) with g(x) = c (a x + b) + d: the error shrinks by |1 - w (1 - c a)| per
    # iteration, so the iterations to reach the tolerance are known to within one.
    a, c, w, tol = 0.5, -0.8, 0.5, 1e-10
    rate = abs(1 - w * (1 - c * a))
    (A, B), info = solve(ConstantRelaxation(w), a=a, c=c, tol=tol)
    x_star = (c * 1.0 + 2.0) / (1 - c * a)
    e0 = abs((c * (a * 2.0 + 1.0) + 2.0) - 2.0)  # first residual g(x0) - x0, x0 = B's initial output d = 2
    expected = 1 + int(np.ceil(np.log(tol / e0) / np.log(rate)))
    assert abs(info.iterations - expected) <= 1
    assert abs(B.get_outputs()["x"][0] - x_star) < 1e-9


def test_aitken_is_the_secant_method_exact_on_a_scalar_linear_map():
    # For a scalar linear g, Aitken's factor after the first update is the exact secant step: the second update
    # lands on the fixed point and the third pass measures a residual of round-off.
    a, b, c, d = 0.5, 1.0, -0.8, 2.0
    x_star = (c * b + d) / (1 - c * a)
    spy = Spy(0.35)
    (A, B), info = solve(spy, a, b, c, d)
    assert info.iterations == 3
    assert abs(B.get_outputs()["x"][0] - x_star) < 1e-12
    assert spy.log[1][1] == pytest.approx(1 / (1 - c * a), rel=1e-12)  # the optimal factor 1 / (1 - g')


def test_aitken_beats_constant_relaxation():
    _, it_c = solve(ConstantRelaxation(0.35))
    _, it_a = solve(AitkenRelaxation(0.35))
    assert it_a.iterations < it_c.iterations


class Unscaled(ImplicitScheme):
    """Aitken's dot products across the raw data (what the scheme did before the scaling)."""

    def _scale(self, shapes):
        return None


def force_and_torque(torque_unit, scheme=ImplicitScheme):
    """Two decoupled fixed points, a force (N) and a torque in N m (``torque_unit=1``) or N mm (``1e3``), iterated
    together (one Aitken factor for both); the torque's tolerance is given in its unit."""
    F = Linear("F", "force_in", "force_N", [[0.6]], [1.0e3])
    T = Linear("T", "torque_in", "torque_Nm", [[-0.7]], [torque_unit * 5.0e2])
    ex = [Exchange("F", "force_N", "F", "force_in"), Exchange("T", "torque_Nm", "T", "torque_in")]
    measures = [AbsoluteMeasure(1e-6, "N"), AbsoluteMeasure(1e-5 * torque_unit, "N m")]
    s = scheme([F, T], ex, ex, AitkenRelaxation(0.35), measures, 200)
    s.initialize()
    info = s.step(1.0)
    assert info.converged
    return info.iterations, F.get_outputs()["force_N"][0], T.get_outputs()["torque_Nm"][0] / torque_unit


def test_aitken_scaled_is_independent_of_the_units():
    # With each quantity's residual in units of its tolerance (preCICE's preconditioner), the same problem in
    # N m or in N mm (tolerance alike) takes the same iterations to the same fixed point (2500, 294.1);
    # unscaled, the N mm entries weigh a million times more in Aitken's dot products and the path changes.
    i1, f1, t1 = force_and_torque(1.0)
    i2, f2, t2 = force_and_torque(1.0e3)
    assert i1 == i2
    assert f1 == pytest.approx(1.0e3 / 0.4, rel=1e-9) and f2 == pytest.approx(f1, rel=1e-9)
    assert t1 == pytest.approx(5.0e2 / 1.7, rel=1e-7) and t2 == pytest.approx(t1, rel=1e-7)
    assert force_and_torque(1.0, Unscaled)[0] != force_and_torque(1.0e3, Unscaled)[0]


def test_each_quantity_has_its_own_tolerance():
    # The force converges to its 1 N at once, the torque (1e-9 N m) needs more passes: the step is converged only
    # when both are, and each residual is reported in its own units.
    F = Linear("F", "force_in", "force_N", [[0.5]], [100.0])
    T = Linear("T", "torque_in", "torque_Nm", [[0.5]], [100.0])
    ex = [Exchange("F", "force_N", "F", "force_in"), Exchange("T", "torque_Nm", "T", "torque_in")]
    loose = ImplicitScheme([F, T], ex, ex, ConstantRelaxation(1.0), [AbsoluteMeasure(1e3, "N"),
                                                                        AbsoluteMeasure(1e3, "N m")], 100)
    loose.initialize()
    assert loose.step(1.0).iterations == 1
    F2 = Linear("F", "force_in", "force_N", [[0.5]], [100.0])
    T2 = Linear("T", "torque_in", "torque_Nm", [[0.5]], [100.0])
    mixed = ImplicitScheme([F2, T2], ex, ex, ConstantRelaxation(1.0), [AbsoluteMeasure(1e3, "N"),
                                                                         AbsoluteMeasure(1e-9, "N m")], 100)
    mixed.initialize()
    info = mixed.step(1.0)
    assert info.converged and info.iterations > 20
    assert info.residuals[1] <= 1e-9 and info.residual <= 1.0
    assert T2.get_outputs()["torque_Nm"][0] == pytest.approx(200.0, abs=1e-8)


def test_explicit_scheme_lags_backward_data_by_one_step():
    (A, B), ex, _ = pair(0.5, 1.0, -0.8, 2.0)
    s = ExplicitScheme([A, B], ex)
    s.initialize()
    x0 = B.get_outputs()["x"][0]
    s.step(1.0)
    # A used B's output of the previous step; B used A's output of this step
    assert A.get_outputs()["y"][0] == pytest.approx(0.5 * x0 + 1.0)
    assert B.get_outputs()["x"][0] == pytest.approx(-0.8 * A.get_outputs()["y"][0] + 2.0)


def test_wiring_errors_are_all_collected_when_the_scheme_is_built():
    (A, B), ex, back = pair(0.5, 1.0, -0.8, 2.0)
    wrong = [Exchange("A", "why", "B", "y"), Exchange("B", "x", "A", "ex"), Exchange("C", "x", "A", "x")]
    stray = Exchange("B", "x", "B", "y")
    problems = exchange_problems([A, B], wrong, [stray])
    assert len(problems) == 4
    text = "\n".join(map(str, problems))
    assert "an output of A: y" in text and "an input of A: x" in text and "a participant" in text
    assert "one of the scene's exchanges" in text
    with pytest.raises(ConfigError) as exc:
        ExplicitScheme([A, B], wrong)
    assert len(exc.value.problems) == 3


@pytest.mark.parametrize("omega", [0.0, -0.1, 1.5])
def test_relaxation_factor_is_checked(omega):
    with pytest.raises(ValueError, match="omega"):
        AitkenRelaxation(omega)


def test_tolerance_is_checked():
    with pytest.raises(ValueError, match="tolerance"):
        AbsoluteMeasure(0.0, "N")
