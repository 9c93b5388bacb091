"""Tests of the Parameterization dataclass (pi = pi_known + S a) itself."""

from __future__ import annotations

import numpy as np
import pytest

from parameterization_support import planar_arm, random_states, rel_err, slotine_li_torque
from regressor_ctrl.exceptions import InvalidInputError, NonFiniteError, ShapeError
from regressor_ctrl.parameterization import Parameterization


@pytest.fixture
def arm():
    return planar_arm()


def _selection(p: int, cols: list[int]) -> np.ndarray:
    S = np.zeros((p, len(cols)))
    S[cols, np.arange(len(cols))] = 1.0
    return S


def _dense(arm, rng):
    """A parameterisation with a dense S (not a selection), pi_known = nominal - S a0."""
    p = arm.n_params
    S = rng.standard_normal((p, 3))
    return Parameterization(arm, S, np.array(arm.parameters), ["u", "v", "w"])


def test_selection_regressor_is_column_slice(arm) -> None:
    cols = [3, 9, 10, 19]
    par = Parameterization(arm, _selection(arm.n_params, cols), arm.parameters, list("abcd"))
    assert par.is_selection
    assert par.n_coordinates == 4
    assert par.n_full == arm.n_params
    rng = np.random.default_rng(0)
    for q, v, vr, ar in random_states(arm, rng, 3):
        Y = arm.regressor(q, v, vr, ar)
        assert np.array_equal(par.regressor(q, v, vr, ar), Y[:, cols])
        assert np.array_equal(par.project(Y), Y[:, cols])


def test_dense_regressor_is_Y_S(arm) -> None:
    rng = np.random.default_rng(1)
    par = _dense(arm, rng)
    assert not par.is_selection
    for q, v, vr, ar in random_states(arm, rng, 3):
        Y = arm.regressor(q, v, vr, ar)
        assert rel_err(par.regressor(q, v, vr, ar), Y @ par.S) < 1e-14


def test_full_parameters_and_coordinates_round_trip(arm) -> None:
    rng = np.random.default_rng(2)
    par = _dense(arm, rng)
    a = rng.standard_normal(3)
    pi = par.full_parameters(a)
    assert rel_err(pi, par.pi_known + par.S @ a) < 1e-15
    # S has full column rank and P is its pseudo-inverse: a comes back exactly.
    assert rel_err(par.coordinates_of(pi), a) < 1e-12
    assert np.array_equal(par.full_parameters(np.zeros(3)), arm.parameters)


def test_split_torque_identity(arm) -> None:
    """Y_a a + Y pi_known is the torque of the model with parameters pi_known + S a."""
    rng = np.random.default_rng(3)
    cols = [1, 2, 6]  # link1's first moments and Iyy
    par = Parameterization(arm, _selection(arm.n_params, cols), arm.parameters, list("abc"))
    a = np.array([0.01, -0.02, 0.003])
    # an algebraic identity: the shifted moments need not be a body's (link1's inertia
    # about its centre of mass turns slightly indefinite), so no physics check
    plant = arm.with_parameters(par.full_parameters(a), check_physics=False)
    for q, v, vr, ar in random_states(arm, rng, 3):
        Y = arm.regressor(q, v, vr, ar)
        tau = par.regressor(q, v, vr, ar) @ a + Y @ par.pi_known
        assert rel_err(tau, slotine_li_torque(plant, q, v, vr, ar)) < 1e-10


def test_arrays_are_read_only_copies(arm) -> None:
    S = _selection(arm.n_params, [0, 1])
    pi0 = np.array(arm.parameters)
    par = Parameterization(arm, S, pi0, ["a", "b"])
    S[0, 0] = 5.0
    pi0[0] = 5.0
    assert par.S[0, 0] == 1.0 and par.pi_known[0] == arm.parameters[0]
    for arr in (par.S, par.pi_known, par.coordinate_map):
        with pytest.raises(ValueError, match="read-only"):
            arr[0] = 1.0
    with pytest.raises(AttributeError):
        par.names = ["x", "y"]  # type: ignore[misc]
    assert "m=2" in repr(par)


def test_check_passes_on_a_valid_instance(arm) -> None:
    par = Parameterization(arm, _selection(arm.n_params, [0]), arm.parameters, ["a"])
    par.check()  # validated at construction; check() is idempotent


@pytest.mark.parametrize(
    ("build", "exc", "message"),
    [
        (lambda p: (np.zeros(p), np.zeros(p), []), ShapeError, "selection must have shape"),
        (
            lambda p: (np.eye(p + 1)[:, :2], np.zeros(p), ["a", "b"]),
            ShapeError,
            "selection must have shape",
        ),
        (lambda p: (np.eye(p)[:, :2], np.zeros(p - 1), ["a", "b"]), ShapeError, "offset"),
        (lambda p: (np.eye(p)[:, :2], np.zeros(p), ["a"]), ShapeError, "names"),
        (
            lambda p: (np.eye(p)[:, :2], np.zeros(p), ["a", "a"]),
            InvalidInputError,
            r"names must be unique; duplicated: \['a'\]",
        ),
        (
            lambda p: (np.eye(p)[:, [0, 0]], np.zeros(p), ["a", "b"]),
            InvalidInputError,
            "must have full column rank 2",
        ),
        (
            lambda p: (np.full((p, 2), np.nan), np.zeros(p), ["a", "b"]),
            NonFiniteError,
            "selection contains NaN",
        ),
        (
            lambda p: (np.eye(p)[:, :2], np.full(p, np.inf), ["a", "b"]),
            NonFiniteError,
            "offset contains NaN or inf",
        ),
    ],
)
def test_construction_rejects_bad_input(arm, build, exc, message) -> None:
    S, pi0, names = build(arm.n_params)
    with pytest.raises(exc, match=message):
        Parameterization(arm, S, pi0, names)


def test_coordinate_map_must_be_a_left_inverse(arm) -> None:
    p = arm.n_params
    with pytest.raises(InvalidInputError, match="not a left inverse of S"):
        Parameterization(arm, np.eye(p)[:, :2], np.zeros(p), ["a", "b"], np.eye(p)[:2] * 2)
    with pytest.raises(ShapeError, match="coordinate_map must have shape"):
        Parameterization(arm, np.eye(p)[:, :2], np.zeros(p), ["a", "b"], np.eye(p))


def test_methods_reject_bad_vectors(arm) -> None:
    par = Parameterization(arm, np.eye(arm.n_params)[:, :2], arm.parameters, ["a", "b"])
    with pytest.raises(ShapeError, match=r"a must have shape \(2,\), got \(3,\)"):
        par.full_parameters(np.zeros(3))
    with pytest.raises(NonFiniteError, match=r"a contains NaN or inf at index \[1\]"):
        par.full_parameters([0.0, np.nan])
    with pytest.raises(ShapeError, match="pi_full must have shape"):
        par.coordinates_of(np.zeros(3))
    with pytest.raises(NonFiniteError, match="pi_full contains NaN"):
        par.coordinates_of(np.full(arm.n_params, np.nan))
    with pytest.raises(ShapeError, match="Y_full must have shape"):
        par.project(np.zeros((2, 3)))


# --- true coordinates of a lumped parameterisation (issue 16, item 1) -------------------
# A horizontal two-link arm (both axes along gravity: no gravity torque) written as the
# textbook does (Slotine & Li, Applied Nonlinear Control, example 9.2): link 1 (mass m1,
# centre of mass lc1 along the link, inertia I1 about it), and link 2 with its load as one
# body "e" (mass me, centre of mass at lce, delta off the link axis, clockwise as the book
# draws it, inertia Ie).
_M1, _LC1, _I1, _L1 = 1.2, 0.25, 0.05, 0.5
_ME, _LCE, _DELTA, _IE = 2.0, 0.3, 0.4, 0.08
_TEXTBOOK_URDF = f"""<robot name="textbook_two_link">
  <link name="base"/>
  <link name="link1"><inertial><origin xyz="{_LC1} 0 0"/><mass value="{_M1}"/>
    <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.04" iyz="0" izz="{_I1}"/></inertial></link>
  <link name="link2"><inertial><mass value="{_ME}"/>
    <origin xyz="{float(_LCE * np.cos(_DELTA))!r} {float(-_LCE * np.sin(_DELTA))!r} 0"/>
    <inertia ixx="0.02" ixy="0" ixz="0" iyy="0.07" iyz="0" izz="{_IE}"/></inertial></link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="link1"/>
    <axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="10" velocity="5"/></joint>
  <joint name="j2" type="revolute"><parent link="link1"/><child link="link2"/>
    <origin xyz="{_L1} 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="10" velocity="5"/></joint>
</robot>"""


def _textbook_a() -> np.ndarray:
    """The closed-form a of the textbook (written from the formulas, not from the model)."""
    return np.array(
        [
            _I1 + _M1 * _LC1**2 + _IE + _ME * _LCE**2 + _ME * _L1**2,
            _IE + _ME * _LCE**2,
            _ME * _L1 * _LCE * np.cos(_DELTA),
            _ME * _L1 * _LCE * np.sin(_DELTA),
        ]
    )


def _textbook_regressor(q, v, vr, ar) -> np.ndarray:
    """Y_book(q, v, vr, ar) with tau = Y_book a: H11 = a1 + 2 a3 c2 + 2 a4 s2, H12 = a2 +
    a3 c2 + a4 s2, H22 = a2, C = h [[-v2, -(v1 + v2)], [v1, 0]], h = a3 s2 - a4 c2."""
    c2, s2 = np.cos(q[1]), np.sin(q[1])
    w = v[1] * vr[0] + (v[0] + v[1]) * vr[1]
    return np.array(
        [
            [
                ar[0],
                ar[1],
                (2 * ar[0] + ar[1]) * c2 - w * s2,
                (2 * ar[0] + ar[1]) * s2 + w * c2,
            ],
            [
                0.0,
                ar[0] + ar[1],
                ar[0] * c2 + v[0] * vr[0] * s2,
                ar[0] * s2 - v[0] * vr[0] * c2,
            ],
        ]
    )


@pytest.fixture(scope="module")
def textbook():
    """(model, S) with Y_full S = Y_book: a1 <- link1.Izz, a2 <- link2.Izz - link1.Izz,
    a3 <- link2.mcx / l1, a4 <- -link2.mcy / l1 (10-vectors about the joints; the book
    measures delta clockwise, so its centre of mass is at y = -lce sin(delta))."""
    from regressor_ctrl.dynamics import RobotModel

    model = RobotModel.from_urdf(_TEXTBOOK_URDF)
    idx = {n: i for i, n in enumerate(model.parameter_names)}
    S = np.zeros((model.n_params, 4))
    S[idx["link1.Izz"], 0] = 1.0
    S[idx["link2.Izz"], 1], S[idx["link1.Izz"], 1] = 1.0, -1.0
    S[idx["link2.mcx"], 2], S[idx["link2.mcy"], 3] = 1.0 / _L1, -1.0 / _L1
    return model, S


def test_textbook_selection_reproduces_the_book_regressor(textbook) -> None:
    model, S = textbook
    rng = np.random.default_rng(3)
    for _ in range(5):
        q, v, vr, ar = rng.standard_normal((4, 2))
        Y_book = _textbook_regressor(q, v, vr, ar)
        assert np.abs(model.regressor(q, v, vr, ar) @ S - Y_book).max() < 1e-12
        # and the book's a reproduces the model's torque: the closed form is right
        tau = model.regressor(q, v, vr, ar) @ model.parameters
        assert np.abs(Y_book @ _textbook_a() - tau).max() < 1e-12


def test_lumped_coordinates_without_a_map_are_refused(textbook) -> None:
    from regressor_ctrl.exceptions import CoordinateMapError

    model, S = textbook
    par = Parameterization(model, S, np.zeros(model.n_params), ["a1", "a2", "a3", "a4"])
    with pytest.raises(CoordinateMapError, match="coordinate_map") as info:
        par.coordinates_of(model.parameters)
    message = str(info.value)
    assert "\n" not in message and "coordinate_map_from_base" in message
    # the residual is the part of pi outside range(S): link2's mass (its m l1^2 in a1)
    assert "link2.m" in info.value.parameters
    assert info.value.residual.shape == (model.n_params,)
    # a vector inside the range is still accepted, to round-off
    a = np.array([0.3, 0.1, 0.05, -0.02])
    assert np.abs(par.coordinates_of(S @ a) - a).max() < 1e-15


def test_lumped_coordinates_through_the_base_map_are_the_closed_form(textbook) -> None:
    from regressor_ctrl.control import AdaptiveController
    from regressor_ctrl.exceptions import CoordinateMapError
    from regressor_ctrl.parameterization import coordinate_map_from_base
    from regressor_ctrl.simulation import simulate
    from regressor_ctrl.trajectories import QuinticTrajectory

    model, S = textbook
    names = ["a1", "a2", "a3", "a4"]
    P = coordinate_map_from_base(model, S)
    par = Parameterization(model, S, np.zeros(model.n_params), names, coordinate_map=P)
    a_true = _textbook_a()
    assert np.abs(par.coordinates_of(model.parameters) - a_true).max() < 1e-12
    traj = QuinticTrajectory(np.zeros(2), np.array([0.3, -0.2]), 0.5)
    controller = AdaptiveController(par, Lambda=5.0, Kd=0.5, Gamma=0.1)
    log = simulate(model, controller, traj, 0.02, control_rate=200.0)
    assert np.abs(log.a_true - a_true).max() < 1e-12
    # without the map, "auto" refuses rather than log a least-squares fit as the truth
    blind = Parameterization(model, S, np.zeros(model.n_params), names)
    with pytest.raises(CoordinateMapError):
        simulate(model, AdaptiveController(blind, 5.0, 0.5, 0.1), traj, 0.02)
