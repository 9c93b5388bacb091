"""Natural (log-det) adaptation: Lyapunov identity, exp-map step, prior, consistency."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from _control_helpers import run_sampled, sinusoid_reference
from regressor_ctrl.control import AdaptiveController
from regressor_ctrl.control.composite import PredictionErrorFilter
from regressor_ctrl.control.natural import (
    NaturalAdaptiveController,
    bregman_divergence,
    euclidean_gain_at,
    exp_map_step,
    gradient_image,
    log_det_gradient,
)
from regressor_ctrl.dynamics import is_physically_consistent, pseudo_inertia
from regressor_ctrl.dynamics.inertial import _DJ
from regressor_ctrl.dynamics.inertial import inertial_parameters_of_pseudo_inertia as phi_of
from regressor_ctrl.exceptions import GainError, InvalidInputError
from regressor_ctrl.models.mit_arm import PaperArmModel
from regressor_ctrl.parameterization import base_parameters, payload_parameters

PANDA_Q0 = np.array([0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785])
SPHERE = pin.Inertia.FromSphere(1.0, 0.1).toDynamicParameters()  # payload prior


def test_gradient_image_and_log_det_gradient():
    rng = np.random.default_rng(0)
    g = rng.normal(size=10)
    Psi = gradient_image(g)
    np.testing.assert_allclose(Psi, Psi.T, atol=0)
    # tr(Psi dJ/dphi_k) = g_k for every k
    E = _DJ.reshape(4, 4, 10)
    np.testing.assert_allclose(np.einsum("ij,jik->k", Psi, E), g, rtol=1e-12, atol=1e-12)
    # grad f against an independent finite difference of -log det J (step 1e-7)
    phi = SPHERE + 0.01 * rng.normal(size=10)
    f = lambda x: -np.linalg.slogdet(pseudo_inertia(x))[1]  # noqa: E731
    fd = np.array([(f(phi + 1e-7 * e) - f(phi - 1e-7 * e)) / 2e-7 for e in np.eye(10)])
    np.testing.assert_allclose(log_det_gradient(phi), fd, rtol=1e-6)
    # the Euclidean gain at phi is gamma times the inverse Hessian: H^-1 g moves J by J Psi J
    G = euclidean_gain_at(phi, 1.0)
    J = pseudo_inertia(phi)
    np.testing.assert_allclose(pseudo_inertia(G @ g), J @ Psi @ J, rtol=1e-9, atol=1e-12)


def test_bregman_divergence_is_zero_at_equality_and_positive_else():
    assert abs(bregman_divergence(SPHERE, SPHERE)) < 1e-12
    other = pin.Inertia.FromBox(2.0, 0.1, 0.2, 0.3).toDynamicParameters()
    assert bregman_divergence(other, SPHERE) > 0.1
    with pytest.raises(InvalidInputError, match="consistent"):
        bregman_divergence(np.zeros(10), SPHERE)


@pytest.mark.parametrize("h", [1e-6, 1e-3, 1.0, 1e3, 1e6, 1e12])
def test_exp_map_step_stays_consistent_at_any_step(h, planar_arm):
    rng = np.random.default_rng(1)
    J = pseudo_inertia(planar_arm.parameters[:10])
    Psi = gradient_image(rng.normal(size=10))
    Jn = exp_map_step(J, Psi, h)
    assert np.linalg.eigvalsh(Jn).min() > 0
    assert is_physically_consistent(phi_of(Jn))
    # a Euclidean step J - h J Psi J of the same size has left the set at these steps
    if h >= 1e3:
        assert np.linalg.eigvalsh(J - h * J @ Psi @ J).min() < 0


def test_exp_map_step_is_first_order_accurate(planar_arm):
    rng = np.random.default_rng(1)
    J = pseudo_inertia(planar_arm.parameters[:10])
    Psi = gradient_image(rng.normal(size=10))
    rate = -(J @ Psi @ J)
    errs = [
        np.linalg.norm((exp_map_step(J, Psi, h) - J) / h - rate) / np.linalg.norm(rate)
        for h in (1e-2, 1e-3)
    ]
    # measured 2.05e-3 at h = 1e-2, 2.06e-4 at 1e-3: the error of the rate is O(h)
    assert errs[0] < 4e-3
    assert 8.0 < errs[0] / errs[1] < 12.0


def _natural_lyapunov_rate(plant, ctrl, a_true, q, v, q_d, v_d, a_d, a_hat, W=None, y=None):
    L = ctrl.Lambda
    s = (v - v_d) + L @ (q - q_d)
    qr_ddot = a_d - L @ (v - v_d)
    tau, a_dot = ctrl.continuous_law(q, v, q_d, v_d, a_d, a_hat, W, y)
    acc = plant.forward_dynamics(q, v, tau)
    H, C = plant.mass_matrix(q), plant.coriolis_matrix(q, v)
    vdot = s @ H @ (acc - qr_ddot) + s @ C @ s
    for b in range(ctrl.n_blocks):
        sl = slice(10 * b, 10 * (b + 1))
        # d/dt [log det J_hat + tr(J_hat^-1 J)] with J_hat_dot = J(a_dot): exact, no Hessian
        Jh_inv = np.linalg.inv(pseudo_inertia(a_hat[sl]))
        Jd, J = pseudo_inertia(a_dot[sl]), pseudo_inertia(a_true[sl])
        rate = np.trace(Jh_inv @ Jd) - np.trace(Jh_inv @ Jd @ Jh_inv @ J)
        vdot += rate / ctrl.gamma[b]
    return vdot, s


def test_lyapunov_rate_identity_payload(panda_with_payload):
    nominal, plant = panda_with_payload
    param = payload_parameters(nominal, "panda_link7")
    a_true = param.coordinates_of(plant.parameters)
    ctrl = NaturalAdaptiveController(param, Lambda=10.0, Kd=20.0, gamma=5.0, a_hat0=SPHERE)
    rng = np.random.default_rng(2)
    for _ in range(4):
        q = PANDA_Q0 + rng.normal(0, 0.3, 7)
        v, q_d, v_d, a_d = (rng.normal(0, 1.0, 7) for _ in range(4))
        a_hat = SPHERE + 0.01 * rng.normal(size=10)
        vdot, s = _natural_lyapunov_rate(plant, ctrl, a_true, q, v, q_d, v_d, a_d, a_hat)
        predicted = -(s @ ctrl.Kd @ s)
        # measured 1e-15 relative
        assert abs(vdot - predicted) < 1e-10 * abs(predicted)


def test_lyapunov_rate_identity_all_parameters_with_prediction(planar_arm):
    # two bodies, and the composite term: dV/dt = -s^T K_D s - e^T R e
    rng = np.random.default_rng(3)
    plant = planar_arm
    prior = plant.parameters * np.repeat(rng.uniform(0.7, 1.3, 2), 10)
    pred = PredictionErrorFilter(
        __import__("regressor_ctrl.parameterization", fromlist=["x"]).all_parameters(plant),
        "momentum",
        10.0,
    )
    ctrl = NaturalAdaptiveController(
        plant, Lambda=8.0, Kd=[[3.0, 0.5], [0.5, 2.0]], gamma=[2.0, 7.0], a_hat0=prior,
        prediction=pred, R=[[0.5, 0.1], [0.1, 0.3]],
    )  # fmt: skip
    a_true = plant.parameters
    for _ in range(4):
        q = rng.normal(0, 1.0, 2)
        v, q_d, v_d, a_d = (rng.normal(0, 1.0, 2) for _ in range(4))
        # consistent estimates: each block scaled, plus a small random consistent body
        blob = pin.Inertia.FromSphere(0.1, 0.05).toDynamicParameters()
        a_hat = prior * np.repeat(rng.uniform(0.8, 1.2, 2), 10) + np.tile(blob, 2)
        assert all(is_physically_consistent(a_hat[10 * b : 10 * b + 10]) for b in range(2))
        W = rng.normal(size=(2, 20))
        y = W @ a_true
        vdot, s = _natural_lyapunov_rate(plant, ctrl, a_true, q, v, q_d, v_d, a_d, a_hat, W, y)
        e = W @ (a_hat - a_true)
        predicted = -(s @ ctrl.Kd @ s) - e @ ctrl.R @ e
        assert abs(vdot - predicted) < 1e-10 * abs(predicted)


def _panda_reference():
    rng = np.random.default_rng(0)
    return sinusoid_reference(
        PANDA_Q0,
        np.column_stack([np.full(7, 0.4), np.full(7, 0.2)]),
        np.column_stack([rng.uniform(1.0, 2.0, 7), rng.uniform(2.5, 4.0, 7)]),
    )


def test_payload_mass_converges_and_every_estimate_is_consistent(panda_with_payload):
    # Panda + 2 kg payload, 1 kHz, prior a 1 kg sphere of radius 0.1 m, gamma = 5.
    # Measured at t = 3 s: mass 1.98 kg (1 %), every estimate consistent (min eig of J
    # > 0 at all 3000 samples). The Euclidean law from zero (no projection) is
    # inconsistent at every sample of the same run.
    nominal, plant = panda_with_payload
    param = payload_parameters(nominal, "panda_link7")
    a_true = param.coordinates_of(plant.parameters)
    ctrl = NaturalAdaptiveController(param, Lambda=10.0, Kd=20.0, gamma=5.0, a_hat0=SPHERE)
    log = run_sampled(plant, ctrl, _panda_reference(), 3.0, control_rate=1000.0, substeps=1)
    assert abs(log["a_hat"][-1][0] - a_true[0]) < 0.05 * a_true[0]
    mins = [np.linalg.eigvalsh(pseudo_inertia(a)).min() for a in log["a_hat"]]
    assert min(mins) > 0
    worst = np.abs(log["q"] - log["q_d"])[-1000:].max()
    assert worst < np.deg2rad(1.0)  # measured 0.47 deg over the last second


def test_unexcited_directions_stay_at_the_prior_in_mirror_coordinates(planar_arm):
    # The vertical planar arm excites 6 of its 20 parameter directions. grad f(a_hat) -
    # grad f(prior) must lie in the span of the gradients g_k = Y_k^T s_k used: exactly
    # in continuous time; with the exp-map step the rest is O(dt): over 1 s, measured
    # 3.0e-3 at 1 kHz and 1.5e-3 at 2 kHz out of a total change of 7.5 (first order).
    prior = planar_arm.parameters.copy()
    prior[:10] *= 1.4
    prior[10:] *= 0.7
    ref = sinusoid_reference([0.3, 0.8], [[0.6, 0.3], [0.7, 0.4]], [[1.3, 3.1], [1.7, 4.3]])
    perp = {}
    for rate in (1000.0, 2000.0):
        ctrl = NaturalAdaptiveController(
            planar_arm, Lambda=10.0, Kd=5.0, gamma=20.0, a_hat0=prior
        )
        grads = []

        def probe(t, *args, _c=ctrl, _g=grads):
            tau = _c(t, *args)
            _g.append(_c.gradient)
            return tau

        run_sampled(planar_arm, probe, ref, 1.0, control_rate=rate, substeps=1)

        G = np.array(grads)
        _, S, Vt = np.linalg.svd(G)
        rank = int((1e-9 * S[0] < S).sum())
        assert rank == 6
        N = Vt[rank:].T  # the never-excited directions

        def mirror(a):
            return np.concatenate([log_det_gradient(a[:10]), log_det_gradient(a[10:])])

        d = mirror(ctrl.a_hat) - mirror(prior)
        perp[rate] = np.linalg.norm(N.T @ d) / np.linalg.norm(d)
    assert perp[1000.0] < 1e-3
    assert 1.6 < perp[1000.0] / perp[2000.0] < 2.4


def test_errors_for_base_parameters_and_bad_priors(panda, planar_arm):
    with pytest.raises(InvalidInputError, match="base parameters"):
        NaturalAdaptiveController(base_parameters(planar_arm), Lambda=5.0, Kd=2.0, gamma=1.0)
    with pytest.raises(InvalidInputError, match="base parameters"):
        NaturalAdaptiveController(PaperArmModel(), Lambda=5.0, Kd=2.0, gamma=1.0)
    param = payload_parameters(panda, "panda_link7")
    with pytest.raises(InvalidInputError, match="prior"):
        NaturalAdaptiveController(param, Lambda=5.0, Kd=2.0, gamma=1.0)
    with pytest.raises(InvalidInputError, match="not physically consistent"):
        NaturalAdaptiveController(param, Lambda=5.0, Kd=2.0, gamma=1.0, a_hat0=np.zeros(10))
    with pytest.raises(GainError, match="gamma"):
        NaturalAdaptiveController(param, Lambda=5.0, Kd=2.0, gamma=-1.0, a_hat0=SPHERE)
    # all parameters: the prior defaults to the model's own (URDF) values
    ctrl = NaturalAdaptiveController(planar_arm, Lambda=5.0, Kd=2.0, gamma=1.0)
    np.testing.assert_array_equal(ctrl.prior, planar_arm.parameters)


def test_natural_tracks_like_the_projected_law_without_leaving_the_set(panda_with_payload):
    # Euclidean law (paper, no projection) from zero on the same run: its estimate is
    # inconsistent at the start (J = 0) and stays so for a while; natural never is.
    nominal, plant = panda_with_payload
    param = payload_parameters(nominal, "panda_link7")
    ref = _panda_reference()
    paper = AdaptiveController(
        param, Lambda=10.0, Kd=20.0, Gamma=[20, 2, 2, 2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2]
    )
    log = run_sampled(plant, paper, ref, 1.0, control_rate=1000.0, substeps=1)
    bad = sum(not is_physically_consistent(a) for a in log["a_hat"])
    assert bad > 100  # measured: 1000 of 1000 samples


def test_set_a_hat_keeps_consistent_bodies_only(panda):
    param = payload_parameters(panda, "panda_link7")
    ctrl = NaturalAdaptiveController(param, Lambda=5.0, Kd=2.0, gamma=1.0, a_hat0=SPHERE)
    other = pin.Inertia.FromBox(2.0, 0.1, 0.2, 0.3).toDynamicParameters()
    ctrl.set_a_hat(other)
    np.testing.assert_array_equal(ctrl.a_hat, other)
    np.testing.assert_allclose(ctrl.J_hat[0], pseudo_inertia(other), atol=0)
    with pytest.raises(InvalidInputError, match="not physically consistent"):
        ctrl.set_a_hat(np.zeros(10))
    with pytest.raises(InvalidInputError, match="freeze/unfreeze belong to"):
        ctrl.freeze()


# --- the robust rules of AdaptationOptions (dead zone, saturation) ----------------------
def _noisy_hold(ctrl, plant, q, duration, *, preset=True):
    """Hold ``q`` with 0.05 rad/s of velocity noise (and the MIT arm's other imperfections)."""
    from regressor_ctrl.simulation import Imperfections, simulate
    from regressor_ctrl.trajectories import QuinticTrajectory

    imp = (
        Imperfections.mit_arm(velocity_noise_std=0.05)
        if preset
        else Imperfections(velocity_noise_std=0.05)
    )
    return simulate(
        plant, ctrl, QuinticTrajectory(q, q, 1.0), duration, imperfections=imp, q0=q,
        v0=np.zeros(2),
    )  # fmt: skip


def test_robust_default_stops_the_noise_driven_drift_on_the_mit_arm():
    # The MIT arm's URDF (the reduced closed chain, 40 parameters) from its own values,
    # holding [45, 130] deg for 1 s on the closed-form plant with the same paper
    # parameters, 5x the arm's tachometer noise (0.05 rad/s, with the rest of
    # Imperfections.mit_arm), natural's gamma matched to Gamma = 0.2; alone and with the
    # momentum prediction (lambda_f = 15 rad/s).
    from regressor_ctrl.adaptation_study import mit_arm_natural_gamma
    from regressor_ctrl.case_study.runs import true_paper_parameters
    from regressor_ctrl.closed_chain import ClosedChainModel
    from regressor_ctrl.control import AdaptationOptions
    from regressor_ctrl.models.mit_arm import MIT_ARM_URDF, paper_parameter_map
    from regressor_ctrl.parameterization import all_parameters

    reduced = ClosedChainModel.from_urdf(MIT_ARM_URDF)
    a_true, A = true_paper_parameters(reduced), paper_parameter_map(reduced)
    gamma = mit_arm_natural_gamma(reduced, np.asarray(reduced.parameters), 0.2)
    q = np.deg2rad([45.0, 130.0])
    dev, floor = {}, {}
    for name, options, predict in (
        ("plain", AdaptationOptions.plain(), False),
        ("robust", None, False),
        ("prediction, tracking gated only", AdaptationOptions(dead_zone=0.2247), True),
        ("prediction, robust", None, True),
    ):
        pred = PredictionErrorFilter(all_parameters(reduced), "momentum", 15.0)
        ctrl = NaturalAdaptiveController(
            reduced, [20.0, 15.0], 2.0, gamma, options=options,
            prediction=pred if predict else None,
        )  # fmt: skip
        log = _noisy_hold(ctrl, PaperArmModel(a_true), q, 1.0)
        d = log.a_hat @ A.T - a_true
        dev[name] = d[np.argmax(np.abs(d[:, 0]))]  # the row of the largest |a1 error|
        floor[name] = ctrl.prediction_floor(q)
    # Measured after 1 s: plain moved a1 by +0.0134 kg.m^2 (+12 % of 0.110; +0.0997 at
    # 4 s: faster than linear, natural's Euclidean gain grows like J^2); the robust
    # default (band 0.2247 rad/s) did not move at all.
    assert dev["plain"][0] > 0.01
    assert np.all(dev["robust"] == 0.0)
    assert ctrl.dead_zone == pytest.approx(0.2247, abs=1e-4)
    # With the prediction: gating the tracking term alone leaves the prediction term's
    # noise leak, a1 -0.0054 (-4.9 %); its own floor (0.251 in ||e||_R at q: lambda_f
    # ||R^1/2 H_hat||_2 r_v) stops it: nothing moved.
    assert dev["prediction, tracking gated only"][0] < -0.003
    assert np.all(dev["prediction, robust"] == 0.0)
    assert floor["prediction, robust"] == pytest.approx(0.2509, abs=1e-3)
    assert floor["prediction, tracking gated only"] == 0.0  # a fixed band gates s only


def test_saturation_rule_zeroes_the_clipped_rows_of_the_tracking_term(planar_arm):
    from _control_helpers import clip_one_joint
    from regressor_ctrl.control.natural import exp_map_step, gradient_image

    prior = planar_arm.parameters
    ctrl = NaturalAdaptiveController(planar_arm, 5.0, 2.0, [2.0, 7.0])
    args, rate = clip_one_joint(ctrl, np.array([0.3, 0.9]), [1.0, -1.5])  # joint 1 clipped
    g = ctrl.Y[1] * ctrl.s[1]  # Y^T s with s_1 = 0
    np.testing.assert_allclose(ctrl.gradient, g, rtol=1e-15)
    np.testing.assert_allclose(ctrl.a_hat_dot, ctrl.rate_at(prior, g), rtol=1e-14)
    assert not np.allclose(ctrl.a_hat_dot, rate)
    ctrl(0.005, *args)  # each body steps along the masked gradient
    for b, gamma in enumerate((2.0, 7.0)):
        sl = slice(10 * b, 10 * b + 10)
        J = exp_map_step(pseudo_inertia(prior[sl]), gradient_image(g[sl]), gamma * 0.005)
        np.testing.assert_allclose(ctrl.J_hat[b], J, rtol=1e-13, atol=1e-16)


def test_without_declared_noise_the_law_is_the_one_before(planar_arm):
    # Natural + momentum prediction, friction but no noise and no torque limit: final
    # estimates and state measured before the robust rules existed (to 1e-12), and the
    # default options give the plain law bit for bit.
    from regressor_ctrl.control import AdaptationOptions
    from regressor_ctrl.parameterization import all_parameters
    from regressor_ctrl.simulation import Imperfections, simulate
    from regressor_ctrl.trajectories import SinusoidTrajectory

    prior = planar_arm.parameters * np.repeat([1.3, 0.8], 10)
    traj = SinusoidTrajectory(
        np.deg2rad([[20.0, 10.0], [25.0, 10.0]]), np.array([[0.3, 0.7], [0.4, 0.9]]),
        offset=[0.3, 0.8],
    )  # fmt: skip
    logs = []
    for options in (None, AdaptationOptions.plain()):
        ctrl = NaturalAdaptiveController(
            planar_arm, 8.0, 3.0, [2.0, 7.0], a_hat0=prior, options=options,
            prediction=PredictionErrorFilter(all_parameters(planar_arm), "momentum", 8.0),
        )  # fmt: skip
        imp = Imperfections(viscous=0.02, coulomb=0.05)
        logs.append(simulate(planar_arm, ctrl, traj, 1.0, imperfections=imp))
    np.testing.assert_array_equal(logs[0].a_hat, logs[1].a_hat)
    before = [1.1476075119847269, 0.19475513266243613, 0.01718137828237036,
              0.5068096957166617, 0.07634438582546693, 0.00517226408691622]  # fmt: skip
    a = logs[0].a_hat[-1][[0, 1, 4, 10, 11, 14]]
    np.testing.assert_allclose(a, before, rtol=1e-12, atol=0)
    np.testing.assert_allclose(
        logs[0].q[-1], [0.46421969921617706, 0.9539398675459372], rtol=1e-12, atol=0
    )


def test_options_other_than_the_robust_rules_are_refused(planar_arm):
    from regressor_ctrl.control import AdaptationOptions

    with pytest.raises(InvalidInputError, match="honours only the dead_zone and saturation"):
        NaturalAdaptiveController(
            planar_arm, 5.0, 2.0, 1.0, options=AdaptationOptions(physical_consistency=True)
        )
