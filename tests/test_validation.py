"""Boundary checks shared by every module (src/regressor_ctrl/_validation.py)."""

from __future__ import annotations

import numpy as np
import pytest

from regressor_ctrl._validation import (
    as_box,
    as_broadcast,
    as_fraction,
    as_gain_matrix,
    as_gain_vector,
    as_int,
    as_mask,
    as_scalar,
    as_vector,
    check_time,
)
from regressor_ctrl.exceptions import (
    DtypeError,
    GainError,
    InvalidInputError,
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


def test_a_float64_vector_of_the_right_shape_comes_back_as_it_is():
    x = np.array([1.0, 2.0])
    assert as_vector("q", x, 2) is x
    # the probe is the sum: 1e308 + 1e308 overflows, every entry is still finite
    big = np.full(2, 1e308)
    assert as_vector("q", big, 2) is big
    with pytest.raises(NonFiniteError, match=r"q contains NaN or inf at index \[0\]"):
        as_vector("q", np.array([np.inf, 1.0]), 2)
    assert as_vector("q", np.array([np.nan, 1.0]), 2, finite=False).shape == (2,)


def test_vector_sign_rules_list_the_values():
    np.testing.assert_array_equal(as_vector("kp", [1, 2], 2, positive=True), [1.0, 2.0])
    with pytest.raises(
        InvalidInputError, match=r"kp must be positive finite numbers, got \[1.0, 0.0\]"
    ):
        as_vector("kp", np.array([1.0, 0.0]), 2, positive=True)
    assert as_vector("d", [0.0, 1.0], 2, non_negative=True)[0] == 0.0
    with pytest.raises(InvalidInputError, match="d must be non-negative finite numbers"):
        as_vector("d", [-1.0, 1.0], 2, non_negative=True)
    with pytest.raises(NonFiniteError):
        as_vector("kp", [np.nan, 1.0], 2, positive=True)
    with pytest.raises(ShapeError):
        as_vector("kp", 1.0, 2, positive=True)  # a vector means one value each


def test_scalar_messages_name_the_unit():
    assert as_scalar("dt", 0.5, positive=True, unit="s") == 0.5
    assert as_scalar("dt", np.float32(0.5), positive=True) == 0.5
    with pytest.raises(
        InvalidInputError, match=r"^dt must be a positive finite number \(s\), got 0\.0$"
    ):
        as_scalar("dt", 0.0, positive=True, unit="s")
    for bad in (float("nan"), float("inf"), True, "1", 1j, [1.0]):
        with pytest.raises(InvalidInputError, match="dt must be a finite number"):
            as_scalar("dt", bad)


def test_integers_are_counts_not_floats_or_booleans():
    assert as_int("n", 3) == 3 and as_int("n", np.int64(0)) == 0
    assert type(as_int("n", np.int32(2), minimum=1)) is int
    for bad, minimum, rule in [
        (0, 1, "a positive integer"),
        (-1, 0, "a non-negative integer"),
        (1, 2, "an integer >= 2"),
        (2.0, 0, "a non-negative integer"),
        (True, 0, "a non-negative integer"),
        ("3", 1, "a positive integer"),
    ]:
        with pytest.raises(InvalidInputError, match=f"^n must be {rule}, got {bad!r}$"):
            as_int("n", bad, minimum=minimum)


def test_fractions_are_open_or_half_open_intervals():
    assert as_fraction("r", 0.5) == 0.5 and as_fraction("r", 1.0, include_one=True) == 1.0
    for bad in (0.0, 1.0, -0.1, 1.5, np.nan, True, "0.5"):
        with pytest.raises(InvalidInputError, match=r"^r must be a number in \(0, 1\), got"):
            as_fraction("r", bad)
    with pytest.raises(InvalidInputError, match=r"r must be a number in \(0, 1\], got 1.5"):
        as_fraction("r", 1.5, include_one=True)


def test_times_are_finite_seconds():
    assert check_time(np.float64(0.25)) == 0.25 and type(check_time(1)) is float
    with pytest.raises(
        NonFiniteError, match=r"^time t must be a finite number of seconds, got nan$"
    ):
        check_time(float("nan"))
    with pytest.raises(InvalidInputError, match="time t0 must be a real number of seconds"):
        check_time("soon", "t0")


def test_broadcast_to_a_vector_or_a_matrix_shape():
    np.testing.assert_array_equal(as_broadcast("k", 2.0, 3), [2.0, 2.0, 2.0])
    np.testing.assert_array_equal(as_broadcast("k", [2.0], 3), [2.0, 2.0, 2.0])
    np.testing.assert_array_equal(as_broadcast("k", 2, None), [2.0])
    row = as_broadcast("f", [1.0, 2.0], (3, 2), positive=True)
    np.testing.assert_array_equal(row, [[1.0, 2.0]] * 3)
    row[0, 0] = 5.0  # a copy, not a broadcast view
    with pytest.raises(
        ShapeError, match=r"f must have shape \(3, 2\), got \(3,\); or a shape"
    ):
        as_broadcast("f", [1.0, 2.0, 3.0], (3, 2), hint="or a shape that broadcasts to it")
    with pytest.raises(ShapeError, match="give a scalar or one value each"):
        as_broadcast("k", [1.0, 2.0], 3)
    with pytest.raises(DtypeError):
        as_broadcast("k", True, 3)


def test_broadcast_with_inf_allowed_still_refuses_nan():
    lim = as_broadcast("lim", [np.inf, 1.0], 2, positive=True, finite=False)
    assert np.isinf(lim[0])
    with pytest.raises(
        InvalidInputError,
        match=r"^lim must be positive numbers \(inf for no limit\), got \[nan, 1.0\]$",
    ):
        as_broadcast(
            "lim", [np.nan, 1.0], 2, positive=True, finite=False, note="inf for no limit"
        )
    with pytest.raises(
        InvalidInputError, match=r"^k must be finite numbers \(Hz\), got \[inf\]$"
    ):
        as_broadcast("k", np.inf, 1, note="Hz")
    with pytest.raises(InvalidInputError, match=r"got array of shape \(20,\)"):  # long: shape
        as_broadcast("t", np.r_[np.zeros(19), np.nan], None)


def test_boxes_are_pairs_with_lower_below_upper():
    lo, hi = as_box("b", (0.0, [1.0, np.inf]), 2)
    np.testing.assert_array_equal(lo, [0.0, 0.0])
    np.testing.assert_array_equal(hi, [1.0, np.inf])
    with pytest.raises(InvalidInputError, match="b must be a pair"):
        as_box("b", 1.0, 2)
    with pytest.raises(
        InvalidInputError, match=r"b\[0\] must be numbers \(-inf/inf for no bound\)"
    ):
        as_box("b", (np.nan, 1.0), 2)
    with pytest.raises(
        InvalidInputError, match=r"lower > upper at index \[1\] \(\[3.\] > \[2.\]\)"
    ):
        as_box("b", ([0.0, 3.0], [1.0, 2.0]), 2)
    with pytest.raises(ShapeError, match=r"b\[1\] must have shape \(2,\), got \(3,\)"):
        as_box("b", ([0.0, 0.0], [1.0, 1.0, 1.0]), None)


def test_masks_are_booleans_or_zeros_and_ones():
    np.testing.assert_array_equal(as_mask("m", True, 3), [True, True, True])
    np.testing.assert_array_equal(as_mask("m", [0, 1], 2), [False, True])
    np.testing.assert_array_equal(as_mask("m", np.array([1.0, 0.0]), 2), [True, False])
    for bad in ([0.5, 1.0], ["no", "yes"], None):
        with pytest.raises(InvalidInputError, match="m must be booleans"):
            as_mask("m", bad, 2)
    with pytest.raises(ShapeError, match=r"m must have shape \(2,\), got \(3,\)"):
        as_mask("m", [True, False, True], 2)
    with pytest.raises(ShapeError, match=r"m must have shape \(2,\), got \(1,\)"):
        as_mask("m", [True], 2)


def test_gain_vectors_are_one_positive_gain_each():
    np.testing.assert_array_equal(as_gain_vector("gamma", 2, 3), [2.0, 2.0, 2.0])
    g = np.array([1.0, 3.0])
    out = as_gain_vector("gamma", g, 2)
    out[0] = 9.0
    assert g[0] == 1.0  # a copy
    for bad in ([1.0], [1.0, 0.0], [1.0, np.inf], [[1.0, 2.0]], True, "1", [1 + 1j, 1.0]):
        with pytest.raises(
            GainError, match=r"^gain gamma must be a positive scalar or 2 positive values"
        ) as e:
            as_gain_vector("gamma", bad, 2)
        assert e.value.value is bad


def test_seed_flag_names_choice_path_and_model_checks_refuse_what_they_cannot_use():
    from regressor_ctrl._validation import (
        as_choice,
        as_flag,
        as_int,
        as_names,
        as_path,
        as_seed,
        check_callable,
        check_model,
        ndim_of,
    )

    assert as_seed("seed", np.int64(3)) == 3 and as_seed("seed", None, allow_none=True) is None
    for bad in (-1, 1.5, "abc", True, None):
        with pytest.raises(InvalidInputError, match="seed must be a non-negative integer"):
            as_seed("seed", bad)
    assert as_flag("f", np.bool_(True)) is True and as_flag("f", 0) is False
    for bad in (np.zeros(2), "yes", None, 2):
        with pytest.raises(InvalidInputError, match="f must be True or False"):
            as_flag("f", bad)
    assert as_names("j", "elbow") == ("elbow",) and as_names("j", ["a", "b"]) == ("a", "b")
    for bad in (None, 3, [1, 2], {"a": 1}, b"ab"):
        with pytest.raises(InvalidInputError, match="j must be a list of"):
            as_names("j", bad)
    assert as_choice("mode", "a", ("a", "b")) == "a"
    with pytest.raises(InvalidInputError, match="mode must be one of 'a', 'b'"):
        as_choice("mode", np.array(["a"]), ("a", "b"))
    with pytest.raises(InvalidInputError, match="cb must be callable as cb"):
        check_callable("cb", "abc", "cb(t)")
    assert as_path("path", "run") == "run"
    for bad in ("", "a\0b", 3, None, b"run"):
        with pytest.raises(InvalidInputError, match="path must be"):
            as_path("path", bad)
    with pytest.raises(InvalidInputError, match="model must be a robot; got str"):
        check_model("model", "abc", ("nv",), "a robot")
    assert ndim_of([[1.0, 2.0], [3.0]]) == -1 and ndim_of(np.zeros((2, 3))) == 2
    with pytest.raises(InvalidInputError, match="n must be at most 10"):
        as_int("n", 11, maximum=10)


def test_strict_flags_take_booleans_only_not_zero_or_one():
    from regressor_ctrl._validation import as_flag

    assert as_flag("f", True, strict=True) is True
    assert as_flag("f", np.bool_(False), strict=True) is False
    for bad in (0, 1, np.int64(1), 1.0, "true"):
        with pytest.raises(InvalidInputError, match=r"^f must be True or False, got"):
            as_flag("f", bad, strict=True)


def test_texts_are_non_empty_strings():
    from regressor_ctrl._validation import as_text

    assert as_text("label", "run 1") == "run 1"
    for bad in ("", None, 3, b"run", ["a"]):
        with pytest.raises(InvalidInputError, match=r"^label must be a non-empty string, got"):
            as_text("label", bad)


def test_reason_of_drops_the_argument_name_for_a_front_end_label():
    from regressor_ctrl._validation import reason_of

    def message(check):
        with pytest.raises(InvalidInputError) as info:
            check()
        return info.value

    key = "controllers[2].Gamma"
    err = message(lambda: as_scalar(key, -1.0, positive=True))
    assert reason_of(err, key) == "must be a positive finite number, got -1.0"
    err = message(lambda: as_gain_vector(key, 0.0, 2))
    assert reason_of(err, key).startswith("must be a positive scalar or 2 positive values")
    err = message(lambda: check_time("soon", "t_end"))
    assert reason_of(err, "t_end") == "must be a real number of seconds, got 'soon'"
    err = message(lambda: as_box("b", 1.0, 2))
    assert reason_of(err, "b") == "must be a pair (lower, upper)"
    assert reason_of(InvalidInputError("a rule about x"), "y") == "a rule about x"
    # a name that is only the start of another word is not cut off
    assert reason_of(InvalidInputError("gains must be set"), "gain") == "gains must be set"


def test_unbounded_times_take_inf_for_no_bound_but_never_nan():
    assert check_time(-np.inf, "t_start", unbounded=True) == -np.inf
    assert check_time(np.float64(np.inf), "t_end", unbounded=True) == np.inf
    with pytest.raises(NonFiniteError, match=r"^time t must be a finite number of seconds"):
        check_time(np.inf)  # bounded is the default
    with pytest.raises(
        NonFiniteError,
        match=r"^time t_end must be a number of seconds \(-inf/inf for no bound\), got nan$",
    ):
        check_time(float("nan"), "t_end", unbounded=True)
    with pytest.raises(
        InvalidInputError, match=r"^time t_start must be a real number of seconds \(-inf/inf"
    ):
        check_time("0.5", "t_start", unbounded=True)


def test_broadcast_above_a_bound_is_strict_and_names_the_bound():
    np.testing.assert_array_equal(as_broadcast("g", [-0.5, 2.0], 2, above=-1.0), [-0.5, 2.0])
    for bad in ([-1.0, 0.0], [0.0, -3.0], [np.nan, 0.0], [np.inf, 0.0]):
        with pytest.raises(
            InvalidInputError, match=r"^g must be finite numbers > -1 \(a note\), got \["
        ):
            as_broadcast("g", bad, 2, above=-1.0, note="a note")
    with pytest.raises(InvalidInputError, match=r"^g must be positive finite numbers > 2,"):
        as_broadcast("g", 1.0, 2, positive=True, above=2.0)


def test_broadcast_of_any_length_can_require_a_minimum_size():
    np.testing.assert_array_equal(as_broadcast("t", 0.5, None, min_size=1), [0.5])
    np.testing.assert_array_equal(as_broadcast("t", [0.0, 1.0], None, min_size=2), [0, 1])
    with pytest.raises(
        ShapeError, match=r"t must have shape \('n',\), got \(0,\); give at least 1 value$"
    ):
        as_broadcast("t", [], None, min_size=1)
    with pytest.raises(ShapeError, match=r"got \(1,\); give at least 2 values$"):
        as_broadcast("t", 0.5, None, min_size=2)
    assert as_broadcast("t", [], None).shape == (0,)  # no minimum by default
