"""Shared fixtures: small URDFs, example robots, random trees (built depth-first)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from regressor_ctrl.dynamics import RobotModel

# --- 2-DoF planar arm in the VERTICAL x-z plane (gravity -z), joints about -y -----------
# Angles are measured from +x towards +z (up). Centres of mass are offset along the link
# (x) AND across it (z) so that every gravity/inertia column of the hand model is used.
PLANAR_ARM = {
    "l1": 0.37,  # m, joint 1 -> joint 2
    "m1": 0.9,
    "c1": (0.17, 0.02, 0.03),  # link-1 com in its frame (x along link, z across)
    "I1": ((0.012, 0.001, 0.002), (0.001, 0.011, 0.0015), (0.002, 0.0015, 0.004)),
    "m2": 0.6,
    "c2": (0.15, -0.01, -0.025),
    "I2": ((0.006, -0.0005, 0.001), (-0.0005, 0.0065, 0.0008), (0.001, 0.0008, 0.002)),
}


def _inertial_xml(m: float, c, inertia) -> str:
    (ixx, ixy, ixz), (_, iyy, iyz), (_, _, izz) = inertia
    return (
        f'<inertial><origin xyz="{c[0]} {c[1]} {c[2]}" rpy="0 0 0"/><mass value="{m}"/>'
        f'<inertia ixx="{ixx}" ixy="{ixy}" ixz="{ixz}" iyy="{iyy}" iyz="{iyz}" izz="{izz}"/>'
        "</inertial>"
    )


_LINK1 = _inertial_xml(PLANAR_ARM["m1"], PLANAR_ARM["c1"], PLANAR_ARM["I1"])
_LINK2 = _inertial_xml(PLANAR_ARM["m2"], PLANAR_ARM["c2"], PLANAR_ARM["I2"])
PLANAR_ARM_URDF = f"""<?xml version="1.0"?>
<robot name="planar_arm">
  <link name="base"/>
  <link name="link1">{_LINK1}</link>
  <link name="link2">{_LINK2}</link>
  <link name="tip"/>
  <joint name="shoulder" type="revolute">
    <parent link="base"/><child link="link1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 -1 0"/>
    <limit lower="-3.14" upper="3.14" effort="9" velocity="10"/>
  </joint>
  <joint name="elbow" type="revolute">
    <parent link="link1"/><child link="link2"/>
    <origin xyz="{PLANAR_ARM["l1"]} 0 0" rpy="0 0 0"/><axis xyz="0 -1 0"/>
    <limit lower="-2.5" upper="2.5" effort="9" velocity="10"/>
  </joint>
  <joint name="tip_joint" type="fixed">
    <parent link="link2"/><child link="tip"/><origin xyz="0.34 0 0" rpy="0 0 0"/>
  </joint>
</robot>
"""


@pytest.fixture(scope="session")
def planar_arm_urdf() -> str:
    """URDF text of the vertical 2-DoF planar arm (see ``PLANAR_ARM``)."""
    return PLANAR_ARM_URDF


@pytest.fixture(scope="session")
def planar_arm() -> RobotModel:
    """The vertical 2-DoF planar arm as a RobotModel."""
    return RobotModel.from_urdf(PLANAR_ARM_URDF)


@pytest.fixture(scope="session")
def panda() -> RobotModel:
    """Franka Panda, fingers locked (7 DoF)."""
    return RobotModel.from_example_robot_data("panda")


@pytest.fixture(scope="session")
def panda_with_payload(panda: RobotModel) -> tuple[RobotModel, RobotModel]:
    """(nominal Panda, the same Panda carrying a 2 kg payload on panda_link7)."""
    from regressor_ctrl.dynamics import add_payload

    plant = add_payload(
        panda, "panda_link7", 2.0, com=(0.02, 0.0, 0.12), inertia=np.diag([0.01, 0.01, 0.005])
    )
    return panda, plant


@pytest.fixture(scope="session")
def ur5() -> RobotModel:
    """Universal Robots UR5 (6 DoF)."""
    return RobotModel.from_example_robot_data("ur5")


@pytest.fixture(scope="session")
def double_pendulum() -> RobotModel:
    """example-robot-data's double pendulum (2 DoF)."""
    return RobotModel.from_example_robot_data("double_pendulum")


DATA = Path(__file__).parent / "data"


@pytest.fixture(scope="session")
def continuous_arm() -> RobotModel:
    """tests/data/continuous_arm.urdf: two continuous joints (one unaligned), 3 DoF."""
    return RobotModel.from_urdf(DATA / "continuous_arm.urdf")


@pytest.fixture(scope="session")
def mimic_arm() -> RobotModel:
    """tests/data/mimic_arm.urdf: 3 coordinates, 4 mimic followers (chain, offsets)."""
    return RobotModel.from_urdf(DATA / "mimic_arm.urdf")


@pytest.fixture(scope="session")
def kinova() -> RobotModel:
    """example-robot-data's Kinova arm (6 DoF, 3 continuous joints)."""
    return RobotModel.from_example_robot_data("kinova")


@pytest.fixture(scope="session")
def double_pendulum_continuous() -> RobotModel:
    """example-robot-data's double pendulum with continuous joints (2 DoF)."""
    return RobotModel.from_example_robot_data("double_pendulum_continuous")


@pytest.fixture(scope="session")
def tiago_no_hand() -> RobotModel:
    """example-robot-data's TIAGo without hand (12 DoF: wheels and head continuous)."""
    return RobotModel.from_example_robot_data("tiago_no_hand")


@pytest.fixture(scope="session")
def bravo7_no_ee() -> RobotModel:
    """example-robot-data's Reach Bravo 7 without end effector (6 DoF, 3 continuous)."""
    return RobotModel.from_example_robot_data("bravo7_no_ee")


def random_tree_model(
    joint_types: list[pin.JointModel], parents: list[int], seed: int
) -> pin.Model:
    """A Pinocchio tree with random placements and random positive definite inertias.

    The inertias need not satisfy the triangle inequality (the algebra under test holds
    for any parameters), so models wrapping it are built with ``check_physics=False``.

    ``parents[k]`` is the index (0 = world, k >= 1 = the k-th joint added) of the parent of
    joint ``k + 1``; joints must be listed depth-first (a joint's subtree before its next
    sibling), as ``crba`` requires.
    """
    rng = np.random.default_rng(seed)
    model = pin.Model()
    ids = [0]
    for k, (jm, parent) in enumerate(zip(joint_types, parents, strict=True)):
        rot = pin.Quaternion(rng.normal(size=4)).normalized().matrix()
        placement = pin.SE3(rot, rng.uniform(-0.4, 0.4, 3))
        jid = model.addJoint(ids[parent], jm, placement, f"joint{k + 1}")
        mass = rng.uniform(0.5, 3.0)
        lever = rng.uniform(-0.2, 0.2, 3)
        A = rng.normal(size=(3, 3))
        inertia = 0.05 * (A @ A.T) + 0.01 * np.eye(3)
        model.appendBodyToJoint(jid, pin.Inertia(mass, lever, inertia), pin.SE3.Identity())
        model.addBodyFrame(f"body{k + 1}", jid, pin.SE3.Identity(), 0)
        ids.append(jid)
    return model


def random_depth_first_parents(n: int, rng: np.random.Generator) -> list[int]:
    """Random parent list of ``n`` joints in depth-first order (see ``random_tree_model``).

    Each new joint hangs on a node of the current root-to-leaf path (the world or an
    ancestor of the last joint added, or that joint itself), so every subtree is complete
    before a sibling branch starts.
    """
    path, parents = [0], []
    for k in range(1, n + 1):
        i = int(rng.integers(0, len(path)))
        parents.append(path[i])
        path = [*path[: i + 1], k]
    return parents


@pytest.fixture(scope="session")
def random_revolute_tree() -> RobotModel:
    """A branching tree of 1-DoF joints (revolute, prismatic, continuous, helical)."""
    types = [
        pin.JointModelRX(),
        pin.JointModelRevoluteUnaligned(
            np.array([0.3, -0.5, 0.8]) / np.linalg.norm([0.3, -0.5, 0.8])
        ),
        pin.JointModelPZ(),
        pin.JointModelRUBY(),
        pin.JointModelRZ(),  # branch from joint 1
        pin.JointModelHY(0.05),
        pin.JointModelRY(),  # second branch from the world
    ]
    parents = [0, 1, 2, 3, 1, 5, 0]
    return RobotModel.from_pinocchio(
        random_tree_model(types, parents, seed=3), name="tree1", check_physics=False
    )


@pytest.fixture(scope="session")
def multi_dof_tree() -> RobotModel:
    """A floating base carrying spherical, planar, translation and 1-DoF joints."""
    types = [
        pin.JointModelFreeFlyer(),
        pin.JointModelSpherical(),
        pin.JointModelRY(),
        pin.JointModelPlanar(),
        pin.JointModelRX(),
        pin.JointModelTranslation(),  # branch from the free flyer
        pin.JointModelSpherical(),
    ]
    parents = [0, 1, 2, 3, 4, 1, 6]
    return RobotModel.from_pinocchio(
        random_tree_model(types, parents, seed=5), name="tree2", check_physics=False
    )


@pytest.fixture
def rng() -> np.random.Generator:
    """A seeded generator (fresh per test)."""
    return np.random.default_rng(12345)


@pytest.fixture(scope="session")
def case_study_results():
    """One run of the default case study (reduced MIT-arm plant, seed 0), shared by the
    whole session: about 11 s on 2 cores, so it runs once."""
    from regressor_ctrl.case_study import run_case_study

    return run_case_study()


@pytest.fixture(scope="session")
def case_study_closed_form():
    """The default case study on the closed-form plant (the reduced model's exact
    dynamics, 5x faster), shared by the session where the plant is not what is tested."""
    from regressor_ctrl.case_study import CaseStudyConfig, run_case_study

    return run_case_study(CaseStudyConfig(plant="closed_form"))


#: The test fixtures' URDF folder.
DATA_DIR = Path(__file__).parent / "data"


@pytest.fixture(scope="session")
def light_wrist_arm() -> RobotModel:
    """tests/data/light_wrist_arm.urdf: 3 DoF, the wrist roll's body 2.4e-4 kg.m^2."""
    return RobotModel.from_urdf(DATA_DIR / "light_wrist_arm.urdf")


@pytest.fixture(scope="session")
def massless_arm() -> RobotModel:
    """tests/data/massless_arm.urdf: the light-wrist arm's kinematics, no <inertial>."""
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return RobotModel.from_urdf(DATA_DIR / "massless_arm.urdf")
