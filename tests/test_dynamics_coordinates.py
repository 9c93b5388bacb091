"""dynamics.coordinates: continuous joints as angles; joints a vector ``q`` cannot hold.

The angle model is checked against Pinocchio's own (cos, sin) model of the same URDF:
the two are the same rigid-body system written in two coordinates, so every quantity
agrees to rounding (measured <= 4e-16 relative; asserted 1e-12).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from regressor_ctrl.dynamics import RobotModel
from regressor_ctrl.dynamics.coordinates import (
    angle_configuration,
    angle_coordinates,
    non_euclidean_joints,
    pinocchio_configuration,
    require_vector_configuration,
)
from regressor_ctrl.exceptions import MissingInertiaWarning, ModelError, UnsupportedJointError

URDF = Path(__file__).parent / "data" / "continuous_arm.urdf"


def test_angle_model_is_pinocchios_cos_sin_model_in_other_coordinates(rng):
    ref = pin.buildModelFromUrdf(str(URDF))
    ref.armature = np.array([0.01, 0.02, 0.03])
    ref.damping = np.array([0.1, 0.2, 0.3])
    new, continuous = angle_coordinates(ref)
    assert continuous == ["yaw", "wrist_roll"]
    assert (ref.nq, ref.nv, new.nq, new.nv) == (5, 3, 3, 3)
    kinds = [new.joints[j].shortname() for j in range(1, new.njoints)]
    assert kinds == ["JointModelRZ", "JointModelRY", "JointModelRevoluteUnaligned"]
    assert [f.name for f in new.frames] == [f.name for f in ref.frames]
    assert np.array_equal(new.armature, ref.armature)
    assert np.array_equal(new.damping, ref.damping)
    assert np.array_equal(new.effortLimit, ref.effortLimit)
    assert new.lowerPositionLimit[1] == -2.0 and new.upperPositionLimit[1] == 2.0
    assert new.upperPositionLimit[0] > 1e300 and new.lowerPositionLimit[2] < -1e300
    rd, nd = ref.createData(), new.createData()
    for _ in range(5):
        th = rng.uniform(-7.0, 7.0, 3)
        v, a = rng.normal(size=(2, 3))
        qp = pinocchio_configuration(ref, th)
        assert np.allclose(qp[[0, 1]], [np.cos(th[0]), np.sin(th[0])])
        assert np.allclose(
            angle_configuration(ref, qp), np.angle(np.exp(1j * th)) * [1, 0, 1] + [0, th[1], 0]
        )
        tau_ref, tau = pin.rnea(ref, rd, qp, v, a), pin.rnea(new, nd, th, v, a)
        assert np.abs(tau - tau_ref).max() <= 1e-12 * np.abs(tau_ref).max()
        M_ref, M = pin.crba(ref, rd, qp), pin.crba(new, nd, th)
        assert np.abs(M - M_ref).max() <= 1e-12 * np.abs(M_ref).max()
        pin.framesForwardKinematics(ref, rd, qp)
        pin.framesForwardKinematics(new, nd, th)
        for fr, fn in zip(rd.oMf, nd.oMf, strict=True):
            assert np.allclose(fr.homogeneous, fn.homogeneous, rtol=0, atol=1e-14)


def test_a_model_without_continuous_joints_is_returned_as_is(ur5):
    model, continuous = angle_coordinates(ur5.pinocchio_model)
    assert model is ur5.pinocchio_model and continuous == []


def test_free_flyer_spherical_and_planar_joints_are_named_with_their_types(multi_dof_tree):
    joints = non_euclidean_joints(multi_dof_tree)
    assert joints == [
        ("joint1", "free-flyer"),
        ("joint2", "spherical"),
        ("joint4", "planar"),
        ("joint7", "spherical"),
    ]
    with pytest.raises(UnsupportedJointError) as err:
        require_vector_configuration(multi_dof_tree, "the controllers")
    assert (err.value.joint, err.value.joint_type) == ("joint1", "free-flyer")
    message = str(err.value)
    for name, kind in joints:
        assert f"'{name}' ({kind})" in message
    assert "nq=" in message and "fixed base" in message


def test_controllers_and_the_simulator_refuse_a_floating_base_by_name(planar_arm_urdf):
    from regressor_ctrl.control import AdaptiveController
    from regressor_ctrl.simulation import simulate
    from regressor_ctrl.trajectories import QuinticTrajectory

    with pytest.warns(MissingInertiaWarning, match="no mass.*: base;"):  # the free root
        floating = RobotModel.from_urdf(planar_arm_urdf, floating_base=True)
    expected = r"'root_joint' of type free-flyer.*the controllers need one coordinate per"
    with pytest.raises(UnsupportedJointError, match=expected):
        AdaptiveController(floating, Lambda=1.0, Kd=1.0, Gamma=1.0)
    traj = QuinticTrajectory(np.zeros(8), np.zeros(8), 1.0)
    with pytest.raises(UnsupportedJointError, match=r"'root_joint' \(free-flyer\)"):
        simulate(floating, lambda *a: np.zeros(8), traj, 0.01)


def test_a_model_without_a_pinocchio_tree_is_refused_with_its_sizes():
    class Odd:
        nq, nv = 3, 2

    with pytest.raises(ModelError, match="nq=3, nv=2"):
        require_vector_configuration(Odd(), "the simulator")
    require_vector_configuration(type("Ok", (), {"nq": 2, "nv": 2})(), "the simulator")
