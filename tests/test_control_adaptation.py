"""Adaptation law options: sampling, dead zone, projection, stop-on-sign-change, sigma,
freezing; each test shows the option's effect against the plain law."""

from __future__ import annotations

import numpy as np
import pytest

from regressor_ctrl.control import AdaptationLaw, AdaptationOptions, AdaptiveController
from regressor_ctrl.exceptions import GainError, InvalidInputError, ShapeError
from regressor_ctrl.models.mit_arm import PaperArmModel

S_BIG = np.array([1.0, 0.0])  # a sliding variable outside any dead zone used here


def drive(law, times, yts):
    """Step the law at the given times with the given Y^T s rows; return the estimates."""
    return np.array([law.step(t, g, S_BIG).copy() for t, g in zip(times, yts, strict=True)])


def test_discrete_update_is_explicit_euler_held_between_samples():
    gamma = np.array([0.5, 2.0])
    law = AdaptationLaw(gamma, [1.0, -1.0], AdaptationOptions())
    g = np.array([[1.0, 2.0], [3.0, -1.0], [0.5, 0.5]])
    a = drive(law, [0.0, 0.01, 0.03], g)
    np.testing.assert_array_equal(a[0], [1.0, -1.0])  # first sample: a_hat0
    # the estimate used at a sample integrates the PREVIOUS sample's rate over the period
    np.testing.assert_allclose(a[1], a[0] - 0.01 * gamma * g[0], rtol=1e-15)
    np.testing.assert_allclose(a[2], a[1] - 0.02 * gamma * g[1], rtol=1e-15)
    np.testing.assert_allclose(law.a_hat_dot, -gamma * g[2])
    # a repeated call at the same time does not integrate again
    np.testing.assert_array_equal(law.step(0.03, g[2], S_BIG), a[2])


@pytest.mark.parametrize(("discrete", "order"), [(True, 1), (False, 2)])
def test_discrete_is_first_order_and_continuous_trapezoid_second_order(discrete, order):
    # Y^T s = cos(t): the continuous law gives a_hat(t) = -Gamma sin(t) exactly.
    def error(dt):
        law = AdaptationLaw(1.0, [0.0], AdaptationOptions(discrete=discrete))
        times = np.arange(0.0, 2.0 + dt / 2, dt)
        a = drive(law, times, np.cos(times)[:, None])
        return np.abs(a[:, 0] + np.sin(times)).max()

    e1, e2 = error(0.02), error(0.01)
    # Halving the period divides the error by 2 (Euler) or 4 (trapezoid): measured ratios
    # 2.0 and 4.0.
    assert e1 / e2 == pytest.approx(2.0**order, rel=0.05)
    # Measured at 100 Hz: 7.1e-3 (Euler), 8.3e-6 (trapezoid).
    assert e2 < (2e-2 if discrete else 3e-5)


def test_trapezoid_sampling_is_closer_to_continuous_adaptation_in_closed_loop():
    # The MIT-arm loop at the paper's 200 Hz, a_hat(0) = 0, Gamma = 1: the estimate after
    # 1 s compared with the continuous-time closed loop (controller and adaptation
    # evaluated at every RK4 stage, h = 0.5 ms).
    from _control_helpers import MIT_A_TRUE as A_TRUE
    from _control_helpers import MIT_PE_REF as PE_REF
    from _control_helpers import run_continuous, run_sampled

    plant = PaperArmModel(A_TRUE)

    def controller(discrete):
        return AdaptiveController(
            PaperArmModel(),
            Lambda=[20, 15],
            Kd=2.0,
            Gamma=1.0,
            options=AdaptationOptions(discrete=discrete),
        )

    cont = run_continuous(plant, controller(True), PE_REF, 1.0, 5e-4, np.zeros(4))
    a_cont = cont["a_hat"][-1]
    dist = {}
    for discrete in (True, False):
        log = run_sampled(
            plant, controller(discrete), PE_REF, 1.005, control_rate=200.0, substeps=20
        )
        assert log["t"][-1] == pytest.approx(1.0)
        dist[discrete] = np.linalg.norm(log["a_hat"][-1] - a_cont)
    # Measured: |a_hat - a_hat_continuous| = 0.130 (Euler) vs 0.044 (trapezoid), with
    # |a_hat_continuous| = 0.09. Both include the zero-order hold of the torque, which the
    # update rule cannot remove; the trapezoid removes most of the one-sample lag.
    assert dist[False] < 0.5 * dist[True]


def test_dead_zone_stops_adaptation_for_small_s():
    law = AdaptationLaw(1.0, [0.0, 0.0], AdaptationOptions(dead_zone=0.05))
    g = np.array([1.0, -1.0])
    small, big = np.array([0.03, 0.03]), np.array([0.04, 0.04])  # |s| = 0.042 and 0.057
    for k in range(10):
        law.step(0.01 * k, g, small)
    np.testing.assert_array_equal(law.a_hat, [0.0, 0.0])
    np.testing.assert_array_equal(law.a_hat_dot, [0.0, 0.0])
    for k in range(10, 20):
        law.step(0.01 * k, g, big)
    np.testing.assert_allclose(law.a_hat, -0.09 * g, rtol=1e-12)  # 9 periods of rate -g
    # without a dead zone the small-s samples adapt too
    plain = AdaptationLaw(1.0, [0.0, 0.0], AdaptationOptions())
    for k in range(10):
        plain.step(0.01 * k, g, small)
    np.testing.assert_allclose(plain.a_hat, -0.09 * g, rtol=1e-12)


def test_projection_keeps_estimates_in_bounds_and_leaves_as_soon_as_update_turns():
    opts = AdaptationOptions(bounds=([-0.1, -np.inf], [0.1, np.inf]))
    law = AdaptationLaw(1.0, [0.0, 0.0], opts)
    push = np.array([-1.0, -1.0])  # rate +1 on both
    a = drive(law, 0.03 * np.arange(8), np.tile(push, (8, 1)))
    assert a[:, 0].max() == 0.1  # clipped exactly onto the bound
    np.testing.assert_allclose(a[-1, 1], 0.21)  # the unbounded one keeps going
    law.step(0.24, -push, S_BIG)  # the update turns: rate -1 from now on
    a_next = law.step(0.27, -push, S_BIG)
    np.testing.assert_allclose(a_next[0], 0.1 - 0.03)
    # continuous-time rate: zero while at the bound and pushing outward
    np.testing.assert_array_equal(law.rate(np.array([0.1, 0.0]), push, S_BIG), [0.0, 1.0])


def test_stop_on_sign_change_holds_inside_bounds_until_the_update_reverses():
    opts = AdaptationOptions(bounds=(-0.1, 0.1), stop_on_sign_change=True)
    law = AdaptationLaw(1.0, [0.0], opts)
    a = drive(law, 0.03 * np.arange(8), np.full((8, 1), -1.0))
    # stops at its last value inside the box (0.09, the next step would reach 0.12),
    # unlike projection, which would sit on the bound 0.1
    assert a[:, 0].max() == pytest.approx(0.09)
    assert bool(law.stopped[0])
    np.testing.assert_allclose(a[-1, 0], 0.09)
    law.step(0.24, np.array([1.0]), S_BIG)  # the update changes sign ...
    a_next = law.step(0.27, np.array([1.0]), S_BIG)
    np.testing.assert_allclose(a_next[0], 0.09 - 0.03)  # ... and adaptation resumes
    assert not law.stopped[0]


def test_sigma_modification_bounds_drift_and_pulls_back_to_a_hat0():
    a0, gamma, sigma, c = np.array([0.5]), 2.0, 0.5, np.array([1.0])
    dt, n = 0.01, 2000
    times = dt * np.arange(n)
    plain = drive(AdaptationLaw(gamma, a0, AdaptationOptions()), times, np.tile(c, (n, 1)))
    mod = drive(
        AdaptationLaw(gamma, a0, AdaptationOptions(sigma=sigma)), times, np.tile(c, (n, 1))
    )
    # constant excitation: the plain law drifts linearly (-Gamma c t = -40 after 20 s),
    # sigma-modification settles at a_hat0 - c / sigma = -1.5
    np.testing.assert_allclose(plain[-1], a0 - gamma * c * times[-1], rtol=1e-12)
    np.testing.assert_allclose(mod[-1], a0 - c / sigma, atol=1e-6)
    # with no excitation (Y^T s = 0) the estimate returns to a_hat0 at the rate
    # Gamma sigma: exactly (1 - dt Gamma sigma)^k for the Euler update
    law = AdaptationLaw(gamma, a0, AdaptationOptions(sigma=sigma))
    drive(law, times[:100], np.tile(c, (100, 1)))
    start = law.step(times[100], np.zeros(1), S_BIG).copy()
    for k in range(1, 101):
        law.step(times[100 + k], np.zeros(1), S_BIG)
    expected = a0 + (1 - dt * gamma * sigma) ** 100 * (start - a0)
    np.testing.assert_allclose(law.a_hat, expected, rtol=1e-12)
    assert abs(law.a_hat[0] - a0[0]) < 0.4 * abs(start[0] - a0[0])


def test_frozen_estimates_do_not_move_and_freeze_unfreeze_work():
    g = np.array([1.0, 1.0, 1.0])
    law = AdaptationLaw(1.0, [1.0, 2.0, 3.0], AdaptationOptions(frozen=[True, False, True]))
    drive(law, [0.0, 0.1, 0.2], np.tile(g, (3, 1)))
    np.testing.assert_allclose(law.a_hat, [1.0, 1.8, 3.0])
    # controller-level: freeze() holds every estimate, unfreeze() resumes
    ctrl = AdaptiveController(PaperArmModel(), Lambda=20.0, Kd=2.0, Gamma=1.0)
    q, v = np.array([0.3, 1.9]), np.array([1.0, -1.0])
    args = (q, v, q + 0.01, np.zeros(2), np.ones(2))
    ctrl(0.0, *args)
    ctrl(0.01, *args)
    ctrl.freeze()
    held = ctrl.a_hat
    ctrl(0.02, *args)
    ctrl(0.03, *args)
    np.testing.assert_array_equal(ctrl.a_hat, held)
    ctrl.unfreeze()
    ctrl(0.04, *args)
    ctrl(0.05, *args)
    assert np.abs(ctrl.a_hat - held).max() > 0
    ctrl.reset()
    np.testing.assert_array_equal(ctrl.a_hat, np.zeros(4))


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"dead_zone": -1.0}, "dead_zone"),
        ({"sigma": -0.1}, "sigma"),
        ({"stop_on_sign_change": True}, "bounds"),
        ({"bounds": (0.0,)}, "pair"),
    ],
)
def test_bad_options_raise(kwargs, match):
    with pytest.raises(InvalidInputError, match=match):
        AdaptationOptions(**kwargs)


@pytest.mark.parametrize(
    ("kwargs", "exc", "match"),
    [
        ({"bounds": ([1.0, 1.0], [0.0, 2.0])}, InvalidInputError, "lower must be <= upper"),
        ({"bounds": ([0.5, 0.5], [1.0, 1.0])}, InvalidInputError, "a_hat0 is outside"),
        ({"bounds": ([0.0, 0.0, 0.0], 1.0)}, ShapeError, r"bounds\[0\]"),
        ({"sigma": [0.1, 0.1, 0.1]}, ShapeError, "sigma"),
        ({"frozen": [True]}, ShapeError, "frozen"),
    ],
)
def test_options_that_do_not_fit_the_parameters_raise(kwargs, exc, match):
    with pytest.raises(exc, match=match):
        AdaptationLaw(1.0, [0.0, 0.0], AdaptationOptions(**kwargs))


def test_gamma_must_be_spd():
    with pytest.raises(GainError, match=r"Gamma.*symmetric"):
        AdaptationLaw([[1.0, 0.5], [0.0, 1.0]], [0.0, 0.0], AdaptationOptions())


class _NoisyVelocity:
    """Wrap a controller: add white noise to the measured velocity (a tachometer)."""

    def __init__(self, ctrl, std, seed=0):
        self.ctrl, self.std, self.rng = ctrl, std, np.random.default_rng(seed)

    def __call__(self, t, q, v, *desired):
        return self.ctrl(t, q, v + self.rng.normal(0.0, self.std, v.size), *desired)

    @property
    def a_hat(self):
        return self.ctrl.a_hat

    @property
    def s(self):
        return self.ctrl.s


NOISY_HOLD_A_TRUE = np.array([0.12, 0.03, 0.035, 0.006])


def noisy_hold_run(options: AdaptationOptions) -> dict:
    """10 s holding a set point on the MIT arm, exact a_hat(0), 0.02 rad/s velocity noise."""
    from _control_helpers import run_sampled

    q_goal = np.deg2rad([45.0, 134.0])

    def hold(t):
        return q_goal, np.zeros(2), np.zeros(2)

    ctrl = AdaptiveController(
        PaperArmModel(), [20.0, 15.0], 2.0, 0.2, a_hat0=NOISY_HOLD_A_TRUE, options=options
    )
    return run_sampled(
        PaperArmModel(NOISY_HOLD_A_TRUE),
        _NoisyVelocity(ctrl, 0.02),
        hold,
        10.0,
        control_rate=200.0,
        substeps=2,
    )


def test_dead_zone_prevents_noise_driven_drift_in_closed_loop():
    # Holding a set point with exact estimates and 0.02 rad/s velocity noise: the noise
    # enters both Y (through qr_ddot = -Lambda e_dot) and s, so Y^T s has a non-zero mean
    # (~ lambda noise^2) and the plain law drifts. A dead zone above the noise level of |s|
    # stops it.
    a_true = NOISY_HOLD_A_TRUE
    drift, s_max = {}, {}
    for dz in (0.0, 0.1):
        log = noisy_hold_run(AdaptationOptions(dead_zone=dz))
        drift[dz] = np.abs(log["a_hat"][-1] - a_true).max()
        s_max[dz] = np.linalg.norm(log["s"], axis=1).max()
    # Measured after 10 s: the plain law moved a1 by 0.017 kg.m^2 (14 %) and a2 by 0.015
    # (50 %); with the dead zone (0.1 rad/s, above the noise's max |s| = 0.091) nothing moved.
    assert drift[0.0] > 0.01
    assert drift[0.1] == 0.0
    assert s_max[0.1] < 0.1


def test_sigma_modification_bounds_noise_driven_drift_in_closed_loop():
    # The set-point-with-noise loop of the dead-zone test: the plain law drifts linearly,
    # sigma-modification (Gamma sigma = 1/s) holds the estimates near a_hat0.
    a_true = NOISY_HOLD_A_TRUE
    dev = {}
    for sigma in (0.0, 5.0):
        log = noisy_hold_run(AdaptationOptions(sigma=sigma))
        dev[sigma] = np.abs(log["a_hat"] - a_true).max(axis=1)
    # Measured: plain 0.0175 after 10 s (still growing: about twice its 5 s value); sigma:
    # 0.0017 after 10 s and at most 0.0020 over the last 5 s (a bounded bias).
    assert dev[0.0][-1] > 1.6 * dev[0.0][1000]
    assert dev[5.0][1000:].max() < 0.15 * dev[0.0][-1]


@pytest.mark.parametrize("stop_on_sign_change", [False, True])
def test_bounds_hold_in_closed_loop_and_adaptation_still_converges(stop_on_sign_change):
    # MIT arm, 200 Hz, a_hat(0) = 0, Gamma = 1: the plain law's transient takes a2, a3
    # negative (min -0.004, -0.0013 kg.m^2: non-physical for a2) and a4 out to
    # -0.077 / +0.068. With the box a1..a3 in [0, 0.5], a4 in [-0.05, 0.05] the estimates
    # stay inside and still converge (true value inside the box).
    from _control_helpers import MIT_A_TRUE as A_TRUE
    from _control_helpers import MIT_PE_REF as PE_REF
    from _control_helpers import run_sampled

    lo, hi = np.array([0.0, 0.0, 0.0, -0.05]), np.array([0.5, 0.5, 0.5, 0.05])
    runs = {}
    for bounds in (None, (lo, hi)):
        ctrl = AdaptiveController(
            PaperArmModel(),
            [20.0, 15.0],
            2.0,
            1.0,
            options=AdaptationOptions(
                bounds=bounds, stop_on_sign_change=stop_on_sign_change and bounds is not None
            ),
        )
        runs[bounds is not None] = run_sampled(
            PaperArmModel(A_TRUE), ctrl, PE_REF, 10.0, control_rate=200.0, substeps=5
        )
    plain, boxed = runs[False]["a_hat"], runs[True]["a_hat"]
    assert plain[:, 1].min() < 0 and plain[:, 3].min() < lo[3]  # what the bounds prevent
    assert np.all(boxed >= lo) and np.all(boxed <= hi)
    # Measured: relative parameter error after 10 s 2.0 % with or without bounds (the
    # 200 Hz sampling bias), tracking error 0.022 deg over the last 2 s.
    rel = np.linalg.norm(boxed[-1] - A_TRUE) / np.linalg.norm(A_TRUE)
    assert rel < 0.05


def _random_spd(m, seed, cond=20.0):
    """A random full symmetric positive-definite matrix with eigenvalues in [1, cond]."""
    rng = np.random.default_rng(seed)
    Q, _ = np.linalg.qr(rng.normal(size=(m, m)))
    G = Q @ np.diag(np.geomspace(1.0, cond, m)) @ Q.T
    return 0.5 * (G + G.T)


def test_full_gamma_rate_is_the_matrix_product():
    G = _random_spd(3, 0)
    assert np.abs(G - np.diag(np.diag(G))).max() > 0.5  # really non-diagonal
    g = np.array([0.3, -1.0, 2.0])
    law = AdaptationLaw(G, np.zeros(3), AdaptationOptions(sigma=[0.5, 0.0, 2.0]))
    a = np.array([0.1, 0.2, -0.3])
    expected = -G @ (g + np.array([0.5, 0.0, 2.0]) * a)
    np.testing.assert_allclose(law.rate(a, g, S_BIG), expected, rtol=1e-14)
    law.step(0.0, g, S_BIG)
    np.testing.assert_allclose(law.step(0.01, g, S_BIG), -0.01 * G @ g, rtol=1e-14)


def test_freezing_with_a_full_gamma_uses_the_free_sub_block():
    # With Gamma full, zeroing rows of -Gamma g would not be the law of any Lyapunov
    # function; the free estimates F follow -Gamma_FF g_F instead.
    G = _random_spd(4, 1)
    g = np.array([1.0, -2.0, 0.5, 3.0])
    law = AdaptationLaw(G, np.zeros(4), AdaptationOptions(frozen=[False, True, False, True]))
    r = law.rate(np.zeros(4), g, S_BIG)
    free = [0, 2]
    np.testing.assert_array_equal(r[[1, 3]], 0.0)
    np.testing.assert_allclose(r[free], -G[np.ix_(free, free)] @ g[free], rtol=1e-14)
    assert np.abs(r[free] - (-G @ g)[free]).max() > 0.1  # differs from zeroing rows
    law.set_frozen(False)
    np.testing.assert_allclose(law.rate(np.zeros(4), g, S_BIG), -G @ g, rtol=1e-14)
    law.set_frozen(True)
    np.testing.assert_array_equal(law.rate(np.zeros(4), g, S_BIG), 0.0)


@pytest.mark.parametrize(
    "options",
    [
        AdaptationOptions(bounds=(-1.0, 1.0)),
        AdaptationOptions(bounds=(-1.0, 1.0), stop_on_sign_change=True),
    ],
)
def test_bounds_with_a_non_diagonal_gamma_raise_gain_error(options):
    with pytest.raises(GainError, match=r"Gamma must be diagonal when") as info:
        AdaptationLaw(_random_spd(3, 2), np.zeros(3), options)
    msg = str(info.value)
    assert "use a diagonal Gamma" in msg
    assert ("stop_on_sign_change" in msg) == options.stop_on_sign_change
    # a diagonal Gamma, as a matrix or a vector, is accepted with the same options
    AdaptationLaw(np.diag([1.0, 2.0, 3.0]), np.zeros(3), options)
    AdaptationLaw([1.0, 2.0, 3.0], np.zeros(3), options)
    with pytest.raises(GainError, match="diagonal"):  # and through the controller
        AdaptiveController(PaperArmModel(), 20.0, 2.0, _random_spd(4, 3), options=options)


# --- the robust default: a dead zone sized from the declared noise ------------------------
def test_chi2_survival_has_the_closed_forms_and_the_tabulated_quantiles():
    import math

    from regressor_ctrl.control.adaptation import chi2_isf, chi2_sf

    for x in (0.1, 1.0, 7.3, 30.0):
        assert chi2_sf(x, 1) == pytest.approx(math.erfc(math.sqrt(x / 2)), rel=1e-14)
        assert chi2_sf(x, 2) == pytest.approx(math.exp(-x / 2), rel=1e-14)
        assert chi2_sf(x, 4) == pytest.approx(math.exp(-x / 2) * (1 + x / 2), rel=1e-14)
        # k = 3 against the density integrated numerically (independent of the series)
        u = np.linspace(x, x + 200.0, 400_001)
        f = np.sqrt(u) * np.exp(-u / 2) / (2**1.5 * math.gamma(1.5))
        w = np.ones(u.size)
        w[1:-1:2], w[2:-1:2] = 4.0, 2.0  # Simpson's rule
        integral = float(w @ f) * (u[1] - u[0]) / 3
        assert chi2_sf(x, 3) == pytest.approx(integral, rel=1e-8)
    # 0.999 quantiles from the standard tables (5 significant digits)
    table = {1: 10.828, 2: 13.816, 3: 16.266, 4: 18.467, 5: 20.515, 9: 27.877, 12: 32.909}
    for k, x in table.items():
        assert chi2_isf(1e-3, k) == pytest.approx(x, abs=1e-3)
        assert chi2_sf(chi2_isf(1e-3, k), k) == pytest.approx(1e-3, rel=1e-10)


def test_noise_dead_zone_is_the_documented_band_and_leaves_a_thousandth_of_the_noise():
    from regressor_ctrl.control.adaptation import NOISE_TAIL, chi2_isf, noise_dead_zone
    from regressor_ctrl.simulation import MIT_ARM_ENCODER_RESOLUTION as STEP

    lam = np.array([20.0, 15.0])
    delta = noise_dead_zone(lam, 0.01, STEP)
    # by hand: 0.01 sqrt(chi2_4^-1(0.999)) + ||Lambda Delta / 2|| = 0.04297 + 0.00982
    r_v = 0.01 * np.sqrt(chi2_isf(NOISE_TAIL, 4))
    r_q = np.hypot(20.0 * STEP / 2, 15.0 * STEP / 2)
    assert delta == pytest.approx(r_v + r_q, rel=1e-14)
    assert delta == pytest.approx(0.05279, abs=1e-5)
    # a full Lambda: |L| applied to the half steps, then the norm
    L = np.array([[20.0, 3.0], [-2.0, 15.0]])
    assert noise_dead_zone(L, None, [1e-3, 2e-3]) == pytest.approx(
        np.linalg.norm([20e-3 / 2 + 3 * 2e-3 / 2, 2e-3 / 2 + 15 * 2e-3 / 2]), rel=1e-14
    )
    assert noise_dead_zone(lam) == 0.0
    # Monte Carlo of the claim: the share of E||n_v||^2 outside r_v is the tail (1e-3);
    # measured 1.00e-3 with 2e6 draws (sampling error ~ 5 %)
    n = np.random.default_rng(1).standard_normal((2_000_000, 2)) * 0.01
    sq = np.einsum("ij,ij->i", n, n)
    share = sq[sq > r_v**2].sum() / sq.sum()
    assert share == pytest.approx(NOISE_TAIL, rel=0.15)


def test_robust_default_is_the_papers_law_until_noise_is_declared():
    ctrl = AdaptiveController(PaperArmModel(), [20.0, 15.0], 2.0, 0.2)
    assert ctrl.options == AdaptationOptions() and ctrl.options.robust
    assert ctrl.dead_zone == 0.0  # nothing declared: no band
    ctrl.declare_imperfections(velocity_noise_std=0.01, encoder_resolution=[1e-3, 1e-3])
    from regressor_ctrl.control.adaptation import noise_dead_zone

    assert ctrl.dead_zone == noise_dead_zone([20.0, 15.0], 0.01, 1e-3) > 0
    ctrl.declare_imperfections()  # a new declaration replaces the old one
    assert ctrl.dead_zone == 0.0
    fixed = AdaptiveController(
        PaperArmModel(), [20.0, 15.0], 2.0, 0.2, options=AdaptationOptions(dead_zone=0.3)
    )
    fixed.declare_imperfections(velocity_noise_std=0.01)
    assert fixed.dead_zone == 0.3  # a number is kept
    plain = AdaptationOptions.plain(sigma=0.1)
    assert (plain.dead_zone, plain.saturation, plain.sigma, plain.robust) == (
        0.0, "ignore", 0.1, False,
    )  # fmt: skip
    assert AdaptationOptions.named("plain") == AdaptationOptions.plain()
    assert AdaptationOptions.named("robust") == AdaptationOptions()


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"dead_zone": "big"}, "dead_zone must be 'auto' or a number"),
        ({"dead_zone": float("nan")}, "dead_zone"),
        ({"dead_zone": True}, "dead_zone"),
        ({"saturation": "clip"}, "saturation must be one of"),
    ],
)
def test_robust_options_refuse_bad_values(kwargs, match):
    with pytest.raises(InvalidInputError, match=match):
        AdaptationOptions(**kwargs)


def test_unknown_adaptation_name_is_refused():
    with pytest.raises(InvalidInputError, match="adaptation must be one of"):
        AdaptationOptions.named("smart")


@pytest.mark.parametrize(
    ("options", "message"),
    [({"bounds": 5}, "bounds must be a pair"), ({"bounds": "ab"}, "bounds must be a pair"),
     ({"dead_zone": "abc"}, "dead_zone must be 'auto' or a number"),
     ({"dead_zone": [1.0, 2.0]}, r"dead_zone \(rad/s\) must be a non-negative finite"),
     ({"saturation": np.zeros(2)}, "saturation must be one of"),
     ({"sigma": 1j}, "sigma must be a finite scalar"),
     ({"discrete": np.zeros(2)}, "discrete must be True or False"),
     ({"consistency_margin": None}, "consistency_margin must be a positive")],
)  # fmt: skip
def test_options_of_the_wrong_type_are_project_errors(options, message):
    # (bounds=5 was "TypeError: object of type 'int' has no len()")
    with pytest.raises(InvalidInputError, match=message):
        AdaptationOptions(**options)


def test_modified_fields_names_what_differs_from_the_defaults():
    assert AdaptationOptions().modified_fields() == ()
    assert AdaptationOptions.plain().modified_fields() == ("dead_zone", "saturation")
    # a vector equal to the scalar default is the default; any other entry is not
    assert AdaptationOptions(sigma=np.zeros(3), frozen=[False, False]).modified_fields() == ()
    opts = AdaptationOptions(
        sigma=[0.0, 1.0], frozen=[False, True], bounds=(0.0, 1.0), discrete=False
    )
    assert opts.modified_fields() == ("bounds", "sigma", "frozen", "discrete")
