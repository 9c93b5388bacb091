"""Loading URDF files/strings and example-robot-data robots; every failure is explicit."""

from __future__ import annotations

import pytest

from regressor_ctrl.dynamics import RobotModel, example_robot_names, load_urdf
from regressor_ctrl.exceptions import (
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
