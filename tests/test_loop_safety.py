"""The safety layer: limits from the URDF, watchdog, estimate bounds, latched safe stop."""

import numpy as np
import pytest

from regressor_ctrl import AdaptiveController
from regressor_ctrl.closed_chain import ClosedChainModel
from regressor_ctrl.exceptions import InvalidInputError, ModelError, ShapeError
from regressor_ctrl.loop import ControlLoop, SafetyLimits
from regressor_ctrl.models.mit_arm import MIT_ARM_URDF
from regressor_ctrl.simulation import simulate
from regressor_ctrl.trajectories import QuinticTrajectory
from simulation_support import PD, Constant, UnitInertia

HOLD = QuinticTrajectory([0.0, 0.0], [0.0, 0.0], 1.0)


class Failing:
    """PD torque until t_fail, then NaN (or an exception)."""

    def __init__(self, t_fail, exc=None):
        self.pd, self.t_fail, self.exc = PD([10.0, 10.0], [2.0, 2.0]), t_fail, exc

    def __call__(self, t, q, v, qd, vd, ad):
        if t >= self.t_fail:
            if self.exc is not None:
                raise self.exc
            return np.full(2, np.nan)
        return self.pd(t, q, v, qd, vd, ad)


def loop_with(ctrl, **limits):
    loop = ControlLoop(ctrl, HOLD, nv=2, safety=SafetyLimits(nv=2, **limits))
    loop.reset()
    return loop


def test_limits_from_the_urdf(panda):
    lim = SafetyLimits.from_model(panda)
    pm = panda.pinocchio_model
    np.testing.assert_array_equal(lim.array("torque_limit"), pm.effortLimit)  # 87 / 12 N.m
    np.testing.assert_array_equal(lim.array("velocity_limit"), pm.velocityLimit)
    np.testing.assert_array_equal(lim.array("position_lower"), pm.lowerPositionLimit)
    q0 = panda.neutral_configuration()
    damping = np.diag(panda.mass_matrix(q0)) / 0.05
    np.testing.assert_allclose(lim.array("stop_damping"), damping)
    assert lim.stop_model is panda
    # the MIT arm: the independent joints of the closed tree, 9 N.m motors
    arm = ClosedChainModel.from_urdf(MIT_ARM_URDF)
    lim = SafetyLimits.from_model(arm, max_age=0.01)
    np.testing.assert_array_equal(lim.array("torque_limit"), [9.0, 9.0])
    red = arm.reduction
    np.testing.assert_array_equal(lim.array("position_upper"), red.upper[red.independent])
    assert lim.max_age == 0.01


def test_non_finite_measurement_stops_and_latches():
    loop = loop_with(PD([10.0, 10.0], [2.0, 2.0]), stop_damping=3.0, torque_limit=1.0)
    loop.step(0.0, np.array([0.1, 0.0]), np.zeros(2))
    tau = loop.step(0.01, np.array([np.nan, 0.0]), np.array([0.2, 0.1]))
    assert loop.fault.kind == "non_finite_measurement" and loop.fault.joints == [0]
    np.testing.assert_allclose(tau, [-0.6, -0.3])  # v is finite: braked by -D v (D = 3)
    tau = loop.step(0.015, np.zeros(2), np.array([np.nan, 0.0]))
    np.testing.assert_array_equal(tau, [0.0, 0.0])  # no finite v, no stop model: no torque
    # latched: later good measurements get the braking torque -D v (clipped), not the law
    tau = loop.step(0.02, np.zeros(2), np.array([0.2, -1.0]))
    np.testing.assert_allclose(tau, [-0.6, 1.0])  # -3 * [0.2, -1.0] clipped to 1 N.m
    assert loop.stopped
    loop.reset()
    assert not loop.stopped and loop.fault is None


def test_stop_holds_gravity_of_the_stop_model(double_pendulum):
    q = np.array([0.3, -0.2])
    lim = SafetyLimits(nv=2, stop_model=double_pendulum, stop_damping=1.0)
    loop = ControlLoop(Failing(0.0), HOLD, nv=2, safety=lim)
    loop.reset()
    tau = loop.step(0.0, q, np.array([0.5, 0.0]))
    assert loop.fault.kind == "controller"
    np.testing.assert_allclose(tau, double_pendulum.gravity(q) - [0.5, 0.0], atol=1e-14)


def test_stale_measurements():
    loop = loop_with(PD([1.0, 1.0], [1.0, 1.0]), max_age=0.002)
    loop.step(0.0, np.zeros(2), np.zeros(2), stamp=-0.001)
    assert not loop.stopped
    loop.step(0.001, np.zeros(2), np.zeros(2), stamp=-0.0015)  # 2.5 ms old
    assert loop.fault.kind == "stale_measurement"
    loop = loop_with(PD([1.0, 1.0], [1.0, 1.0]), stale_steps=2)
    for k in range(3):  # the same reading 3 times: allowed (2 repeats)
        loop.step(0.001 * k, np.ones(2), np.zeros(2))
    assert not loop.stopped
    loop.step(0.003, np.ones(2), np.zeros(2))
    assert loop.fault.kind == "stale_measurement" and loop.fault.time == 0.003


def test_state_limits_and_torque_clipping():
    loop = loop_with(PD([100.0, 100.0], [1.0, 1.0]), torque_limit=[5.0, 50.0],
                     position_lower=-1.0, position_upper=1.0, velocity_limit=2.0)  # fmt: skip
    tau = loop.step(0.0, np.array([0.2, 0.2]), np.zeros(2))
    np.testing.assert_allclose(tau, [-5.0, -20.0])  # -100 * 0.2 clipped on joint 0
    np.testing.assert_allclose(loop.tau_cmd, [-20.0, -20.0])
    assert loop.saturated_steps == 1 and not loop.stopped
    loop.step(0.01, np.array([0.0, 1.2]), np.zeros(2))
    assert loop.fault.kind == "position_limit" and loop.fault.joints == [1]
    loop.reset()
    loop.step(0.0, np.zeros(2), np.array([0.0, -2.5]))
    assert loop.fault.kind == "velocity_limit" and loop.fault.joints == [1]


def test_controller_failure_is_a_fault_not_an_exception():
    loop = loop_with(Failing(0.0, ModelError("singular")))
    loop.step(0.0, np.zeros(2), np.zeros(2))
    assert loop.fault.kind == "controller" and "singular" in loop.fault.message


def test_estimates_held_in_bounds():
    model = UnitInertia(2)
    ctrl = AdaptiveController(model, 5.0, 2.0, 100.0)  # fast adaptation of a = [I1, I2]
    lim = SafetyLimits(nv=2, estimate_bounds=([0.5, 0.5], [1.5, 1.5]))
    loop = ControlLoop(ctrl, QuinticTrajectory([0.0, 0.0], [1.0, 1.0], 0.5), safety=lim)
    loop.reset()
    loop.step(0.0, np.zeros(2), np.zeros(2))
    np.testing.assert_array_equal(ctrl.a_hat, [0.5, 0.5])  # a_hat(0) = 0 clipped up
    for k in range(1, 50):
        loop.step(0.005 * k, np.full(2, -0.05), np.zeros(2))
        assert np.all((ctrl.a_hat >= 0.5) & (ctrl.a_hat <= 1.5))
    assert not loop.stopped
    # a controller that cannot be corrected faults instead
    ctrl2 = Constant([0.0, 0.0])
    ctrl2.a_hat = np.array([3.0, 0.0])
    ctrl2.parameter_names = ["a", "b"]
    loop = loop_with(ctrl2, estimate_bounds=([0.0, 0.0], [1.0, 1.0]))
    loop.step(0.0, np.zeros(2), np.zeros(2))
    assert loop.fault.kind == "estimate_bounds" and loop.fault.joints == [0]


def test_bad_limits():
    with pytest.raises(ShapeError):
        SafetyLimits(nv=2, torque_limit=[1.0, 2.0, 3.0])
    with pytest.raises(InvalidInputError):
        SafetyLimits(nv=2, torque_limit=-1.0)
    with pytest.raises(InvalidInputError):
        SafetyLimits(nv=2, position_lower=1.0, position_upper=0.0)
    with pytest.raises(InvalidInputError):
        SafetyLimits(nv=2, stale_steps=0)
    with pytest.raises(ShapeError):
        ControlLoop(Constant([0.0, 0.0]), HOLD, nv=2, safety=SafetyLimits(nv=3))


def test_simulated_fault_brakes_the_arm():
    # A NaN torque at t = 0.3 s: without safety the run ends, with it the loop brakes the
    # unit inertias with -D v_meas (D = 20 N.m.s/rad, I = 1: time constant 50 ms), so after
    # 0.7 s the speed is below exp(-14) of what it was (the sampled brake is stable:
    # D dt / I = 0.1 < 2).
    traj = QuinticTrajectory([0.0, 0.0], [1.0, -1.0], 0.5)
    with pytest.raises(Exception, match="non-finite torque"):
        simulate(UnitInertia(2), Failing(0.3), traj, 1.0)
    lim = SafetyLimits(nv=2, stop_damping=20.0)
    log = simulate(UnitInertia(2), Failing(0.3), traj, 1.0, safety=lim)
    k = round(0.3 / 0.005)
    assert np.all(np.isfinite(log.tau_cmd))
    np.testing.assert_allclose(log.tau_cmd[k:], -20.0 * log.v_meas[k:], atol=1e-15)
    v_fault = np.abs(log.v[k]).max()
    assert v_fault > 0.5 and np.abs(log.v[-1]).max() < 1e-5 * v_fault
