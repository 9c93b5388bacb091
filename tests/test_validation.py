"""Boundary checks shared by every module (src/regressor_ctrl/_validation.py)."""

from __future__ import annotations

import numpy as np
import pytest

from regressor_ctrl._validation import as_gain_matrix, as_vector
from regressor_ctrl.exceptions import (
    DtypeError,
    GainError,
    NonFiniteError,
    RegressorCtrlError,
    ShapeError,
)
from regressor_ctrl.models.mit_arm import DRAWING_PARAMETERS, PaperArmModel


def test_vectors_of_ints_floats_and_lists_are_accepted_as_float64():
    for x in ([1, 2], (1.0, 2.5), np.array([1, 2], dtype=np.int32), np.array([1.0, 2.0])):
        out = as_vector("q", x, 2)
        assert out.dtype == np.float64 and out.shape == (2,)
    np.testing.assert_array_equal(as_vector("q", [1, 2], 2), [1.0, 2.0])


@pytest.mark.parametrize(
    "bad, dtype",
    [
        (np.array([1 + 1j, 2.0]), "complex"),
        (np.array([True, False]), "bool"),
        (np.array(["1", "2"]), "<U1"),
        (np.array([None, 1.0], dtype=object), "object"),
    ],
)
def test_non_real_vectors_raise_dtype_error_instead_of_being_cast(bad, dtype):
    with pytest.raises(DtypeError, match=rf"v must be a real-valued .*got dtype {dtype}") as e:
        as_vector("v", bad, 2)
    assert e.value.name == "v" and isinstance(e.value, RegressorCtrlError)


def test_ragged_and_misshaped_vectors_raise_shape_error():
    with pytest.raises(ShapeError, match=r"q must have shape \(2,\), got \(3,\)"):
        as_vector("q", [1.0, 2.0, 3.0], 2)
    with pytest.raises(ShapeError, match="not an array"):
        as_vector("q", [[1.0, 2.0], [3.0]], 2)


def test_non_finite_vectors_name_the_entries():
    with pytest.raises(NonFiniteError, match=r"v contains NaN or inf at index \[1\]") as e:
        as_vector("v", [0.0, np.nan], 2)
    assert e.value.indices == [1]
    assert np.isinf(as_vector("v", [0.0, np.inf], 2, finite=False)[1])


def test_gains_scalar_vector_matrix_forms():
    np.testing.assert_array_equal(as_gain_matrix("Kd", 2.0, 2), 2.0 * np.eye(2))
    np.testing.assert_array_equal(as_gain_matrix("Kd", [1.0, 3.0], 2), np.diag([1.0, 3.0]))
    full = np.array([[2.0, 0.5], [0.5, 1.0]])
    np.testing.assert_array_equal(as_gain_matrix("Kd", full, 2), full)
    assert np.array_equal(as_gain_matrix("sigma", 0.0, 2, allow_zero=True), np.zeros((2, 2)))


@pytest.mark.parametrize(
    "gain, reason",
    [
        (np.array([[1.0, 0.2], [0.0, 1.0]]), "must be symmetric"),
        (np.diag([1.0, -1.0]), r"must be positive definite \(smallest eigenvalue -1\)"),
        (0.0, r"must be positive definite \(smallest eigenvalue 0\)"),
        (np.diag([1.0, np.nan]), r"must be finite \(it holds NaN or inf\)"),
    ],
)
def test_bad_gains_raise_gain_error_saying_why(gain, reason):
    with pytest.raises(GainError, match=rf"gain Kd {reason}") as e:
        as_gain_matrix("Kd", gain, 2)
    assert e.value.name == "Kd"


def test_gain_of_the_wrong_size_or_dtype():
    with pytest.raises(ShapeError, match="a gain vector is a diagonal"):
        as_gain_matrix("Lambda", [1.0, 2.0, 3.0], 2)
    with pytest.raises(DtypeError, match="got dtype complex"):
        as_gain_matrix("Lambda", 1j, 2)


def test_models_refuse_complex_states_instead_of_dropping_the_imaginary_part():
    model = PaperArmModel(DRAWING_PARAMETERS)
    q = np.array([0.3, 1.7])
    with pytest.raises(DtypeError, match="v must be a real-valued"):
        model.regressor(q, np.array([0.1 + 0.5j, 0.2]), np.zeros(2), np.zeros(2))


def test_bounded_limits_is_the_one_joint_limit_test():
    from regressor_ctrl._validation import bounded_limits

    big = np.finfo(float).max  # Pinocchio's "no limit"
    lo = np.array([-1.0, -np.inf, -big, 0.5, 0.0, np.nan, -1e9])
    hi = np.array([1.0, 1.0, big, 0.5, -1.0, 1.0, 1e9])
    np.testing.assert_array_equal(
        bounded_limits(lo, hi), [True, False, False, False, False, False, True]
    )


def test_a_gain_error_names_the_joints_and_stays_one_line(massless_arm):
    # A massless URDF's default K_D = 2 lambda H(q0) is the zero matrix: before, the
    # message printed the whole 7x7 array (several hundred characters); now it names the
    # joints and the failing value, and the array stays on the exception.
    from regressor_ctrl.control import AdaptiveController

    K = np.zeros((3, 3))
    with pytest.raises(GainError) as info:
        AdaptiveController(massless_arm, Lambda=10.0, Kd=K, Gamma=1.0)
    assert str(info.value) == (
        "gain Kd must be positive definite (smallest eigenvalue 0) at yaw (0), pitch (0), "
        "roll (0)"
    )
    assert info.value.value.shape == (3, 3) and info.value.concerned[0] == "yaw (0)"
    # a full matrix: the joints along the failing direction, the eigenvalue
    K = np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 2.0], [0.0, 2.0, 1.0]])
    with pytest.raises(GainError) as info:
        as_gain_matrix("Kd", K, 3, labels=["yaw", "pitch", "roll"])
    assert str(info.value) == (
        "gain Kd must be positive definite (smallest eigenvalue -1) at pitch, roll"
    )
    with pytest.raises(GainError, match=r"must be symmetric \(Kd\[1, 2\] = 2 but Kd\[2, 1\]"):
        as_gain_matrix("Kd", np.triu(K), 3)
    with pytest.raises(GainError, match=r"must be finite .* at index 1$"):
        as_gain_matrix("Kd", [1.0, np.inf, 1.0], 3)
