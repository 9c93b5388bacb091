"""LoopReduction: closure solve, velocity map G, velocity product Gdot, clear errors."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from closed_chain_cases import (
    CASES,
    NON_PARALLELOGRAM,
    ROUNDED_RODS,
    fresh,
    load,
    random_states,
)
from regressor_ctrl.closed_chain import ClosedChainModel, LoopReduction, parse_loop_closures
from regressor_ctrl.dynamics import RobotModel
from regressor_ctrl.exceptions import (
    ClosureError,
    ClosureNotSatisfiableError,
    ConfigurationOutOfRangeError,
    ShapeError,
    UnderdeterminedClosureError,
    UnknownNameError,
)
from regressor_ctrl.models.mit_arm import MIT_ARM_URDF

pytestmark = pytest.mark.filterwarnings(ROUNDED_RODS)  # the test URDFs' rods

ALL = list(CASES)
MIT_TEXT = Path(MIT_ARM_URDF).read_text()


def _mit_reduction(text: str = MIT_TEXT, **kwargs) -> LoopReduction:
    return LoopReduction(pin.buildModelFromXML(text), parse_loop_closures(text), **kwargs)


@pytest.mark.parametrize("name", ALL)
def test_solve_closes_the_loop_and_keeps_the_independent_joints(name):
    model = load(name)
    red = model.reduction
    for q, *_ in random_states(model, 10, seed=1):
        kin = red.solve(q)
        # Newton stops at 1e-12 * length scale (~1e-12 m); it converges quadratically,
        # so the residual is usually at round-off (1e-16 m).
        assert np.linalg.norm(red.closure_residual(kin.qt)) <= red.tol
        np.testing.assert_array_equal(kin.qt[red.independent], q)


def test_planar_loops_have_a_redundant_closure_row():
    # CONTACT_3D-style point closures in a plane: 3 equations each, rank 2 (the
    # out-of-plane row is identically zero); the SVD null space handles it. A mimic
    # coupling adds one independent row (mimic_loop: 3).
    for name in ALL:
        red = load(name).reduction
        n_loops, n_mimic = len(red.closures), len(red.mimic)
        assert n_mimic == (3 if name == "mimic_loop" else 0)
        assert red.m == 3 * n_loops + n_mimic and red.rank == 2 * n_loops + n_mimic
        assert red.k == red.n - red.rank


def test_mit_arm_is_on_the_parallelogram_branch_with_constant_g():
    red = load("mit_arm").reduction
    names = red.joint_names
    expected_G = None
    for q, *_ in random_states(load("mit_arm"), 10, seed=2):
        kin = red.solve(q)
        qt = dict(zip(names, kin.qt, strict=True))
        assert qt["elbow"] == pytest.approx(q[1] - q[0], abs=1e-12)
        assert qt["coupler"] == pytest.approx(q[0] - q[1], abs=1e-12)
        G = dict(zip(names, kin.G, strict=True))
        np.testing.assert_allclose(G["elbow"], [-1, 1], atol=1e-12)
        np.testing.assert_allclose(G["coupler"], [1, -1], atol=1e-12)
        expected_G = kin.G if expected_G is None else expected_G
        np.testing.assert_allclose(kin.G, expected_G, atol=1e-12)


@pytest.mark.parametrize("name", ALL)
def test_constraint_jacobian_matches_finite_differences(name):
    model = load(name)
    red = model.reduction
    q = random_states(model, 1, seed=3)[0][0]
    qt = red.solve(q).qt
    eps = 1e-6
    J_fd = np.column_stack(
        [
            (red.closure_residual(qt + eps * e) - red.closure_residual(qt - eps * e))
            / (2 * eps)
            for e in np.eye(red.n)
        ]
    )
    # central differences: truncation eps^2 |Phi'''| ~ 1e-12, rounding 1e-16 / eps ~ 1e-10
    np.testing.assert_allclose(red.constraint_jacobian(qt), J_fd, atol=1e-9)


@pytest.mark.parametrize("name", ALL)
def test_velocity_map_spans_the_null_space_and_is_the_derivative_of_phi(name):
    model = fresh(name)
    red = model.reduction
    for q, *_ in random_states(model, 5, seed=4):
        kin = red.solve(q)
        np.testing.assert_allclose(kin.J @ kin.G, 0.0, atol=1e-14)
        np.testing.assert_allclose(kin.G[red.independent], np.eye(red.k), atol=1e-15)
        eps = 1e-6
        G_fd = np.column_stack(
            [
                (red.solve(q + eps * e).qt - red.solve(q - eps * e).qt) / (2 * eps)
                for e in np.eye(red.k)
            ]
        )
        np.testing.assert_allclose(red.solve(q).G, G_fd, atol=1e-8)


@pytest.mark.parametrize("name", ALL)
def test_jacobian_time_variation_is_the_symmetric_hessian_from_polarization(name):
    model = load(name)
    red = model.reduction
    rng = np.random.default_rng(5)
    q = random_states(model, 1, seed=5)[0][0]
    qt = red.solve(q).qt
    x, y = rng.normal(size=(2, red.n))
    # polarization of the drift Jdot(x) x (classical acceleration, zero joint acceleration)
    hxy = red.hessian_product(qt, x, y)
    np.testing.assert_allclose(red.jacobian_time_variation(qt, x) @ y, hxy, atol=1e-13)
    np.testing.assert_allclose(red.jacobian_time_variation(qt, y) @ x, hxy, atol=1e-13)
    np.testing.assert_allclose(
        red.drift(qt, x), red.jacobian_time_variation(qt, x) @ x, atol=1e-13
    )
    eps = 1e-6
    Jdot_fd = (
        red.constraint_jacobian(qt + eps * x) - red.constraint_jacobian(qt - eps * x)
    ) / (2 * eps)
    np.testing.assert_allclose(red.jacobian_time_variation(qt, x), Jdot_fd, atol=1e-8)


@pytest.mark.parametrize("name", ALL)
def test_velocity_product_is_the_time_derivative_of_g(name):
    model = fresh(name)
    red = model.reduction
    rng = np.random.default_rng(6)
    for q, v, w, _ in random_states(model, 5, seed=6, scale=1.0):
        kin = red.solve(q)
        eps = 1e-6
        Gdot_fd = (red.solve(q + eps * v).G - red.solve(q - eps * v).G) / (2 * eps)
        kin = red.solve(q)
        np.testing.assert_allclose(red.velocity_map_derivative(kin, v), Gdot_fd, atol=1e-7)
        np.testing.assert_allclose(red.velocity_product(kin, v, w), Gdot_fd @ w, atol=1e-7)
    del rng


@pytest.mark.parametrize("name", ALL)
def test_tree_acceleration_is_the_second_derivative_of_phi(name):
    model = fresh(name)
    for q, v, _, a in random_states(model, 4, seed=7, scale=1.0):
        at = model.tree_acceleration(q, v, a)
        h = 1e-4

        def phi(t, q=q, v=v, a=a):
            return model.tree_configuration(q + v * t + 0.5 * a * t**2)

        # second difference: truncation h^2 |phi''''| ~ 1e-8, rounding 1e-16 / h^2 ~ 1e-8
        second = (phi(h) - 2 * phi(0.0) + phi(-h)) / h**2
        np.testing.assert_allclose(at, second, atol=1e-6)
        vt_fd = (phi(1e-6) - phi(-1e-6)) / 2e-6
        np.testing.assert_allclose(model.tree_velocity(q, v), vt_fd, atol=1e-8)


@pytest.mark.parametrize("name", NON_PARALLELOGRAM)
def test_non_parallelogram_has_varying_g_and_nonzero_velocity_product(name):
    model = load(name)
    states = random_states(model, 6, seed=8, scale=1.0)
    Gs = [model.velocity_map(q) for q, *_ in states]
    assert max(np.abs(G - Gs[0]).max() for G in Gs) > 0.05
    products = [np.linalg.norm(model.velocity_product(q, v)) for q, v, *_ in states]
    assert min(products) > 1e-3


def test_solution_does_not_depend_on_the_evaluation_order():
    """Branch continuation: visiting configurations in any order gives the same assembly."""
    for name in (*NON_PARALLELOGRAM, "mit_arm"):
        qs = [q for q, *_ in random_states(load(name), 8, seed=9)]
        forward = [fresh(name).tree_configuration(q) for q in qs]
        one = fresh(name)
        backward = [one.tree_configuration(q) for q in reversed(qs)][::-1]
        np.testing.assert_allclose(np.array(forward), np.array(backward), atol=1e-12)


def test_crank_rocker_follows_its_branch_through_a_full_crank_turn():
    model = fresh("crank_rocker")
    rocker = model.tree_joint_names.index("rocker_joint")
    angles = np.linspace(-np.pi, np.pi, 73)
    psi = np.array([model.tree_configuration([t])[rocker] for t in angles])
    # upper branch: rocker between 83.1 and 132.9 deg (from the loop's geometry)
    assert np.rad2deg(psi).min() > 83.0 and np.rad2deg(psi).max() < 133.0
    assert np.abs(np.diff(psi)).max() < np.deg2rad(10)  # continuous, no branch jump


# --- bad input ------------------------------------------------------------------------
def test_unknown_link_raises_unknown_name_error():
    text = MIT_TEXT.replace('<link2 name="coupler" xyz=', '<link2 name="coupler_bar" xyz=')
    with pytest.raises(UnknownNameError, match="unknown link 'coupler_bar'; available links"):
        ClosedChainModel.from_urdf(text)


def test_unsatisfiable_closure_raises_closure_not_satisfiable_error():
    # a 3 m coupler cannot reach a point 0.05 m behind the elbow of a 0.71 m arm
    text = MIT_TEXT.replace(
        '<link2 name="coupler" xyz="0.37 0 0"/>', '<link2 name="coupler" xyz="3.0 0 0"/>'
    )
    with pytest.raises(ClosureNotSatisfiableError, match="cannot be made to coincide") as info:
        ClosedChainModel.from_urdf(text)
    assert info.value.residual > 1.0


def test_configuration_outside_the_elbow_range_raises():
    model = fresh("mit_arm")
    # the paper's garbled end point [70, 100] deg: elbow 30 deg, outside 39..139 deg
    with pytest.raises(ConfigurationOutOfRangeError, match=r"'elbow' would be at 30\.000 deg"):
        model.tree_configuration(np.deg2rad([70.0, 100.0]))
    with pytest.raises(ConfigurationOutOfRangeError, match="outside its limits"):
        model.mass_matrix(np.deg2rad([0.0, 150.0]))
    assert model.is_admissible(np.deg2rad([70.0, 160.0]))


def test_configuration_where_the_loop_cannot_close_raises():
    # crank 0.21 m: the loop closes only for crank angles away from 0 and pi
    text = Path(CASES["crank_rocker"]).read_text()
    text = text.replace('<origin xyz="0.08 0 0"/>', '<origin xyz="0.21 0 0"/>')
    tree = RobotModel.from_pinocchio(pin.buildModelFromXML(text))
    model = ClosedChainModel.from_tree(tree, parse_loop_closures(text), check_limits=False)
    with pytest.raises(
        ConfigurationOutOfRangeError, match="the loop cannot close there"
    ) as info:
        model.tree_configuration([np.pi])
    np.testing.assert_array_equal(info.value.q, [np.pi])


def test_too_few_independent_joints_raises_underdetermined():
    with pytest.raises(UnderdeterminedClosureError, match="2 degrees of freedom but 1"):
        _mit_reduction(independent_joints=["shoulder"])


def test_independent_joints_that_do_not_determine_the_loop_raise_underdetermined():
    # elbow = q2 - q1 and coupler = q1 - q2: holding both leaves the arm free to rotate
    with pytest.raises(UnderdeterminedClosureError, match="do not determine the loop"):
        _mit_reduction(independent_joints=["elbow", "coupler"])


def test_too_many_independent_joints_raise_closure_error():
    with pytest.raises(ClosureError, match="over-determined"):
        _mit_reduction(independent_joints=["shoulder", "crank", "elbow"])


def test_unknown_independent_joint_raises_unknown_name_error():
    with pytest.raises(UnknownNameError, match="unknown joint 'wrist'"):
        _mit_reduction(independent_joints=["shoulder", "wrist"])


def test_missing_independent_declaration_raises_closure_error():
    text = MIT_TEXT.replace('<independent joints="shoulder crank"/>', "")
    with pytest.raises(ClosureError, match="no independent joints declared"):
        ClosedChainModel.from_urdf(text)


def test_solve_checks_the_shape_of_q():
    with pytest.raises(ShapeError, match=r"q must have shape \(2,\)"):
        load("mit_arm").reduction.solve(np.zeros(3))


def test_no_closure_raises_closure_error():
    with pytest.raises(ClosureError, match="no loop closure given"):
        LoopReduction(pin.buildModelFromXML(MIT_TEXT), [])


def test_a_continuous_crank_closes_the_loop_like_the_revolute_one(rng):
    # a continuous joint is one angle (dynamics.coordinates): the crank-rocker with its
    # crank declared continuous is the same closed chain, G and Y_r agree to rounding
    text = Path(CASES["crank_rocker"]).read_text()
    text = text.replace(
        '<joint name="crank_joint" type="revolute">',
        '<joint name="crank_joint" type="continuous">',
    )
    continuous, revolute = ClosedChainModel.from_urdf(text), load("crank_rocker")
    assert continuous.tree.continuous_joints == ("crank_joint",)
    q = revolute.neutral_configuration() + 0.1
    v, vr, ar = rng.normal(size=(3, revolute.nv))
    assert np.allclose(continuous.velocity_map(q), revolute.velocity_map(q), atol=1e-12)
    Y_c, Y_r = continuous.regressor(q, v, vr, ar), revolute.regressor(q, v, vr, ar)
    assert np.abs(Y_c - Y_r).max() <= 1e-10 * np.abs(Y_r).max()


def test_rocker_driven_four_bar_cannot_pass_its_dead_centre():
    """Driven by the rocker, the crank-rocker only reaches rocker angles 83.1..132.8 deg;
    beyond them the loop cannot close (the crank would have to pass a dead centre)."""
    base = load("crank_rocker")
    model = ClosedChainModel.from_tree(
        base.tree, base.closures, independent_joints=["rocker_joint"], check_limits=False
    )
    assert model.joint_names == ["rocker_joint"]
    assert model.is_admissible(np.deg2rad([110.0]))
    with pytest.raises(ConfigurationOutOfRangeError, match="the loop cannot close"):
        model.tree_configuration(np.deg2rad([80.0]))
    with pytest.raises(ConfigurationOutOfRangeError, match="the loop cannot close"):
        model.tree_configuration(np.deg2rad([136.0]))


def test_reference_assembly_outside_the_joint_limits_is_reported():
    # with a 0.21 m crank the assembly nearest mid-limits puts the rocker outside 75..140
    text = Path(CASES["crank_rocker"]).read_text()
    text = text.replace('<origin xyz="0.08 0 0"/>', '<origin xyz="0.21 0 0"/>')
    with pytest.raises(
        ClosureNotSatisfiableError, match="closes near the reference configuration only with"
    ):
        ClosedChainModel.from_urdf(text)


def _svd_kinematics(red, q, qt):
    """The SVD route's G and Jd_pinv at a solved qt (the reference computation)."""
    return red._kinematics(np.array(q, dtype=float), np.array(qt, dtype=float))


@pytest.mark.parametrize("name", ALL)
def test_fixed_partition_equals_the_svd_route(name):
    # G is unique (J G = 0, E_i G = I), so both routes agree to rounding (measured <= 4e-15
    # on G, 2e-14 on Jd_pinv @ b); the fixed rows are 2 of each closure's 3 (the planar
    # loops' out-of-plane row is dropped)
    model = fresh(name)
    red = model.reduction
    assert red.partition_rows is not None and len(red.partition_rows) == red.rank
    for q, *_ in random_states(model, 12, seed=5):
        kin = red.solve(q)
        ref = _svd_kinematics(red, q, kin.qt)
        np.testing.assert_allclose(kin.G, ref.G, rtol=0, atol=1e-12)
        b = kin.J @ np.random.default_rng(0).normal(size=red.n)  # in range(J)
        np.testing.assert_allclose(kin.Jd_pinv @ b, ref.Jd_pinv @ b, rtol=0, atol=1e-11)
        np.testing.assert_allclose(kin.J[:, red.dependent] @ (kin.Jd_pinv @ b), b, atol=1e-12)


def test_smooth_path_stays_on_the_fixed_partition_and_big_jumps_use_the_svd_route():
    model = fresh("skewed_arm")
    red = model.reduction
    q0 = model.neutral_configuration()
    for t in np.linspace(0.0, 0.2, 50):  # steps of 4e-3 rad << max_step = 0.2 rad
        red.solve(q0 + np.array([t, t]))  # both links turn: the elbow angle is kept
    assert red.svd_solves == 0
    red.solve(q0 + np.array([0.5, 0.5]))  # 0.3 rad away: continuation in steps
    assert red.svd_solves == 1
