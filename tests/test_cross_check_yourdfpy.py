"""Second engine for the URDFs: yourdfpy's scene graph against regressor_ctrl (Pinocchio).

yourdfpy parses the URDF with its own XML reader and composes the joint transforms with its
own code, so agreement checks, independently of Pinocchio's URDF parser:

- the pose of every link frame at random configurations (``RobotModel`` and Pinocchio);
- the closed chains: at ``ClosedChainModel.tree_configuration(q)`` the two points of each
  ``<loop_closure>`` element (read here with ``xml.etree``, not with the project's parser)
  coincide in yourdfpy's scene graph, which confirms the Newton solve of the closure and
  the URDF frames it works in;
- the inertial parameters: ``RobotModel.parameters`` (per moving body, the 10-vector
  ``[m, m c, Ixx, Ixy, Iyy, Ixz, Iyz, Izz]`` about the joint frame) against the same vector
  computed here from yourdfpy's ``<inertial>`` origins, masses and tensors, links welded by
  fixed (or locked) joints merged into their moving body by the parallel-axis theorem.

The Panda and the UR5 of example-robot-data load without their meshes
(``load_meshes=False``), so they are compared too.

Tolerances: a link pose is a product of at most ~12 rigid transforms with entries of order
1 (lengths below 1.5 m), so both engines round at a few 1e-16. Measured worst gaps over 50
configurations per robot: link poses 8.6e-16 (Panda; 1.1e-16 on our URDFs), closure points
7.6e-16 m, parameters 1.1e-16 (kg, kg.m, kg.m^2). 1e-12 leaves three orders of magnitude
for other BLAS/compilers, while a modelling error (a wrong sign, axis, origin or
parallel-axis term) is >= 1e-6 for these files: ``test_an_open_loop_is_seen_by_yourdfpy``
and ``test_the_parameter_check_sees_a_wrong_inertia`` show a 1 mrad joint error and a 1 mm
origin error failing.
"""

from __future__ import annotations

import io
import os
import xml.etree.ElementTree as ET
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from closed_chain_cases import ROUNDED_RODS
from cross_check_support import CLOSED_CHAINS, EXAMPLE_ROBOTS, example_robot_urdf
from regressor_ctrl.closed_chain import ClosedChainModel
from regressor_ctrl.dynamics import RobotModel
from regressor_ctrl.models.mit_arm import MIT_ARM_URDF

yourdfpy = pytest.importorskip(
    "yourdfpy", reason="yourdfpy (the `check` extra) is needed for this second-engine check"
)

TOL = 1e-12  # see the module docstring

pytestmark = pytest.mark.filterwarnings(ROUNDED_RODS)  # the test URDFs' rods


def load_yourdfpy(path: str | os.PathLike):
    # no meshes are read: only the kinematic and inertial elements matter here
    return yourdfpy.URDF.load(
        str(path),
        build_scene_graph=True,
        load_meshes=False,
        build_collision_scene_graph=False,
        load_collision_meshes=False,
    )


def tree_of(model):
    """The spanning tree (RobotModel) of a ClosedChainModel, or the model itself."""
    return getattr(model, "tree", model)


def yourdfpy_cfg(pm: pin.Model, q: np.ndarray) -> dict[str, float]:
    """Joint name -> value, for a Pinocchio model of 1-DoF joints (nq == nv)."""
    cfg = {}
    for jid in range(1, pm.njoints):
        joint = pm.joints[jid]
        assert joint.nq == 1, f"{pm.names[jid]}: only 1-DoF joints are compared"
        cfg[pm.names[jid]] = float(q[joint.idx_q])
    return cfg


def pinocchio_link_poses(pm: pin.Model, q: np.ndarray) -> dict[str, np.ndarray]:
    data = pm.createData()
    pin.framesForwardKinematics(pm, data, q)
    return {
        f.name: data.oMf[i].homogeneous
        for i, f in enumerate(pm.frames)
        if f.type == pin.FrameType.BODY
    }


def assert_link_poses_agree(urdf: yourdfpy.URDF, tree, q: np.ndarray) -> float:
    """Compare every link frame; return the largest entry difference."""
    pm = tree.pinocchio_model
    urdf.update_cfg(yourdfpy_cfg(pm, q))
    poses = pinocchio_link_poses(pm, q)
    worst = 0.0
    for link in urdf.link_map:
        T_ref = urdf.get_transform(link)  # root link -> link (root = Pinocchio's universe)
        if link == urdf.base_link:
            np.testing.assert_allclose(T_ref, np.eye(4), rtol=0, atol=0)
        if link not in poses:  # the root link of a file may not be a Pinocchio body frame
            assert link == urdf.base_link, link
            continue
        np.testing.assert_allclose(poses[link], T_ref, rtol=0, atol=TOL, err_msg=link)
        # the library's own call too, where the name is one frame only (in mit_arm.urdf
        # the joints "crank" and "coupler" share their child links' names)
        if sum(f.name == link for f in pm.frames) == 1:
            p = tree.frame_position(q, link)
            np.testing.assert_allclose(p, T_ref[:3, 3], rtol=0, atol=TOL, err_msg=link)
        worst = max(worst, float(np.abs(poses[link] - T_ref).max()))
    return worst


# --- forward kinematics --------------------------------------------------------------------
@pytest.mark.parametrize("name", sorted(CLOSED_CHAINS))
def test_spanning_tree_link_poses_match_yourdfpy(name):
    path = CLOSED_CHAINS[name]
    tree = tree_of(ClosedChainModel.from_urdf(path))
    urdf = load_yourdfpy(path)
    assert set(urdf.actuated_joint_names) == set(tree.joint_names)
    rng = np.random.default_rng(1)
    # the tree alone, anywhere within its joint limits (the loop left open)
    for _ in range(10):
        assert assert_link_poses_agree(urdf, tree, tree.random_configuration(rng)) < TOL


@pytest.mark.parametrize("name", EXAMPLE_ROBOTS)
def test_example_robot_link_poses_match_yourdfpy(name):
    model = RobotModel.from_example_robot_data(name)
    urdf = load_yourdfpy(example_robot_urdf(name))
    pm = model.pinocchio_model
    # the Panda's finger joints are locked at 0 in the model; yourdfpy's default is 0 too
    # (finger 2 mimics finger 1), and the check below would see them otherwise
    assert set(pm.names[1:]) <= set(urdf.actuated_joint_names)
    locked = set(urdf.actuated_joint_names) - set(pm.names[1:])
    assert locked == ({"panda_finger_joint1"} if name == "panda" else set())
    rng = np.random.default_rng(2)
    for _ in range(10):
        q = model.random_configuration(rng)
        cfg = yourdfpy_cfg(pm, q)
        cfg.update(dict.fromkeys(locked, 0.0))
        urdf.update_cfg(cfg)
        assert assert_link_poses_agree(urdf, model, q) < TOL


# --- loop closures -------------------------------------------------------------------------
def closure_points(path: Path) -> list[tuple[str, np.ndarray, str, np.ndarray]]:
    """``(link1, point1, link2, point2)`` of each <loop_closure>, read with xml.etree."""
    out = []
    for element in ET.parse(path).getroot().iter("loop_closure"):
        a, b = element.find("link1"), element.find("link2")
        out.append(
            (
                a.get("name"),
                np.array(a.get("xyz").split(), dtype=float),
                b.get("name"),
                np.array(b.get("xyz").split(), dtype=float),
            )
        )
    return out


@pytest.mark.parametrize("name", sorted(CLOSED_CHAINS))
def test_closure_points_coincide_in_yourdfpy_at_the_solved_tree_configuration(name):
    path = CLOSED_CHAINS[name]
    model = ClosedChainModel.from_urdf(path)
    closures = closure_points(path)
    assert closures and hasattr(model, "tree_configuration")
    urdf = load_yourdfpy(path)
    pm = model.pinocchio_model
    assert model.tree_joint_names == list(pm.names[1:])
    rng = np.random.default_rng(3)
    gaps = []
    for _ in range(20):
        q = model.random_configuration(rng)
        qt = model.tree_configuration(q)
        cfg = yourdfpy_cfg(pm, qt)
        # the independent joints are the coordinates q themselves
        for i, joint in enumerate(model.joint_names):
            assert cfg[joint] == q[i]
        urdf.update_cfg(cfg)
        for link1, p1, link2, p2 in closures:
            x1 = urdf.get_transform(link1) @ np.append(p1, 1.0)
            x2 = urdf.get_transform(link2) @ np.append(p2, 1.0)
            gaps.append(float(np.linalg.norm(x1 - x2)))
        # and the solved tree is the same pose for Pinocchio
        assert assert_link_poses_agree(urdf, model.tree, qt) < TOL
    assert max(gaps) < TOL, max(gaps)


def test_an_open_loop_is_seen_by_yourdfpy():
    # the same check fails where it should: moving a dependent joint off the solution
    # opens the loop by millimetres
    model = ClosedChainModel.from_urdf(MIT_ARM_URDF)
    ((link1, p1, link2, p2),) = closure_points(MIT_ARM_URDF)
    urdf = load_yourdfpy(MIT_ARM_URDF)
    cfg = yourdfpy_cfg(model.pinocchio_model, model.tree_configuration([0.3, 2.0]))
    cfg[model.dependent_joint_names[0]] += 1e-3
    urdf.update_cfg(cfg)
    gap = np.linalg.norm(
        urdf.get_transform(link1) @ np.append(p1, 1)
        - urdf.get_transform(link2) @ np.append(p2, 1)
    )
    assert gap > 1e-5


# --- inertial parameters -------------------------------------------------------------------
def parameters_from_yourdfpy(urdf: yourdfpy.URDF, moving_joints: list[str]) -> np.ndarray:
    """Stack, per joint of ``moving_joints``, the 10-vector of its body about its frame.

    The body of a joint is its child link plus every link welded to it by joints that are
    not in ``moving_joints`` (fixed, or locked at the current configuration).
    """
    child_of = {j.name: j.child for j in urdf.robot.joints}
    parent_joint = {j.child: j.name for j in urdf.robot.joints}
    moving = set(moving_joints)

    def body_joint(link: str) -> str | None:
        while link in parent_joint:
            joint = parent_joint[link]
            if joint in moving:
                return joint
            link = urdf.joint_map[joint].parent
        return None  # welded to the root

    out = []
    for joint in moving_joints:
        frame = child_of[joint]
        T_frame_inv = np.linalg.inv(urdf.get_transform(frame))
        m_tot, first, second = 0.0, np.zeros(3), np.zeros((3, 3))
        for link_name, link in urdf.link_map.items():
            if link.inertial is None or body_joint(link_name) != joint:
                continue
            T = T_frame_inv @ urdf.get_transform(link_name) @ link.inertial.origin
            R, c, m = T[:3, :3], T[:3, 3], float(link.inertial.mass)
            I_c = R @ np.asarray(link.inertial.inertia) @ R.T  # about the com, frame axes
            m_tot += m
            first += m * c
            second += I_c + m * (c @ c * np.eye(3) - np.outer(c, c))  # parallel axis
        out.append(
            [
                m_tot,
                *first,
                second[0, 0],
                second[0, 1],
                second[1, 1],
                second[0, 2],
                second[1, 2],
                second[2, 2],
            ]
        )
    return np.concatenate(out)


def compare_parameters(model, urdf: yourdfpy.URDF, cfg: dict[str, float]) -> float:
    pm = model.pinocchio_model
    joints = list(pm.names[1:])
    urdf.update_cfg(cfg)
    expected = parameters_from_yourdfpy(urdf, joints)
    # the blocks are named after the joints' child links, in the joints' order
    names = model.parameter_names
    assert len(names) == model.n_params == 10 * len(joints)  # no extra columns here
    for k, joint in enumerate(joints):
        assert names[10 * k] == f"{urdf.joint_map[joint].child}.m", (names[10 * k], joint)
    np.testing.assert_allclose(model.parameters, expected, rtol=0, atol=TOL)
    assert expected[::10].min() > 0  # every body has mass: a non-trivial comparison
    return float(np.abs(model.parameters - expected).max())


@pytest.mark.parametrize("name", sorted(CLOSED_CHAINS))
def test_inertial_parameters_of_our_urdfs_match_yourdfpy(name):
    path = CLOSED_CHAINS[name]
    model = ClosedChainModel.from_urdf(path)
    urdf = load_yourdfpy(path)
    # the merge of welded links uses transforms at some configuration; any one will do
    q = tree_of(model).random_configuration(np.random.default_rng(4))
    assert compare_parameters(model, urdf, yourdfpy_cfg(model.pinocchio_model, q)) < TOL


@pytest.mark.parametrize("name", EXAMPLE_ROBOTS)
def test_inertial_parameters_of_example_robots_match_yourdfpy(name):
    model = RobotModel.from_example_robot_data(name)
    urdf = load_yourdfpy(example_robot_urdf(name))
    cfg = dict.fromkeys(urdf.actuated_joint_names, 0.0)  # fingers locked at 0
    assert compare_parameters(model, urdf, cfg) < TOL


def test_the_parameter_check_sees_a_wrong_inertia():
    # a welded rotor moved by 1 mm changes link1's parameters by ~1e-3 kg.m: seen at once
    text = Path(MIT_ARM_URDF).read_text()
    moved = text.replace(
        '<joint name="motor1_rotor_joint" type="fixed">\n    <parent link="link1"/>\n'
        '    <child link="motor1_rotor"/>\n    <origin xyz="0 0 0"/>',
        '<joint name="motor1_rotor_joint" type="fixed">\n    <parent link="link1"/>\n'
        '    <child link="motor1_rotor"/>\n    <origin xyz="0.001 0 0"/>',
    )
    assert moved != text
    model = ClosedChainModel.from_urdf(MIT_ARM_URDF)
    other = yourdfpy.URDF.load(io.StringIO(moved), load_meshes=False)
    cfg = yourdfpy_cfg(model.pinocchio_model, np.zeros(4))
    with pytest.raises(AssertionError):
        compare_parameters(model, other, cfg)
