from contextlib import nullcontext

import numpy as np
import pytest

from regressor_ctrl.exceptions import (
    InvalidInputError,
    RegressorCtrlWarning,
    SaturationWarning,
    ShapeError,
)
from regressor_ctrl.models import PaperArmModel
from regressor_ctrl.simulation import Imperfections, simulate
from regressor_ctrl.trajectories import (
    CartesianQuintic,
    QuinticTrajectory,
    TimeScaledTrajectory,
)
from simulation_support import ComputedTorque, check_derivatives

Q_S, Q_E = np.deg2rad([20.0, 100.0]), np.deg2rad([70.0, 160.0])
LIMIT = 9.0  # N.m, the MIT arm's motors


def saturating_run(scaled: bool):
    """Computed torque on the MIT arm along the paper's motion done in 0.2 s, not 0.5 s.

    The feedforward alone asks for 23 N.m > 9 N.m on joint 1.
    """
    model = PaperArmModel()
    base = QuinticTrajectory(Q_S, Q_E, 0.2)
    traj = TimeScaledTrajectory(base, LIMIT) if scaled else base
    ctrl = ComputedTorque(model, 2 * 20.0, 20.0**2)
    # both clip joint 1 (on 16.4 % of the samples unscaled, 7.0 % scaled)
    with pytest.warns(SaturationWarning, match=r"active in .* %; shoulder\)"):
        log = simulate(model, ctrl, traj, 1.0, imperfections=Imperfections(torque_limit=LIMIT))
    return log, traj, base


@pytest.fixture(scope="module")
def runs():
    return saturating_run(False), saturating_run(True)


def test_without_observations_it_is_the_base_trajectory():
    base = QuinticTrajectory(Q_S, Q_E, 0.5)
    traj = TimeScaledTrajectory(base, LIMIT)
    for t in np.linspace(-0.1, 0.8, 19):
        for a, b in zip(traj(t), base(t), strict=True):
            np.testing.assert_array_equal(a, b)


def test_lowers_peak_torque_and_tracking_error_under_saturation(runs):
    (plain, _, _), (scaled, traj, _) = runs
    peak_plain = np.abs(plain.tau_cmd).max()
    peak_scaled = np.abs(scaled.tau_cmd).max()
    # measured: peak command 23.3 -> 10.6 N.m, max tracking error 5.30 -> 0.65 deg;
    # the clock slowed to r = 0.69 and the motion finished later (sigma(1 s) = 0.92 s)
    assert peak_scaled < 0.6 * peak_plain
    assert scaled.max_error_deg().max() < 0.25 * plain.max_error_deg().max()
    rate = scaled.extras["time_scale_rate"]
    assert rate.min() < 0.8 and rate.max() <= 1.0 and rate.min() >= traj.min_rate
    np.testing.assert_allclose(scaled.q[-1], Q_E, atol=1e-5)  # it still gets there


def test_keeps_the_path_exactly(runs):
    _, (log, traj, base) = runs
    sigmas = np.array([traj.path_time(t) for t in log.t])
    assert np.all(np.diff(sigmas) > 0) and np.all(sigmas <= log.t + 1e-15)
    for k in range(0, log.n_samples, 7):
        np.testing.assert_array_equal(log.q_d[k], base(sigmas[k])[0])
    for t in np.linspace(0.0, 1.0, 37):  # and between the knots
        np.testing.assert_array_equal(traj(t)[0], base(traj.path_time(t))[0])


def test_chain_rule_derivatives_are_exact(runs):
    _, (log, traj, base) = runs
    # mid-way between control instants, where r(t) is smooth
    check_derivatives(traj, log.t[:-1:5] + 0.0025, h=1e-6)
    # v_d = p'(sigma) r, a_d = p''(sigma) r^2 + p'(sigma) r_dot at a slowing instant
    k = int(np.argmin(log.extras["time_scale_rate"]))
    t = log.t[k] - 0.0025
    sigma, r, rd = traj.path_time(t), traj.rate(t), traj.rate_derivative(t)
    _, dp, ddp = base(sigma)
    _, v, a = traj(t)
    np.testing.assert_allclose(v, dp * r, rtol=1e-15)
    np.testing.assert_allclose(a, ddp * r**2 + dp * rd, rtol=1e-14)
    assert r < 1.0


def test_slows_when_pushing_and_holds_the_rate_when_braking():
    base = QuinticTrajectory([0.0], [1.0], 1.0)
    traj = TimeScaledTrajectory(base, 1.0, threshold=0.5, rate_slope=4.0)
    traj.observe(0.3, [0.75])  # rho = 0.75: margin u = 0.5, torque along the motion
    assert traj.rate_derivative(0.31) == pytest.approx(-2.0)
    traj.observe(0.4, [-0.75])  # braking: hold the rate reached
    r = traj.rate(0.4)
    assert r == pytest.approx(1.0 - 2.0 * 0.1)
    assert traj.rate(0.6) == pytest.approx(r)
    traj.observe(0.6, [0.1])  # low torque: recover towards 1 with time constant 0.2 s
    assert traj.rate_derivative(0.61) == pytest.approx((1.0 - r) / 0.2)
    assert traj.rate(5.0) == 1.0  # and stops at 1
    traj.reset()
    assert traj.rate(0.5) == 1.0 and traj.path_time(0.5) == 0.5


def test_rate_stops_at_min_rate():
    traj = TimeScaledTrajectory(QuinticTrajectory([0.0], [1.0], 1.0), 1.0, min_rate=0.5)
    traj.observe(0.1, [5.0])  # u = 1: slope -10 /s, reaches 0.5 after 0.05 s
    assert traj.rate(0.2) == 0.5 and traj.rate_derivative(0.2) == 0.0
    # sigma = 0.1 + 0.05 (1 + 0.5)/2 + 0.5 (0.2 - 0.15)
    assert traj.path_time(0.2) == pytest.approx(0.1 + 0.0375 + 0.025, rel=1e-14)


def test_cartesian_base_keeps_its_frame():
    base = CartesianQuintic(np.zeros(3), np.ones(3), 1.0, "end_effector")
    traj = TimeScaledTrajectory(base, [9.0, 9.0])
    assert traj.frame == "end_effector" and traj.dim == 3
    traj.observe(0.2, [9.0, 0.0])  # no braking test in task space: slows down
    assert traj.rate_derivative(0.21) < 0


def test_bad_inputs():
    base = QuinticTrajectory([0.0], [1.0], 1.0)
    with pytest.raises(InvalidInputError, match="torque_limit must be positive"):
        TimeScaledTrajectory(base, 0.0)
    with pytest.raises(InvalidInputError, match="threshold must be a number in"):
        TimeScaledTrajectory(base, 1.0, threshold=1.0)
    with pytest.raises(InvalidInputError, match="min_rate must be a number in"):
        TimeScaledTrajectory(base, 1.0, min_rate=0.0)
    traj = TimeScaledTrajectory(base, [1.0, 2.0])
    with pytest.raises(ShapeError, match="tau"):
        traj.observe(0.0, [1.0, 2.0, 3.0])
    traj.observe(0.5, [0.0, 0.0])
    with pytest.raises(InvalidInputError, match="earlier than the last observation"):
        traj.observe(0.4, [0.0, 0.0])


def test_observations_before_t0_are_ignored():
    traj = TimeScaledTrajectory(QuinticTrajectory([0.0], [1.0], 1.0), 1.0, t0=0.5)
    traj.observe(0.1, [5.0])
    assert traj.rate(0.4) == 1.0 and traj.rate(0.9) == 1.0
    traj.observe(0.6, [5.0])
    assert traj.rate(0.61) < 1.0 and traj.path_time(0.5) == 0.5


def test_prevents_adaptation_windup_under_saturation_with_the_papers_imperfections():
    # The paper's adaptive controller (lambda = [20, 15], K_D = 2, gains 0.2, a_hat(0) = 0)
    # on an arm carrying a load (a2 x 2.5, a3 x 2.2), the paper's motion in 0.3 s, the MIT
    # arm's imperfections (9 N.m saturation, gain error, friction, encoder, noise).
    # The paper's law as printed (AdaptationOptions.plain()): the robust default stops the
    # update on clipped joints, which already prevents this wind-up (measured: peak
    # command 27.9 N.m instead of 434; tests/test_control_adaptive.py); time scaling is
    # the other remedy, shown here against the plain law.
    from regressor_ctrl import AdaptationOptions, AdaptiveController
    from regressor_ctrl.models import DRAWING_PARAMETERS

    plant = PaperArmModel(DRAWING_PARAMETERS * np.array([1.6, 2.5, 2.2, 1.0]))
    base = QuinticTrajectory(Q_S, Q_E, 0.3)
    logs = {}
    for name, traj in (("plain", base), ("scaled", TimeScaledTrajectory(base, LIMIT))):
        ctrl = AdaptiveController(
            PaperArmModel(), Lambda=[20.0, 15.0], Kd=2.0, Gamma=0.2,
            options=AdaptationOptions.plain(),
        )  # fmt: skip
        with pytest.warns(RegressorCtrlWarning) if name == "plain" else nullcontext():
            logs[name] = simulate(
                plant, ctrl, traj, 1.0, imperfections=Imperfections.mit_arm()
            )
    # measured: saturated, the estimates wind up and the commands reach 434 N.m with
    # 16.2 deg of error; slowed down (r >= 0.62), the peak command is 11.2 N.m and the
    # error 1.7 deg
    assert np.abs(logs["plain"].tau_cmd).max() > 100.0
    assert np.abs(logs["scaled"].tau_cmd).max() < 20.0
    assert logs["scaled"].max_error_deg().max() < 0.25 * logs["plain"].max_error_deg().max()
