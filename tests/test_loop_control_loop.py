"""ControlLoop: the controller-side step shared by simulate() and a robot's callback."""

import numpy as np
import pytest

from regressor_ctrl.exceptions import InvalidInputError, ShapeError
from regressor_ctrl.loop import ControlLoop, TimingStats
from regressor_ctrl.trajectories import QuinticTrajectory
from simulation_support import PD, Constant


class CountingTrajectory:
    dim = 2

    def __init__(self):
        self.calls = []

    def __call__(self, t):
        self.calls.append(t)
        return np.full(2, t), np.ones(2), np.zeros(2)


def test_pass_through_step_is_the_controller():
    traj = QuinticTrajectory([0.0, 0.0], [1.0, 2.0], 1.0)
    ctrl = PD([10.0, 20.0], [1.0, 2.0])
    loop = ControlLoop(ctrl, traj, nv=2)
    loop.reset()
    q, v = np.array([0.1, 0.2]), np.array([0.0, 0.3])
    for t in (0.0, 0.1, 0.2):
        tau = loop.step(t, q, v)
        qd, vd, ad = traj(t)
        np.testing.assert_array_equal(tau, ctrl(t, q, v, qd, vd, ad))
        np.testing.assert_array_equal(loop.q_d, qd)
        np.testing.assert_array_equal(loop.tau_cmd, tau)
    assert loop.timing.count == 3 and not loop.stopped


def test_reset_checks_the_reference_once_and_the_first_step_reuses_it():
    traj = CountingTrajectory()
    loop = ControlLoop(Constant([0.0, 0.0]), traj, nv=2)
    first = loop.reset()
    assert traj.calls == [0.0] and first[0].tolist() == [0.0, 0.0]
    loop.step(0.0, np.zeros(2), np.zeros(2))
    loop.step(0.01, np.zeros(2), np.zeros(2))
    assert traj.calls == [0.0, 0.01]


def test_bad_arguments():
    traj = QuinticTrajectory([0.0, 0.0], [1.0, 2.0], 1.0)
    with pytest.raises(InvalidInputError):
        ControlLoop("pd", traj, nv=2)
    with pytest.raises(InvalidInputError, match="nv"):
        ControlLoop(Constant([0.0, 0.0]), traj)  # the test controller has no nv
    with pytest.raises(ShapeError):
        ControlLoop(Constant([0.0] * 3), traj, nv=3)
    loop = ControlLoop(Constant([0.0] * 3), QuinticTrajectory([0.0] * 2, [1.0] * 2, 1), nv=2)
    loop.reset()
    with pytest.raises(ShapeError, match="one torque per joint"):
        loop.step(0.0, np.zeros(2), np.zeros(2))


def test_timing_statistics():
    stats = TimingStats(period=50e-6, capacity=64)
    for us in range(1, 101):  # 1..100 us; only the last 64 (37..100 us) are kept
        stats.record(us * 1000)
    s = stats.summary()
    assert s["count"] == 100 and s["overruns"] == 50  # 51..100 us exceed 50 us
    assert s["max_us"] == 100.0
    assert s["p50_us"] == pytest.approx(68.5)  # median of 37..100
    np.testing.assert_allclose(stats.latencies(), np.arange(37, 101) * 1e-6)
    stats.reset()
    assert stats.count == 0 and np.isnan(stats.percentile(50))
    with pytest.raises(InvalidInputError):
        TimingStats(period=0.0)


def test_every_step_is_timed_and_counted_as_overrun_past_its_period():
    loop = ControlLoop(
        Constant([0.0]), QuinticTrajectory([0.0], [1.0], 1.0), nv=1, period=1e-12
    )  # fmt: skip  (no step takes under a picosecond)
    loop.reset()
    for k in range(5):
        loop.step(0.001 * k, np.zeros(1), np.zeros(1))
    assert loop.timing.count == 5 and loop.timing.overruns == 5
    assert loop.timing.max_ns > 0


def _clipping_loop(**kw):
    """The paper's arm, a_hat(0) = 0, told the 1 N.m / no limit its ControlLoop clips to."""
    from regressor_ctrl.control import AdaptiveController
    from regressor_ctrl.loop import SafetyLimits
    from regressor_ctrl.models.mit_arm import PaperArmModel

    ctrl = AdaptiveController(PaperArmModel(), [20.0, 15.0], 2.0, 0.2)
    ctrl.declare_imperfections(torque_limit=[1.0, np.inf])  # inf: no limit on joint 2
    traj = QuinticTrajectory([0.35, 1.95], [0.35, 1.95], 1.0)  # hold q_d = (0.35, 1.95)
    safety = SafetyLimits(nv=2, torque_limit=[1.0, np.inf])
    return ctrl, ControlLoop(ctrl, traj, safety=safety, **kw)


def _regressor(ctrl, loop, q, v):
    """Y(q, v, qr_dot, qr_ddot) of the last step, from the model's public regressor."""
    L = ctrl.Lambda
    e, e_dot = q - loop.q_d, v - loop.v_d
    Y = ctrl.model.regressor(q, v, loop.v_d - L @ e, loop.a_d - L @ e_dot)
    np.testing.assert_allclose(ctrl.s, e_dot + L @ e, rtol=1e-15)
    return ctrl.parameterization.project(Y)


def test_a_clipped_joints_update_is_skipped_in_the_control_loop():
    # q - q_d = (-0.05, -0.05) rad, v = (0.2, -0.1): the command is (1.6, 1.7) N.m
    # (measured), joint 1 above its 1 N.m limit, clipped to 1.0; the loop tells the
    # controller, whose held update is then -Gamma Y^T s with s_1 = 0 (the saturation
    # rule), as simulate does with its actuator model.
    q, v = np.array([0.3, 1.9]), np.array([0.2, -0.1])
    ctrl, loop = _clipping_loop()
    loop.reset()
    tau = loop.step(0.0, q, v)
    assert abs(loop.tau_cmd[0]) > 1.0 and tau[0] == 1.0 and tau[1] == loop.tau_cmd[1]
    assert loop.saturated_steps == 1
    Y = _regressor(ctrl, loop, q, v)
    masked = -0.2 * Y[1] * ctrl.s[1]  # joint 1 (row 0 of Y) does not adapt
    # rtol 1e-15: Y is the controller's to the bit; Gamma's product rounds (~1e-16)
    np.testing.assert_allclose(ctrl.a_hat_dot, masked, rtol=1e-15)
    unmasked = -0.2 * Y.T @ ctrl.s
    assert np.abs(masked - unmasked).max() > 0.1 * np.abs(unmasked).max()
    # a driver's later report replaces the loop's: unclipped, the full update again
    ctrl.observe_applied_torque(np.array([0.9, tau[1]]))
    np.testing.assert_allclose(ctrl.a_hat_dot, unmasked, rtol=1e-15)
    ctrl.observe_applied_torque(tau)
    np.testing.assert_allclose(ctrl.a_hat_dot, masked, rtol=1e-15)
    loop.step(0.005, q, v)  # the held (masked) rate is what is integrated from 0
    np.testing.assert_allclose(ctrl.a_hat, 0.005 * masked, rtol=1e-15)
    # observe_applied=False (simulate's loop: it reports after its actuator model): the
    # full update, as before
    ctrl, loop = _clipping_loop(observe_applied=False)
    loop.reset()
    loop.step(0.0, q, v)
    np.testing.assert_allclose(ctrl.a_hat_dot, -0.2 * _regressor(ctrl, loop, q, v).T @ ctrl.s,
                               rtol=1e-15)  # fmt: skip
    with pytest.raises(InvalidInputError, match="observe_applied"):
        ControlLoop(ctrl, QuinticTrajectory([0.0] * 2, [1.0] * 2, 1), observe_applied="no")


def test_an_infinite_declared_torque_limit_is_no_limit_and_minus_inf_is_refused():
    from regressor_ctrl.control import AdaptiveController
    from regressor_ctrl.models.mit_arm import PaperArmModel

    ctrl = AdaptiveController(PaperArmModel(), [20.0, 15.0], 2.0, 0.2)
    ctrl.declare_imperfections(torque_limit=np.inf)
    for bad in (-np.inf, np.nan, 0.0):
        with pytest.raises(InvalidInputError, match="torque_limit"):
            ctrl.declare_imperfections(torque_limit=[1.0, bad])
