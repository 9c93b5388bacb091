"""Slotine-Li regressor: hand-derived closed form, fast vs general path, building blocks."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from conftest import PLANAR_ARM, random_depth_first_parents, random_tree_model
from regressor_ctrl.dynamics import RobotModel, SlotineLiRegressor, fast_path_applies
from regressor_ctrl.dynamics.slotine_li import body_regressor_matrix, check_supported_joints
from regressor_ctrl.exceptions import MissingInertiaWarning, ModelError, UnsupportedJointError

G = 9.81  # Pinocchio's default gravity, along -z


def hand_regressor(q, v, vr, ar, l1=PLANAR_ARM["l1"]):
    """Closed-form Slotine-Li regressor of the vertical planar arm, from its Lagrangian.

    Angles q1 (link 1 from +x towards +z) and q2 (relative); link i's centre of mass at
    (cx_i, cz_i) in its frame, h_i = m_i c_i; J_i the inertia about joint i's axis (y)
    at the joint. With phi(q2) = h2x cos q2 - h2z sin q2 the kinetic energy is
        T = 1/2 (J1 + m2 l1^2) q1d^2 + 1/2 J2 (q1d + q2d)^2 + l1 phi(q2) q1d (q1d + q2d),
    and the potential V = g [(h1x + m2 l1) sin q1 + h1z cos q1 + h2x sin q12 + h2z cos q12].
    H = [[J1 + m2 l1^2 + J2 + 2 l1 phi, J2 + l1 phi], [J2 + l1 phi, J2]],
    Christoffel C = [[-k q2d, -k (q1d + q2d)], [k q1d, 0]] with k = -l1 phi'(q2),
    g = dV/dq. Everything is linear in the 6 parameters
        b = [J1 + m2 l1^2, J2, h1x + m2 l1, h1z, h2x, h2z]
    (the hand count of identifiable parameters), and H ar + C vr + g = Y_hand b.
    """
    q1, q2 = q
    q1d, q2d = v
    s2, c2 = np.sin(q2), np.cos(q2)
    c1, s1 = np.cos(q1), np.sin(q1)
    c12, s12 = np.cos(q1 + q2), np.sin(q1 + q2)
    cor1 = q2d * vr[0] + (q1d + q2d) * vr[1]  # row 1 of C / k
    cor2 = q1d * vr[0]  # row 2 of C / k
    A1 = 2 * ar[0] + ar[1]
    return np.array(
        [
            [
                ar[0],
                ar[0] + ar[1],
                G * c1,
                -G * s1,
                l1 * (c2 * A1 - s2 * cor1) + G * c12,
                l1 * (-s2 * A1 - c2 * cor1) - G * s12,
            ],
            [
                0.0,
                ar[0] + ar[1],
                0.0,
                0.0,
                l1 * (c2 * ar[0] + s2 * cor2) + G * c12,
                l1 * (-s2 * ar[0] + c2 * cor2) - G * s12,
            ],
        ]
    )


def hand_parameter_map(l1: float) -> np.ndarray:
    """Linear map T (6 x 20): b = T pi from the generic 10-vectors of the two links.

    pi_i about joint i's origin: index 10 (i-1) + [m, mcx, mcy, mcz, Ixx, Ixy, Iyy, ...];
    Iyy about the origin is J_i.
    """
    T = np.zeros((6, 20))
    T[0, 6], T[0, 10] = 1.0, l1**2  # J1 + m2 l1^2
    T[1, 16] = 1.0  # J2
    T[2, 1], T[2, 10] = 1.0, l1  # h1x + m2 l1
    T[3, 3] = 1.0  # h1z
    T[4, 11] = 1.0  # h2x
    T[5, 13] = 1.0  # h2z
    return T


def test_generic_regressor_equals_the_hand_derived_one_up_to_the_parameter_map(
    planar_arm, rng
):
    T = hand_parameter_map(PLANAR_ARM["l1"])
    for _ in range(20):
        q = rng.uniform(-np.pi, np.pi, 2)
        v, vr, ar = rng.normal(size=(3, 2)) * 2.0
        Y_hand = hand_regressor(q, v, vr, ar)
        for path in ("fast", "general"):
            Y = planar_arm.regressor(q, v, vr, ar, path=path)
            # The matrices agree column by column (all 20 columns, zeros included):
            # entries are O(10); 1e-12 absolute is ~1e3 times rounding.
            assert np.allclose(Y, Y_hand @ T, rtol=0, atol=1e-12), path


def test_hand_model_parameters_reproduce_the_urdf_arm_torque(planar_arm, rng):
    # An independent check of the map: the URDF's own values through the hand formulas.
    b = hand_parameter_map(PLANAR_ARM["l1"]) @ planar_arm.parameters
    m1, c1, m2, c2, l1 = (PLANAR_ARM[k] for k in ("m1", "c1", "m2", "c2", "l1"))
    assert np.allclose(b[2:], [m1 * c1[0] + m2 * l1, m1 * c1[2], m2 * c2[0], m2 * c2[2]])
    assert np.isclose(b[1], PLANAR_ARM["I2"][1][1] + m2 * (c2[0] ** 2 + c2[2] ** 2))
    q, v, vr, ar = rng.normal(size=(4, 2))
    tau = hand_regressor(q, v, vr, ar) @ b
    H, C, g = (
        planar_arm.mass_matrix(q),
        planar_arm.coriolis_matrix(q, v),
        planar_arm.gravity(q),
    )
    assert np.allclose(tau, H @ ar + C @ vr + g, rtol=0, atol=1e-12)


def test_rank_of_the_sampled_regressor_is_the_hand_count(planar_arm, rng):
    # 6 identifiable combinations (hand_regressor); the 14 other directions of pi do not
    # affect the torque, so the regressor stacked over states has rank 6.
    rows = []
    for _ in range(30):
        q = rng.uniform(-np.pi, np.pi, 2)
        v, vr, ar = rng.normal(size=(3, 2))
        rows.append(planar_arm.regressor(q, v, vr, ar))
    s = np.linalg.svd(np.vstack(rows), compute_uv=False)
    assert s[5] / s[0] > 1e-3 and s[6] / s[0] < 1e-13


def test_gravity_columns_are_exercised_in_the_vertical_plane(planar_arm):
    q = np.array([0.2, 0.5])
    Y = planar_arm.regressor(q, np.zeros(2), np.zeros(2), np.zeros(2))
    assert np.abs(Y @ planar_arm.parameters).min() > 0.1  # g(q) is not zero


@pytest.mark.parametrize("fixture", ["planar_arm", "ur5", "panda", "random_revolute_tree"])
def test_fast_and_general_paths_agree(fixture, request, rng):
    model: RobotModel = request.getfixturevalue(fixture)
    for _ in range(5):
        q = model.random_configuration(rng)
        v, vr, ar = rng.normal(size=(3, model.nv))
        Yf = model.regressor(q, v, vr, ar, path="fast")
        Yg = model.regressor(q, v, vr, ar, path="general")
        # entrywise, relative to the largest entry: both exact to ~1e-15
        assert np.abs(Yf - Yg).max() / np.abs(Yg).max() < 1e-12


def test_fast_path_is_refused_for_multi_dof_joints(multi_dof_tree, rng):
    q = multi_dof_tree.random_configuration(rng)
    z = np.zeros(multi_dof_tree.nv)
    with pytest.raises(ModelError, match="fast regressor path needs a tree of 1-DoF joints"):
        multi_dof_tree.regressor(q, z, z, z, path="fast")
    with pytest.raises(ValueError, match="path must be"):
        multi_dof_tree.regressor(q, z, z, z, path="quick")


def test_polarisation_does_not_hold_for_spherical_joints(multi_dof_tree, rng):
    # docs/derivations.md, section 1: the fast formula is O(1) wrong on multi-DoF joints; the
    # general path is what makes those models exact.
    m = multi_dof_tree
    sl = SlotineLiRegressor(m.pinocchio_model)
    q = m.random_configuration(rng)
    v, vr, ar = rng.normal(size=(3, m.nv))
    rhs = m.mass_matrix(q) @ ar + m.coriolis_matrix(q, v) @ vr + m.gravity(q)
    err_fast = np.abs(sl.fast(q, v, vr, ar) @ m.parameters - rhs).max() / np.abs(rhs).max()
    err_general = (
        np.abs(sl.general(q, v, vr, ar) @ m.parameters - rhs).max() / np.abs(rhs).max()
    )
    assert err_fast > 1e-3 and err_general < 1e-12


def test_body_regressor_matrix_matches_pinocchio(rng):
    for _ in range(5):
        x = rng.normal(size=6)
        ref = pin.bodyRegressor(pin.Motion.Zero(), pin.Motion(x))
        assert np.allclose(body_regressor_matrix(x), ref, rtol=0, atol=1e-15)
        inertia = pin.Inertia.Random()
        phi = inertia.toDynamicParameters()
        assert np.allclose(body_regressor_matrix(x) @ phi, inertia.matrix() @ x, atol=1e-13)
    xs = rng.normal(size=(4, 6))
    K = body_regressor_matrix(xs)
    assert K.shape == (4, 6, 10) and np.array_equal(K[2], body_regressor_matrix(xs[2]))


def test_sample_manipulator_and_random_trees(rng):
    sample = pin.buildSampleModelManipulator()
    models = [RobotModel.from_pinocchio(sample, name="sample")]
    for seed in range(3):
        n = 6
        parents = random_depth_first_parents(n, rng)
        types = [
            pin.JointModelRX(),
            pin.JointModelRY(),
            pin.JointModelRZ(),
            pin.JointModelPX(),
        ]
        chosen = [types[int(rng.integers(0, 4))] for _ in range(n)]
        tm = random_tree_model(chosen, parents, seed=seed)
        models.append(RobotModel.from_pinocchio(tm, name=f"random{seed}", check_physics=False))
    for model in models:
        assert model.regressor_path == "fast"
        q = model.random_configuration(rng)
        v, vr, ar = rng.normal(size=(3, model.nv))
        rhs = model.mass_matrix(q) @ ar + model.coriolis_matrix(q, v) @ vr + model.gravity(q)
        Y = model.regressor(q, v, vr, ar)
        assert np.abs(Y @ model.parameters - rhs).max() / np.abs(rhs).max() < 1e-10


def test_unsupported_joint_types_are_rejected_with_a_hint():
    model = random_tree_model([pin.JointModelRX(), pin.JointModelSphericalZYX()], [0, 1], 0)
    assert not fast_path_applies(model)
    with pytest.raises(UnsupportedJointError, match="JointModelSphericalZYX") as info:
        check_supported_joints(model)
    assert info.value.joint == "joint2" and "lock it with locked_joints" in str(info.value)
    with pytest.raises(UnsupportedJointError):
        RobotModel.from_pinocchio(model)


def test_motion_action_matrix_matches_pinocchio(rng):
    from regressor_ctrl.dynamics.slotine_li import motion_action_matrix

    for _ in range(5):
        x, y = rng.normal(size=(2, 6))
        mx = pin.Motion(x)
        assert np.allclose(motion_action_matrix(x), mx.action, rtol=0, atol=1e-15)
        assert np.allclose(
            motion_action_matrix(x) @ y, mx.cross(pin.Motion(y)).vector, atol=1e-14
        )
        # force cross product x x* = -A(x)^T = pinocchio's dualAction
        assert np.allclose(-motion_action_matrix(x).T, mx.dualAction, rtol=0, atol=1e-15)


def test_fast_path_matches_the_reference_polarisation_formulas(ur5, rng):
    # Two other exact forms (docs/derivations.md, section 1), from the raw regressor
    # Y_P(q, w, a):
    #   3 calls: Y_P(q, 0, ar) + 1/4 [Y_P(q, v + vr, 0) - Y_P(q, v - vr, 0)]
    #   2 calls: 4/3 Y_P(q, v + 3/16 vr, ar) - 1/3 Y_P(q, 2 v - 3/8 vr, ar)
    # (in the 3-call bracket the gravity columns cancel: g - g = 0).
    pm, pd = ur5.pinocchio_model, ur5.pinocchio_model.createData()
    q = ur5.random_configuration(rng)

    def raw(w, a):
        return pin.computeJointTorqueRegressor(pm, pd, q, w, a)

    v, vr, ar = rng.normal(size=(3, ur5.nv))
    z = np.zeros(ur5.nv)
    three = raw(z, ar) + 0.25 * (raw(v + vr, z) - raw(v - vr, z))
    two = 4 / 3 * raw(v + 3 / 16 * vr, ar) - 1 / 3 * raw(2 * v - 3 / 8 * vr, ar)
    Y = ur5.regressor(q, v, vr, ar)
    scale = np.abs(Y).max()
    assert np.abs(Y - three).max() / scale < 1e-13
    assert np.abs(Y - two).max() / scale < 1e-13


def test_general_path_handles_any_gravity_direction(planar_arm_urdf, rng):
    with pytest.warns(MissingInertiaWarning, match="no mass.*: base;"):  # the free root
        model = RobotModel.from_urdf(
            planar_arm_urdf, floating_base=True, gravity=[1.0, -2.0, -9.0]
        )
    assert np.array_equal(model.pinocchio_model.gravity.linear, [1.0, -2.0, -9.0])
    q = model.random_configuration(rng)
    v, vr, ar = rng.normal(size=(3, model.nv))
    rhs = model.mass_matrix(q) @ ar + model.coriolis_matrix(q, v) @ vr + model.gravity(q)
    Y = model.regressor(q, v, vr, ar)
    assert np.abs(Y @ model.parameters - rhs).max() / np.abs(rhs).max() < 1e-12
