"""PD controller (paper section 4.1)."""

from __future__ import annotations

import numpy as np
import pytest

from _control_helpers import run_sampled
from regressor_ctrl.control import PDController
from regressor_ctrl.exceptions import GainError, InvalidInputError, NonFiniteError, ShapeError
from regressor_ctrl.models.mit_arm import PaperArmModel


def test_torque_is_minus_kd_edot_minus_kp_e():
    pd = PDController(Kp=[40.0, 30.0], Kd=2.0)
    q, v = np.array([0.5, 1.5]), np.array([0.1, -0.2])
    q_d, v_d = np.array([0.4, 1.6]), np.array([0.0, 0.1])
    tau = pd(0.0, q, v, q_d, v_d, np.zeros(2))
    np.testing.assert_allclose(tau, -2.0 * (v - v_d) - np.array([40.0, 30.0]) * (q - q_d))
    pd.reset()  # stateless: reset is allowed and changes nothing
    np.testing.assert_array_equal(pd(0.0, q, v, q_d, v_d, np.zeros(2)), tau)


def test_pd_regulates_the_mit_arm_to_a_setpoint():
    # Horizontal plane, no gravity: PD alone drives a constant setpoint error to zero.
    q_goal = np.deg2rad([70.0, 160.0])

    def setpoint(t):
        return q_goal, np.zeros(2), np.zeros(2)

    log = run_sampled(
        PaperArmModel(),
        PDController(Kp=[40.0, 30.0], Kd=2.0),
        setpoint,
        3.0,
        control_rate=200.0,
        q0=np.deg2rad([20.0, 100.0]),
    )
    err = np.rad2deg(np.abs(log["q"] - q_goal))
    # Measured: 50 / 60 deg initial error, 3e-3 deg after 1 s, 5e-11 deg after 3 s (an
    # ideal plant with no torque limit: the first torques are 35 / 31 N.m).
    assert err[0].min() > 40
    assert err[-1].max() < 1e-6


@pytest.mark.parametrize(
    ("kwargs", "exc", "match"),
    [
        ({"Kp": [[40, 1], [0, 30]], "Kd": 2.0}, GainError, "Kp.*symmetric"),
        ({"Kp": [40, 0.0], "Kd": 2.0}, GainError, "Kp.*positive definite"),
        ({"Kp": [40, 30], "Kd": [[1.0, 3.0], [3.0, 1.0]]}, GainError, "Kd.*positive definite"),
        ({"Kp": 1.0, "Kd": 2.0}, InvalidInputError, "nv="),
        ({"Kp": [1.0, 2.0], "Kd": [1.0, 2.0, 3.0]}, InvalidInputError, "disagree"),
        ({"Kp": [1.0, np.nan], "Kd": 1.0}, GainError, "gain Kp must be finite"),
    ],
)
def test_bad_gains_raise(kwargs, exc, match):
    with pytest.raises(exc, match=match):
        PDController(**kwargs)


def test_scalar_gains_with_nv():
    pd = PDController(Kp=10.0, Kd=1.0, nv=3)
    np.testing.assert_array_equal(pd.Kp, 10.0 * np.eye(3))


def test_bad_measurements_raise():
    pd = PDController(Kp=[40.0, 30.0], Kd=2.0)
    z = np.zeros(2)
    with pytest.raises(ShapeError, match=r"q \(measured\) must have shape \(2,\)"):
        pd(0.0, np.zeros(3), z, z, z, z)
    with pytest.raises(NonFiniteError, match="v_d"):
        pd(0.0, z, z, z, np.array([np.inf, 0.0]), z)
