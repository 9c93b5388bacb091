"""Slotine-Li adaptive controller: Lyapunov function, convergence, variants, bad input."""

from __future__ import annotations

import re

import numpy as np
import pytest

from _control_helpers import MIT_A_TRUE as A_TRUE
from _control_helpers import MIT_PE_REF as PE_REF
from _control_helpers import (
    TwoLinkGravityArm,
    run_continuous,
    run_sampled,
    sinusoid_reference,
)
from regressor_ctrl import accel
from regressor_ctrl.closed_chain import ClosedChainModel
from regressor_ctrl.control import AdaptationOptions, AdaptiveController, SlidingModeTerm
from regressor_ctrl.exceptions import GainError, InvalidInputError, NonFiniteError, ShapeError
from regressor_ctrl.models.mit_arm import MIT_ARM_URDF, PaperArmModel

D = np.deg2rad
PAPER_GAINS = {"Lambda": [20.0, 15.0], "Kd": 2.0, "Gamma": 0.2}


def _damping(variant, value):
    """``Kd=value`` for the joint law, ``Kd=None, lam=value`` for Remark 3."""
    return {"Kd": value} if variant == "joint" else {"Kd": None, "lam": value}


def lyapunov(plant, ctrl, q, v, q_d, v_d, a_hat):
    """``V = 1/2 s^T H s + 1/2 a_tilde^T Gamma^-1 a_tilde`` for the true plant."""
    s = (v - v_d) + ctrl.Lambda @ (q - q_d)
    a_t = a_hat - plant.parameters
    return 0.5 * s @ plant.mass_matrix(q) @ s + 0.5 * a_t @ np.linalg.solve(ctrl.Gamma, a_t)


def lyapunov_rate(plant, ctrl, q, v, q_d, v_d, a_d, a_hat):
    """Exact ``dV/dt`` along the closed loop at one state, and the predicted value.

    ``dV/dt = s^T H s_dot + 1/2 s^T Hdot s + a_tilde^T Gamma^-1 a_hat_dot`` with
    ``s_dot = a - qr_ddot`` (the plant's acceleration under the controller's torque) and
    ``Hdot = C + C^T``. Predicted: ``-s^T K_D s`` (joint) or ``-lambda s^T H s`` (Remark 3).
    """
    L = ctrl.Lambda
    s = (v - v_d) + L @ (q - q_d)
    qr_ddot = a_d - L @ (v - v_d)
    tau, a_dot = ctrl.continuous_law(q, v, q_d, v_d, a_d, a_hat)
    acc = plant.forward_dynamics(q, v, tau)
    H, C = plant.mass_matrix(q), plant.coriolis_matrix(q, v)
    a_t = a_hat - plant.parameters
    vdot = s @ H @ (acc - qr_ddot) + s @ C @ s + a_t @ np.linalg.solve(ctrl.Gamma, a_dot)
    predicted = -(s @ ctrl.Kd @ s) if ctrl.variant == "joint" else -ctrl.lam * (s @ H @ s)
    return vdot, predicted


def random_spd(m, rng, cond=50.0, lo=0.1):
    """A random full (non-diagonal) SPD matrix, eigenvalues spread over [lo, lo cond]."""
    Q, _ = np.linalg.qr(rng.normal(size=(m, m)))
    G = Q @ np.diag(lo * np.geomspace(1.0, cond, m)) @ Q.T
    return 0.5 * (G + G.T)


@pytest.mark.parametrize("full_gamma", [False, True], ids=["diagonal-Gamma", "full-Gamma"])
@pytest.mark.parametrize("variant", ["joint", "remark3"])
@pytest.mark.parametrize("model_cls", [PaperArmModel, TwoLinkGravityArm])
def test_lyapunov_rate_equals_minus_s_kd_s_at_random_states(variant, model_cls, full_gamma):
    rng = np.random.default_rng(3)
    nominal = model_cls()
    plant = nominal.with_parameters(
        nominal.parameters * rng.uniform(0.5, 1.5, nominal.n_params)
    )
    kd = 3.0 if variant == "remark3" else np.array([[2.0, 0.3], [0.3, 1.5]])
    if full_gamma:  # V uses Gamma^-1: the cross terms cancel only with the full product
        gamma = random_spd(nominal.n_params, rng)
        off = gamma - np.diag(np.diag(gamma))
        assert np.abs(off).max() > 0.2 * np.abs(np.diag(gamma)).max()
    else:
        gamma = np.diag(rng.uniform(0.1, 2, nominal.n_params))
    ctrl = AdaptiveController(
        nominal,
        Lambda=[[20.0, 2.0], [2.0, 15.0]],
        Gamma=gamma,
        variant=variant,
        **_damping(variant, kd),
    )
    np.testing.assert_array_equal(ctrl.Gamma, gamma)
    for _ in range(20):
        q = np.array([0.4, 1.9]) + rng.normal(0, 0.3, 2)
        v, q_d, v_d, a_d = (rng.normal(0, 1.0, 2) for _ in range(4))
        a_hat = rng.normal(0, 0.2, nominal.n_params)
        vdot, predicted = lyapunov_rate(plant, ctrl, q, v, q_d, v_d, a_d, a_hat)
        # Exact identity: the cross terms cancel analytically; what is left is rounding
        # (terms of size |s|^2 |H| ~ 1..100, so 1e-12 relative to the largest term).
        scale = max(1.0, abs(predicted))
        assert abs(vdot - predicted) < 1e-11 * scale, (vdot, predicted)
        assert predicted < 0


@pytest.mark.parametrize("variant", ["joint", "remark3"])
def test_lyapunov_function_decreases_along_the_continuous_closed_loop(variant):
    plant = PaperArmModel(A_TRUE)
    damping = _damping(variant, 2.0 if variant == "joint" else 10.0)
    ctrl = AdaptiveController(
        PaperArmModel(), Lambda=10.0, Gamma=0.5, variant=variant, **damping
    )
    h, T = 2e-3, 2.0
    log = run_continuous(plant, ctrl, PE_REF, T, h, np.zeros(4))
    V, W = [], []
    for t, q, v, a in zip(log["t"], log["q"], log["v"], log["a_hat"], strict=True):
        q_d, v_d, a_d = PE_REF(t)
        V.append(lyapunov(plant, ctrl, q, v, q_d, v_d, a))
        W.append(lyapunov_rate(plant, ctrl, q, v, q_d, v_d, a_d, a)[1])
    V, W = np.array(V), np.array(W)
    # Non-increasing up to RK4 error: no step may increase V by more than 1e-10 V0
    # (measured: every step decreases V; the smallest decrease is 3e-8 V0).  V falls to
    # 4 % (joint) and 0.08 % (Remark 3) of V0 in 2 s.
    assert np.diff(V).max() < 1e-10 * V[0]
    assert V[-1] < 0.2 * V[0]
    # V(T) - V(0) equals the integral of Vdot = -s^T K_D s (Simpson's rule on the samples):
    # measured mismatch 7e-7 V0 (RK4 + Simpson error at h = 2 ms); bound 1e-5 V0. A wrong
    # sign or a missing term in the law shows as an O(1) mismatch.
    integral = h / 3 * (W[0] + W[-1] + 4 * W[1:-1:2].sum() + 2 * W[2:-1:2].sum())
    assert abs((V[-1] - V[0]) - integral) < 1e-5 * V[0]


def test_paper_arm_tracking_and_parameters_converge_in_continuous_time():
    # The paper's gains, a_hat(0) = 0, ideal plant, continuous-time adaptation.
    plant = PaperArmModel(A_TRUE)
    ctrl = AdaptiveController(PaperArmModel(), **PAPER_GAINS)
    log = run_continuous(plant, ctrl, PE_REF, 10.0, 2e-3, np.zeros(4))
    q_d = np.array([PE_REF(t)[0] for t in log["t"]])
    err_deg = np.rad2deg(np.abs(log["q"] - q_d))
    last = log["t"] >= 9.0
    # Measured: max error over the last second 3.2e-4 deg (joint 1); relative parameter
    # error 5.5e-5. Bounds 1e-3 deg and 2e-3 leave a 3x / 30x margin for the still
    # decaying transient (the parameter error keeps shrinking exponentially).
    assert err_deg[last].max() < 1e-3
    rel = np.linalg.norm(log["a_hat"][-1] - A_TRUE) / np.linalg.norm(A_TRUE)
    assert rel < 2e-3
    # and the error was large at the start (a_hat(0) = 0 is far from the truth).
    assert err_deg[log["t"] < 1.0].max() > 0.3


def test_full_gamma_estimates_converge_in_continuous_time():
    # The MIT-arm closed form with a random full SPD Gamma (eigenvalues 0.05..0.5, the
    # off-diagonal entries as large as the diagonal ones), the paper's Lambda and K_D,
    # a_hat(0) = 0, continuous-time law, the persistently exciting reference.
    rng = np.random.default_rng(11)
    gamma = random_spd(4, rng, cond=10.0, lo=0.05)
    plant = PaperArmModel(A_TRUE)
    ctrl = AdaptiveController(PaperArmModel(), Lambda=[20.0, 15.0], Kd=2.0, Gamma=gamma)
    # a full Gamma: the law's Gamma @ g branch (not the diagonal shortcut) runs
    assert np.abs(ctrl.Gamma - np.diag(np.diag(ctrl.Gamma))).max() > 0.01
    log = run_continuous(plant, ctrl, PE_REF, 6.0, 2e-3, np.zeros(4))
    rel = np.linalg.norm(log["a_hat"] - A_TRUE, axis=1) / np.linalg.norm(A_TRUE)
    # Measured: relative parameter error 1 at t = 0, 0.039 at 3 s, 0.0044 at 6 s (the
    # scalar Gamma = 0.2 of the paper: 0.087 and 0.0017); bounds 0.1 and 0.015.
    assert rel[0] == pytest.approx(1.0)
    assert rel[1500] < 0.1
    assert rel[-1] < 0.015
    # Tracking: measured max 0.75 deg (start), 0.0098 deg over the last second.
    q_d = np.array([PE_REF(t)[0] for t in log["t"]])
    err_deg = np.rad2deg(np.abs(log["q"] - q_d))
    assert err_deg[log["t"] >= 5.0].max() < 0.05 * err_deg.max()


def test_paper_arm_at_200_hz_tracks_and_estimates_within_sampling_bias():
    # The paper's setting: 200 Hz control, explicit Euler adaptation, estimate held.
    plant = PaperArmModel(A_TRUE)
    ctrl = AdaptiveController(PaperArmModel(), **PAPER_GAINS)
    log = run_sampled(plant, ctrl, PE_REF, 10.0, control_rate=200.0, substeps=5)
    err_deg = np.rad2deg(np.abs(log["q"] - log["q_d"]))
    late = log["t"] >= 8.0
    # Measured: 0.017 / 0.020 deg over the last 2 s. Sampling at 5 ms leaves a small
    # residual and a parameter bias (the discrete loop is not the continuous one): bound
    # 0.05 deg and 5 % relative parameter error (measured 0.66 %).
    assert err_deg[late].max() < 0.05
    rel = np.linalg.norm(log["a_hat"][-1] - A_TRUE) / np.linalg.norm(A_TRUE)
    assert rel < 0.05
    assert err_deg[late].max() < 0.1 * err_deg[log["t"] < 1.0].max()


def test_urdf_mit_arm_base_parameters_converge_on_the_reduced_closed_chain():
    # The same controller on the URDF arm (four-bar reduced to two coordinates) adapting its
    # 4 base parameters from a_hat(0) = 0; the plant carries a 0.5 kg load at the tip.
    from regressor_ctrl import add_payload, base_parameters
    from regressor_ctrl.models.mit_arm import MIT_ARM_URDF

    model = ClosedChainModel.from_urdf(MIT_ARM_URDF)
    base = base_parameters(model)
    plant = add_payload(model, "link2", 0.5, com=(0.34, 0.0, 0.0))
    a_true = base.coordinates_of(plant.parameters)
    # The 2nd and 3rd base coordinates are first moments (kg.m) whose regressor columns
    # are ~20x smaller than the inertias' (they enter multiplied by lengths ~0.05 m), so
    # their gains are 400x larger for comparable convergence rates.
    ctrl = AdaptiveController(base, Lambda=[20.0, 15.0], Kd=2.0, Gamma=[0.2, 80.0, 80.0, 0.2])
    log = run_continuous(plant, ctrl, PE_REF, 8.0, 4e-3, np.zeros(4))
    q_d = np.array([PE_REF(t)[0] for t in log["t"]])
    err_deg = np.rad2deg(np.abs(log["q"] - q_d))
    # Measured: 4.1e-4 deg over the last second, relative base-parameter error 2.3e-4.
    assert err_deg[log["t"] >= 7.0].max() < 2e-3
    rel = np.linalg.norm(log["a_hat"][-1] - a_true) / np.linalg.norm(a_true)
    assert rel < 2e-3


def test_hand_written_gravity_model_adaptation_beats_frozen_estimates():
    # A user's model (not from this library) with gravity: the same controller code works.
    nominal = TwoLinkGravityArm()
    plant = TwoLinkGravityArm((0.6, 0.25, 0.2, 7.0, 2.5))
    ref = sinusoid_reference([0.3, 1.2], [[0.5, 0.2], [0.4, 0.3]], [[1.3, 3.1], [1.7, 2.9]])
    errors = {}
    for frozen in (False, True):
        ctrl = AdaptiveController(
            nominal,
            Lambda=10.0,
            Kd=20.0,
            Gamma=[5, 5, 5, 200, 200],
            a_hat0=nominal.parameters,
            options=AdaptationOptions(frozen=frozen),
        )
        log = run_continuous(plant, ctrl, ref, 6.0, 2e-3, nominal.parameters)
        q_d = np.array([ref(t)[0] for t in log["t"]])
        errors[frozen] = np.abs(log["q"] - q_d)[log["t"] >= 4.0].max()
    # Measured over 4..6 s: 6.2e-4 rad adaptive vs 9.0e-3 rad frozen (14.6x); bound 10x.
    assert errors[False] < 0.1 * errors[True]


def test_remark3_torque_is_computed_torque_with_critical_damping():
    # With Lambda = lambda I: tau = H_hat (a_d - 2 lambda e_dot - lambda^2 e) + C_hat qr_dot.
    model = PaperArmModel(A_TRUE)
    lam = 7.0
    ctrl = AdaptiveController.remark3(model, Lambda=lam, lam=lam, Gamma=1.0, a_hat0=A_TRUE)
    rng = np.random.default_rng(0)
    q, v, q_d, v_d, a_d = (rng.normal(0, 1, 2) for _ in range(5))
    e, e_dot = q - q_d, v - v_d
    expected = model.mass_matrix(q) @ (
        a_d - 2 * lam * e_dot - lam**2 * e
    ) + model.coriolis_matrix(q, v) @ (v_d - lam * e)
    np.testing.assert_allclose(
        ctrl(0.0, q, v, q_d, v_d, a_d), expected, rtol=1e-12, atol=1e-12
    )


def test_joint_torque_is_y_a_hat_minus_kd_s_and_robust_term_adds():
    model = PaperArmModel()
    rng = np.random.default_rng(1)
    a_hat = rng.normal(0, 0.1, 4)
    robust = SlidingModeTerm([0.5, 0.3])
    plain = AdaptiveController(model, Lambda=[20, 15], Kd=2.0, Gamma=0.2, a_hat0=a_hat)
    rob = AdaptiveController(
        model, Lambda=[20, 15], Kd=2.0, Gamma=0.2, a_hat0=a_hat, robust=robust
    )
    q, v, q_d, v_d, a_d = (rng.normal(0, 1, 2) for _ in range(5))
    L = np.diag([20.0, 15.0])
    s = (v - v_d) + L @ (q - q_d)
    Y = model.regressor(q, v, v_d - L @ (q - q_d), a_d - L @ (v - v_d))
    assert plain.Y is None  # no step yet
    np.testing.assert_allclose(
        plain(0.0, q, v, q_d, v_d, a_d), Y @ a_hat - 2.0 * s, rtol=1e-13
    )
    np.testing.assert_allclose(plain.s, s, rtol=1e-14)
    np.testing.assert_allclose(plain.Y, Y, rtol=1e-14)  # the step's Y, public
    plain.Y[0, 0] += 1.0  # a copy: the controller's own is untouched
    np.testing.assert_allclose(plain.Y, Y, rtol=1e-14)
    plain.reset()
    assert plain.Y is None
    np.testing.assert_allclose(
        rob(0.0, q, v, q_d, v_d, a_d),
        Y @ a_hat - 2.0 * s - [0.5, 0.3] * np.sign(s),
        rtol=1e-13,
    )


def test_reset_restores_initial_estimate():
    ctrl = AdaptiveController(PaperArmModel(), **PAPER_GAINS)
    log = run_sampled(PaperArmModel(A_TRUE), ctrl, PE_REF, 0.2, control_rate=200.0)
    assert np.abs(log["a_hat"][-1]).max() > 0
    ctrl.reset()
    np.testing.assert_array_equal(ctrl.a_hat, np.zeros(4))
    np.testing.assert_array_equal(ctrl.s, np.zeros(2))
    # after reset, time may start again from 0
    ctrl(0.0, *PE_REF(0.0)[:1], np.zeros(2), *PE_REF(0.0))


def test_time_going_backwards_is_an_error():
    ctrl = AdaptiveController(PaperArmModel(), **PAPER_GAINS)
    x = PE_REF(0.0)
    ctrl(1.0, x[0], x[1], *x)
    with pytest.raises(InvalidInputError, match=r"backwards.*reset"):
        ctrl(0.5, x[0], x[1], *x)


@pytest.mark.parametrize(
    ("kwargs", "exc", "match"),
    [
        ({"Lambda": [[20, 1], [0, 15]]}, GainError, "Lambda.*symmetric"),
        ({"Lambda": [20, -1]}, GainError, "Lambda.*positive definite"),
        ({"Kd": [[1, 2], [2, 1]]}, GainError, "Kd.*positive definite"),
        ({"Gamma": [1, 1, 1]}, ShapeError, "Gamma"),
        ({"Gamma": 0.0}, GainError, "Gamma.*positive definite"),
        ({"a_hat0": [0, 0]}, ShapeError, "a_hat0"),
        ({"a_hat0": [0, np.nan, 0, 0]}, NonFiniteError, "a_hat0"),
        ({"variant": "fast"}, InvalidInputError, "variant"),
        ({"variant": "remark3", "Kd": None, "lam": [1.0, 2.0]}, GainError, "lam.*scalar"),
        ({"variant": "remark3", "Kd": None, "lam": -1.0}, GainError, "lam.*positive"),
        ({"variant": "remark3", "Kd": None}, GainError, "lam.*required"),
        ({"variant": "remark3", "lam": 2.0}, GainError, "Kd.*must be None.*lam="),
        ({"lam": 2.0}, GainError, "lam.*only with variant"),
        ({"robust": SlidingModeTerm([1, 1, 1])}, ShapeError, "eta"),
        ({"robust": 0.5}, InvalidInputError, "SlidingModeTerm"),
        ({"options": {"dead_zone": 0.1}}, InvalidInputError, "AdaptationOptions"),
    ],
)
def test_bad_construction_arguments_raise_clear_errors(kwargs, exc, match):
    args = {**PAPER_GAINS, **kwargs}
    with pytest.raises(exc, match=match):
        AdaptiveController(PaperArmModel(), **args)


def test_not_a_model_is_rejected():
    with pytest.raises(InvalidInputError, match="Parameterization or a DynamicsModel"):
        AdaptiveController(object(), **PAPER_GAINS)


@pytest.mark.parametrize("which", range(5))
def test_nan_or_wrongly_shaped_measurement_raises(which):
    ctrl = AdaptiveController(PaperArmModel(), **PAPER_GAINS)
    args = [np.array([0.3, 1.8]), np.zeros(2), np.array([0.3, 1.8]), np.zeros(2), np.zeros(2)]
    names = ["q", "v", "q_d", "v_d", "a_d"]
    bad = list(args)
    bad[which] = np.array([np.nan, 0.0])
    with pytest.raises(NonFiniteError, match=names[which]):
        ctrl(0.0, *bad)
    bad[which] = np.zeros(3)
    with pytest.raises(ShapeError, match=rf"{names[which]}.*\(2,\)"):
        ctrl(0.0, *bad)
    with pytest.raises(NonFiniteError, match="t "):
        ctrl(float("nan"), *args)


# --- Panda from example-robot-data ---------------------------------------------------
PANDA_Q0 = np.array([0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785])


@pytest.mark.parametrize("variant", ["joint", "remark3"])
def test_lyapunov_rate_identity_on_panda_with_all_70_parameters(panda_with_payload, variant):
    nominal, plant = panda_with_payload
    rng = np.random.default_rng(5)
    ctrl = AdaptiveController(
        nominal,
        Lambda=8.0,
        Gamma=rng.uniform(0.5, 2.0, 70),
        variant=variant,
        **_damping(variant, 4.0),
    )
    for _ in range(5):
        q = PANDA_Q0 + rng.normal(0, 0.3, 7)
        v, q_d, v_d, a_d = (rng.normal(0, 1.0, 7) for _ in range(4))
        a_hat = nominal.parameters + rng.normal(0, 0.01, 70)
        vdot, predicted = lyapunov_rate(plant, ctrl, q, v, q_d, v_d, a_d, a_hat)
        # Terms of size up to ~1e3 (gravity torques x s); rounding 1e-12 relative.
        assert abs(vdot - predicted) < 1e-10 * max(1.0, abs(predicted))


def test_panda_payload_adaptation_cuts_tracking_error_at_least_5x(panda_with_payload):
    from regressor_ctrl.parameterization import payload_parameters

    nominal, plant = panda_with_payload
    param = payload_parameters(nominal, "panda_link7")
    a_true = param.coordinates_of(plant.parameters)
    rng = np.random.default_rng(0)
    ref = sinusoid_reference(
        PANDA_Q0,
        np.column_stack([np.full(7, 0.4), np.full(7, 0.2)]),
        np.column_stack([rng.uniform(1.0, 2.0, 7), rng.uniform(2.5, 4.0, 7)]),
    )
    T = 4.0
    worst, a_hat = {}, None
    for frozen in (True, False):  # frozen at a_hat0 = 0: the payload ignored
        ctrl = AdaptiveController(
            param,
            Lambda=10.0,
            Kd=20.0,
            Gamma=[20, 2, 2, 2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2],
            options=AdaptationOptions(frozen=frozen),
        )
        log = run_sampled(plant, ctrl, ref, T, control_rate=1000.0, substeps=2)
        worst[frozen] = np.abs(log["q"] - log["q_d"])[log["t"] >= T - 1.0].max()
        a_hat = log["a_hat"][-1]
    # Measured over the last second: 2.79 deg ignoring the 2 kg payload, 0.034 deg
    # adapting its 10 parameters (82x). The issue asks for at least 5x.
    assert worst[False] < worst[True] / 5
    assert worst[False] < 0.1 * np.pi / 180
    # The payload mass is well excited (gravity on every pitch joint): within 1 %
    # (measured 2.004 kg vs 2.0 kg).
    assert abs(a_hat[0] - a_true[0]) < 0.01 * a_true[0]


def test_bare_model_means_all_parameters(panda_with_payload):
    from regressor_ctrl.parameterization import all_parameters

    nominal, _ = panda_with_payload
    rng = np.random.default_rng(11)
    a0 = nominal.parameters * rng.uniform(0.8, 1.2, 70)
    bare = AdaptiveController(nominal, 10.0, 20.0, 0.5, a_hat0=a0)
    explicit = AdaptiveController(all_parameters(nominal), 10.0, 20.0, 0.5, a_hat0=a0)
    assert bare.parameter_names == explicit.parameter_names == list(nominal.parameter_names)
    for k in range(3):
        q = PANDA_Q0 + rng.normal(0, 0.2, 7)
        args = (q, rng.normal(0, 1, 7), q + 0.01, rng.normal(0, 1, 7), rng.normal(0, 1, 7))
        np.testing.assert_allclose(
            bare(0.01 * k, *args), explicit(0.01 * k, *args), rtol=1e-12
        )
        np.testing.assert_allclose(bare.a_hat, explicit.a_hat, rtol=1e-12)


@pytest.fixture(scope="module")
def lean_cases(panda):
    """label -> factory of one fresh controller (the parameterisations built once)."""
    from regressor_ctrl.dynamics import RobotModel
    from regressor_ctrl.parameterization import base_parameters, payload_parameters

    rng = np.random.default_rng(5)
    link7 = payload_parameters(panda, "panda_link7")  # a column slice plus pi_known
    hand = payload_parameters(panda, "panda_hand")  # welded on: a 10x10 block
    base = base_parameters(panda)  # a dense block
    L, Kd = random_spd(7, rng, 5.0, 5.0), random_spd(7, rng, 5.0, 10.0)
    G10 = random_spd(10, rng, 20.0, 0.1)
    friction = RobotModel.from_example_robot_data("panda", extra_columns=("viscous",))
    closed_chain = ClosedChainModel.from_urdf(MIT_ARM_URDF)
    return {
        "all, scalar gains": lambda: AdaptiveController(panda, 10.0, 20.0, 0.1),
        "payload slice, vector gains": lambda: AdaptiveController(
            link7, np.linspace(5, 11, 7), np.linspace(10, 30, 7), np.geomspace(0.1, 10, 10)
        ),
        "welded payload, full Lambda and Kd": lambda: AdaptiveController(hand, L, Kd, 1.0),
        "base parameters, Remark 3": lambda: AdaptiveController.remark3(
            base, 8.0, 6.0, 0.05, a_hat0=base.coordinates_of(panda.parameters)
        ),
        "full Gamma, frozen mass, robust term": lambda: AdaptiveController(
            link7,
            10.0,
            20.0,
            G10,
            options=AdaptationOptions(frozen=[True] + [False] * 9),
            robust=SlidingModeTerm(0.5, 0.1),
        ),
        "bounds, trapezoidal, sigma, dead zone": lambda: AdaptiveController(
            link7,
            10.0,
            20.0,
            1.0,
            options=AdaptationOptions(
                bounds=(-5.0, 5.0), discrete=False, sigma=0.1, dead_zone=0.05
            ),
        ),
        "friction columns (checked kernel)": lambda: AdaptiveController(
            friction, 10.0, 20.0, 0.1, a_hat0=friction.parameters
        ),
        "closed form (its unchecked kernel)": lambda: AdaptiveController(
            PaperArmModel(), **PAPER_GAINS
        ),
        "closed chain (no unchecked kernel)": lambda: AdaptiveController(
            closed_chain, **PAPER_GAINS, a_hat0=np.full(closed_chain.n_params, 0.01)
        ),
    }


@pytest.mark.parametrize(
    "label",
    [
        "all, scalar gains",
        "payload slice, vector gains",
        "welded payload, full Lambda and Kd",
        "base parameters, Remark 3",
        "full Gamma, frozen mass, robust term",
        "bounds, trapezoidal, sigma, dead zone",
        "friction columns (checked kernel)",
        "closed form (its unchecked kernel)",
        "closed chain (no unchecked kernel)",
    ],
)
def test_one_function_step_is_the_layered_step_bit_for_bit(label, lean_cases, monkeypatch):
    # float64 arrays take AdaptiveController.__call__'s one-function step; the same
    # values as lists take the layered one (check_step_inputs, _step, _signals, the law,
    # _torque). Same arithmetic in the same order: equal to the last bit, over a run
    # that adapts, with a freeze and a set_a_hat in the middle.
    import regressor_ctrl.control.base as base_module

    with accel.disabled():  # the Python one-function step (the compiled one: test_accel)
        lean, layered = lean_cases[label](), lean_cases[label]()
    a_hat0 = lean.a_hat
    calls = []
    checked = base_module.check_step_inputs

    def spy(*args, **kwargs):
        calls.append(1)
        return checked(*args, **kwargs)

    monkeypatch.setattr(base_module, "check_step_inputs", spy)
    n = lean.nv
    q0 = PANDA_Q0 if n == 7 else D([45.0, 134.0])
    rng = np.random.default_rng(7)
    for k in range(12):
        q = q0 + rng.normal(0, 0.2, n)
        args = (q, rng.normal(0, 1, n), q + rng.normal(0, 0.05, n), rng.normal(0, 1, n),
                rng.normal(0, 1, n))  # fmt: skip
        t = 1e-3 * k
        before = len(calls)
        tau = lean(t, *args)
        assert len(calls) == before  # the one-function step validated by itself
        tau_ref = layered(t, *(x.tolist() for x in args))
        assert len(calls) == before + 1
        np.testing.assert_array_equal(tau, tau_ref)
        np.testing.assert_array_equal(lean.a_hat, layered.a_hat)
        np.testing.assert_array_equal(lean.a_hat_dot, layered.a_hat_dot)
        np.testing.assert_array_equal(lean.s, layered.s)
        if k == 5:
            for c in (lean, layered):
                c.freeze(np.arange(c.n_coordinates) % 3 == 0)
        if k == 8:
            a_new = lean.a_hat * 1.01
            for c in (lean, layered):
                c.unfreeze()
                c.set_a_hat(a_new)
    assert np.any(lean.a_hat != a_hat0)  # it adapted


def test_one_function_step_raises_what_the_layered_step_raises(panda):
    ctrl = AdaptiveController(panda, 10.0, 20.0, 0.1)
    q = PANDA_Q0.copy()
    good = (q, np.zeros(7), q, np.zeros(7), np.zeros(7))
    for i, bad in enumerate((np.nan, np.inf, -np.inf)):
        for j, name in enumerate(("q (measured)", "v (measured)", "q_d", "v_d", "a_d")):
            args = [x.copy() for x in good]
            args[j][i] = bad
            with pytest.raises(NonFiniteError, match=rf"^{re.escape(name)} contains"):
                ctrl(0.0, *args)
    with pytest.raises(ShapeError, match="q_d"):
        ctrl(0.0, q, np.zeros(7), q[:6], np.zeros(7), np.zeros(7))
    with pytest.raises(NonFiniteError):
        ctrl(float("nan"), *good)
    ctrl(1.0, *good)
    with pytest.raises(InvalidInputError, match="backwards"):
        ctrl(0.5, *good)


# --- robust adaptation in closed loop (issue 9, items 1-2) --------------------------------
def _mit_run(mode, duration, imperfections, *, traj=None, a_hat0=None, Gamma=0.2):
    """The paper's controller on the closed-form MIT arm, through simulate()."""
    import warnings

    from regressor_ctrl.simulation import simulate
    from regressor_ctrl.trajectories import QuinticTrajectory

    q_s, q_e = np.deg2rad([20.0, 100.0]), np.deg2rad([70.0, 160.0])
    traj = QuinticTrajectory(q_s, q_e, 0.5) if traj is None else traj
    ctrl = AdaptiveController(
        PaperArmModel(), [20.0, 15.0], 2.0, Gamma, a_hat0=a_hat0,
        options=AdaptationOptions.named(mode),
    )  # fmt: skip
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        log = simulate(
            PaperArmModel(A_TRUE), ctrl, traj, duration, imperfections=imperfections,
            q0=traj(0.0)[0], v0=np.zeros(2),
        )  # fmt: skip
    return log, ctrl, [type(w.message).__name__ for w in caught]


def test_robust_default_stops_the_noise_driven_drift_the_plain_law_shows():
    # A shortened drift scenario: holding a set point from the exact estimates with 5x
    # the MIT arm's tachometer noise (0.05 rad/s) and Gamma = 1, so the plain law's
    # drift Gamma lambda sigma^2 = 0.05 kg.m^2/s shows in 4 s (at the paper's 0.01 rad/s
    # and Gamma = 0.2 the same drift needs minutes: benchmarks/soak.py).
    from regressor_ctrl.simulation import Imperfections
    from regressor_ctrl.trajectories import QuinticTrajectory

    q = np.deg2rad([45.0, 130.0])
    imp = Imperfections.mit_arm(velocity_noise_std=0.05)
    hold = QuinticTrajectory(q, q, 1.0)
    dev = {}
    for mode in ("plain", "robust"):
        log, ctrl, _ = _mit_run(mode, 4.0, imp, traj=hold, a_hat0=A_TRUE, Gamma=1.0)
        dev[mode] = np.abs(log.a_hat - A_TRUE).max(axis=0)
    # Measured: plain moved a1 by 0.220 (predicted 20 * 0.05^2 * 4 s = 0.20) and a2 by
    # 0.200 kg.m^2 (8x its true 0.0285); robust (band 0.2247 rad/s, never left by the
    # noise here) did not move at all.
    assert dev["plain"][0] > 0.15 and dev["plain"][1] > 0.15
    assert np.all(dev["robust"] == 0.0)
    assert ctrl.dead_zone == pytest.approx(0.2247, abs=1e-4)


def test_no_update_on_clipped_joints_stops_the_wind_up_under_a_half_newton_metre_limit():
    # The case: the case study's motion with a 0.5 N.m torque limit, 5 s.
    from regressor_ctrl.simulation import Imperfections

    imp = Imperfections.mit_arm(torque_limit=0.5)
    growth, final = {}, {}
    for mode in ("plain", "robust"):
        log, _, caught = _mit_run(mode, 5.0, imp)
        growth[mode] = np.abs(log.a_hat).max() / np.abs(A_TRUE).max()
        final[mode] = np.rad2deg(np.abs(log.q[-1] - log.q_d[-1])).max()
        assert "SaturationWarning" in caught
        assert ("EstimateGrowthWarning" in caught) == (mode == "plain")
    # Measured max |a_hat| / max |a_true| on this plant (MIT_A_TRUE): plain 133, robust
    # 0.13; final error plain 5.3 deg, robust 0.004 deg (the arm gets there, slowly). On
    # the case study's plant (the URDF's a) the same runs give 118 (the 118x) and
    # 0.20, 3.7 and 0.004 deg.
    assert growth["plain"] > 100.0
    assert growth["robust"] < 0.3
    assert final["robust"] < 0.05 < final["plain"]


def test_saturation_rule_recomputes_only_the_clipped_sample_with_zeroed_rows():
    from _control_helpers import assert_plain_law_ignores_clipping, clip_one_joint

    ctrl = AdaptiveController(PaperArmModel(), [20.0, 15.0], 2.0, 0.2)
    args, rate = clip_one_joint(ctrl, np.array([0.3, 1.9]), [-1.0, 1.5])  # joint 1 clipped
    masked = -0.2 * ctrl.Y[1] * ctrl.s[1]  # -Gamma Y^T s with s_1 = 0
    np.testing.assert_allclose(ctrl.a_hat_dot, masked, rtol=1e-15)
    assert not np.allclose(masked, rate)
    ctrl(0.005, *args)  # the held (recomputed) rate is what is integrated, from a_hat0 = 0
    np.testing.assert_allclose(ctrl.a_hat, 0.005 * masked, rtol=1e-15)
    plain = AdaptiveController(
        PaperArmModel(), [20.0, 15.0], 2.0, 0.2, options=AdaptationOptions.plain()
    )
    assert_plain_law_ignores_clipping(plain, args)  # "ignore": the paper's law
