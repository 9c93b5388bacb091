"""Tests of payload_parameters: adapting an unknown payload on a named link."""

from __future__ import annotations

import numpy as np
import pytest

from parameterization_support import (
    PLANAR_2R_URDF,
    example_robot,
    floating_arm,
    mit_arm,
    planar_arm,
    random_states,
    rel_err,
    slotine_li_torque,
)
from regressor_ctrl.dynamics import RobotModel
from regressor_ctrl.dynamics.payload import Payload, add_payload
from regressor_ctrl.exceptions import InvalidInputError, ModelError, UnknownNameError
from regressor_ctrl.parameterization import payload_parameters

PAYLOAD = Payload(
    1.3,
    [0.01, -0.02, 0.05],
    [[0.010, 0.001, -0.0005], [0.001, 0.012, 0.0002], [-0.0005, 0.0002, 0.015]],
)

CASES = [
    ("panda", "panda_link7", True),  # child of a revolute joint: a column selection
    ("panda", "panda_hand", False),  # welded by two fixed joints: exact SE3 transform
    ("panda", "panda_rightfinger", False),  # on a locked finger joint
    ("ur5", "tool0", False),
    ("ur5", "forearm_link", True),
    ("2r", "tool", False),
    ("2r", "link2", True),
    ("floating", "tool", False),  # free-flyer: the general regressor path
    ("floating", "base", True),  # the floating body itself
    ("mit", "end_effector", False),  # closed four-bar (reduced ClosedChainModel)
]


def _model(name: str):
    if name == "floating":
        return floating_arm()
    if name == "mit":
        return mit_arm()
    return planar_arm() if name == "2r" else example_robot(name)


@pytest.mark.parametrize(("robot", "link", "selection"), CASES)
def test_adapting_the_payload_reproduces_the_loaded_plant(robot, link, selection) -> None:
    model = _model(robot)
    par = payload_parameters(model, link)
    assert par.kind == "payload" and par.n_coordinates == 10
    assert par.is_selection == selection
    plant = add_payload(model, link, PAYLOAD.mass, PAYLOAD.com, PAYLOAD.inertia)
    a = PAYLOAD.dynamic_parameters()
    # The parameterisation at the payload's true coordinates is the loaded plant's vector
    # (the plant is built with Pinocchio's Inertia.se3Action, the parameterisation with
    # its own linear map: two computations that must agree to round-off).
    assert rel_err(par.full_parameters(a), plant.parameters) < 1e-13
    rng = np.random.default_rng(5)
    for q, v, vr, ar in random_states(model, rng, 4):
        Y = model.regressor(q, v, vr, ar)
        expected = slotine_li_torque(plant, q, v, vr, ar)  # crba + Coriolis + gravity
        assert rel_err(Y @ par.full_parameters(a), expected) < 1e-10
        assert rel_err(par.regressor(q, v, vr, ar) @ a + Y @ par.pi_known, expected) < 1e-10
        # Without the payload the torque differs: the check above can fail.
        assert rel_err(Y @ model.parameters, expected) > 1e-3


@pytest.mark.parametrize(("robot", "link", "selection"), CASES[:4])
def test_coordinates_of_the_loaded_plant_are_the_payload(robot, link, selection) -> None:
    model = _model(robot)
    par = payload_parameters(model, link)
    plant = add_payload(model, link, PAYLOAD.mass, PAYLOAD.com, PAYLOAD.inertia)
    a = par.coordinates_of(plant.parameters)
    assert rel_err(a, PAYLOAD.dynamic_parameters()) < 1e-12
    assert rel_err(par.full_parameters(a), plant.parameters) < 1e-13
    assert np.abs(par.coordinates_of(model.parameters)).max() == 0.0


def test_payload_names() -> None:
    par = payload_parameters(planar_arm(), "tool")
    assert par.names[0] == "payload@tool.m"
    assert par.names[-1] == "payload@tool.Izz"


def test_payload_on_unknown_link_lists_the_links() -> None:
    with pytest.raises(
        UnknownNameError, match="unknown link 'gripper'; available links:"
    ) as e:
        payload_parameters(planar_arm(), "gripper")
    assert e.value.available == ["base", "link1", "link2", "tool"]
    assert "link2, tool" in str(e.value)


def test_payload_on_a_link_fixed_to_the_world() -> None:
    with pytest.raises(InvalidInputError, match="'base' is rigidly fixed to the world"):
        payload_parameters(planar_arm(), "base")


def test_payload_needs_a_pinocchio_model() -> None:
    class Closed:  # e.g. a hand-written closed-form model
        n_params = 4

    with pytest.raises(ModelError, match="Closed has no pinocchio_model"):
        payload_parameters(Closed(), "link2")


def test_payload_block_with_extra_columns() -> None:
    # Extra columns come after the inertial blocks: the payload block is unchanged.
    model = RobotModel.from_urdf(PLANAR_2R_URDF, extra_columns=("armature", "viscous"))
    par = payload_parameters(model, "tool")
    plant = add_payload(model, "tool", PAYLOAD.mass, PAYLOAD.com, PAYLOAD.inertia)
    a = par.coordinates_of(plant.parameters)
    assert rel_err(a, PAYLOAD.dynamic_parameters()) < 1e-12
    rng = np.random.default_rng(8)
    for q, v, vr, ar in random_states(model, rng, 3):
        tau = model.regressor(q, v, vr, ar) @ par.full_parameters(a)
        assert rel_err(tau, plant.regressor(q, v, vr, ar) @ plant.parameters) < 1e-12
    # The adapted payload reads back in physical terms.
    estimate = Payload.from_dynamic_parameters(a)
    assert estimate.mass == pytest.approx(PAYLOAD.mass, rel=1e-12)
