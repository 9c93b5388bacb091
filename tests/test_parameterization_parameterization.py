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
    plant = arm.with_parameters(par.full_parameters(a))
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
