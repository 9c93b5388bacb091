"""Loading URDF files/strings and example-robot-data robots; every failure is explicit."""

from __future__ import annotations

import os

import numpy as np
import pytest

from regressor_ctrl.dynamics import RobotModel, example_robot_names, load_urdf
from regressor_ctrl.exceptions import (
    MimicJointError,
    RegressorCtrlError,
    UnknownNameError,
    UnknownRobotError,
    UrdfError,
)


def test_urdf_file_and_string_give_the_same_model(planar_arm_urdf, tmp_path):
    path = tmp_path / "arm.urdf"
    path.write_text(planar_arm_urdf)
    from_path = RobotModel.from_urdf(path)  # os.PathLike
    from_str_path = RobotModel.from_urdf(str(path))
    from_xml = RobotModel.from_urdf(planar_arm_urdf)
    for m in (from_path, from_str_path):
        assert m.joint_names == from_xml.joint_names == ["shoulder", "elbow"]
        assert (m.parameters == from_xml.parameters).all()
    assert load_urdf(path).source == str(path)
    assert load_urdf(planar_arm_urdf).source == "<xml string>"


def test_missing_file_raises_urdf_error_naming_the_path(tmp_path):
    missing = tmp_path / "nope.urdf"
    with pytest.raises(UrdfError, match="file not found") as info:
        RobotModel.from_urdf(missing)
    assert info.value.source == str(missing) and str(missing) in str(info.value)


def test_malformed_xml_raises_urdf_error_with_the_parser_position():
    with pytest.raises(UrdfError, match=r"malformed XML \(.*line 1.*\); fix the XML syntax"):
        RobotModel.from_urdf('<robot name="x"><link name="a">')


def test_xml_that_is_not_a_robot_is_rejected():
    with pytest.raises(UrdfError, match="root element is <sdf>, a URDF needs <robot>"):
        RobotModel.from_urdf('<sdf version="1.6"/>')


def test_invalid_urdf_raises_urdf_error_with_a_hint():
    bad = (
        '<robot name="x"><link name="a"/><link name="b"/>'
        '<joint name="j" type="revolute"><parent link="a"/><child link="b"/></joint></robot>'
    )
    with pytest.raises(UrdfError, match=r"not a valid URDF.*<limit>"):
        RobotModel.from_urdf(bad)


def test_non_string_source_is_rejected():
    with pytest.raises(UrdfError, match="expected a path"):
        RobotModel.from_urdf(42)


def test_unknown_robot_name_lists_the_available_robots():
    with pytest.raises(UnknownRobotError) as info:
        RobotModel.from_example_robot_data("pandaa")
    err = info.value
    assert isinstance(err, UnknownNameError) and isinstance(err, RegressorCtrlError)
    assert err.name == "pandaa" and "panda" in err.available and "ur5" in err.available
    assert str(err).startswith("unknown robot 'pandaa'; available robots: ")


def test_unknown_locked_joint_lists_the_joints(planar_arm_urdf):
    with pytest.raises(UnknownNameError) as info:
        RobotModel.from_urdf(planar_arm_urdf, locked_joints=["wrist"])
    assert info.value.kind == "joint" and info.value.available == ["shoulder", "elbow"]
    assert str(info.value) == "unknown joint 'wrist'; available joints: shoulder, elbow"


def test_example_robot_names_include_the_documented_robots():
    names = example_robot_names()
    assert {"panda", "ur5", "double_pendulum"} <= set(names)


def test_example_robots_load_with_the_expected_sizes(panda, ur5, double_pendulum):
    assert (panda.nv, ur5.nv, double_pendulum.nv) == (7, 6, 2)
    assert (panda.n_params, ur5.n_params, double_pendulum.n_params) == (70, 60, 20)


MIMIC_URDF = """<robot name="mimic">
  <link name="base"/>
  <link name="a"><inertial><mass value="1"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1"
    iyz="0" izz="0.1"/></inertial></link>
  <link name="b"><inertial><mass value="1"/><inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1"
    iyz="0" izz="0.1"/></inertial></link>
  <joint name="leader" type="revolute"><parent link="base"/><child link="a"/>
    <axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
  <joint name="follower" type="revolute"><parent link="a"/><child link="b"/>
    <origin xyz="0.3 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-1" upper="1" effort="1" velocity="1"/><mimic joint="leader"/></joint>
</robot>"""


def test_a_mimic_joint_is_reduced_not_treated_as_independent():
    # follower = leader: one coordinate; the follower's body turns with the leader
    model = RobotModel.from_urdf(MIMIC_URDF)
    assert (model.nv, model.joint_names) == (1, ["leader"])
    assert model.mimic_joints[0].follower == "follower"
    assert np.allclose(model.tree_configuration([0.4]), [0.4, 0.4])
    # locking the leader locks the follower too; the follower alone cannot be locked
    assert RobotModel.from_urdf(MIMIC_URDF, locked_joints=["leader"]).nv == 0
    with pytest.raises(MimicJointError, match=r"'follower' mimics 'leader', which stays"):
        RobotModel.from_urdf(MIMIC_URDF, locked_joints=["follower"])


def test_panda_fingers_are_one_coordinate_and_locked_by_default():
    # the default keeps the 7-DoF arm people mean by "panda" (DEFAULT_LOCKED_JOINTS)
    assert RobotModel.from_example_robot_data("panda").nv == 7
    both = RobotModel.from_example_robot_data("panda", locked_joints=())
    assert both.nv == 8 and both.joint_names[-1] == "panda_finger_joint1"
    leader = RobotModel.from_example_robot_data("panda", locked_joints=["panda_finger_joint1"])
    assert leader.nv == 7 and not leader.mimic_joints
    with pytest.raises(MimicJointError, match="panda_finger_joint2"):
        RobotModel.from_example_robot_data("panda", locked_joints=["panda_finger_joint2"])


def test_undeclared_namespace_prefixes_in_a_gazebo_block_load_like_urdfdom(rng):
    # tests/data/gazebo_prefixes.urdf = continuous_arm.urdf + a <gazebo> block with
    # <sensor:camera>, <interface:camera>, xacro:if=... and no xmlns declaration:
    # Pinocchio (urdfdom) parses it; the library must too, with the same model
    import xml.etree.ElementTree as ET
    from pathlib import Path

    data = Path(__file__).parent / "data"
    text = (data / "gazebo_prefixes.urdf").read_text()
    with pytest.raises(ET.ParseError, match="unbound prefix"):
        ET.fromstring(text)
    model = RobotModel.from_urdf(data / "gazebo_prefixes.urdf")
    same = RobotModel.from_urdf(data / "continuous_arm.urdf")
    assert model.joint_names == same.joint_names and model.nv == 3
    q = same.random_configuration(rng)
    assert np.array_equal(model.mass_matrix(q), same.mass_matrix(q))
    # a real syntax error is still reported as malformed XML
    with pytest.raises(UrdfError, match="malformed XML"):
        RobotModel.from_urdf(text.replace("</gazebo>", "</gazebo"))


def test_a_name_that_loads_another_robot_warns_naming_the_file(monkeypatch, tmp_path):
    # A loader of our own that points the name "arm3" at a file of robot "arm5" (the way
    # example-robot-data 5.0.0's "ur3" points at ur5_robot.urdf).
    import warnings
    from pathlib import Path

    import example_robot_data as erd

    from regressor_ctrl.dynamics.loading import load_example_robot_data, name_conflict
    from regressor_ctrl.exceptions import RobotNameWarning

    text = (Path(__file__).parent / "data" / "light_wrist_arm.urdf").read_text()
    (tmp_path / "arm5_robot.urdf").write_text(text.replace('"light_wrist_arm"', '"arm5"'))

    class WrongFileLoader:
        path, urdf_subpath, urdf_filename = "", "", "arm5_robot.urdf"
        model_path, free_flyer = str(tmp_path), False

    monkeypatch.setitem(erd.ROBOTS, "arm3", WrongFileLoader)
    with pytest.warns(RobotNameWarning) as record:
        loaded = load_example_robot_data("arm3")
    assert len(record) == 1
    message = str(record[0].message)
    assert message == (
        f"robot name 'arm3' loaded {tmp_path / 'arm5_robot.urdf'} (URDF robot 'arm5'; "
        "'arm3' asked for, 'arm5' loaded): the model is that file's robot, not the one named"
    )
    assert record[0].message.path == str(tmp_path / "arm5_robot.urdf")
    assert loaded.model.nv == 3
    # the same file under a name without a contradicting model number: silent
    monkeypatch.setitem(erd.ROBOTS, "arm", WrongFileLoader)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        load_example_robot_data("arm")
    # the rule on example-robot-data's own names
    assert name_conflict("ur3", "ur5_robot", "ur5") == "'ur3' asked for, 'ur5' loaded"
    assert name_conflict("ur3_limited", "ur3_joint_limited_robot", "ur3") == ""
    assert name_conflict("solo8", "solo", "solo") == ""  # no other model number there
    assert name_conflict("b1_z1", "b1-z1", "b1_description") == ""


def test_urdfdom_rejection_carries_its_reason_and_prints_nothing(capfd):
    # urdfdom explains on the C++ stderr; the error used to carry only Pinocchio's "The XML
    # stream does not contain a valid URDF model" while the reason went to the terminal.
    no_limit = """<robot name="r"><link name="a"/><link name="b"/>
      <joint name="j" type="revolute"><parent link="a"/><child link="b"/>
      <axis xyz="0 0 1"/></joint></robot>"""
    missing_child = """<robot name="r"><link name="a"/>
      <joint name="j" type="fixed"><parent link="a"/><child link="zz"/></joint></robot>"""
    from regressor_ctrl.dynamics import RobotModel
    from regressor_ctrl.exceptions import UrdfError

    with pytest.raises(UrdfError, match=r"urdfdom: Joint \[j\] is of type REVOLUTE but it "
                       "does not specify limits"):  # fmt: skip
        RobotModel.from_urdf(no_limit)
    with pytest.raises(UrdfError, match=r"child link \[zz\] of joint \[j\] not found"):
        RobotModel.from_urdf(missing_child)
    assert capfd.readouterr().err == ""  # the C++ text is in the errors, not on stderr
    os.write(2, b"stderr restored\n")
    assert capfd.readouterr().err == "stderr restored\n"


def test_what_urdfdom_prints_about_an_accepted_file_is_a_warning_not_terminal_text(capfd):
    # urdfdom accepts a link whose <visual> has an empty <geometry> (it drops the link's
    # visuals) and explains on the C++ stderr; that text used to be replayed raw.
    from regressor_ctrl.exceptions import NativeMessageWarning

    text = """<robot name="r"><link name="a"/>
      <link name="b"><inertial><mass value="1"/><origin xyz="0 0 0.1"/>
        <inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial>
        <visual><geometry/></visual></link>
      <joint name="j" type="continuous"><parent link="a"/><child link="b"/>
        <axis xyz="0 0 1"/></joint></robot>"""
    with pytest.warns(NativeMessageWarning) as record:
        model = RobotModel.from_urdf(text)
    warning = record[0].message
    assert warning.library == "urdfdom" and warning.source == "<xml string>"
    assert warning.messages == (
        "Geometry tag contains no child element",
        "Could not parse visual element for Link [b]",
    )
    assert "at line" not in str(warning) and "\n" not in str(warning)
    assert model.nv == 1 and model.parameters[0] == 1.0  # the mass is read
    assert capfd.readouterr() == ("", "")
