"""The paper's closed-form MIT arm model (regressor_ctrl.models.mit_arm)."""

from __future__ import annotations

import numpy as np
import pytest

from regressor_ctrl.exceptions import InvalidInputError, ShapeError, UnknownNameError
from regressor_ctrl.models.mit_arm import (
    DRAWING_PARAMETERS,
    PaperArmModel,
    paper_parameters,
)
from regressor_ctrl.protocol import DynamicsModel, KinematicModel

# Random parameters (a3, a4 of either sign, a4 != 0 so every column is exercised) with
# H positive definite: a1 a2 > a3^2 + a4^2.
A_TEST = np.array([0.11, 0.0285, 0.033, -0.012])


def _states(n: int, seed: int = 0):
    rng = np.random.default_rng(seed)
    model = PaperArmModel(A_TEST)
    for _ in range(n):
        q = model.random_configuration(rng)
        v, vr, ar = (rng.normal(scale=3.0, size=2) for _ in range(3))
        yield q, v, vr, ar


def _printed_regressor(q, v, vr, ar):
    """Y as printed in the paper summary (section 3.2), kept to show it is wrong."""
    c, s = np.cos(q[1] - q[0]), np.sin(q[1] - q[0])
    return np.array(
        [
            [ar[0], 0, c * ar[1] - s * v[1] * vr[1], s * ar[1] - c * v[1] * vr[1]],
            [0, ar[1], c * ar[0] - s * v[0] * vr[0], s * ar[0] - c * v[0] * vr[0]],
        ]
    )


def test_paper_arm_model_satisfies_the_protocols():
    model = PaperArmModel()
    assert isinstance(model, DynamicsModel)
    assert isinstance(model, KinematicModel)
    assert (model.nq, model.nv, model.n_params) == (2, 2, 4)
    assert model.parameter_names == ["a1", "a2", "a3", "a4"]
    np.testing.assert_array_equal(model.parameters, DRAWING_PARAMETERS)


def test_regressor_times_parameters_is_h_ar_plus_c_vr():
    model = PaperArmModel(A_TEST)
    for q, v, vr, ar in _states(20):
        lhs = model.regressor(q, v, vr, ar) @ A_TEST
        rhs = model.mass_matrix(q) @ ar + model.coriolis_matrix(q, v) @ vr
        np.testing.assert_allclose(lhs, rhs, rtol=1e-13, atol=1e-14)
        np.testing.assert_allclose(
            model.inverse_dynamics(q, v, ar), model.regressor(q, v, v, ar) @ A_TEST, rtol=1e-14
        )


def _christoffel(model, q, v, eps=1e-6):
    """C_ij = sum_k Gamma_ijk v_k from central differences of H."""
    n = 2
    dH = np.zeros((n, n, n))  # dH[:, :, k] = dH/dq_k
    for k in range(n):
        dq = np.zeros(n)
        dq[k] = eps
        dH[:, :, k] = (model.mass_matrix(q + dq) - model.mass_matrix(q - dq)) / (2 * eps)
    C = np.zeros((n, n))
    for i in range(n):
        for j in range(n):
            C[i, j] = sum(
                0.5 * (dH[i, j, k] + dH[i, k, j] - dH[j, k, i]) * v[k] for k in range(n)
            )
    return C


def test_coriolis_matrix_is_the_christoffel_form_of_h():
    model = PaperArmModel(A_TEST)
    for q, v, _, _ in _states(10, seed=1):
        # central differences: error ~ eps^2 |H'''| ~ 1e-12 (plus rounding 1e-16/eps)
        np.testing.assert_allclose(
            model.coriolis_matrix(q, v), _christoffel(model, q, v), atol=1e-9
        )


def test_hdot_minus_2c_is_skew_symmetric_and_h_is_spd():
    model = PaperArmModel(A_TEST)
    eps = 1e-6
    for q, v, _, _ in _states(10, seed=2):
        Hdot = (model.mass_matrix(q + eps * v) - model.mass_matrix(q - eps * v)) / (2 * eps)
        N = Hdot - 2 * model.coriolis_matrix(q, v)
        np.testing.assert_allclose(N, -N.T, atol=1e-8)
        H = model.mass_matrix(q)
        np.testing.assert_array_equal(H, H.T)
        assert np.linalg.eigvalsh(H).min() > 0


def _lagrange_torque(model, q, v, a, eps=1e-5):
    """tau = d/dt (dL/dv) - dL/dq for L = 1/2 v^T H(q) v, by central differences."""

    def p(t):  # generalised momentum along q(t) = q + v t + a t^2 / 2
        qt, vt = q + v * t + 0.5 * a * t**2, v + a * t
        return model.mass_matrix(qt) @ vt

    dpdt = (p(eps) - p(-eps)) / (2 * eps)
    dLdq = np.zeros(2)
    for k in range(2):
        dq = np.zeros(2)
        dq[k] = eps
        dLdq[k] = 0.5 * v @ (model.mass_matrix(q + dq) - model.mass_matrix(q - dq)) @ v
        dLdq[k] /= 2 * eps
    return dpdt - dLdq


def test_inverse_dynamics_matches_euler_lagrange_and_printed_form_does_not():
    model = PaperArmModel(A_TEST)
    printed_errors = []
    for q, v, _, a in _states(10, seed=3):
        tau_fd = _lagrange_torque(model, q, v, a)
        # central differences with eps = 1e-5: truncation ~ 1e-10 * |d3|, rounding ~ 1e-11
        np.testing.assert_allclose(model.inverse_dynamics(q, v, a), tau_fd, atol=1e-8)
        printed_errors.append(np.abs(_printed_regressor(q, v, v, a) @ A_TEST - tau_fd).max())
    # The printed Y14 / Y23 signs give torques wrong by ~ |a3 s v^2| + |a4 c v^2| ~ 0.1 N.m
    assert min(printed_errors) > 1e-3


def test_derived_regressor_differs_from_print_only_in_y14_and_y23():
    rng = np.random.default_rng(4)
    model = PaperArmModel()
    q, v, vr, ar = model.random_configuration(rng), *rng.normal(size=(3, 2))
    diff = model.regressor(q, v, vr, ar) - _printed_regressor(q, v, vr, ar)
    mask = np.zeros((2, 4), dtype=bool)
    mask[0, 3] = mask[1, 2] = True
    np.testing.assert_allclose(diff[~mask], 0.0, atol=1e-15)
    assert np.all(np.abs(diff[mask]) > 0)


def test_forward_dynamics_inverts_inverse_dynamics():
    model = PaperArmModel(A_TEST)
    for q, v, _, a in _states(10, seed=5):
        tau = model.inverse_dynamics(q, v, a)
        np.testing.assert_allclose(
            model.forward_dynamics(q, v, tau), a, rtol=1e-11, atol=1e-12
        )
    np.testing.assert_array_equal(model.gravity(np.zeros(2)), np.zeros(2))


def test_with_parameters_returns_an_independent_copy():
    model = PaperArmModel()
    other = model.with_parameters(A_TEST)
    np.testing.assert_array_equal(other.parameters, A_TEST)
    np.testing.assert_array_equal(model.parameters, DRAWING_PARAMETERS)
    with pytest.raises(ValueError):
        other.parameters[0] = 1.0  # read-only


def test_end_effector_kinematics_match_finite_differences():
    model = PaperArmModel()
    rng = np.random.default_rng(6)
    q = model.random_configuration(rng)
    v = rng.normal(size=2)
    np.testing.assert_allclose(
        model.frame_position(np.array([0.0, 0.0]), "end_effector"), [0.71, 0, 0], atol=1e-15
    )
    np.testing.assert_allclose(
        model.frame_position(np.array([0.0, np.pi / 2]), "end_effector"),
        [0.37, 0.34, 0],
        atol=1e-15,
    )
    eps = 1e-6
    for frame in ("end_effector", "elbow"):
        J = model.frame_jacobian(q, frame)
        J_fd = np.column_stack(
            [
                (
                    model.frame_position(q + eps * e, frame)
                    - model.frame_position(q - eps * e, frame)
                )
                / (2 * eps)
                for e in np.eye(2)
            ]
        )
        np.testing.assert_allclose(J, J_fd, atol=1e-9)
        Jdot_fd = (
            model.frame_jacobian(q + eps * v, frame) - model.frame_jacobian(q - eps * v, frame)
        ) / (2 * eps)
        np.testing.assert_allclose(
            model.frame_jacobian_dot_v(q, v, frame), Jdot_fd @ v, atol=1e-9
        )


def test_paper_parameters_follow_the_printed_formulas():
    a = paper_parameters(
        J1=0.01,
        J2=0.02,
        Ja=0.003,
        Jb=0.004,
        m2=0.6,
        ma=0.05,
        l1=0.37,
        h2=0.15,
        ha=0.185,
        ra=0.05,
        delta=0.3,
    )
    expected = [
        0.01 + 0.003 + 0.6 * 0.37**2 + 0.05 * 0.185**2,
        0.02 + 0.004 + 0.6 * 0.15**2 + 0.05 * 0.05**2,
        0.6 * 0.15 * 0.37 * np.cos(0.3) - 0.05 * 0.185 * 0.05,
        0.6 * 0.15 * 0.37 * np.sin(0.3),
    ]
    np.testing.assert_allclose(a, expected, rtol=1e-15)


def test_bad_input_raises_clear_errors():
    model = PaperArmModel()
    with pytest.raises(ShapeError, match=r"q must have shape \(2,\)"):
        model.mass_matrix(np.zeros(3))
    with pytest.raises(UnknownNameError, match="unknown frame 'tool'"):
        model.frame_position(np.zeros(2), "tool")
    with pytest.raises(ShapeError, match="parameters"):
        PaperArmModel(np.zeros(5))
    with pytest.raises(InvalidInputError, match="finite"):
        paper_parameters(np.nan, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0)
