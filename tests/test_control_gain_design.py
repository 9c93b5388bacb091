"""The rate-limited adaptation gain: the excitation matrix M, the rates of Gamma M, its
limits, unit covariance, and bad input."""

from __future__ import annotations

import numpy as np
import pytest

from _control_helpers import TwoLinkGravityArm, sinusoid_reference
from regressor_ctrl.control import AdaptiveController
from regressor_ctrl.control.gain_design import excitation_matrix, rate_limited_gamma
from regressor_ctrl.exceptions import GainError, InvalidInputError, ShapeError

REF = sinusoid_reference([0.3, 1.2], [[0.4, 0.1], [0.5, 0.2]], [[1.3, 3.1], [1.7, 4.3]])
TIMES = np.linspace(0.0, 3.0, 61)
KD = np.array([[3.0, 0.5], [0.5, 1.0]])


class _Scaled:
    """The arm's parameters in other units: ``a' = C^-1 a``, regressor ``Y C``."""

    def __init__(self, model, c):
        self.model, self.c = model, np.asarray(c, dtype=float)
        self.n_coordinates = model.n_params
        self.names = [f"{n}'" for n in model.parameter_names]

    def project(self, Y_full):
        return Y_full * self.c

    def full_parameters(self, a):
        return self.c * a


def test_excitation_matrix_is_the_mean_of_y_kd_inverse_y_at_the_desired_states():
    model = TwoLinkGravityArm()
    M = excitation_matrix(model, REF, KD, TIMES)
    Kinv = np.linalg.inv(KD)
    expected = np.zeros((5, 5))
    for t in TIMES:
        q, v, a = REF(t)
        Y = model.regressor(q, v, v, a)  # qr = q_d on the desired trajectory
        expected += Y.T @ Kinv @ Y
    expected /= TIMES.size
    np.testing.assert_allclose(M, expected, rtol=1e-12, atol=1e-14 * np.abs(expected).max())
    np.testing.assert_array_equal(M, M.T)


@pytest.mark.parametrize(("gain", "max_rate"), [(1.0, 20.0), (30.0, 5.0)])
def test_rates_are_the_harmonic_combination_of_the_scalar_rate_and_the_cap(gain, max_rate):
    # Gamma = (M / r + I / g)^-1 commutes with M: for an eigenvalue mu of M the rate
    # (eigenvalue of Gamma M) is g mu r / (g mu + r) <= min(g mu, r).
    model = TwoLinkGravityArm()
    M = excitation_matrix(model, REF, KD, TIMES)
    G = rate_limited_gamma(model, REF, KD, TIMES, gamma0=gain, max_rate=max_rate)
    np.testing.assert_array_equal(G, G.T)
    assert np.linalg.eigvalsh(G).min() > 0
    mu = np.linalg.eigvalsh(M)
    rates = np.sort(np.linalg.eigvals(G @ M).real)
    expected = np.sort(gain * mu * max_rate / (gain * mu + max_rate))
    np.testing.assert_allclose(rates, expected, rtol=1e-9, atol=1e-12 * max_rate)
    assert np.all(rates < np.minimum(gain * np.sort(mu), max_rate) * (1 + 1e-12))
    # the excitation here spans mu = 0.076 .. 10.3 (this arm and K_D): with g = 30 the
    # scalar gain's rates would reach 308/s; the cap holds them below 5/s
    if gain == 30.0:
        assert gain * mu.max() > 10 * max_rate
        assert rates.max() < max_rate


def test_limits_scalar_gain_when_nothing_is_excited_or_the_cap_is_huge():
    model = TwoLinkGravityArm()
    G = rate_limited_gamma(
        model, REF, KD, TIMES, gamma0=[1.0, 2.0, 3.0, 4.0, 5.0], max_rate=1e15
    )
    np.testing.assert_allclose(G, np.diag([1.0, 2.0, 3.0, 4.0, 5.0]), atol=1e-12)

    class _Zero(TwoLinkGravityArm):
        def regressor(self, q, v, vr, ar):
            return np.zeros((2, 5))

    np.testing.assert_array_equal(rate_limited_gamma(_Zero(), REF, KD, TIMES), np.eye(5))


def test_gamma_is_covariant_under_a_change_of_parameter_units():
    # The same physical adaptation in any units: for a' = C^-1 a (Y' = Y C) and
    # Gamma_0' = C^-1 Gamma_0 C^-1, the gain is C^-1 Gamma C^-1, so
    # a'_dot = -Gamma' Y'^T s = C^-1 a_dot.
    model = TwoLinkGravityArm()
    c = np.array([1e-3, 10.0, 0.5, 1e2, 3.0])
    g0 = np.array([1.0, 0.5, 2.0, 1.0, 0.1])
    G = rate_limited_gamma(model, REF, KD, TIMES, gamma0=g0)
    G_scaled = rate_limited_gamma(_Scaled(model, c), REF, KD, TIMES, gamma0=g0 / c**2)
    np.testing.assert_allclose(G_scaled, G / np.outer(c, c), rtol=1e-9)


def test_rate_limited_gamma_works_in_the_controller_and_is_not_diagonal():
    model = TwoLinkGravityArm()
    G = rate_limited_gamma(model, REF, KD, TIMES)
    ctrl = AdaptiveController(model, Lambda=5.0, Kd=KD, Gamma=G)
    np.testing.assert_array_equal(ctrl.Gamma, G)
    assert np.abs(G - np.diag(np.diag(G))).max() > 1e-3 * np.abs(G).max()


@pytest.mark.parametrize(
    ("kwargs", "exc", "match"),
    [
        ({"max_rate": 0.0}, InvalidInputError, "max_rate must be a positive"),
        ({"max_rate": np.nan}, InvalidInputError, "max_rate must be a positive"),
        ({"gamma0": -1.0}, GainError, "^gain gamma0 must be a positive scalar or 5 posi"),
        ({"gamma0": [1.0, 2.0]}, GainError, "gamma0 must be a positive scalar or 5 positive"),
        ({"times": []}, ShapeError, r"times must have .* got \(0,\); give at least 1 value"),
        ({"times": [0.0, np.nan]}, InvalidInputError, r"times must be finite numbers \(s\)"),
        ({"Kd": -1.0}, GainError, "Kd"),
    ],
)
def test_bad_arguments_raise(kwargs, exc, match):
    args = {"Kd": KD, "times": TIMES, **kwargs}
    Kd, times = args.pop("Kd"), args.pop("times")
    with pytest.raises(exc, match=match):
        rate_limited_gamma(TwoLinkGravityArm(), REF, Kd, times, **args)


# --- design_gains: the defaults from the robot's own numbers ----------------------------
def _quintic():
    from regressor_ctrl.trajectories import QuinticTrajectory

    return QuinticTrajectory(np.zeros(3), np.deg2rad([20.0, -20.0, 20.0]), 0.5)


def test_length_scales_are_the_rms_distance_of_each_body_from_its_joint(light_wrist_arm):
    from regressor_ctrl.control.gain_design import body_length_scales

    r = body_length_scales(light_wrist_arm)
    # by hand from the URDF: r^2 = |c|^2 + tr(I_c) / (2 m)
    assert r["upper"] == pytest.approx(np.sqrt(0.15**2 + 0.045 / 4.0), rel=1e-12)
    assert r["forearm"] == pytest.approx(np.sqrt(0.2**2 + 0.042 / 3.0), rel=1e-12)
    assert r["wrist"] == pytest.approx(np.sqrt(0.03**2 + 0.00054 / 0.6), rel=1e-12)


def test_gamma0_weights_are_r_to_the_power_of_twice_the_length_unit(light_wrist_arm):
    from regressor_ctrl.control.gain_design import body_length_scales, gamma0_weights
    from regressor_ctrl.parameterization import all_parameters, payload_parameters

    r2 = body_length_scales(light_wrist_arm)["wrist"] ** 2  # 0.0018 m^2
    w = gamma0_weights(payload_parameters(light_wrist_arm, "wrist"))
    np.testing.assert_allclose(w, [1.0] + [r2] * 3 + [r2**2] * 6, rtol=1e-12)
    w_all = gamma0_weights(all_parameters(light_wrist_arm))
    np.testing.assert_allclose(w_all[20:], w, rtol=1e-12)  # the wrist's own 10-vector
    assert w_all[0] == 1.0 and w_all[4] == pytest.approx(0.18371173070873836**4)


def test_design_gains_is_the_documented_rule(light_wrist_arm):
    from regressor_ctrl.control.gain_design import design_gains, gamma0_weights
    from regressor_ctrl.parameterization import payload_parameters

    traj = _quintic()
    par = payload_parameters(light_wrist_arm, "wrist")
    g = design_gains(light_wrist_arm, traj, par, duration=1.0, Lambda=10.0)
    H0 = light_wrist_arm.mass_matrix(np.zeros(3))
    np.testing.assert_allclose(g.Kd, 20.0 * H0, rtol=1e-14)
    np.testing.assert_allclose(g.Kp, 100.0 * H0, rtol=1e-14)
    assert (g.k1, g.k2, g.max_rate) == (20.0, 100.0, 20.0)
    np.testing.assert_allclose(g.gamma0, gamma0_weights(par), rtol=0)
    # the adaptive law: Remark 3, K_D = 2 lambda H_hat(q); M with 2 lambda H(q_d(t_k))
    assert g.lam == 20.0
    times = np.linspace(0.0, 1.0, 201)
    M = np.zeros((10, 10))
    for t in times:
        q, v, a = traj(t)
        Y = par.project(light_wrist_arm.regressor(q, v, v, a))
        M += Y.T @ np.linalg.solve(20.0 * light_wrist_arm.mass_matrix(q), Y)
    M /= times.size
    expected = np.linalg.inv(M / 20.0 + np.diag(1.0 / g.gamma0))
    np.testing.assert_allclose(g.Gamma, expected, rtol=1e-9)
    assert g.min_control_rate == pytest.approx((20.0 + 10.0) / 0.5)  # eig(H^-1 K_D) = 20
    ctrl = g.adaptive_controller()
    assert ctrl.variant == "remark3" and ctrl.lam == 20.0 and ctrl.Kd is None
    np.testing.assert_array_equal(ctrl.Gamma, g.Gamma)
    # with feedback="constant" (laws without a Remark-3 form): the joint law, K_D = Kd
    joint = design_gains(light_wrist_arm, traj, par, duration=1.0, feedback="constant")
    assert joint.lam is None
    np.testing.assert_allclose(
        joint.Gamma,
        rate_limited_gamma(par, traj, joint.Kd, times, gamma0=joint.gamma0, max_rate=20.0),
        rtol=1e-13,
    )
    assert np.array_equal(joint.adaptive_controller().Kd, joint.Kd)
    # a user's K_D = 1 I on the 2.4e-4 kg.m^2 wrist: its mode 1 / 2.4e-4 = 4167/s
    stiff = design_gains(light_wrist_arm, traj, Kd=1.0, Kp=10.0)
    assert stiff.Gamma is None and stiff.lam is None
    assert stiff.min_control_rate == pytest.approx((1.0 / 2.4e-4 + 10.0) / 0.5, rel=1e-3)


def test_design_gains_refuses_a_massless_model_naming_its_bodies(
    massless_arm, light_wrist_arm
):
    from regressor_ctrl.control.gain_design import design_gains
    from regressor_ctrl.exceptions import SingularMassMatrixError

    with pytest.raises(SingularMassMatrixError, match="upper, forearm, wrist") as info:
        design_gains(massless_arm, _quintic())
    assert "inertia_model=" in str(info.value)
    g = design_gains(massless_arm, _quintic(), inertia_model=light_wrist_arm)
    np.testing.assert_allclose(g.Kd, 20.0 * light_wrist_arm.mass_matrix(np.zeros(3)))


def test_the_payload_run_on_a_light_wrist_holds_with_the_designed_gains(light_wrist_arm):
    # 0.76 kg (20 % of the arm) 5.8 cm off the wrist's roll axis, unknown to the
    # controllers; 1 s at 500 Hz. Measured: with a uniform Gamma_0 = 1 (same K_D, same
    # rate cap) the payload's inertia estimates grow until the wrist's H_hat (0.1 kg.m^2
    # and more against the true 2.6e-3) makes -H_hat Lambda e_dot a derivative gain the
    # sampled loop cannot take: divergence at t = 0.1832 s. With the designed gains
    # (Gamma_0 with r^2 = 1.8e-3 m^2 on first moments, r^4 on inertias; K_D = 2 lambda
    # H_hat(q), Remark 3): max errors 0.897, 3.30, 31.0 deg, mass 0.804 kg (with the
    # constant K_D = 2 lambda H(q0) of the joint law: 1.36, 5.22, 52.7 deg, 0.878 kg);
    # computed torque ignoring the payload 3.37, 14.9, 125.9 deg.
    from regressor_ctrl.control.gain_design import design_gains
    from regressor_ctrl.dynamics import add_payload
    from regressor_ctrl.exceptions import SimulationDivergedError
    from regressor_ctrl.parameterization import payload_parameters
    from regressor_ctrl.simulation import simulate

    plant = add_payload(light_wrist_arm, "wrist", 0.76, (0.05, 0.03, 0.0))
    traj = _quintic()
    par = payload_parameters(light_wrist_arm, "wrist")
    g = design_gains(light_wrist_arm, traj, par, duration=1.0)
    uniform = rate_limited_gamma(par, traj, g.Kd, np.linspace(0.0, 1.0, 201), gamma0=1.0)
    with pytest.raises(SimulationDivergedError) as info:
        simulate(
            plant, AdaptiveController(par, 10.0, g.Kd, uniform), traj, 1.0, control_rate=500.0
        )
    assert info.value.time == pytest.approx(0.1832, abs=0.002) and info.value.joints == [2]
    runs = {
        name: simulate(plant, ctrl, traj, 1.0, control_rate=500.0)
        for name, ctrl in (
            ("adaptive", g.adaptive_controller()),
            ("computed torque", g.computed_torque_controller(light_wrist_arm)),
        )
    }
    err = {k: np.rad2deg(np.abs(log.q - log.q_d).max(axis=0)) for k, log in runs.items()}
    np.testing.assert_allclose(err["adaptive"], [0.897, 3.30, 31.0], rtol=0.01)
    assert np.all(err["adaptive"] < 0.3 * err["computed torque"])
    assert runs["adaptive"].a_hat[-1][0] == pytest.approx(0.804, abs=0.005)


def test_a_massless_urdf_as_the_structure_adapts_every_parameter_from_zero(
    massless_arm, light_wrist_arm
):
    # The massless URDF gives the controller its regressor; the plant is the arm with
    # masses; all 30 parameters adapted from a_hat = 0 (K_D from the plant's H(q0)).
    # Measured over the 1 s quintic: max errors 0.63, 4.93, 2.84 deg, final 0.008, 0.070,
    # 0.063 deg; the log's truth is the plant's parameters.
    from regressor_ctrl.control.gain_design import design_gains
    from regressor_ctrl.parameterization import all_parameters
    from regressor_ctrl.simulation import simulate

    par = all_parameters(massless_arm)
    traj = _quintic()
    g = design_gains(massless_arm, traj, par, duration=1.0, inertia_model=light_wrist_arm)
    log = simulate(light_wrist_arm, g.adaptive_controller(), traj, 1.0, control_rate=500.0)
    e = np.rad2deg(np.abs(log.q - log.q_d))
    np.testing.assert_allclose(e.max(axis=0), [0.63, 4.93, 2.84], rtol=0.01)
    assert np.all(e[-1] < 0.1)
    np.testing.assert_array_equal(log.a_true, light_wrist_arm.parameters)


def test_a_wrist_that_starts_near_a_singularity_keeps_its_bandwidth():
    # example-robot-data kinova (Jaco2) starts at the middle of its limits with joints 4
    # and 6 almost parallel: H0's smallest eigenvalue 8.8e-5 kg.m^2. Along the 20 deg
    # quintic (here 1 s) the slowest mode of H(q)^-1 2 lambda H0 falls far below lambda
    # (0.1/s at the end of the 2 s run), while K_D = 2 lambda H_hat(q) keeps every mode
    # at lambda. Payload run, 0.87 kg on the last link, unknown, 500 Hz. Measured: max
    # error 3.80 deg with the design's K_D = 2 lambda H_hat(q), 26.1 deg with the constant
    # K_D (feedback="constant"), computed torque ignoring the payload 18.7 deg.
    import warnings

    from regressor_ctrl.control.gain_design import design_gains
    from regressor_ctrl.dynamics import RobotModel, add_payload
    from regressor_ctrl.parameterization import payload_parameters
    from regressor_ctrl.simulation import simulate
    from regressor_ctrl.workflow import demo_trajectory, start_configuration

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        arm = RobotModel.from_example_robot_data("kinova")
    q0 = start_configuration(arm)
    traj = demo_trajectory(arm, "quintic", 20.0, 1.0, q0)
    H = [arm.mass_matrix(traj(t)[0]) for t in (0.0, 0.5)]
    assert np.linalg.eigvalsh(H[0])[0] == pytest.approx(8.8e-5, rel=0.01)
    slowest = np.linalg.eigvals(np.linalg.solve(H[1], 20.0 * H[0])).real.min()
    assert slowest < 1.0  # the constant gain's mode at the end of the move (1/s)
    plant = add_payload(arm, "j2s6s200_link_6", 0.87, (0.0, 0.0, 0.0))
    par = payload_parameters(arm, "j2s6s200_link_6")
    err = {}
    for feedback in ("inertia", "constant"):
        g = design_gains(arm, traj, par, duration=1.0, q0=q0, feedback=feedback)
        log = simulate(plant, g.adaptive_controller(), traj, 1.0, control_rate=500.0, q0=q0)
        err[feedback] = np.rad2deg(np.abs(log.q - log.q_d).max())
    log = simulate(plant, g.computed_torque_controller(arm), traj, 1.0, control_rate=500.0)
    err["ct"] = np.rad2deg(np.abs(log.q - log.q_d).max())
    assert err["inertia"] == pytest.approx(3.80, rel=0.02)
    assert err["constant"] == pytest.approx(26.1, rel=0.02)
    assert err["ct"] == pytest.approx(18.7, rel=0.02)
