"""dynamics.mimic: mimic joints reduced by the constant map q_t = G q + o.

Independent routes. (1) The tree quantities mapped BY HAND here: the free tree is
Pinocchio's own model of the file (followers as ordinary joints, the continuous roll as
(cos, sin)), ``G`` and ``o`` are written below from the numbers in
tests/data/mimic_arm.urdf, and ``H_r = G^T H_t G``, ``C_r = G^T C_t(G v) G``,
``g_r = G^T g_t`` come from Pinocchio's crba / computeCoriolisMatrix /
computeGeneralizedGravity at ``q_t``. (2) Pinocchio's own mimic joints
(``buildModel(..., mimic=True)``, whose crba and rnea accept them) on the Panda with its
fingers free. Both agree with the library to rounding (measured <= 1.2e-14
relative; asserted 1e-10).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from regressor_ctrl.dynamics import RobotModel
from regressor_ctrl.dynamics.mimic import MimicJoint, parse_mimic_joints, resolve_chains
from regressor_ctrl.exceptions import MimicJointError, UrdfError

URDF = Path(__file__).parent / "data" / "mimic_arm.urdf"
RTOL = 1e-10

# tree order: shoulder, elbow, wrist, roll, finger_l, finger_r, pad; q = [sh, el, fl]
G_HAND = np.array(
    [
        [1, 0, 0],
        [0, 1, 0],
        [0, -0.5, 0],  # wrist = -0.5 elbow + 0.2
        [0, -1.0, 0],  # roll = 2 wrist - 0.1 = -elbow + 0.3 (chain)
        [0, 0, 1],
        [0, 0, -1.0],  # finger_r = -finger_l
        [0, 0, 0.5],  # pad = 0.5 finger_l + 0.01
    ]
)
O_HAND = np.array([0, 0, 0.2, 0.3, 0, 0, 0.01])


def _pin_tree():
    model = pin.buildModelFromUrdf(str(URDF))  # followers free, roll as (cos, sin)
    return model, model.createData()


def _pin_q(qt: np.ndarray) -> np.ndarray:
    """Tree angles to Pinocchio's q of the file (roll, index 3, as cos/sin)."""
    return np.concatenate([qt[:3], [np.cos(qt[3]), np.sin(qt[3])], qt[4:]])


def _rel(a, b) -> float:
    return float(np.abs(a - b).max() / max(np.abs(b).max(), 1e-300))


def test_mimic_declarations_are_parsed_and_chains_resolved():
    import xml.etree.ElementTree as ET

    declared = parse_mimic_joints(ET.parse(URDF).getroot())
    assert declared[1] == MimicJoint("roll", "wrist", 2.0, -0.1)
    resolved = resolve_chains(declared)
    assert resolved["roll"].leader == "elbow"
    assert resolved["roll"].multiplier == -1.0
    assert resolved["roll"].offset == pytest.approx(0.3, abs=1e-15)
    loop = [MimicJoint("a", "b"), MimicJoint("b", "a")]
    with pytest.raises(UrdfError, match="cycle"):
        resolve_chains(loop)


def test_reduced_model_has_the_leaders_and_free_joints_as_coordinates(mimic_arm):
    m = mimic_arm
    assert (m.nq, m.nv, m.pinocchio_model.nv) == (3, 3, 7)
    assert m.joint_names == ["shoulder", "elbow", "finger_l_joint"]
    assert m.continuous_joints == ("roll",)
    assert np.array_equal(m.velocity_map(), G_HAND)
    q = np.array([0.3, -0.7, 0.012])
    assert np.allclose(m.tree_configuration(q), G_HAND @ q + O_HAND, rtol=0, atol=1e-15)
    assert m.n_params == 70  # every body keeps its 10 parameters


def test_dynamics_are_the_tree_quantities_mapped_by_hand(mimic_arm, rng):
    m, (pm, pd) = mimic_arm, _pin_tree()
    G = G_HAND
    for _ in range(5):
        q = m.random_configuration(rng)
        v, vr, ar = rng.normal(size=(3, 3))
        qp = _pin_q(G @ q + O_HAND)
        Ht = pin.crba(pm, pd, qp)
        Ht = np.triu(Ht) + np.triu(Ht, 1).T
        Ct = pin.computeCoriolisMatrix(pm, pd, qp, G @ v)
        gt = pin.computeGeneralizedGravity(pm, pd, qp)
        H, C, g = G.T @ Ht @ G, G.T @ Ct @ G, G.T @ gt
        assert _rel(m.mass_matrix(q), H) < RTOL
        assert _rel(m.coriolis_matrix(q, v), C) < RTOL
        assert _rel(m.gravity(q), g) < RTOL
        rhs = H @ ar + C @ vr + g
        assert _rel(m.regressor(q, v, vr, ar) @ m.parameters, rhs) < RTOL
        tau = G.T @ pin.rnea(pm, pd, qp, G @ v, G @ ar)
        assert _rel(m.inverse_dynamics(q, v, ar), tau) < RTOL
        assert _rel(m.forward_dynamics(q, v, tau), ar) < 1e-11
        # kinematics: the hand frame where the followers put it, J_t G, Jdot_t(G v) G v
        pin.framesForwardKinematics(pm, pd, qp)
        fid = pm.getFrameId("pad")
        assert np.allclose(m.frame_position(q, "pad"), pd.oMf[fid].translation, atol=1e-15)
        J = pin.computeFrameJacobian(pm, pd, qp, fid, pin.LOCAL_WORLD_ALIGNED)[:3] @ G
        assert _rel(m.frame_jacobian(q, "pad"), J) < RTOL
        dJv = m.frame_jacobian_dot(q, v, "pad") @ v
        assert _rel(m.frame_jacobian_dot_v(q, v, "pad"), dJv) < RTOL


def test_reduced_Hdot_minus_2C_is_skew_and_C_is_christoffel(mimic_arm, rng):
    # Hdot by Richardson-extrapolated central differences along q0 + v t (as in
    # test_dynamics_robot_model); C(q, x) y == C(q, y) x (Christoffel: the fast path's
    # polarisation needs it). Measured 3e-12 and 4e-16 relative.
    m, h = mimic_arm, 3e-4
    q0 = m.random_configuration(rng)
    v, w = rng.normal(size=(2, 3))

    def D(step):
        return (m.mass_matrix(q0 + v * step) - m.mass_matrix(q0 - v * step)) / (2 * step)

    Hdot = (4 * D(h) - D(2 * h)) / 3
    N = Hdot - 2 * m.coriolis_matrix(q0, v)
    assert np.abs(N + N.T).max() / np.abs(Hdot).max() < 1e-9
    Cxy, Cyx = m.coriolis_matrix(q0, v) @ w, m.coriolis_matrix(q0, w) @ v
    assert _rel(Cxy, Cyx) < RTOL


def test_panda_fingers_match_pinocchios_own_mimic_joints(rng):
    free = RobotModel.from_example_robot_data("panda", locked_joints=())
    assert free.nv == 8 and free.joint_names[-1] == "panda_finger_joint1"
    ref = pin.buildModelFromUrdf(str(free.urdf_path), mimic=True)  # nq = nv = 8
    assert ref.nv == 8
    rd = ref.createData()
    for _ in range(3):
        q = free.random_configuration(rng)
        v, ar = rng.normal(size=(2, 8))
        H = pin.crba(ref, rd, q)
        H = np.triu(H) + np.triu(H, 1).T
        assert _rel(free.mass_matrix(q), H) < RTOL
        assert _rel(free.inverse_dynamics(q, v, ar), pin.rnea(ref, rd, q, v, ar)) < RTOL
        # Pinocchio 4.1's computeCoriolisMatrix on a mimic model disagrees with its own
        # rnea (C v vs rnea(q, v, 0) - g: measured 5e-4 relative; ours 8e-15), so it is
        # not a reference; rnea is, through Y(q, v, v, a) pi = rnea(q, v, a)
        nle = pin.rnea(ref, rd, q, v, np.zeros(8)) - pin.computeGeneralizedGravity(ref, rd, q)
        assert _rel(free.coriolis_matrix(q, v) @ v, nle) < RTOL
        tau = pin.rnea(ref, rd, q, v, ar)
        assert _rel(free.regressor(q, v, v, ar) @ free.parameters, tau) < RTOL
        g = pin.computeGeneralizedGravity(ref, rd, q)
        assert _rel(free.gravity(q), g) < RTOL


def test_extra_columns_include_the_followers_rotors_and_friction(rng):
    m = RobotModel.from_urdf(URDF, extra_columns=("armature", "viscous", "coulomb"))
    assert m.n_params == 70 + 3 * 7  # per tree DoF: a follower has its own motor/friction
    pi = m.parameters.copy()
    pi[70:] = rng.uniform(0.01, 0.1, 21)
    m = m.with_parameters(pi)
    assert m.mimic_joints and m.nv == 3
    q = m.random_configuration(rng)
    v, vr, ar = rng.normal(size=(3, 3))
    rhs = m.mass_matrix(q) @ ar + m.coriolis_matrix(q, v) @ vr + m.gravity(q) + m.friction(v)
    assert _rel(m.regressor(q, v, vr, ar) @ m.parameters, rhs) < RTOL
    # the follower's armature a_f enters H as m^2 a_f: wrist (-0.5) and roll (-1)
    arm = pi[70:77]
    H0 = RobotModel.from_urdf(URDF).mass_matrix(q)
    expected = arm[1] + 0.25 * arm[2] + 1.0 * arm[3]
    assert m.mass_matrix(q)[1, 1] - H0[1, 1] == pytest.approx(expected, rel=1e-12)


def test_random_configurations_keep_every_follower_within_its_limits(mimic_arm):
    lo, hi = mimic_arm.position_limits
    assert np.allclose([lo[2], hi[2]], [0.0, 0.02])  # finger_l narrowed by pad's limits
    pm = mimic_arm.pinocchio_model
    tl, th = np.array(pm.lowerPositionLimit), np.array(pm.upperPositionLimit)
    for seed in range(100):
        qt = mimic_arm.tree_configuration(mimic_arm.random_configuration(seed))
        assert np.all((qt >= tl - 1e-12) & (qt <= th + 1e-12))


def test_locking_a_leader_locks_its_followers_where_the_coupling_puts_them():
    locked = RobotModel.from_urdf(URDF, locked_joints=["elbow"])
    assert locked.joint_names == ["shoulder", "finger_l_joint"]
    assert [mj.follower for mj in locked.mimic_joints] == ["finger_r_joint", "pad_joint"]
    # the wrist sits at 0.2 rad and the roll at 0.3 rad (elbow 0): compare the pad frame
    pm, pd = _pin_tree()
    qt = np.array([0.4, 0.0, 0.2, 0.3, 0.01, -0.01, 0.015])
    pin.framesForwardKinematics(pm, pd, _pin_q(qt))
    expected = pd.oMf[pm.getFrameId("pad")].translation
    assert np.allclose(locked.frame_position([0.4, 0.01], "pad"), expected, atol=1e-15)


def test_locking_followers_alone_lists_every_follower_at_once():
    with pytest.raises(MimicJointError) as err:
        RobotModel.from_urdf(URDF, locked_joints=["wrist", "finger_r_joint", "pad_joint"])
    assert err.value.followers == ("wrist", "finger_r_joint", "pad_joint")
    assert err.value.leaders == ("elbow", "finger_l_joint")
    message = str(err.value)
    assert "'wrist', 'finger_r_joint', 'pad_joint'" in message
    assert "locked_joints=['elbow', 'finger_l_joint']" in message
    # a follower locked with its leader is fine
    assert RobotModel.from_urdf(URDF, locked_joints=["finger_l_joint", "pad_joint"]).nv == 2
