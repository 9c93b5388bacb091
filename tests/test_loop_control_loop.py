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
