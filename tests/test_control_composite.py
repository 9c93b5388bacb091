"""Composite adaptation: Lyapunov identity, exact prediction, convergence, torque source."""

from __future__ import annotations

import contextlib

import numpy as np
import pytest

from _control_helpers import MIT_A_TRUE as A_TRUE
from _control_helpers import MIT_PE_REF as PE_REF
from _control_helpers import TwoLinkGravityArm, run_sampled
from regressor_ctrl.control import AdaptationOptions, AdaptiveController
from regressor_ctrl.control.composite import (
    CompositeAdaptiveController,
    PredictionErrorFilter,
)
from regressor_ctrl.exceptions import (
    EstimateGrowthWarning,
    GainError,
    InvalidInputError,
    ModelError,
    SaturationWarning,
)
from regressor_ctrl.models.mit_arm import PaperArmModel
from regressor_ctrl.simulation import Imperfections, simulate
from regressor_ctrl.trajectories import SinusoidTrajectory

PAPER = {"Lambda": [20.0, 15.0], "Kd": 2.0, "Gamma": 0.2}


def composite_lyapunov_rate(plant, ctrl, q, v, q_d, v_d, a_d, a_hat, W, y, P):
    """Exact ``dV/dt`` of ``V = 1/2 s^T H s + 1/2 a_tilde^T P^-1 a_tilde`` at one state."""
    L = ctrl.Lambda
    s = (v - v_d) + L @ (q - q_d)
    qr_ddot = a_d - L @ (v - v_d)
    tau, a_dot, Pinv_dot = ctrl.continuous_law(q, v, q_d, v_d, a_d, a_hat, W, y, P)
    acc = plant.forward_dynamics(q, v, tau)
    H, C = plant.mass_matrix(q), plant.coriolis_matrix(q, v)
    a_t = a_hat - plant.parameters
    Pinv = np.linalg.inv(P)
    vdot = (
        s @ H @ (acc - qr_ddot) + s @ C @ s + a_t @ Pinv @ a_dot + 0.5 * a_t @ Pinv_dot @ a_t
    )
    return vdot, s, a_t, Pinv


@pytest.mark.parametrize("gain", ["constant", "bgf"])
@pytest.mark.parametrize("model_cls", [PaperArmModel, TwoLinkGravityArm])
def test_lyapunov_rate_identity_at_random_states(model_cls, gain):
    rng = np.random.default_rng(7)
    nominal = model_cls()
    m = nominal.n_params
    plant = nominal.with_parameters(nominal.parameters * rng.uniform(0.5, 1.5, m))
    ctrl = CompositeAdaptiveController(
        nominal,
        Lambda=[[20.0, 2.0], [2.0, 15.0]],
        Kd=[[2.0, 0.3], [0.3, 1.5]],
        Gamma=np.diag(rng.uniform(0.1, 0.5, m)),
        R=[[1.5, 0.2], [0.2, 0.7]],
        gain=gain,
        gain_bound=2.0,
        forgetting=0.7,
    )
    for _ in range(10):
        q = np.array([0.4, 1.9]) + rng.normal(0, 0.3, 2)
        v, q_d, v_d, a_d = (rng.normal(0, 1.0, 2) for _ in range(4))
        a_hat = rng.normal(0, 0.2, m)
        W = rng.normal(size=(2, m))
        y = W @ plant.parameters  # the filters' identity W a = y for the true a
        A = rng.normal(size=(m, m))
        P = 0.05 * (A @ A.T) + 0.05 * np.eye(m)  # ||P|| < k_0 = 2 here
        vdot, s, a_t, Pinv = composite_lyapunov_rate(
            plant, ctrl, q, v, q_d, v_d, a_d, a_hat, W, y, P
        )
        e = W @ a_t
        predicted = -(s @ ctrl.Kd @ s) - e @ ctrl.R @ e
        if gain == "bgf":  # -s K s - 1/2 e R e - lambda/2 a~ P^-1 a~
            lam = 0.7 * (1.0 - np.linalg.eigvalsh(P)[-1] / 2.0)
            assert lam > 0
            predicted += 0.5 * e @ ctrl.R @ e - 0.5 * lam * a_t @ Pinv @ a_t
        # exact identity; rounding 1e-13 relative measured
        assert abs(vdot - predicted) < 1e-10 * max(1.0, abs(predicted)), (vdot, predicted)
        assert predicted < 0


@pytest.mark.parametrize(
    ("source", "bound_200", "bound_1000"),
    # measured max |W a - y| over t in [0.5, 1.2] s (|y| up to 0.87 N.m, 1.2 W for energy):
    # momentum 2.2e-5 / 8.9e-7 (second order in dt: x25 for x5 rate), energy 3.1e-4 /
    # 1.2e-5 (second order), torque with a finite-difference acceleration 4.1e-3 / 8.1e-4
    # (first order).
    [("momentum", 5e-5, 2e-6), ("energy", 6e-4, 3e-5), ("torque", 8e-3, 1.6e-3)],
)
def test_prediction_is_exact_up_to_the_sampling(source, bound_200, bound_1000):
    plant = PaperArmModel(A_TRUE)
    ctrl = CompositeAdaptiveController(
        PaperArmModel(), Lambda=[20.0, 15.0], Kd=2.0, Gamma=1e-12, a_hat0=A_TRUE, source=source
    )
    worst = {}
    for rate in (200.0, 1000.0):
        ctrl.reset()
        res = []

        def probe(t, q, v, q_d, v_d, a_d, _res=res):
            tau = ctrl(t, q, v, q_d, v_d, a_d)
            _res.append(ctrl.filter.W @ A_TRUE - ctrl.filter.y)
            return tau

        run_sampled(plant, probe, PE_REF, 1.2, control_rate=rate, substeps=2)
        worst[rate] = np.abs(np.array(res[int(0.5 * rate) :])).max()
    assert worst[200.0] < bound_200
    assert worst[1000.0] < bound_1000
    if source == "torque":
        assert worst[1000.0] > 0.5 * bound_1000 / 2  # visibly first-order (not exact)


def _time_to(log, a_true, level=0.05):
    err = np.linalg.norm(log["a_hat"] - a_true, axis=1) / np.linalg.norm(a_true)
    bad = np.flatnonzero(err > level)
    return log["t"][bad[-1] + 1] if bad.size and bad[-1] + 1 < err.size else np.inf


def test_bgf_composite_converges_sooner_than_the_tracking_law():
    # Same plant, reference, Lambda, K_D and initial gain scale (Gamma = P(0) = 0.2 I),
    # 200 Hz, ideal plant. Measured time to ||a_hat - a|| <= 5 % ||a||: tracking law
    # 3.29 s, composite momentum + BGF 1.92 s (1.7x sooner; R = 5 N.m^-2 s^-1: 1.36 s).
    plant = PaperArmModel(A_TRUE)
    logs = {}
    for name, ctrl in {
        "tracking": AdaptiveController(PaperArmModel(), **PAPER),
        "bgf": CompositeAdaptiveController(PaperArmModel(), **PAPER, gain="bgf"),
    }.items():
        logs[name] = run_sampled(plant, ctrl, PE_REF, 6.0, control_rate=200.0)
        assert _time_to(logs[name], A_TRUE) < 4.0
    assert _time_to(logs["bgf"], A_TRUE) < 0.65 * _time_to(logs["tracking"], A_TRUE)
    assert np.linalg.norm(logs["bgf"]["a_hat"][-1] - A_TRUE) < 0.005 * np.linalg.norm(A_TRUE)


def test_bounded_gain_forgetting_keeps_the_gain_below_k0():
    plant = PaperArmModel(A_TRUE)
    ctrl = CompositeAdaptiveController(PaperArmModel(), **PAPER, gain="bgf", forgetting=2.0)
    norms = []

    def probe(t, *args):
        tau = ctrl(t, *args)
        norms.append(np.linalg.eigvalsh(ctrl.P)[[0, -1]])
        return tau

    run_sampled(plant, probe, PE_REF, 3.0, control_rate=200.0)
    norms = np.array(norms)
    assert norms[:, 1].max() <= 0.2 * (1 + 1e-9)  # k_0 = ||Gamma|| = 0.2 by default
    # the excitation shrank P: measured eigenvalues 0.034 .. 0.129 at t = 3 s
    assert norms[-1, 0] < 0.05
    assert norms[-1, 1] < 0.15
    assert ctrl.forgetting_rate() > 0.0


def _pe_trajectory():
    omegas = np.array([[2.1, 5.3, 1.0], [2.1, 5.3, 3.7]])
    return SinusoidTrajectory(
        np.deg2rad([[30.0, 15.0, 0.0], [30.0, 15.0, 35.0]]),
        omegas / (2 * np.pi),
        offset=np.deg2rad([45.0, 134.0]),
    )


@contextlib.contextmanager
def _saturating(grows=False):
    """A 1 N.m run warns that it saturates; ``grows``: also that its estimates grow
    (above 10x their scale: the plain law predicting with the commanded torque)."""
    with pytest.warns(SaturationWarning, match="torque limit was active"):
        if grows:
            with pytest.warns(EstimateGrowthWarning, match="grew to"):
                yield
        else:
            yield


def test_applied_torque_removes_the_saturation_bias():
    # 1 N.m saturation, the paper's law (plain options: adapting through the clipping):
    # 12 % (applied) to 16 % (commanded) of the commanded samples are clipped.
    # Predicting with the commanded torque makes W a = y false there: error at t = 4 s
    # 345 % (measured; the estimates wander). The applied torque (simulate's callback)
    # keeps the identity: 11.6 % at 4 s (5.4 % at 6 s).
    plant = PaperArmModel(A_TRUE)
    imp = Imperfections(torque_limit=1.0)
    err = {}
    for torque in ("commanded", "applied"):
        ctrl = CompositeAdaptiveController(
            PaperArmModel(), **PAPER, gain="bgf", torque=torque,
            options=AdaptationOptions.plain(),
        )  # fmt: skip
        cb = ctrl.simulation_callback if torque == "applied" else None
        with _saturating(grows=torque == "commanded"):
            log = simulate(plant, ctrl, _pe_trajectory(), 4.0, imperfections=imp, callback=cb)
        err[torque] = np.linalg.norm(log.a_hat[-1] - A_TRUE) / np.linalg.norm(A_TRUE)
        assert 0.05 < np.mean(np.abs(log.tau_cmd) > 1.0) < 0.2
    assert err["applied"] < 0.15
    assert err["commanded"] > 1.0
    # without saturation both are the same run
    logs = []
    for torque in ("commanded", "applied"):
        ctrl = CompositeAdaptiveController(PaperArmModel(), **PAPER, torque=torque)
        cb = ctrl.simulation_callback if torque == "applied" else None
        logs.append(simulate(plant, ctrl, _pe_trajectory(), 0.5, callback=cb).a_hat)
    np.testing.assert_allclose(logs[0], logs[1], rtol=0, atol=1e-15)


def test_simulate_feeds_the_applied_torque_through_the_loop_hook():
    # no callback: simulate calls observe_applied_torque after each step; same run as
    # with the explicit callback, and a commanded-torque controller ignores the hook
    plant = PaperArmModel(A_TRUE)
    imp = Imperfections(torque_limit=1.0)
    runs = []
    for torque, cb in (("applied", False), ("applied", True), ("commanded", False)):
        ctrl = CompositeAdaptiveController(PaperArmModel(), **PAPER, gain="bgf", torque=torque)
        callback = ctrl.simulation_callback if cb else None
        with _saturating():  # the saturation rule (default options): no growth
            runs.append(simulate(plant, ctrl, _pe_trajectory(), 0.5, imperfections=imp,
                                 callback=callback).a_hat)  # fmt: skip
    np.testing.assert_array_equal(runs[0], runs[1])
    assert np.abs(runs[0] - runs[2]).max() > 1e-4  # saturation: the two sources differ


def test_applied_torque_must_be_reported():
    ctrl = CompositeAdaptiveController(PaperArmModel(), **PAPER, torque="applied")
    args = (np.array([0.5, 2.0]), np.zeros(2), np.array([0.5, 2.0]), np.zeros(2), np.zeros(2))
    ctrl(0.0, *args)
    with pytest.raises(InvalidInputError, match="observe_torque"):
        ctrl(0.005, *args)
    ctrl.reset()
    ctrl(0.0, *args)
    ctrl.observe_torque([0.1, 0.2])
    ctrl(0.005, *args)


@pytest.mark.parametrize(
    ("kwargs", "exc", "match"),
    [
        ({"source": "jerk"}, InvalidInputError, "source must be one of"),
        ({"gain": "rls"}, InvalidInputError, "gain must be one of"),
        ({"torque": "measured"}, InvalidInputError, "torque must be one of"),
        ({"bandwidth": -1.0}, InvalidInputError, "bandwidth must be a positive"),
        ({"gain": "bgf", "gain_bound": 0.1}, GainError, "gain_bound"),
        ({"R": -1.0}, GainError, "R"),
        ({"forgetting": 0.0}, InvalidInputError, "forgetting"),
    ],
)
def test_bad_arguments_raise_clear_errors(kwargs, exc, match):
    with pytest.raises(exc, match=match):
        CompositeAdaptiveController(PaperArmModel(), **PAPER, **kwargs)


def test_energy_source_needs_a_potential_energy():
    with pytest.raises(ModelError, match="potential_energy_regressor"):
        PredictionErrorFilter(
            __import__(
                "regressor_ctrl.control._parameters", fromlist=["x"]
            ).as_parameterization(TwoLinkGravityArm()),
            "energy",
            10.0,
        )


def test_panda_payload_momentum_composite_with_offset(panda_with_payload):
    # A payload parameterisation has a known part pi_known (the arm): it moves to y.
    from regressor_ctrl.parameterization import payload_parameters

    nominal, plant = panda_with_payload
    param = payload_parameters(nominal, "panda_link7")
    a_true = param.coordinates_of(plant.parameters)
    ctrl = CompositeAdaptiveController(param, Lambda=10.0, Kd=20.0, Gamma=1e-12, a_hat0=a_true)
    q0 = np.array([0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785])
    rng = np.random.default_rng(0)
    A, w = rng.uniform(0.1, 0.3, 7), rng.uniform(1.0, 3.0, 7)

    def ref(t):
        return q0 + A * np.sin(w * t), A * w * np.cos(w * t), -A * w**2 * np.sin(w * t)

    res = []

    def probe(t, *args):
        tau = ctrl(t, *args)
        res.append(np.abs(ctrl.prediction_error).max())
        return tau

    run_sampled(plant, probe, ref, 1.0, control_rate=1000.0, substeps=2)
    # |y| ~ 10..60 N.m (gravity); measured residual 1.2e-5 N.m at 1 kHz
    assert max(res[200:]) < 1e-4


def test_set_a_hat_and_freeze():
    ctrl = CompositeAdaptiveController(PaperArmModel(), **PAPER)
    ctrl.set_a_hat([0.1, 0.02, 0.03, 0.0])
    np.testing.assert_array_equal(ctrl.a_hat, [0.1, 0.02, 0.03, 0.0])
    with pytest.raises(InvalidInputError, match="freeze/unfreeze belong to"):
        ctrl.freeze()
    with pytest.raises(InvalidInputError, match="freeze/unfreeze belong to"):
        ctrl.unfreeze()


# --- concurrent learning (history stack) -------------------------------------------------
def test_lyapunov_rate_identity_with_a_history_stack():
    # dV/dt = -s^T K_D s - e^T R e - sum_j e_j^T R e_j (constant gain, exact pairs)
    rng = np.random.default_rng(11)
    nominal = PaperArmModel()
    plant = nominal.with_parameters(nominal.parameters * rng.uniform(0.5, 1.5, 4))
    ctrl = CompositeAdaptiveController(
        nominal, Lambda=[[20.0, 2.0], [2.0, 15.0]], Kd=[[2.0, 0.3], [0.3, 1.5]],
        Gamma=np.diag(rng.uniform(0.1, 0.5, 4)), R=[[1.5, 0.2], [0.2, 0.7]], history=3,
    )  # fmt: skip
    a = plant.parameters
    for _ in range(5):
        q = np.array([0.4, 1.9]) + rng.normal(0, 0.3, 2)
        v, q_d, v_d, a_d = (rng.normal(0, 1.0, 2) for _ in range(4))
        a_hat = rng.normal(0, 0.2, 4)
        W = rng.normal(size=(2, 4))
        stack = [(Wj, Wj @ a) for Wj in rng.normal(size=(3, 2, 4))]
        L = ctrl.Lambda
        s = (v - v_d) + L @ (q - q_d)
        tau, a_dot, _ = ctrl.continuous_law(
            q, v, q_d, v_d, a_d, a_hat, W, W @ a, ctrl.Gamma, stack=stack
        )
        acc = plant.forward_dynamics(q, v, tau)
        H, C = plant.mass_matrix(q), plant.coriolis_matrix(q, v)
        a_t = a_hat - a
        vdot = (
            s @ H @ (acc - (a_d - L @ (v - v_d)))
            + s @ C @ s
            + a_t @ np.linalg.solve(ctrl.Gamma, a_dot)
        )
        e = W @ a_t
        predicted = -(s @ ctrl.Kd @ s) - e @ ctrl.R @ e
        predicted -= sum((Wj @ a_t) @ ctrl.R @ (Wj @ a_t) for Wj, _ in stack)
        assert abs(vdot - predicted) < 1e-10 * abs(predicted)


def test_history_stack_converges_on_point_to_point_moves():
    # MIT arm, large load, back-and-forth quintic moves (not persistently exciting):
    # composite BGF alone ends at 23 % error (6 s); with a stack of 10 pairs it reaches
    # 5 % at 2.25 s and ends at 0.07 % (measured on 6 s; at 3 s, as here: 2.5 %).
    # sigma_min of the stack never decreases.
    from regressor_ctrl.adaptation_study import build_case, estimate_error

    case = build_case("mit_arm", 3.0)
    ctrl = CompositeAdaptiveController(
        case.param, **PAPER, a_hat0=case.a_prior, gain="bgf", history=10
    )
    sig = []

    def probe(t, *args):
        tau = ctrl(t, *args)
        sig.append(ctrl.stack_sigma_min)
        return tau

    log = run_sampled(case.plant, probe, case.trajectories["point_to_point"], 3.0,
                      control_rate=200.0, substeps=4)  # fmt: skip
    a_hat = np.array([ctrl.a_hat])
    assert np.all(np.diff(sig) >= 0.0)
    assert len(ctrl.stack) == 10 and ctrl.stack_sigma_min > 1.0  # measured 3.2
    assert estimate_error(case, a_hat)[0] < 0.04
    assert log["t"][-1] > 2.9


def test_history_must_be_a_count():
    with pytest.raises(InvalidInputError, match="history must be a non-negative integer"):
        CompositeAdaptiveController(PaperArmModel(), **PAPER, history=-1)
    with pytest.raises(InvalidInputError, match="history_interval"):
        CompositeAdaptiveController(PaperArmModel(), **PAPER, history=3, history_interval=0)


# --- the robust rules of AdaptationOptions (dead zone, saturation) ----------------------
def _noisy_hold(options, gain="constant", duration=4.0):
    """Hold [45, 130] deg from the exact estimates with 5x the MIT arm's tachometer noise."""
    from regressor_ctrl.trajectories import QuinticTrajectory

    q = np.deg2rad([45.0, 130.0])
    ctrl = CompositeAdaptiveController(
        PaperArmModel(), [20.0, 15.0], 2.0, 1.0, a_hat0=A_TRUE, gain=gain, options=options
    )
    log = simulate(
        PaperArmModel(A_TRUE), ctrl, QuinticTrajectory(q, q, 1.0), duration,
        imperfections=Imperfections.mit_arm(velocity_noise_std=0.05), q0=q, v0=np.zeros(2),
    )  # fmt: skip
    return log, ctrl


def test_robust_default_stops_the_noise_driven_drift_of_both_terms():
    # The drift scenario of the tracking law (test_control_adaptive.py): 0.05 rad/s of
    # velocity noise, Gamma = 1, 4 s at a set point from the exact estimates, constant
    # gain (bounded-gain forgetting gates the same way: benchmarks/soak.py).
    dev, final = {}, {}
    for name, options in (
        ("plain", AdaptationOptions.plain()),
        ("robust", None),  # the default options
        ("tracking gated only", AdaptationOptions(dead_zone=0.2247)),  # a fixed band
    ):
        log, ctrl = _noisy_hold(options)
        dev[name] = np.abs(log.a_hat - A_TRUE).max(axis=0)
        final[name] = log.a_hat[-1]
    # Measured: plain moved a1 by 0.049 and a2 by 0.084 kg.m^2 (2.8x its true 0.03; with
    # bounded-gain forgetting 0.039 and 0.064): the tracking term's noise mean Gamma lambda
    # sigma^2 = 0.05 kg.m^2/s on a1, partly held back by the prediction term's own leak
    # (below). The robust default (band 0.2247
    # rad/s on s, the prediction's floor on ||e||_R) moved nothing at all.
    assert dev["plain"][0] > 0.03 and dev["plain"][1] > 0.04
    assert np.all(dev["robust"] == 0.0)
    assert ctrl.dead_zone == pytest.approx(0.2247, abs=1e-4)
    # Gating the tracking term alone is not enough: at a set point W carries noise only,
    # so the prediction term is a leak E[W^T R W] a_hat toward zero, rate ~ Gamma lambda_f^2
    # sigma^2 R = 1 * 15^2 * 0.05^2 / 2 = 0.28 /s (e^(-0.28 * 4) = 0.33): measured a1 0.045
    # after 4 s for the true 0.12 (bgf: 0.061).
    assert final["tracking gated only"][0] < 0.6 * A_TRUE[0]


def test_prediction_floor_is_the_inertia_weighted_velocity_band(planar_arm):
    # delta_e = lambda_f ||R^1/2 H_hat(q)||_2 r_v (momentum), sqrt(2) times that (torque),
    # lambda_f sqrt(R) ||H_hat||_2 r_v^2 / 2 (energy), with H_hat from the model's own
    # mass matrix (Pinocchio's CRBA) as the independent check of the regressor columns.
    from regressor_ctrl.control.adaptation import chi2_isf

    q = np.array([0.4, -0.9])
    R = np.array([[0.5, 0.1], [0.1, 0.3]])
    r_v = 0.02 * np.sqrt(chi2_isf(1e-3, 4))
    H = planar_arm.mass_matrix(q)
    w, U = np.linalg.eigh(R)
    expected = 7.0 * np.linalg.norm((U * np.sqrt(w)) @ U.T @ H, 2) * r_v
    for source, factor in (("momentum", 1.0), ("torque", np.sqrt(2.0))):
        ctrl = CompositeAdaptiveController(
            planar_arm, 5.0, 2.0, 0.1, a_hat0=planar_arm.parameters, source=source,
            bandwidth=7.0, R=R,
        )  # fmt: skip
        assert ctrl.prediction_floor(q) == 0.0  # nothing declared
        ctrl.declare_imperfections(velocity_noise_std=[0.01, 0.02], encoder_resolution=1e-3)
        assert ctrl.prediction_floor(q) == pytest.approx(factor * expected, rel=1e-10)
        plain = CompositeAdaptiveController(
            planar_arm, 5.0, 2.0, 0.1, source=source, options=AdaptationOptions.plain()
        )
        plain.declare_imperfections(velocity_noise_std=0.02)
        assert plain.prediction_floor(q) == 0.0
    ctrl = CompositeAdaptiveController(
        planar_arm, 5.0, 2.0, 0.1, a_hat0=planar_arm.parameters, source="energy",
        bandwidth=7.0, R=0.4,
    )  # fmt: skip
    ctrl.declare_imperfections(velocity_noise_std=0.02)
    energy = 0.5 * 7.0 * np.sqrt(0.4) * np.linalg.norm(H, 2) * r_v**2
    assert ctrl.prediction_floor(q) == pytest.approx(energy, rel=1e-10)


def test_saturation_rule_zeroes_the_clipped_rows_of_the_tracking_term():
    from _control_helpers import assert_plain_law_ignores_clipping, clip_one_joint

    ctrl = CompositeAdaptiveController(PaperArmModel(), [20.0, 15.0], 2.0, 0.2)
    args, rate = clip_one_joint(ctrl, np.array([0.3, 1.9]), [-1.0, 1.5])
    masked = -0.2 * ctrl.Y[1] * ctrl.s[1]  # -Gamma Y^T s with s_1 = 0 (W(0) = 0)
    np.testing.assert_allclose(ctrl.a_hat_dot, masked, rtol=1e-15)
    assert not np.allclose(masked, rate)
    ctrl(0.005, *args)  # the held (masked) gradient is what is integrated, from 0
    np.testing.assert_allclose(ctrl.a_hat, 0.005 * masked, rtol=1e-14)
    plain = CompositeAdaptiveController(
        PaperArmModel(), [20.0, 15.0], 2.0, 0.2, options=AdaptationOptions.plain()
    )
    assert_plain_law_ignores_clipping(plain, args)  # "ignore": the published law


def test_saturation_rule_under_a_one_newton_metre_limit():
    # The run of test_applied_torque_removes_the_saturation_bias with the default
    # (robust) options: no tracking update on clipped joints.
    plant = PaperArmModel(A_TRUE)
    imp = Imperfections(torque_limit=1.0)
    err, growth = {}, {}
    for torque in ("commanded", "applied"):
        ctrl = CompositeAdaptiveController(PaperArmModel(), **PAPER, gain="bgf", torque=torque)
        with _saturating():  # 5.4x at most: no EstimateGrowthWarning (plain: 22x)
            log = simulate(plant, ctrl, _pe_trajectory(), 4.0, imperfections=imp)
        err[torque] = np.linalg.norm(log.a_hat[-1] - A_TRUE) / np.linalg.norm(A_TRUE)
        growth[torque] = np.abs(log.a_hat).max() / np.abs(A_TRUE).max()
    # Measured: final error 35.6 % commanded (plain: 345 %), 4.0 % applied (plain
    # 11.6 %); largest |a_hat| 5.4x and 0.96x the largest true parameter (plain 22x, 9.1x)
    assert err["commanded"] < 0.5 and err["applied"] < 0.06
    assert growth["applied"] < 1.5


def test_without_declared_noise_the_law_is_the_one_before(planar_arm):
    # Friction but no sensor noise and no torque limit: the robust rules have nothing to
    # act on. Final estimates and state of a 2 s run, measured before the rules existed
    # (same numbers to 1e-12), and the default options give the plain law bit for bit.
    omegas = np.array([[2.1, 5.3, 1.0], [2.1, 5.3, 3.7]])
    traj = SinusoidTrajectory(
        np.deg2rad([[30.0, 15.0, 0.0], [30.0, 15.0, 35.0]]), omegas / (2 * np.pi),
        offset=np.deg2rad([45.0, 134.0]),
    )  # fmt: skip
    imp = Imperfections(viscous=0.02, coulomb=0.05)
    logs = []
    for options in (None, AdaptationOptions.plain()):
        ctrl = CompositeAdaptiveController(
            PaperArmModel(), [20.0, 15.0], 2.0, 0.2, gain="bgf", options=options
        )
        logs.append(simulate(PaperArmModel(A_TRUE), ctrl, traj, 2.0, imperfections=imp))
    np.testing.assert_array_equal(logs[0].a_hat, logs[1].a_hat)
    before = [0.11756843627193903, 0.02789289528366843, 0.0300663490977521,
              0.00601736141962613]  # fmt: skip
    np.testing.assert_allclose(logs[0].a_hat[-1], before, rtol=1e-12, atol=0)
    np.testing.assert_allclose(
        logs[0].q[-1], [0.08935448194801796, 2.1916347949044233], rtol=1e-12, atol=0
    )


def test_options_other_than_the_robust_rules_are_refused():
    for options in (
        AdaptationOptions(sigma=1.0),
        AdaptationOptions.plain(bounds=(-1.0, 1.0)),
        AdaptationOptions(discrete=False),
        AdaptationOptions(frozen=True),
    ):
        with pytest.raises(InvalidInputError, match="honours only the dead_zone and satur"):
            CompositeAdaptiveController(PaperArmModel(), **PAPER, options=options)
    ctrl = CompositeAdaptiveController(
        PaperArmModel(), **PAPER, options=AdaptationOptions(sigma=np.zeros(4), dead_zone=0.1)
    )
    assert ctrl.dead_zone == 0.1


def test_a_sample_below_the_noise_floor_does_not_enter_the_history_stack():
    # Exact estimates, measured velocities of 1e-3 rad/s at a set point: with 0.05 rad/s
    # of declared noise every sample is within the prediction's floor, so nothing is
    # recorded (it would pull at every later step); undeclared, the same samples fill it.
    q = np.deg2rad([45.0, 130.0])
    stacks = {}
    for declared in (True, False):
        ctrl = CompositeAdaptiveController(
            PaperArmModel(), **PAPER, a_hat0=A_TRUE, history=3, history_interval=0.01
        )
        if declared:
            ctrl.declare_imperfections(velocity_noise_std=0.05)
        for k in range(20):
            v = 1e-3 * np.array([np.sin(k), np.cos(k)])
            ctrl(0.005 * k, q, v, q, np.zeros(2), np.zeros(2))
            assert ctrl.predicting == (not declared)
        stacks[declared] = len(ctrl.stack)
    assert stacks == {True: 0, False: 3}
