"""Computed-torque controller with fixed parameters (paper section 4.2)."""

from __future__ import annotations

import numpy as np
import pytest

from _control_helpers import TwoLinkGravityArm
from regressor_ctrl.control import ComputedTorqueController
from regressor_ctrl.exceptions import GainError, NonFiniteError, ShapeError
from regressor_ctrl.models.mit_arm import DRAWING_PARAMETERS, PaperArmModel

K1, K2 = np.array([20.0, 16.0]), np.array([100.0, 64.0])


@pytest.mark.parametrize("model", [PaperArmModel(), TwoLinkGravityArm()])
def test_exact_parameters_give_linear_error_dynamics(model):
    # With pi_hat = pi: e_ddot + k1 e_dot + k2 e = 0 at every state (an identity).
    ctrl = ComputedTorqueController(model, K1, K2)
    rng = np.random.default_rng(0)
    for _ in range(10):
        q = np.array([0.4, 1.9]) + rng.normal(0, 0.3, 2)
        v, q_d, v_d, a_d = (rng.normal(0, 1, 2) for _ in range(4))
        acc = model.forward_dynamics(q, v, ctrl(0.0, q, v, q_d, v_d, a_d))
        e, e_dot = q - q_d, v - v_d
        residual = (acc - a_d) + K1 * e_dot + K2 * e
        assert np.abs(residual).max() < 1e-11 * (1 + np.abs(K2 * e).max())


def test_torque_formula_with_given_parameters():
    # tau = H_hat (a_d - k1 e_dot - k2 e) + C_hat v + g_hat at the drawing parameters
    model = PaperArmModel([0.12, 0.03, 0.035, 0.006])
    ctrl = ComputedTorqueController(model, K1, K2, parameters=DRAWING_PARAMETERS)
    hat = PaperArmModel(DRAWING_PARAMETERS)
    q, v = np.array([0.4, 2.0]), np.array([1.0, -0.5])
    q_d, v_d, a_d = np.array([0.5, 1.9]), np.array([0.5, 0.0]), np.array([2.0, -1.0])
    e, e_dot = q - q_d, v - v_d
    expected = hat.mass_matrix(q) @ (a_d - K1 * e_dot - K2 * e) + hat.coriolis_matrix(q, v) @ v
    np.testing.assert_allclose(ctrl(0.0, q, v, q_d, v_d, a_d), expected, rtol=1e-13)
    # wrong parameters no longer give the linear error dynamics
    acc = model.forward_dynamics(q, v, ctrl(0.0, q, v, q_d, v_d, a_d))
    assert np.abs((acc - a_d) + K1 * e_dot + K2 * e).max() > 1e-2


def test_parameterization_input_uses_pi_known_plus_s_a():
    from regressor_ctrl.dynamics import RobotModel, add_payload
    from regressor_ctrl.parameterization import payload_parameters

    nominal = RobotModel.from_example_robot_data("panda")
    plant = add_payload(nominal, "panda_link7", 1.5, com=(0.0, 0.0, 0.1))
    param = payload_parameters(nominal, "panda_link7")
    ctrl = ComputedTorqueController(
        param, 10.0, 25.0, parameters=param.coordinates_of(plant.parameters)
    )
    np.testing.assert_allclose(ctrl.parameters, plant.parameters, atol=1e-12)
    default = ComputedTorqueController(param, 10.0, 25.0)  # nominal: payload coordinates 0
    np.testing.assert_allclose(default.parameters, nominal.parameters, atol=1e-12)


@pytest.mark.parametrize(
    ("kwargs", "exc", "match"),
    [
        ({"k1": [[1, 2], [0, 1]]}, GainError, "k1.*symmetric"),
        ({"k2": -1.0}, GainError, "k2.*positive definite"),
        ({"parameters": [0.1, 0.2]}, ShapeError, "parameters"),
        ({"parameters": [0.1, 0.2, np.nan, 0.0]}, NonFiniteError, "parameters"),
    ],
)
def test_bad_arguments_raise(kwargs, exc, match):
    args = {"k1": K1, "k2": K2, **kwargs}
    with pytest.raises(exc, match=match):
        ComputedTorqueController(PaperArmModel(), **args)


def test_nan_measurement_raises():
    ctrl = ComputedTorqueController(PaperArmModel(), K1, K2)
    z = np.zeros(2)
    with pytest.raises(NonFiniteError, match="q"):
        ctrl(0.0, np.array([np.nan, 1.0]), z, z, z, z)
