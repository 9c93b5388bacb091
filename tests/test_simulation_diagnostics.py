"""Run diagnostics: the saturation and estimate-growth flags of the log and their warnings."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from _control_helpers import MIT_A_TRUE as A_TRUE
from regressor_ctrl.control import AdaptationOptions, AdaptiveController
from regressor_ctrl.exceptions import (
    EstimateGrowthWarning,
    RegressorCtrlWarning,
    SaturationWarning,
)
from regressor_ctrl.models.mit_arm import PaperArmModel
from regressor_ctrl.simulation import Imperfections, simulate
from regressor_ctrl.simulation.diagnostics import (
    GROWTH_BOUND,
    SATURATION_SHARE,
    diagnose,
    estimate_growth,
    estimate_scale,
)
from regressor_ctrl.trajectories import QuinticTrajectory

Q_S, Q_E = np.deg2rad([20.0, 100.0]), np.deg2rad([70.0, 160.0])


def run(imperfections, duration=1.0, mode="robust", a_hat0=None):
    ctrl = AdaptiveController(
        PaperArmModel(), [20.0, 15.0], 2.0, 0.2, a_hat0=a_hat0,
        options=AdaptationOptions.named(mode),
    )  # fmt: skip
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        log = simulate(
            PaperArmModel(A_TRUE), ctrl, QuinticTrajectory(Q_S, Q_E, 0.5), duration,
            imperfections=imperfections, q0=Q_S, v0=np.zeros(2),
        )  # fmt: skip
    return log, [w.message for w in caught]


def test_log_flags_the_saturated_samples_and_the_estimate_growth():
    log, caught = run(Imperfections.mit_arm(torque_limit=3.0))
    sat = log.extras["saturated"]
    assert sat.dtype == bool and sat.shape == log.tau_applied.shape
    np.testing.assert_array_equal(sat, np.abs(log.tau_applied) >= 3.0)
    assert sat.any() and not sat.all()
    np.testing.assert_allclose(
        log.extras["estimate_growth"],
        np.abs(log.a_hat).max(axis=1) / np.abs(A_TRUE).max(),
        rtol=1e-15,
    )
    # measured: 3 N.m clips 10.4 % of the samples (during the motion): one warning (4 N.m:
    # 0.5 %, none)
    share = sat.any(axis=1).mean()
    assert 0.05 < share < 0.15
    assert [type(m) for m in caught] == [SaturationWarning]
    assert caught[0].share == pytest.approx(share) and caught[0].joints == [0]  # shoulder


def test_a_healthy_run_raises_no_flag_and_no_torque_limit_means_no_saturation_column():
    log, caught = run(Imperfections.mit_arm(), duration=1.0)
    assert caught == [] and diagnose(log) == []
    assert not log.extras["saturated"].any()
    # measured: the estimates reach 0.90x the true scale over the case-study motion
    assert log.extras["estimate_growth"].max() < 1.2
    ideal, caught = run(None, duration=0.1)
    assert "saturated" not in ideal.extras and caught == []


@pytest.mark.parametrize("delay", [3, 5])
def test_a_delayed_loop_does_not_complete_silently(delay):
    # 3-5 samples of computation delay (15-25 ms at 200 Hz): the loop limit-cycles with
    # every law (with exact, frozen estimates it still oscillates from 4 samples on with
    # the paper's gains), the run "completes" -- and says so. Measured, 5 s, robust
    # default: max |a_hat| 88x (3 samples) and 28x (5) the true scale, errors 52 and 32
    # deg, saturated in 97 % and 98 % of the samples; the plain law: 1263x and 2980x.
    log, caught = run(Imperfections.mit_arm(delay_steps=delay), duration=5.0)
    kinds = {type(m) for m in caught}
    assert kinds == {SaturationWarning, EstimateGrowthWarning}
    growth = next(m for m in caught if isinstance(m, EstimateGrowthWarning))
    assert growth.growth == pytest.approx(log.extras["estimate_growth"].max())
    assert 20.0 < growth.growth < 150.0
    # the robust default was on: the advice is about the loop, not "use the robust law"
    assert "robust rules were on" in str(growth) and "use the robust law" not in str(growth)
    assert np.rad2deg(np.abs(log.q - log.q_d)).max() > 10.0
    assert all(isinstance(m, RegressorCtrlWarning) for m in caught)


def test_diagnose_bounds_and_the_scale_of_the_estimates():
    log, _ = run(Imperfections.mit_arm(torque_limit=3.0))
    share = log.extras["saturated"].any(axis=1).mean()
    assert [d.kind for d in diagnose(log, saturation_share=share)] == []
    top = log.extras["estimate_growth"].max()
    flags = diagnose(log, saturation_share=1.0, growth_bound=0.5 * top)
    assert [d.kind for d in flags] == ["estimate_growth"]
    assert flags[0].value == pytest.approx(top) and flags[0].bound == 0.5 * top
    advice = {
        robust: diagnose(log, saturation_share=1.0, growth_bound=0.5 * top, robust=robust)[
            0
        ].message
        for robust in (None, True, False)
    }
    assert "use the robust law" in advice[None] and "plain law" not in advice[None]
    assert "plain law" in advice[False] and "use the robust law" in advice[False]
    assert "robust rules were on" in advice[True] and "use the robust" not in advice[True]
    assert (SATURATION_SHARE, GROWTH_BOUND) == (0.05, 10.0)
    a_hat = np.array([[1.0, -2.0], [3.0, 0.0]])
    assert estimate_scale(a_hat, np.array([0.5, 0.0])) == 0.5
    assert estimate_scale(a_hat, None) == 2.0  # the initial estimate
    assert estimate_scale(np.zeros((2, 2)), None) is None
    np.testing.assert_array_equal(estimate_growth(a_hat, None), [1.0, 1.5])
    assert estimate_growth(np.zeros((2, 2))) is None
