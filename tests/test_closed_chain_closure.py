"""Loop closures declared in a URDF: parse_loop_closures, LoopClosure, the MIT arm file."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

from regressor_ctrl.closed_chain import LoopClosure, parse_loop_closures
from regressor_ctrl.exceptions import ClosureError, UrdfError
from regressor_ctrl.models.mit_arm import MIT_ARM_URDF

MIT_TEXT = Path(MIT_ARM_URDF).read_text()


def test_mit_arm_closure_is_parsed():
    (closure,) = parse_loop_closures(MIT_TEXT)
    assert closure == LoopClosure(
        name="fourbar",
        link1="link2",
        point1=(-0.05, 0.0, 0.0),
        link2="coupler",
        point2=(0.37, 0.0, 0.0),
        independent_joints=("shoulder", "crank"),
    )


def test_several_closures_are_parsed_in_file_order():
    text = (Path(__file__).parent / "data" / "two_loop_arm.urdf").read_text()
    first, second = parse_loop_closures(text)
    assert (first.name, first.link1, first.link2) == (
        "skewed_fourbar",
        "link2",
        "coupler_link",
    )
    assert first.independent_joints == ("shoulder", "crank")
    assert (second.name, second.link1, second.link2) == (
        "wrist_fourbar",
        "wrist_coupler_link",
        "wrist_rocker_link",
    )
    assert second.point1 == (0.15, 0.0, 0.0) and second.point2 == (0.10, 0.0, 0.0)
    # each closure keeps its own list; the union is formed by the reduction
    assert second.independent_joints == ("crank", "wrist")


def test_pinocchio_urdf_parser_ignores_the_loop_closure_element():
    stripped = re.sub(r"\n\s*<loop_closure name=.*?</loop_closure>", "", MIT_TEXT, flags=re.S)
    assert "<loop_closure name=" not in stripped
    with_closure = pin.buildModelFromXML(MIT_TEXT)
    without = pin.buildModelFromXML(stripped)
    assert list(with_closure.names) == list(without.names)
    assert [f.name for f in with_closure.frames] == [f.name for f in without.frames]
    for j in range(1, without.njoints):
        np.testing.assert_array_equal(
            with_closure.inertias[j].toDynamicParameters(),
            without.inertias[j].toDynamicParameters(),
        )


def test_urdf_without_closure_gives_empty_list():
    assert parse_loop_closures('<robot name="r"><link name="a"/></robot>') == []


def test_default_point_is_the_link_origin_and_independent_is_optional():
    (c,) = parse_loop_closures(
        '<robot name="r"><loop_closure name="x"><link1 name="a"/>'
        '<link2 name="b" xyz="1 2 3"/></loop_closure></robot>'
    )
    assert c.point1 == (0.0, 0.0, 0.0) and c.point2 == (1.0, 2.0, 3.0)
    assert c.independent_joints == ()


@pytest.mark.parametrize(
    ("body", "message"),
    [
        ('<link1 name="a"/>', r"needs <link2 name="),
        ('<link1 name="a" xyz="1 2"/><link2 name="b"/>', r"must be three numbers"),
        ('<link1 name="a" xyz="1 x 2"/><link2 name="b"/>', r"must be three numbers"),
        ('<link1 name="a"/><link2 name="a"/>', r"joins link 'a' to itself"),
        ('<link1 name="a"/><link2 name="b"/><independent joints=" "/>', r"lists no joint"),
    ],
)
def test_malformed_closure_raises_closure_error(body, message):
    with pytest.raises(ClosureError, match=message):
        parse_loop_closures(
            f'<robot name="r"><loop_closure name="x">{body}</loop_closure></robot>'
        )


def test_duplicate_closure_names_are_rejected():
    one = '<loop_closure name="x"><link1 name="a"/><link2 name="b"/></loop_closure>'
    with pytest.raises(ClosureError, match="two loop closures are named 'x'"):
        parse_loop_closures(f'<robot name="r">{one}{one}</robot>')


def test_malformed_xml_raises_urdf_error():
    with pytest.raises(UrdfError, match="not well-formed XML"):
        parse_loop_closures("<robot><loop_closure></robot>")


def test_loop_closure_rejects_non_finite_points():
    with pytest.raises(ClosureError, match="point2 must be 3 finite numbers"):
        LoopClosure("x", "a", (0, 0, 0), "b", (0, np.nan, 0))


def test_the_mit_arm_urdf_is_one_file_found_through_importlib_resources():
    from importlib import resources

    packaged = resources.files("regressor_ctrl").joinpath("data", "mit_arm.urdf")
    assert Path(MIT_ARM_URDF) == Path(str(packaged)) and Path(MIT_ARM_URDF).is_file()
    assert "<loop_closure" in Path(MIT_ARM_URDF).read_text(encoding="utf-8")
    root = Path(__file__).parents[1]
    assert not (root / "urdf" / "mit_arm.urdf").exists()  # no second copy to drift
