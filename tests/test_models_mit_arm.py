"""The paper's closed-form MIT arm model (regressor_ctrl.models.mit_arm)."""

from __future__ import annotations

import numpy as np
import pytest

from regressor_ctrl.closed_chain import ClosedChainModel
from regressor_ctrl.exceptions import (
    InvalidInputError,
    NonFiniteError,
    ShapeError,
    UnknownNameError,
)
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


def test_unchecked_forward_dynamics_is_cramers_rule_of_the_same_equations():
    # explicit 2x2 inverse vs LAPACK's solve: equal to rounding (measured 4e-16 relative)
    model = PaperArmModel(A_TEST)
    for q, v, _, a in _states(10, seed=6):
        tau = model.inverse_dynamics(q, v, a)
        a_fast = model.forward_dynamics_unchecked(q, v, tau)
        np.testing.assert_allclose(a_fast, model.forward_dynamics(q, v, tau), rtol=1e-13,
                                   atol=1e-13)  # fmt: skip


def test_unchecked_regressor_is_the_regressor_bit_for_bit():
    # the controllers' kernel: the same closed form without the input checks
    model = PaperArmModel(A_TEST)
    for q, v, vr, a in _states(10, seed=8):
        np.testing.assert_array_equal(
            model.regressor_unchecked(q, v, vr, a), model.regressor(q, v, vr, a)
        )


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
    with pytest.raises(NonFiniteError, match=r"vr contains NaN or inf at index \[1\]"):
        model.regressor(np.zeros(2), np.zeros(2), np.array([0.0, np.inf]), np.zeros(2))
    with pytest.raises(ShapeError, match=r"ar must have shape \(2,\)"):
        model.regressor(np.zeros(2), np.zeros(2), np.zeros(2), [1.0, 2.0, 3.0])
    # lists are accepted like arrays
    np.testing.assert_array_equal(
        model.regressor([0.0, 1.0], [0.0, 0.0], [0.0, 0.0], [1.0, 0.0])[:, 0], [1.0, 0.0]
    )


# --- the URDF's reduced model against the closed form -------------------------------------
# (Generic path: ClosedChainModel.from_urdf(MIT_ARM_URDF), 40 tree parameters.)


@pytest.fixture(scope="module")
def reduced():
    from regressor_ctrl.models.mit_arm import MIT_ARM_URDF

    return ClosedChainModel.from_urdf(MIT_ARM_URDF)


def _urdf_physical_quantities(model) -> dict:
    """Read the paper's physical quantities off the URDF model's bodies (pinocchio)."""
    pm = model.pinocchio_model
    body = {
        name: pm.inertias[pm.getJointId(name)]
        for name in ("shoulder", "elbow", "crank", "coupler")
    }
    link2, coupler = body["elbow"], body["coupler"]
    izz_about_joint = {
        k: (b.inertia[2, 2] + b.mass * (b.lever[0] ** 2 + b.lever[1] ** 2))
        for k, b in body.items()
    }
    return {
        "J1": izz_about_joint["shoulder"],  # link 1 + motor-1 rotor, about the shoulder
        "J2": link2.inertia[2, 2],  # about link 2's centroid
        "Ja": coupler.inertia[2, 2],  # about the coupler's centroid
        "Jb": izz_about_joint["crank"],  # crank + motor-2 rotor, about the base axis
        "m2": link2.mass,
        "ma": coupler.mass,
        "l1": float(np.linalg.norm(pm.jointPlacements[pm.getJointId("elbow")].translation)),
        "h2": float(np.hypot(link2.lever[0], link2.lever[1])),
        "ha": float(np.hypot(coupler.lever[0], coupler.lever[1])),
        "ra": float(np.linalg.norm(pm.jointPlacements[pm.getJointId("coupler")].translation)),
        "delta": float(-np.arctan2(link2.lever[1], link2.lever[0])),  # clockwise, see map doc
    }


def test_urdf_gives_the_drawing_parameters_within_one_percent(reduced):
    from regressor_ctrl.models.mit_arm import paper_parameters_of

    a = paper_parameters(**_urdf_physical_quantities(reduced))
    np.testing.assert_allclose(paper_parameters_of(reduced), a, rtol=1e-13, atol=1e-16)
    # chosen values reproduce a1..a3 to 0.031 % and a4 = 0 exactly (delta = 0)
    np.testing.assert_allclose(a[:3], DRAWING_PARAMETERS[:3], rtol=4e-4)
    assert a[3] == 0.0


def _random_physical_parameters(model, rng):
    """The URDF's 40-vector with every body's mass, first moments and Izz perturbed."""
    pi = model.parameters.copy()
    names = model.parameter_names
    for i, n in enumerate(names):
        if n.endswith((".m", ".Izz")):
            pi[i] *= rng.uniform(0.5, 1.5)
        elif n.endswith((".mcx", ".mcy")):
            pi[i] += rng.normal(scale=0.02)
    return pi


def test_reduced_regressor_equals_closed_form_at_a_of_pi(reduced):
    from regressor_ctrl.models.mit_arm import paper_parameter_map

    rng = np.random.default_rng(20)
    A = paper_parameter_map(reduced)
    closed = PaperArmModel()
    pis = [reduced.parameters] + [_random_physical_parameters(reduced, rng) for _ in range(3)]
    for pi in pis:
        a = A @ pi
        assert abs(a[3]) > 0 or pi is reduced.parameters  # perturbed: delta != 0 too
        for _ in range(5):
            q = reduced.random_configuration(rng)
            v, vr, ar = rng.normal(scale=2.0, size=(3, 2))
            lhs = reduced.regressor(q, v, vr, ar) @ pi
            rhs = closed.regressor(q, v, vr, ar) @ a
            # two derivations (tree regressor + reduction, closed form) of ~1 N.m torques
            np.testing.assert_allclose(lhs, rhs, rtol=1e-11, atol=1e-13)


def test_reduced_h_c_and_forward_dynamics_equal_the_closed_form(reduced):
    from regressor_ctrl.models.mit_arm import paper_parameters_of

    closed = PaperArmModel(paper_parameters_of(reduced))
    rng = np.random.default_rng(21)
    for _ in range(5):
        q = reduced.random_configuration(rng)
        v, tau = rng.normal(size=(2, 2))
        np.testing.assert_allclose(reduced.mass_matrix(q), closed.mass_matrix(q), atol=1e-15)
        # G is constant for the parallelogram, so C_r is the Christoffel form exactly
        np.testing.assert_allclose(
            reduced.coriolis_matrix(q, v), closed.coriolis_matrix(q, v), atol=1e-14
        )
        np.testing.assert_allclose(
            reduced.forward_dynamics(q, v, tau), closed.forward_dynamics(q, v, tau), rtol=1e-11
        )


def test_numerical_base_parameters_are_four_and_map_to_a(reduced):
    from regressor_ctrl.models.mit_arm import paper_parameter_map
    from regressor_ctrl.parameterization import base_parameters

    base = base_parameters(reduced)
    assert base.n_coordinates == 4
    # Y_r S = Y_closed T for a constant T (4x4): fit T on samples, then check elsewhere.
    closed = PaperArmModel()
    rng = np.random.default_rng(22)

    def sample():
        q = reduced.random_configuration(rng)
        v, vr, ar = rng.normal(size=(3, 2))
        return base.regressor(q, v, vr, ar), closed.regressor(q, v, vr, ar)

    pairs = [sample() for _ in range(12)]
    T = np.linalg.lstsq(
        np.vstack([p[1] for p in pairs]), np.vstack([p[0] for p in pairs]), rcond=None
    )[0]
    for Yb, Yc in (sample() for _ in range(5)):
        np.testing.assert_allclose(Yb, Yc @ T, atol=1e-11)
    # a(pi) through the numerical base map equals the paper formulas, for any pi
    A = paper_parameter_map(reduced)
    for pi in [reduced.parameters, _random_physical_parameters(reduced, rng)]:
        np.testing.assert_allclose(T @ base.coordinates_of(pi), A @ pi, rtol=1e-9, atol=1e-12)


def test_rotor_inertia_keeps_four_base_parameters(reduced):
    """Why rotors add no parameter: each spins about a base-fixed axis with an actuated
    coordinate (motor 1 with q1, motor 2 with q2), so its kinetic energy 1/2 Jr q_i_dot^2
    only adds to a1 or a2. In the URDF they are bodies on fixed joints (merged into link 1
    and the crank); as armature columns of the actuated joints they give columns equal to
    those of link1.Izz and crank.Izz."""
    from regressor_ctrl.models.mit_arm import MIT_ARM_URDF, paper_parameter_map
    from regressor_ctrl.parameterization import base_parameters

    names = reduced.parameter_names
    pm = reduced.pinocchio_model
    rotor = 0.006  # kg.m^2, mit_arm.urdf
    assert pm.inertias[pm.getJointId("shoulder")].inertia[2, 2] > rotor  # merged in
    with_armature = ClosedChainModel.from_urdf(MIT_ARM_URDF, extra_columns=("armature",))
    an = with_armature.parameter_names
    rng = np.random.default_rng(23)
    q = with_armature.random_configuration(rng)
    v, vr, ar = rng.normal(size=(3, 2))
    Y = with_armature.regressor(q, v, vr, ar)
    np.testing.assert_allclose(
        Y[:, an.index("shoulder.armature")], Y[:, an.index("link1.Izz")], atol=1e-15
    )
    np.testing.assert_allclose(
        Y[:, an.index("crank.armature")], Y[:, an.index("crank.Izz")], atol=1e-15
    )
    # rotor inertia on the actuated joints: still Y_r pi == Y_closed a(pi)
    pi = with_armature.parameters.copy()
    pi[an.index("shoulder.armature")] = 0.004
    pi[an.index("crank.armature")] = 0.003
    a = paper_parameter_map(with_armature) @ pi
    a_no_rotor = paper_parameter_map(reduced) @ reduced.parameters
    np.testing.assert_allclose(
        a, a_no_rotor + np.array([0.004, 0.003, 0, 0]), rtol=1e-14, atol=1e-17
    )
    np.testing.assert_allclose(
        Y @ pi, PaperArmModel(a).regressor(q, v, vr, ar) @ a, rtol=1e-11, atol=1e-13
    )
    # Counting with ALL armature columns: the passive joints' (elbow, coupler: one shared
    # column, since their rates are q2dot - q1dot and its negative) add a fifth parameter,
    # a rotor turning with the relative angle, which the real arm does not have.
    assert base_parameters(with_armature).n_coordinates == 5
    assert len(names) == 40 and len(an) == 44


def test_payload_on_the_end_effector_maps_to_the_closed_form(reduced):
    """A load off link 2's axis changes m2, h2 and delta: a1..a4 all move, a4 != 0."""
    from regressor_ctrl.dynamics import add_payload
    from regressor_ctrl.models.mit_arm import paper_parameters_of

    loaded = add_payload(reduced, "end_effector", mass=1.5, com=(0.01, 0.02, 0.0))
    a0, a = paper_parameters_of(reduced), paper_parameters_of(loaded)
    l1, l2 = 0.37, 0.34
    # point-mass algebra: a1 += m l1^2, a2 += m |(l2 + 0.01, 0.02)|^2,
    # a3 += m l1 (l2 + 0.01), a4 -= m l1 0.02 (delta measured clockwise)
    expected = a0 + 1.5 * np.array(
        [l1**2, (l2 + 0.01) ** 2 + 0.02**2, l1 * (l2 + 0.01), -l1 * 0.02]
    )
    np.testing.assert_allclose(a, expected, rtol=1e-12, atol=1e-15)
    closed = PaperArmModel(a)
    rng = np.random.default_rng(24)
    for _ in range(5):
        q = loaded.random_configuration(rng)
        v, vr, ar = rng.normal(size=(3, 2))
        np.testing.assert_allclose(
            loaded.regressor(q, v, vr, ar) @ loaded.parameters,
            closed.regressor(q, v, vr, ar) @ a,
            rtol=1e-11,
            atol=1e-13,
        )


def test_parameter_map_names_what_a_model_of_another_arm_lacks(planar_arm):
    from regressor_ctrl.models.mit_arm import paper_parameter_map

    # the planar arm has a shoulder and an elbow but no four-bar
    with pytest.raises(UnknownNameError, match="coupler"):
        paper_parameter_map(planar_arm)


def test_models_package_reexports_the_public_names_of_mit_arm():
    import regressor_ctrl.models as models
    from regressor_ctrl.models import mit_arm

    assert models.__all__ == mit_arm.__all__
    assert "PaperArmModel" in models.__all__ and "paper_parameters_of" in models.__all__
    for name in mit_arm.__all__:
        assert getattr(models, name) is getattr(mit_arm, name), name
