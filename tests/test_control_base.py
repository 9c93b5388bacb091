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


def test_check_step_inputs_hot_path_matches_the_general_path():
    """Float64 arrays of the right shapes come back as they are; anything else is checked
    argument by argument: NaN/inf anywhere, a finite overflow of the probe's sum, a wrong
    dtype or shape all reach the same specific errors as before."""
    from regressor_ctrl.control.base import check_step_inputs
    from regressor_ctrl.exceptions import ShapeError

    rng = np.random.default_rng(3)
    x = [rng.normal(size=3) for _ in range(5)]
    out = check_step_inputs(3, *x)
    assert all(a is b for a, b in zip(out, x, strict=True))
    # 1e308 + 1e308 overflows the probe's sum, yet every entry is finite: general path
    big = [np.full(3, 1e308) for _ in range(5)]
    assert all(
        np.array_equal(a, b) for a, b in zip(check_step_inputs(3, *big), big, strict=True)
    )
    for i, bad in enumerate((np.nan, np.inf, -np.inf)):
        y = [a.copy() for a in x]
        y[i][1] = bad
        with pytest.raises(NonFiniteError, match=("q", "v", "q_d")[i]):
            check_step_inputs(3, *y)
    f32 = [a.astype(np.float32) for a in x]
    assert all(a.dtype == np.float64 for a in check_step_inputs(3, *f32))
    with pytest.raises(ShapeError):
        check_step_inputs(3, x[0], x[1], x[2], x[3], np.zeros(4))
    cart = check_step_inputs(3, x[0], x[1], *(np.zeros(2),) * 3, m=2)
    assert cart.q_d.shape == (2,)
