"""Tests of regressor_ctrl.dynamics.payload: the 10-vector algebra, Payload, add_payload."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from parameterization_support import example_robot, planar_arm
from regressor_ctrl.dynamics.inertial import INERTIAL_SUFFIXES
from regressor_ctrl.dynamics.payload import (
    Payload,
    add_payload,
    inertial_parameter_block,
    inertial_transform_matrix,
    link_attachment,
)
from regressor_ctrl.exceptions import (
    InertiaError,
    InvalidInputError,
    ModelError,
    NonFiniteError,
    ShapeError,
    UnknownNameError,
)

# A payload with an offset centre of mass and a full (non-diagonal) inertia, so that every
# one of the 10 parameters is non-zero.
MASS = 1.3
COM = np.array([0.01, -0.02, 0.05])
INERTIA = np.array([[0.010, 0.001, -0.0005], [0.001, 0.012, 0.0002], [-0.0005, 0.0002, 0.015]])


@pytest.fixture
def panda():
    return example_robot("panda")


@pytest.fixture
def ur5():
    return example_robot("ur5")


@pytest.fixture
def double_pendulum():
    return example_robot("double_pendulum")


@pytest.fixture
def arm2r():
    return planar_arm()


def _rel(a: np.ndarray, b: np.ndarray) -> float:
    return float(np.abs(a - b).max() / max(np.abs(b).max(), 1e-300))


# --- the linear change of frame -------------------------------------------------------
def test_inertial_transform_matrix_matches_pinocchio_se3_action() -> None:
    rng = np.random.default_rng(0)
    for _ in range(20):
        pin.seed(int(rng.integers(1 << 30)))
        X, inertia = pin.SE3.Random(), pin.Inertia.Random()
        expected = inertia.se3Action(X).toDynamicParameters()
        got = inertial_transform_matrix(X) @ inertia.toDynamicParameters()
        # Same maths, different operation order: round-off only.
        assert _rel(got, expected) < 1e-13


def test_inertial_transform_matrix_inverse_and_identity() -> None:
    pin.seed(3)
    X = pin.SE3.Random()
    T, T_inv = inertial_transform_matrix(X), inertial_transform_matrix(X.inverse())
    assert np.abs(T @ T_inv - np.eye(10)).max() < 1e-13
    assert np.array_equal(inertial_transform_matrix(pin.SE3.Identity()), np.eye(10))


def test_inertial_transform_matrix_composes_like_se3() -> None:
    pin.seed(4)
    X1, X2 = pin.SE3.Random(), pin.SE3.Random()
    T12 = inertial_transform_matrix(X1 * X2)
    assert (
        np.abs(T12 - inertial_transform_matrix(X1) @ inertial_transform_matrix(X2)).max()
        < 1e-13
    )


# --- Payload --------------------------------------------------------------------------
def test_payload_dynamic_parameters_match_pinocchio() -> None:
    payload = Payload(MASS, COM, INERTIA)
    expected = pin.Inertia(MASS, COM, INERTIA).toDynamicParameters()
    assert _rel(payload.dynamic_parameters(), expected) < 1e-15
    assert payload.to_pinocchio().isApprox(pin.Inertia(MASS, COM, INERTIA))
    assert len(INERTIAL_SUFFIXES) == 10


def test_payload_point_mass_default() -> None:
    payload = Payload(2.0, [0.0, 0.0, 0.1])
    # Point mass 2 kg at z = 0.1 m: first moment 0.2 kg.m, Ixx = Iyy = m z^2 = 0.02.
    assert np.allclose(payload.dynamic_parameters(), [2, 0, 0, 0.2, 0.02, 0, 0.02, 0, 0, 0])


def test_payload_is_immutable() -> None:
    payload = Payload(MASS, COM, INERTIA)
    with pytest.raises(ValueError, match="read-only"):
        payload.com[0] = 1.0
    with pytest.raises(AttributeError):
        payload.mass = 2.0  # type: ignore[misc]


@pytest.mark.parametrize(
    ("kwargs", "exc", "message"),
    [
        ({"mass": 0.0}, InertiaError, "mass must be > 0 kg"),
        ({"mass": -1.0}, InertiaError, "mass must be > 0 kg"),
        ({"mass": float("nan")}, NonFiniteError, "mass contains NaN or inf"),
        ({"mass": [1.0, 2.0]}, ShapeError, r"mass must have shape \(1,\)"),
        ({"com": [0.0, 0.0]}, ShapeError, r"com must have shape \(3,\)"),
        (
            {"com": [0.0, np.inf, 0.0]},
            NonFiniteError,
            r"com contains NaN or inf at index \[1\]",
        ),
        ({"com": "abc"}, ShapeError, "com must be a real-valued"),
        ({"inertia": np.eye(2)}, ShapeError, r"inertia must have shape \(3, 3\)"),
        ({"inertia": np.full((3, 3), np.nan)}, NonFiniteError, "inertia contains NaN"),
        (
            {"inertia": [[1, 0.5, 0], [0, 1, 0], [0, 0, 1]]},
            InertiaError,
            "inertia must be symmetric",
        ),
        (
            {"inertia": np.diag([1.0, 1.0, -0.1])},
            InertiaError,
            "inertia must be positive semi-definite",
        ),
        (
            {"inertia": np.diag([0.1, 0.1, 1.0])},
            InertiaError,
            "inertia violates the triangle inequality",
        ),
    ],
)
def test_payload_rejects_bad_input(kwargs: dict, exc: type, message: str) -> None:
    args = {"mass": MASS, "com": COM, "inertia": INERTIA, **kwargs}
    with pytest.raises(exc, match=message):
        Payload(**args)


def test_payload_accepts_extreme_but_valid_inertia() -> None:
    # A thin rod along z: principal moments (I, I, 0) meet the triangle inequality exactly.
    Payload(1.0, inertia=np.diag([0.1, 0.1, 0.0]))


# --- add_payload ----------------------------------------------------------------------
def _independent_plant_torque(model, link, q, v, a) -> np.ndarray:
    """rnea of a copy of the Pinocchio model with the payload appended by Pinocchio."""
    pm = model.pinocchio_model.copy()
    frame = pm.frames[pm.getFrameId(link, pin.FrameType.BODY)]
    pm.appendBodyToJoint(frame.parentJoint, pin.Inertia(MASS, COM, INERTIA), frame.placement)
    return pin.rnea(pm, pm.createData(), q, v, a)


@pytest.mark.parametrize(
    ("robot", "link", "welded"),
    [
        ("panda", "panda_link7", False),  # child of a revolute joint
        ("panda", "panda_hand", True),  # two fixed joints below panda_link7
        ("panda", "panda_leftfinger", True),  # on a locked finger joint
        ("ur5", "tool0", True),
        ("double_pendulum", "link2", False),
        ("arm2r", "tool", True),
    ],
)
def test_add_payload_matches_pinocchio_append_body(request, robot, link, welded) -> None:
    model = request.getfixturevalue(robot)
    plant = add_payload(model, link, MASS, COM, INERTIA)
    assert (not link_attachment(model, link).placement.isIdentity()) == welded
    rng = np.random.default_rng(7)
    for _ in range(5):
        q = model.random_configuration(rng)
        v, a = rng.standard_normal((2, model.nv))
        expected = _independent_plant_torque(model, link, q, v, a)
        # Two implementations of the same rigid-body sum: round-off only.
        assert _rel(plant.inverse_dynamics(q, v, a), expected) < 1e-12
        # The payload changes the torque noticeably (the check above is not vacuous).
        assert _rel(model.inverse_dynamics(q, v, a), expected) > 1e-3


def test_add_payload_leaves_the_model_unchanged(panda) -> None:
    before = np.array(panda.parameters)
    plant = add_payload(panda, "panda_hand", MASS, COM, INERTIA)
    assert np.array_equal(panda.parameters, before)
    changed = np.flatnonzero(plant.parameters != before)
    block = inertial_parameter_block(panda, link_attachment(panda, "panda_hand").joint_id)
    assert set(changed) <= set(range(block.start, block.stop))
    assert plant.parameters[block.start] == pytest.approx(
        before[block.start] + MASS, rel=1e-15
    )


def test_link_attachment_of_welded_link(panda) -> None:
    where = link_attachment(panda, "panda_hand")
    assert where.joint_name == "panda_joint7"
    assert where.link == "panda_hand"


def test_add_payload_unknown_link_lists_links(panda) -> None:
    with pytest.raises(UnknownNameError, match="unknown link 'gripper'") as info:
        add_payload(panda, "gripper", 1.0)
    assert "panda_hand" in str(info.value)
    assert "panda_hand" in info.value.available


def test_add_payload_on_link_fixed_to_world(panda) -> None:
    with pytest.raises(InvalidInputError, match="rigidly fixed to the world"):
        add_payload(panda, "panda_link0", 1.0)


def test_add_payload_link_not_a_string(panda) -> None:
    with pytest.raises(InvalidInputError, match="link must be a link name"):
        add_payload(panda, 7, 1.0)  # type: ignore[arg-type]


def test_add_payload_rejects_bad_payload(panda) -> None:
    with pytest.raises(InertiaError, match="mass must be > 0"):
        add_payload(panda, "panda_hand", 0.0)


def test_payload_helpers_need_a_pinocchio_model() -> None:
    class Bare:
        parameters = np.zeros(10)

    with pytest.raises(ModelError, match="has no pinocchio_model"):
        add_payload(Bare(), "link", 1.0)


def test_payloads_accumulate(panda) -> None:
    # Two point masses at the same point are one point mass of the summed mass; the second
    # add_payload also exercises the layout check on a with_parameters copy.
    twice = add_payload(add_payload(panda, "panda_hand", 0.5, COM), "panda_hand", 0.8, COM)
    once = add_payload(panda, "panda_hand", 1.3, COM)
    assert _rel(twice.parameters, once.parameters) < 1e-14


def test_payload_from_dynamic_parameters_round_trip() -> None:
    payload = Payload(MASS, COM, INERTIA)
    back = Payload.from_dynamic_parameters(payload.dynamic_parameters())
    assert back.mass == pytest.approx(MASS, rel=1e-15)
    assert np.abs(back.com - COM).max() < 1e-15
    assert np.abs(back.inertia - INERTIA).max() < 1e-15


@pytest.mark.parametrize(
    ("phi", "exc", "message"),
    [
        (np.zeros(10), InertiaError, r"phi has mass 0.0 kg; a payload needs m > 0"),
        (np.ones(9), ShapeError, r"phi must have shape \(10,\)"),
        (np.full(10, np.nan), NonFiniteError, "phi contains NaN"),
        # 1 kg, no offset, Izz = 3 > Ixx + Iyy = 2: no rigid body.
        ([1, 0, 0, 0, 1, 0, 1, 0, 0, 3], InertiaError, "triangle inequality"),
    ],
)
def test_payload_from_dynamic_parameters_rejects_impossible_bodies(phi, exc, message) -> None:
    with pytest.raises(exc, match=message):
        Payload.from_dynamic_parameters(phi)
