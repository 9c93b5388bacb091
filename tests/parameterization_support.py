"""Models and helpers for the parameterisation and payload tests (owned by those tests).

Loading a robot takes tens of milliseconds; the loaders are cached per test session.
The models are only read by the tests (``add_payload`` and ``with_parameters`` return
copies).
"""

from __future__ import annotations

from functools import cache

import numpy as np

from regressor_ctrl.closed_chain import ClosedChainModel
from regressor_ctrl.dynamics import RobotModel

# Link lengths and masses of the paper's arm (0.37 m / 0.34 m, 0.9 kg / 0.6 kg); centres
# of mass off the link axes and full inertia tensors, so that no parameter is
# accidentally zero.
L1, L2 = 0.37, 0.34

PLANAR_2R_URDF = f"""<?xml version="1.0"?>
<robot name="planar_2r_vertical">
  <link name="base"/>
  <link name="link1">
    <inertial>
      <origin xyz="0.17 0.01 0.02" rpy="0.1 -0.2 0.3"/>
      <mass value="0.9"/>
      <inertia ixx="0.002" ixy="0.0001" ixz="-0.0002" iyy="0.011" iyz="0.0003" izz="0.012"/>
    </inertial>
  </link>
  <link name="link2">
    <inertial>
      <origin xyz="0.15 -0.01 0.015" rpy="-0.2 0.1 0.05"/>
      <mass value="0.6"/>
      <inertia ixx="0.001" ixy="-0.0001" ixz="0.0001" iyy="0.007" iyz="-0.0002" izz="0.0075"/>
    </inertial>
  </link>
  <link name="tool"/>
  <!-- Joint axes along y, links along x: the arm moves in the vertical x-z plane,
       and Pinocchio's gravity is -9.81 z. -->
  <joint name="shoulder" type="revolute">
    <parent link="base"/><child link="link1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-3.0" upper="3.0" effort="9" velocity="10"/>
  </joint>
  <joint name="elbow" type="revolute">
    <parent link="link1"/><child link="link2"/>
    <origin xyz="{L1} 0 0" rpy="0 0 0"/><axis xyz="0 1 0"/>
    <limit lower="-3.0" upper="3.0" effort="9" velocity="10"/>
  </joint>
  <joint name="tool_mount" type="fixed">
    <parent link="link2"/><child link="tool"/>
    <origin xyz="{L2} 0 0.02" rpy="0.3 0.2 -0.1"/>
  </joint>
</robot>
"""


@cache
def example_robot(name: str) -> RobotModel:
    """``RobotModel.from_example_robot_data(name)`` (Panda with its fingers locked)."""
    return RobotModel.from_example_robot_data(name)


@cache
def planar_arm(gravity: bool = True) -> RobotModel:
    """The 2R arm of :data:`PLANAR_2R_URDF`, with or without gravity."""
    if gravity:
        return RobotModel.from_urdf(PLANAR_2R_URDF)
    return RobotModel.from_urdf(PLANAR_2R_URDF, gravity=np.zeros(3))


@cache
def floating_arm() -> RobotModel:
    """The 2R arm on a free-flying base of 3 kg (a mobile manipulator; general path)."""
    base = (
        '<link name="base"><inertial><origin xyz="0 0 0.05"/><mass value="3.0"/>'
        '<inertia ixx="0.02" ixy="0" ixz="0" iyy="0.03" iyz="0" izz="0.04"/></inertial></link>'
    )
    urdf = PLANAR_2R_URDF.replace('<link name="base"/>', base)
    return RobotModel.from_urdf(urdf, floating_base=True)


@cache
def mit_arm() -> RobotModel:
    """The MIT arm's URDF with its four-bar closed (a ClosedChainModel, 2 DoF)."""
    from regressor_ctrl.models.mit_arm import MIT_ARM_URDF

    return ClosedChainModel.from_urdf(MIT_ARM_URDF)


def random_states(model, rng: np.random.Generator, n: int):
    """``n`` random ``(q, v, vr, ar)`` with ``vr != v`` (Slotine-Li form)."""
    for _ in range(n):
        q = model.random_configuration(rng)
        v, vr, ar = rng.standard_normal((3, model.nv))
        yield q, v, vr, ar


def slotine_li_torque(model, q, v, vr, ar) -> np.ndarray:
    """``H(q) ar + C(q, v) vr + g(q)`` from the model's matrices (not its regressor)."""
    return model.mass_matrix(q) @ ar + model.coriolis_matrix(q, v) @ vr + model.gravity(q)


def rel_err(a: np.ndarray, b: np.ndarray) -> float:
    """``max |a - b| / max |b|``."""
    return float(np.abs(np.asarray(a) - b).max() / max(np.abs(b).max(), 1e-300))
