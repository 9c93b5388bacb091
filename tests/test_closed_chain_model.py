"""ClosedChainModel: reduced dynamics vs identities, Euler-Lagrange and constraintDynamics."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from closed_chain_cases import (
    CASES,
    FD_RTOL,
    ROUNDED_RODS,
    fresh,
    load,
    random_states,
    richardson_derivative,
    rk4_step,
    unlimited,
)
from regressor_ctrl.closed_chain import ClosedChainModel, ConstraintDynamicsPlant
from regressor_ctrl.exceptions import InvalidInputError, ModelError, ShapeError
from regressor_ctrl.models.mit_arm import MIT_ARM_URDF
from regressor_ctrl.protocol import DynamicsModel, KinematicModel

pytestmark = pytest.mark.filterwarnings(ROUNDED_RODS)  # the test URDFs' rods

ALL = list(CASES)
#: A moving frame per case (the crank-rocker's rocker frame sits on the fixed rocker axis,
#: J = 0 there, so its coupler is used).
FRAMES = {
    "mit_arm": "end_effector",
    "crank_rocker": "coupler",
    "skewed_arm": "tool",
    "two_loop_arm": "gripper_tip",
    "mimic_loop": "tip",
}
#: Pinocchio's constraintDynamics has no mimic coupling: mimic_loop is checked against a
#: KKT solve written in the test instead.
CONSTRAINT_DYNAMICS = [name for name in ALL if name != "mimic_loop"]

# FD_MEASURED: worst relative errors of the richardson_derivative checks below
# (closed_chain_cases.FD_STEP = 3e-4, three levels), over 60 states per case with the
# tests' seeds (mit_arm / crank_rocker / skewed_arm / two_loop_arm): Hdot - 2C skew
# 6.1e-12 / 1.4e-11 / 4.7e-11 / 5.0e-11; Euler-Lagrange 1.1e-11 / 8.7e-13 / 2.2e-12 /
# 1.8e-11; frame J and Jdot u 5.6e-12 / 1.3e-12 / 1.6e-11 / 3.3e-11; d/dt (J_t G)
# 2.5e-11 / 5.7e-13 / 4.5e-11 / 1.6e-11; Christoffel 2.0e-12 / 5.4e-12 / 7.5e-12 /
# 1.1e-11. All asserted at FD_RTOL = 1e-10 (the plain eps = 1e-6 differences
# these replace erred up to ~1e-8 relative near the skewed arm's dead centre).


def _scale(x: np.ndarray) -> float:
    return max(1.0, float(np.abs(x).max()))


def test_from_urdf_returns_the_reduced_mit_arm_in_paper_coordinates():
    model = ClosedChainModel.from_urdf(MIT_ARM_URDF)
    assert isinstance(model, ClosedChainModel)
    assert isinstance(model, DynamicsModel) and isinstance(model, KinematicModel)
    assert (model.nq, model.nv) == (2, 2)
    assert model.joint_names == ["shoulder", "crank"]
    assert sorted(model.dependent_joint_names) == ["coupler", "elbow"]
    assert model.n_params == 40 and len(model.parameter_names) == 40
    np.testing.assert_array_equal(model.parameters, model.tree.parameters)
    # horizontal plane: no gravity torque on the reduced model
    np.testing.assert_allclose(model.gravity(model.neutral_configuration()), 0.0, atol=1e-15)


def test_two_closures_give_the_union_of_independent_joints_then_the_loop_free_ones():
    """two_loop_arm: closures skewed_fourbar (declares "shoulder crank") and wrist_fourbar
    ("crank wrist"), plus the loop-free tool_roll declared nowhere. Documented order of
    q (closure.py, docs/urdf.md): the union of the lists in order of first appearance,
    then the loop-free tree joints. The dynamics identities, Hdot - 2C skew, Euler-Lagrange,
    constraintDynamics and the RK4 loop-closure tests run on this case through ALL."""
    model = ClosedChainModel.from_urdf(CASES["two_loop_arm"])
    assert isinstance(model, ClosedChainModel)
    assert [c.name for c in model.closures] == ["skewed_fourbar", "wrist_fourbar"]
    # 8 tree joints, 2 x 2 independent planar closure equations: 4 DoF
    assert len(model.tree_joint_names) == 8 and model.reduction.rank == 4
    assert (model.nq, model.nv) == (4, 4)
    assert model.joint_names == ["shoulder", "crank", "wrist", "tool_roll"]
    # not the tree's (Pinocchio's depth-first) order, which starts with the crank branch
    tree_order = [j for j in model.tree_joint_names if j in model.joint_names]
    assert tree_order != model.joint_names
    assert sorted(model.dependent_joint_names) == sorted(
        ["coupler", "elbow", "wrist_coupler", "wrist_rocker"]
    )
    # the loop-free joint moves alone: its column of G is its unit vector, and no other
    # independent coordinate moves it
    roll = model.tree_joint_names.index("tool_roll")
    for q, *_ in random_states(model, 3, seed=24):
        G = model.velocity_map(q)
        np.testing.assert_array_equal(G[:, 3], np.eye(8)[roll])
        np.testing.assert_array_equal(G[roll], [0.0, 0.0, 0.0, 1.0])
        # each loop is closed (both 3-vectors of the residual at round-off)
        gap = model.closure_residual(model.tree_configuration(q)).reshape(2, 3)
        assert np.abs(gap).max() < 1e-14


@pytest.mark.parametrize("name", ALL)
def test_reduced_regressor_satisfies_the_slotine_li_identity(name):
    model = load(name)
    pi = model.parameters
    for q, v, vr, ar in random_states(model, 10, seed=11):
        Y = model.regressor(q, v, vr, ar)
        assert Y.shape == (model.nv, model.n_params)
        rhs = model.mass_matrix(q) @ ar + model.coriolis_matrix(q, v) @ vr + model.gravity(q)
        # three independent computations (regressor, crba, coriolis matrix) agree to
        # round-off of torques of order 1 N.m
        np.testing.assert_allclose(Y @ pi, rhs, rtol=1e-11, atol=1e-12 * _scale(rhs))
        np.testing.assert_allclose(
            model.regressor(q, v, v, ar) @ pi,
            model.inverse_dynamics(q, v, ar),
            rtol=1e-11,
            atol=1e-12 * _scale(rhs),
        )


@pytest.mark.parametrize("name", ALL)
def test_reduced_mass_matrix_is_spd_and_hdot_minus_2c_is_skew(name):
    # Hdot along q + t u (u = v / |v|_max: a step of h in q, whatever |v|) by
    # richardson_derivative (error budget there: 1e-10 relative to |Hdot| + |H|).
    # Measured worst: see FD_MEASURED at the top of the module.
    model, plain = fresh(name), unlimited(name)
    for q, v, *_ in random_states(model, 6, seed=12, scale=1.0):
        H = model.mass_matrix(q)
        np.testing.assert_array_equal(H, H.T)
        assert np.linalg.eigvalsh(H).min() > 0
        u = v / np.abs(v).max()
        C = model.coriolis_matrix(q, u)
        Hdot = richardson_derivative(lambda t, q=q, u=u: plain.mass_matrix(q + t * u))
        N = Hdot - 2 * C
        scale = np.abs(Hdot).max() + np.abs(H).max()
        assert np.abs(N + N.T).max() / scale < FD_RTOL
        assert np.abs(Hdot - C - C.T).max() / scale < FD_RTOL


def _lagrange_torque(model, q, v, a):
    """H a + C v + g from the reduced Lagrangian L = 1/2 v^T H_r(q) v - V(q), by FD.

    d/dt (H_r v) along q(t) = q + v t + a t^2 / 2 and dL/dq along the unit vectors, both
    by richardson_derivative. Uses only H_r(q) = G^T H_t G and g_r: an independent check
    of C_r (hence of Gdot).
    """

    def p(t):
        return model.mass_matrix(q + v * t + 0.5 * a * t**2) @ (v + a * t)

    dLdq = np.array(
        [
            richardson_derivative(lambda t, e=e: 0.5 * v @ model.mass_matrix(q + t * e) @ v)
            for e in np.eye(model.nv)
        ]
    )
    return richardson_derivative(p) - dLdq + model.gravity(q)


@pytest.mark.parametrize("name", ALL)
def test_reduced_dynamics_match_the_euler_lagrange_equations_of_the_reduced_lagrangian(name):
    # v scaled to max-norm 1 so that the FD step moves q by ~h (a random v of 0.002 on
    # the crank-rocker would leave rounding / (h |v|) ~ 1e-8); a (up to ~4 rad/s^2) adds
    # a t^2 / 2 < 2e-6. Error budget (richardson_derivative): 1e-10 relative to the
    # largest of |H a|, |C v|, |g|. Measured worst: FD_MEASURED.
    model, plain = fresh(name), unlimited(name)
    for q, v, _, a in random_states(model, 5, seed=13, scale=1.5):
        v = v / np.abs(v).max()
        tau = model.inverse_dynamics(q, v, a)
        terms = (model.mass_matrix(q) @ a, model.coriolis_matrix(q, v) @ v, model.gravity(q))
        scale = max(np.abs(t).max() for t in terms)
        assert np.abs(tau - _lagrange_torque(plain, q, v, a)).max() / scale < FD_RTOL


@pytest.mark.parametrize("name", CONSTRAINT_DYNAMICS)
@pytest.mark.parametrize("mu", [1e-8, 1e-6])
def test_reduced_forward_dynamics_equal_pinocchio_constraint_dynamics(name, mu):
    model = load(name)
    rng = np.random.default_rng(14)
    worst = 0.0
    for q, v, *_ in random_states(model, 10, seed=14):
        tau = rng.normal(scale=2.0, size=model.nv)
        a = model.forward_dynamics(q, v, tau)
        a_c = model.constraint_forward_dynamics(q, v, tau, mu=mu)
        worst = max(worst, np.abs(a - a_c).max() / _scale(a))
        at_c = model.constraint_forward_dynamics(q, v, tau, mu=mu, return_tree=True)
        np.testing.assert_allclose(
            at_c, model.tree_acceleration(q, v, a), atol=1e-8 * _scale(a)
        )
    # The proximal solver iterates to its 1e-12 accuracy (the loop constraints are
    # consistent, so mu only slows convergence, it does not bias the answer): measured
    # worst relative differences 4e-14 / 7e-14 (mit_arm), 5e-15 (crank_rocker), 2e-14
    # (skewed_arm), 5e-15 (two_loop_arm) for mu = 1e-8 / 1e-6. The 1e-11 bound leaves
    # a factor ~100 for other seeds and the conditioning of H_r (|G| up to 6 on
    # skewed_arm).
    assert worst < 1e-11


@pytest.mark.parametrize("name", ALL)
def test_forward_dynamics_inverts_inverse_dynamics(name):
    model = load(name)
    for q, v, _, a in random_states(model, 5, seed=15):
        tau = model.inverse_dynamics(q, v, a)
        np.testing.assert_allclose(
            model.forward_dynamics(q, v, tau), a, rtol=1e-10, atol=1e-10
        )


@pytest.mark.parametrize("name", ALL)
def test_unchecked_forward_dynamics_equal_the_checked_ones(name):
    model = load(name)
    plant = model.constraint_plant()
    for q, v, _, a in random_states(model, 3, seed=16):
        tau = model.inverse_dynamics(q, v, a)
        assert np.array_equal(model.forward_dynamics_unchecked(q, v, tau),
                              model.forward_dynamics(q, v, tau))  # fmt: skip
        if model.reduction.mimic:  # constraintDynamics cannot couple mimic joints
            with pytest.raises(ModelError, match="mimic"):
                plant.forward_dynamics_unchecked(q, v, tau)
            continue
        assert np.array_equal(plant.forward_dynamics_unchecked(q, v, tau),
                              plant.forward_dynamics(q, v, tau))  # fmt: skip


def _torque(model, q0, q, v):
    """Gravity compensation + PD towards q0 + 0.3 rad: a lively motion (peak speed
    ~4 rad/s) that stays inside the linkage's range."""
    H0 = model.mass_matrix(q0)  # natural frequency ~10 rad/s whatever the inertia
    return model.gravity(q) - H0 @ (100.0 * (q - q0 - 0.3) + 2.0 * v)


@pytest.mark.parametrize("name", ALL)
def test_simulated_motion_keeps_the_loop_closed(name):
    """RK4 on the TREE state with the reduced model's tree accelerations, no projection.

    at = G a + Gdot(v) v must be tangent to the closure manifold to second order; a wrong G
    or Gdot would open the loop at O(1) rate (a 1 % error in Gdot v v ~ 1 m/s^2 opens it
    by ~1e-3 m in 0.5 s). What remains is RK4 error, which shrinks as h^4. Measured over
    0.5 s at h = 2 / 1 / 0.5 ms, closure gap (m), |qt - phi(q)| (rad), |vt - G v| (rad/s):
    mit_arm (G constant) ~1e-15 throughout; crank_rocker (peak 4 rad/s) gap 1.2e-10 /
    7.6e-12 / 4.7e-13; skewed_arm (2.7 rad/s) gap 9.6e-12 / 6.1e-13 / 3.7e-14;
    two_loop_arm (the light wrist and roll joints swing at up to 15 rad/s, its wrist
    coupler at 19 rad/s) gap 1.5e-7 / 9.4e-9 / 5.9e-10, qt 1.8e-6 / 1.1e-7 / 7.2e-9, vt
    6.9e-6 / 4.3e-7 / 2.7e-8: each a clean factor 16 per halving. Bounds at h = 1 ms:
    the other cases' 1e-9 m / 1e-9 / 1e-8; two_loop_arm's ~2-3x its measured values.
    """
    gap_bound, qt_bound, vt_bound = {"two_loop_arm": (2e-8, 3e-7, 1e-6)}.get(
        name, (1e-9, 1e-9, 1e-8)
    )
    model = fresh(name)
    red = model.reduction
    ind = red.independent
    q0 = model.neutral_configuration()
    n = red.n
    x = np.concatenate([model.tree_configuration(q0), np.zeros(n)])

    def f(x):
        qt, vt = x[:n], x[n:]
        q, v = qt[ind], vt[ind]
        # evaluate the reduced model at the tree state's independent part; the tree
        # state itself (dependent joints included) is what is integrated and checked
        a = model.forward_dynamics(q, v, _torque(model, q0, q, v))
        return np.concatenate([vt, model.tree_acceleration(q, v, a)])

    worst = 0.0
    for _ in range(500):
        x = rk4_step(f, x, 1e-3)
        worst = max(worst, np.linalg.norm(model.closure_residual(x[:n])))
    assert worst < gap_bound
    # and the tree state stays the closure solution at its independent coordinates
    assert np.abs(x[:n] - model.tree_configuration(x[:n][ind])).max() < qt_bound
    assert np.abs(x[n:] - model.tree_velocity(x[:n][ind], x[n:][ind])).max() < vt_bound


@pytest.mark.parametrize("name", CONSTRAINT_DYNAMICS)
def test_constraint_dynamics_simulation_matches_the_reduced_one(name):
    model = fresh(name)
    plant = model.constraint_plant(mu=1e-8)
    assert isinstance(plant, ConstraintDynamicsPlant) and isinstance(plant, DynamicsModel)
    q0 = model.neutral_configuration()
    x_r = x_c = np.concatenate([q0, np.zeros(model.nv)])
    k = model.nv

    def f(m):
        return lambda x: np.concatenate(
            [x[k:], m.forward_dynamics(x[:k], x[k:], _torque(model, q0, x[:k], x[k:]))]
        )

    for _ in range(200):
        x_r = rk4_step(f(model), x_r, 1e-3)
        x_c = rk4_step(f(plant), x_c, 1e-3)
    # same ODE through two engines: differences at the 1e-12 level accumulate to ~1e-11
    np.testing.assert_allclose(x_c, x_r, atol=1e-9)


@pytest.mark.parametrize("name", ALL)
def test_frame_kinematics_match_finite_differences(name):
    model = fresh(name)
    frame = FRAMES[name]
    # richardson_derivative along unit vectors and along u = v / |v|_max (budget there:
    # 1e-10 relative to |J| (m), resp. |J| + |Jdot u|). Measured worst: FD_MEASURED.
    plain = unlimited(name)
    for q, v, *_ in random_states(model, 3, seed=16, scale=1.0):
        J = model.frame_jacobian(q, frame)
        J_fd = np.column_stack(
            [
                richardson_derivative(
                    lambda t, e=e, q=q: plain.frame_position(q + t * e, frame)
                )
                for e in np.eye(model.nv)
            ]
        )
        assert np.abs(J - J_fd).max() / np.abs(J).max() < FD_RTOL
        u = v / np.abs(v).max()
        Jdot_fd = richardson_derivative(
            lambda t, q=q, u=u: plain.frame_jacobian(q + t * u, frame)
        )
        jdv = model.frame_jacobian_dot_v(q, u, frame)
        scale = np.abs(J).max() + np.abs(jdv).max()
        assert np.abs(jdv - Jdot_fd @ u).max() / scale < FD_RTOL


@pytest.mark.parametrize("name", ALL)
def test_frame_jacobian_dot_is_the_time_derivative_of_the_reduced_jacobian(name):
    # d/dt (J_t G) = Jdot_t(G v) G + J_t Gdot(v), against richardson_derivative of
    # frame_jacobian along q + t u, u = v / |v|_max (budget there: 1e-10 relative to
    # |J| + |dJ|; two-level Richardson at h = 1e-3 erred 5e-7 on the skewed arm).
    # Measured worst: FD_MEASURED. Plus the exact identity with frame_jacobian_dot_v
    # (rounding only: measured <= 1e-15, asserted 1e-12). The crank-rocker's coupler
    # moves (its rocker frame sits on the fixed rocker axis, J = 0 there).
    model, plain = fresh(name), unlimited(name)
    frame = FRAMES[name]
    for q, v, *_ in random_states(model, 3, seed=23, scale=1.0):
        v = v / np.abs(v).max()
        dJ = model.frame_jacobian_dot(q, v, frame)
        assert dJ.shape == (3, model.nv)
        fd = richardson_derivative(lambda t, q=q, v=v: plain.frame_jacobian(q + t * v, frame))
        scale = np.abs(model.frame_jacobian(q, frame)).max() + np.abs(dJ).max()
        assert np.abs(dJ - fd).max() / scale < FD_RTOL
        jdv = model.frame_jacobian_dot_v(q, v, frame)
        assert np.abs(dJ @ v - jdv).max() / _scale(jdv) < 1e-12


def test_mit_arm_end_effector_is_the_paper_forward_kinematics():
    model = load("mit_arm")
    for q, *_ in random_states(model, 5, seed=17):
        expected = 0.37 * np.array([np.cos(q[0]), np.sin(q[0]), 0]) + 0.34 * np.array(
            [np.cos(q[1]), np.sin(q[1]), 0]
        )
        np.testing.assert_allclose(
            model.frame_position(q, "end_effector"), expected, atol=1e-14
        )


def test_with_parameters_returns_an_independent_model():
    model = load("skewed_arm")
    pi = model.parameters.copy()
    assert model.parameter_names[1] == "crank_link.mcx"
    pi[1] += 0.01  # kg.m: the crank's first moment (its gravity torque)
    other = model.with_parameters(pi)
    assert other.parameters[1] == model.parameters[1] + 0.01
    np.testing.assert_array_equal(model.parameters, model.tree.parameters)
    q, v, vr, ar = random_states(model, 1, seed=18)[0]
    rhs = other.mass_matrix(q) @ ar + other.coriolis_matrix(q, v) @ vr + other.gravity(q)
    np.testing.assert_allclose(other.regressor(q, v, vr, ar) @ pi, rhs, rtol=1e-10)
    # the crank's centre of mass moved: the gravity torque changes, the regressor does not
    assert np.abs(other.gravity(q) - model.gravity(q)).max() > 1e-3
    np.testing.assert_allclose(model.regressor(q, v, vr, ar), other.regressor(q, v, vr, ar))


def test_random_configurations_are_admissible_and_reproducible():
    model = fresh("mit_arm")
    qs = [model.random_configuration(np.random.default_rng(3)) for _ in range(2)]
    np.testing.assert_array_equal(qs[0], qs[1])
    for q in (model.random_configuration(i) for i in range(20)):
        assert np.deg2rad(39) - 1e-12 <= q[1] - q[0] <= np.deg2rad(139) + 1e-12


def test_bad_shapes_and_parameters_raise():
    model = load("mit_arm")
    q = model.neutral_configuration()
    with pytest.raises(ShapeError, match=r"v must have shape \(2,\)"):
        model.regressor(q, np.zeros(3), np.zeros(2), np.zeros(2))
    with pytest.raises(InvalidInputError, match="mu must be a positive"):
        model.constraint_forward_dynamics(q, np.zeros(2), np.zeros(2), mu=0.0)
    with pytest.raises(InvalidInputError, match="needs q"):
        model.friction(np.zeros(2))


def _reduced_standard_regressor(model, q, x, a):
    """G^T Y_pin(qt, G x, G a + Gdot(x) x): Pinocchio's raw regressor (same x in both
    velocity slots) of the tree, with the velocity-product term in the acceleration slot.
    Y @ pi == H_r a + C_r(q, x) x + g_r. (The MIT-like fixtures have no extra columns.)"""
    pm, pd = model.tree.pinocchio_model, model.tree.pinocchio_model.createData()
    G, qt = model.velocity_map(q), model.tree_configuration(q)
    at = G @ a + model.velocity_product(q, x)
    return G.T @ pin.computeJointTorqueRegressor(pm, pd, qt, G @ x, at)


@pytest.mark.parametrize("name", ALL)
def test_polarization_identities_extend_to_the_reduced_regressor(name):
    """C_r(q, x) y = G^T (H_t Gdot(x) y + C_t(G x) G y) is symmetric in (x, y): Gdot(x) y
    = -K Jdot(G x) G y with Jdot a Hessian (symmetric), and the tree's Christoffel C_t(x) y
    is symmetric. Hence the identities of docs/derivations.md (sections 1, 3) hold for the
    reduced system, built from raw Pinocchio regressors with the velocity product in the
    acceleration slot:
        Y_SL = Y(q, 0, ar) + 1/4 [Y(q, v + vr, 0) - Y(q, v - vr, 0)]
        Y_SL = 4/3 Y(q, v + 3/16 vr, ar) - 1/3 Y(q, 2 v - 3/8 vr, ar)."""
    model = load(name)
    zero = np.zeros(model.nv)
    for q, v, vr, ar in random_states(model, 5, seed=19):
        Y = model.regressor(q, v, vr, ar)
        Y3 = _reduced_standard_regressor(model, q, zero, ar) + 0.25 * (
            _reduced_standard_regressor(model, q, v + vr, zero)
            - _reduced_standard_regressor(model, q, v - vr, zero)
        )
        Y2 = 4 / 3 * _reduced_standard_regressor(
            model, q, v + 3 / 16 * vr, ar
        ) - 1 / 3 * _reduced_standard_regressor(model, q, 2 * v - 3 / 8 * vr, ar)
        scale = max(1.0, np.abs(Y).max())
        np.testing.assert_allclose(Y3, Y, atol=1e-12 * scale)
        np.testing.assert_allclose(Y2, Y, atol=1e-12 * scale)
        # and the symmetry itself
        np.testing.assert_allclose(
            model.coriolis_matrix(q, v) @ vr, model.coriolis_matrix(q, vr) @ v, atol=1e-13
        )


@pytest.mark.parametrize("name", ALL)
def test_reduced_coriolis_matrix_is_the_christoffel_form_of_reduced_h(name):
    """Symmetric in (x, y) and skew-consistent, C_r is the Christoffel matrix of H_r.

    dH_r/dq_m by richardson_derivative (budget there: 1e-10 relative to |H| + |dH|, with v
    scaled to max-norm 1). Measured worst: FD_MEASURED.
    """
    model, plain = fresh(name), unlimited(name)
    for q, v, *_ in random_states(model, 3, seed=20, scale=1.0):
        k = model.nv
        v = v / np.abs(v).max()
        dH = [
            richardson_derivative(lambda t, e=e, q=q: plain.mass_matrix(q + t * e))
            for e in np.eye(k)
        ]
        C = np.array(
            [
                [
                    sum(
                        0.5 * (dH[m][i, j] + dH[j][i, m] - dH[i][j, m]) * v[m]
                        for m in range(k)
                    )
                    for j in range(k)
                ]
                for i in range(k)
            ]
        )
        scale = np.abs(model.mass_matrix(q)).max() + max(np.abs(d).max() for d in dH)
        assert np.abs(model.coriolis_matrix(q, v) - C).max() / scale < FD_RTOL


def test_constraint_plant_delegates_and_follows_new_parameters():
    model = load("skewed_arm")
    plant = model.constraint_plant(mu=1e-7)
    assert plant.joint_names == model.joint_names and plant.n_params == model.n_params
    pi = model.parameters.copy()
    pi[1] += 0.01  # crank first moment
    heavier = plant.with_parameters(pi)
    assert isinstance(heavier, ConstraintDynamicsPlant) and heavier.mu == 1e-7
    q, v, *_ = random_states(model, 1, seed=21)[0]
    tau = np.array([0.5, -0.2])
    np.testing.assert_allclose(
        heavier.forward_dynamics(q, v, tau),
        model.with_parameters(pi).forward_dynamics(q, v, tau),
        rtol=1e-10,
    )
    assert not np.allclose(
        heavier.forward_dynamics(q, v, tau), plant.forward_dynamics(q, v, tau)
    )
    with pytest.raises(InvalidInputError, match="mu must be a positive"):
        model.constraint_plant(mu=-1.0)


def test_mimic_and_loop_forward_dynamics_equal_a_kkt_solve_written_here():
    """tests/data/mimic_loop.urdf against the tree's constrained dynamics solved here.

    Pinocchio's constraintDynamics cannot hold a mimic coupling, so the independent route
    is the KKT system of the free tree (Pinocchio's crba and rnea of the file, followers
    as ordinary joints) with the closure rows (frame Jacobians of the two closure points,
    added here) and the mimic rows written by hand from the file:
    ``[H J^T; J 0] [a_t; -lambda] = [tau_t - b; -Jdot v_t]``. Only the state
    ``(q_t, v_t) = (phi(q), G v)`` comes from the model (and is checked to satisfy the
    constraints). Measured worst 1e-15 relative over 10 states; asserted 1e-10.
    """
    model = load("mimic_loop")
    pm = pin.buildModelFromUrdf(str(CASES["mimic_loop"]))
    names = [pm.names[j] for j in range(1, pm.njoints)]
    assert names == model.tree_joint_names
    # q_f - m q_l = o for finger/crank (-0.5, 0.1), tip/rocker (-1, 0.5), jaw2/jaw (2, 0)
    A, b = np.zeros((3, pm.nv)), np.array([0.1, 0.5, 0.0])
    for r, (f, lead, m) in enumerate(
        [("finger_joint", "crank_joint", -0.5), ("tip_joint", "rocker_joint", -1.0),
         ("jaw2", "jaw", 2.0)]
    ):  # fmt: skip
        A[r, names.index(f)], A[r, names.index(lead)] = 1.0, -m
    for link, xyz in (("coupler", [0.30, 0, 0]), ("rocker", [0.20, 0, 0])):
        parent = pm.getFrameId(link, pin.FrameType.BODY)
        frame = pm.frames[parent]
        pm.addFrame(
            pin.Frame(f"pt_{link}", frame.parentJoint, parent,
                      frame.placement * pin.SE3(np.eye(3), np.array(xyz)),
                      pin.FrameType.OP_FRAME)
        )  # fmt: skip
    pa, pb = pm.getFrameId("pt_coupler"), pm.getFrameId("pt_rocker")
    data = pm.createData()
    lwa = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
    indep = [names.index(n) for n in model.joint_names]
    rng = np.random.default_rng(21)
    worst = 0.0
    for q, v, *_ in random_states(model, 10, seed=21):
        tau = rng.normal(scale=0.5, size=model.nv)
        qt, vt = model.tree_configuration(q), model.tree_velocity(q, v)
        assert np.abs(A @ qt - b).max() < 1e-14 and np.abs(A @ vt).max() < 1e-14
        pin.computeJointJacobians(pm, data, qt)
        pin.framesForwardKinematics(pm, data, qt)
        gap = data.oMf[pa].translation - data.oMf[pb].translation
        assert np.abs(gap).max() < 1e-12
        Jc = (
            pin.getFrameJacobian(pm, data, pa, lwa) - pin.getFrameJacobian(pm, data, pb, lwa)
        )[:3]
        pin.forwardKinematics(pm, data, qt, vt, np.zeros(pm.nv))
        drift = (
            pin.getFrameClassicalAcceleration(pm, data, pa, lwa).linear
            - pin.getFrameClassicalAcceleration(pm, data, pb, lwa).linear
        )
        J = np.vstack([Jc[[0, 2]], A])  # the y row of the planar loop is identically 0
        H = pin.crba(pm, data, qt)
        H = np.triu(H) + np.triu(H, 1).T
        bias = pin.rnea(pm, data, qt, vt, np.zeros(pm.nv))
        tau_t = np.zeros(pm.nv)
        tau_t[indep] = tau
        n, c = pm.nv, J.shape[0]
        K = np.block([[H, J.T], [J, np.zeros((c, c))]])
        rhs = np.concatenate([tau_t - bias, -drift[[0, 2]], np.zeros(3)])
        at = np.linalg.solve(K, rhs)[:n]
        a = model.forward_dynamics(q, v, tau)
        worst = max(worst, np.abs(a - at[indep]).max() / _scale(at))
        assert np.abs(model.tree_acceleration(q, v, a) - at).max() < 1e-10 * _scale(at)
    assert worst < 1e-10
