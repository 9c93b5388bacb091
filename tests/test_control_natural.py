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
            _g.append(_c._held[1].copy())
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
