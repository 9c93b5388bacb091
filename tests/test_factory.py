"""factory.load_model: one entry point, parse once, branch on what was parsed."""

from __future__ import annotations

import ast
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

from closed_chain_cases import ROUNDED_RODS
from regressor_ctrl import ClosedChainModel, RobotModel, load_model
from regressor_ctrl.exceptions import ClosureError, ModelError, UnknownRobotError
from regressor_ctrl.models.mit_arm import MIT_ARM_URDF

DATA = Path(__file__).parent / "data"
SRC = Path(__file__).resolve().parents[1] / "src" / "regressor_ctrl"


@pytest.mark.filterwarnings(ROUNDED_RODS)  # mimic_loop.urdf's rods
def test_load_model_returns_the_class_the_file_describes():
    tree = load_model(DATA / "continuous_arm.urdf")
    assert type(tree) is RobotModel and tree.nv == 3
    arm = load_model(MIT_ARM_URDF)
    assert type(arm) is ClosedChainModel and arm.joint_names == ["shoulder", "crank"]
    panda = load_model("panda")  # an example-robot-data name: fingers locked by default
    assert type(panda) is RobotModel and panda.nv == 7
    assert load_model("panda", locked_joints=()).nv == 8
    both = load_model(DATA / "mimic_loop.urdf")  # mimic couplings closed with the loop
    assert type(both) is ClosedChainModel and both.joint_names == ["crank_joint", "jaw"]


def test_constructors_return_what_their_names_say():
    with pytest.raises(ModelError, match=r"<loop_closure> elements.*load_model"):
        RobotModel.from_urdf(MIT_ARM_URDF)
    with pytest.raises(ClosureError, match=r"declares no <loop_closure>.*RobotModel"):
        ClosedChainModel.from_urdf(DATA / "continuous_arm.urdf")
    assert type(ClosedChainModel.from_urdf(MIT_ARM_URDF)) is ClosedChainModel


def test_a_comment_mentioning_loop_closure_is_not_a_loop_closure():
    # the former substring test read this tree as a closed chain ("no loop closure given")
    text = (DATA / "continuous_arm.urdf").read_text()
    text = text.replace("<robot ", "<!-- no <loop_closure> here --><robot ", 1)
    assert "<loop_closure" in text
    model = load_model(text)
    assert type(model) is RobotModel and model.nv == 3
    assert RobotModel.from_urdf(text).nv == 3


def test_the_xml_is_parsed_once(monkeypatch):
    calls = []
    original = ET.fromstring

    def counting(text, *args, **kwargs):
        calls.append(len(text))
        return original(text, *args, **kwargs)

    monkeypatch.setattr(ET, "fromstring", counting)
    load_model(MIT_ARM_URDF)
    assert len(calls) == 1  # parse_urdf; closures and mimic joints read the parsed tree


def test_unknown_names_list_the_robots():
    with pytest.raises(UnknownRobotError, match="unknown robot 'no_such_robot'"):
        load_model("no_such_robot")


def test_dynamics_never_imports_closed_chain():
    # the layering: closed_chain builds on dynamics, the factory sits above both
    offenders = []
    for path in sorted((SRC / "dynamics").glob("*.py")):
        for node in ast.walk(ast.parse(path.read_text())):
            if isinstance(node, ast.ImportFrom) and "closed_chain" in (node.module or ""):
                offenders.append(f"{path.name}:{node.lineno}")
            if isinstance(node, ast.Import) and any(
                "closed_chain" in a.name for a in node.names
            ):
                offenders.append(f"{path.name}:{node.lineno}")
    assert offenders == []
