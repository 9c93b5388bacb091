"""Sliding-mode robust term and its effect on an adaptive loop with a disturbance."""

from __future__ import annotations

import numpy as np
import pytest

from _control_helpers import run_sampled, sinusoid_reference
from regressor_ctrl.control import AdaptationOptions, AdaptiveController, SlidingModeTerm
from regressor_ctrl.exceptions import InvalidInputError, ShapeError
from regressor_ctrl.models.mit_arm import DRAWING_PARAMETERS, PaperArmModel


def test_sign_and_boundary_layer_values():
    s = np.array([-0.2, 0.0, 0.05, 3.0])
    np.testing.assert_array_equal(SlidingModeTerm(2.0)(s), [2.0, 0.0, -2.0, -2.0])
    sat = SlidingModeTerm([1.0, 1.0, 1.0, 0.5], boundary_layer=0.1)(s)
    np.testing.assert_allclose(sat, [1.0, 0.0, -0.5, -0.5])
    # per-joint layers, 0 meaning sgn on that joint
    mixed = SlidingModeTerm(1.0, boundary_layer=[0.0, 0.1, 0.1, 0.0])(s)
    np.testing.assert_allclose(mixed, [1.0, 0.0, -0.5, -1.0])


@pytest.mark.parametrize(
    ("kwargs", "exc", "match"),
    [
        ({"eta": -1.0}, InvalidInputError, "eta"),
        ({"eta": [1.0, np.nan]}, InvalidInputError, "eta"),
        ({"eta": 1.0, "boundary_layer": -0.1}, InvalidInputError, "boundary_layer"),
        ({"eta": [1.0, 2.0], "boundary_layer": [0.1, 0.1, 0.1]}, ShapeError, "disagree"),
        ({"eta": [[1.0]]}, ShapeError, "eta"),
    ],
)
def test_bad_values_raise(kwargs, exc, match):
    with pytest.raises(exc, match=match):
        SlidingModeTerm(**kwargs)


class _DisturbedPlant:
    """The MIT arm with an unmodelled torque ripple d(t) ~ 0.3 N.m added to the motors."""

    def __init__(self):
        self.m = PaperArmModel(DRAWING_PARAMETERS)
        self.nv = 2

    def forward_dynamics(self, q, v, tau):
        d = np.array([0.3, -0.25]) * np.sign(np.sin(40.0 * q[0]) + 0.1)
        return self.m.forward_dynamics(q, v, tau + d)


def test_robust_term_reduces_the_error_caused_by_a_bounded_disturbance():
    ref = sinusoid_reference([0.8, 2.3], [[0.3], [0.3]], [[2.0], [3.0]])
    errors, s_max = {}, {}
    for name, robust in (("none", None), ("robust", SlidingModeTerm([0.4, 0.3], 0.05))):
        # exact parameters, frozen: the only error source is the disturbance
        ctrl = AdaptiveController(
            PaperArmModel(),
            Lambda=[20.0, 15.0],
            Kd=2.0,
            Gamma=0.2,
            a_hat0=DRAWING_PARAMETERS,
            options=AdaptationOptions(frozen=True),
            robust=robust,
        )
        log = run_sampled(_DisturbedPlant(), ctrl, ref, 3.0, control_rate=1000.0, substeps=2)
        late = log["t"] >= 1.0
        errors[name] = np.abs(log["q"] - log["q_d"])[late].max()
        s_max[name] = np.abs(log["s"][late]).max()
    # Measured after 1 s: max error 0.48 deg without, 0.12 deg with the robust term
    # (eta above the 0.3 / 0.25 N.m disturbance, boundary layer phi = 0.05 rad/s); |s|
    # stays inside the layer (0.034 < 0.05), against 0.15 without. (Pure sgn: 0.033 deg.)
    assert errors["robust"] < 0.5 * errors["none"], errors
    assert s_max["robust"] < 0.05 < s_max["none"]


def test_lyapunov_rate_with_the_robust_term_is_minus_s_kd_s_minus_eta_abs_s():
    # Vdot = -s^T K_D s - sum_i eta_i |s_i| (sgn, no disturbance): an exact identity.
    rng = np.random.default_rng(8)
    plant = PaperArmModel([0.12, 0.03, 0.035, 0.006])
    eta = np.array([0.4, 0.3])
    Gamma = np.diag([0.5, 1.0, 2.0, 0.7])
    ctrl = AdaptiveController(
        PaperArmModel(), [20.0, 15.0], 2.0, Gamma, robust=SlidingModeTerm(eta)
    )
    L = np.diag([20.0, 15.0])
    for _ in range(10):
        q = np.array([0.4, 1.9]) + rng.normal(0, 0.3, 2)
        v, q_d, v_d, a_d = (rng.normal(0, 1.0, 2) for _ in range(4))
        a_hat = rng.normal(0, 0.1, 4)
        s = (v - v_d) + L @ (q - q_d)
        tau, a_dot = ctrl.continuous_law(q, v, q_d, v_d, a_d, a_hat)
        acc = plant.forward_dynamics(q, v, tau)
        H, C = plant.mass_matrix(q), plant.coriolis_matrix(q, v)
        a_t = a_hat - plant.parameters
        vdot = s @ H @ (acc - (a_d - L @ (v - v_d))) + s @ C @ s
        vdot += a_t @ np.linalg.solve(Gamma, a_dot)
        expected = -2.0 * (s @ s) - eta @ np.abs(s)
        assert abs(vdot - expected) < 1e-11 * max(1.0, abs(expected))
