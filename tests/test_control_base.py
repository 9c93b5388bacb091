"""Every controller satisfies the Controller protocol the simulator relies on."""

from __future__ import annotations

import numpy as np
import pytest

from regressor_ctrl.control import (
    AdaptiveController,
    CartesianAdaptiveController,
    ComputedTorqueController,
    Controller,
    PDController,
)
from regressor_ctrl.exceptions import InvalidInputError, NonFiniteError
from regressor_ctrl.models.mit_arm import PaperArmModel

CONTROLLERS = {
    "pd": lambda: PDController([40.0, 30.0], 2.0),
    "computed_torque": lambda: ComputedTorqueController(PaperArmModel(), 20.0, 100.0),
    "adaptive": lambda: AdaptiveController(PaperArmModel(), [20.0, 15.0], 2.0, 0.2),
    "remark3": lambda: AdaptiveController.remark3(PaperArmModel(), 10.0, 10.0, 0.2),
    "cartesian": lambda: CartesianAdaptiveController(
        PaperArmModel(), "end_effector", 10.0, 2.0, 0.2, axes=(0, 1)
    ),
}


@pytest.mark.parametrize("name", CONTROLLERS)
def test_controller_protocol_and_step(name):
    ctrl = CONTROLLERS[name]()
    assert isinstance(ctrl, Controller)
    q, v = np.deg2rad([45.0, 134.0]), np.array([0.1, -0.1])
    desired = (np.array([0.3, 0.4]), np.zeros(2), np.zeros(2))
    if name != "cartesian":
        desired = (q + 0.01, np.zeros(2), np.zeros(2))
    tau = ctrl(0.0, q, v, *desired)
    assert tau.shape == (2,) and np.all(np.isfinite(tau))
    ctrl.reset()
    np.testing.assert_allclose(ctrl(0.0, q, v, *desired), tau, rtol=1e-14)
    with pytest.raises(NonFiniteError):
        ctrl(float("inf"), q, v, *desired)
    with pytest.raises(InvalidInputError, match="t must be a real number"):
        ctrl("soon", q, v, *desired)
    if name in ("adaptive", "remark3", "cartesian"):
        assert ctrl.a_hat.shape == (4,)
        assert ctrl.parameter_names == ["a1", "a2", "a3", "a4"]
        assert ctrl.s.shape == (2,)
