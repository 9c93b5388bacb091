import numpy as np
import pytest

from regressor_ctrl.exceptions import InvalidInputError, ShapeError
from regressor_ctrl.trajectories import QuinticTrajectory, quintic_coefficients
from simulation_support import check_derivatives

Q_S = np.deg2rad([20.0, 100.0])
Q_E = np.deg2rad([70.0, 160.0])


def test_boundary_conditions_are_met_exactly():
    traj = QuinticTrajectory(Q_S, Q_E, 0.5)
    q, v, a = traj(0.0)
    np.testing.assert_allclose(q, Q_S, rtol=0, atol=1e-15)
    np.testing.assert_allclose(v, 0.0, atol=1e-15)
    np.testing.assert_allclose(a, 0.0, atol=1e-15)
    q, v, a = traj(0.5)
    np.testing.assert_allclose(q, Q_E, rtol=1e-14)
    # polynomial terms of size |h|/T^2 ~ 10 cancel at the end: round-off ~ 1e-14
    np.testing.assert_allclose(v, 0.0, atol=1e-13)
    np.testing.assert_allclose(a, 0.0, atol=1e-12)


def test_midpoint_matches_minimum_jerk_closed_form():
    # q(T/2) = midpoint, v(T/2) = 15/8 h / T (the peak), a(T/2) = 0
    traj = QuinticTrajectory([0.0, 1.0], [2.0, -1.0], 2.0, t0=1.0)
    q, v, a = traj(2.0)
    np.testing.assert_allclose(q, [1.0, 0.0], atol=1e-14)
    np.testing.assert_allclose(v, [15 / 8, -15 / 8], rtol=1e-14)
    np.testing.assert_allclose(a, 0.0, atol=1e-14)


def test_derivatives_match_finite_differences():
    traj = QuinticTrajectory(Q_S, Q_E, 0.5, t0=0.1)
    check_derivatives(traj, np.linspace(0.12, 0.58, 17))


def test_general_boundary_conditions():
    traj = QuinticTrajectory(
        [0.0], [1.0], 1.5, v_start=[0.3], v_end=[-0.2], a_start=[1.0], a_end=[0.5]
    )
    q0, v0, a0 = traj(0.0)
    q1, v1, a1 = traj(1.5)
    np.testing.assert_allclose([q0[0], v0[0], a0[0]], [0.0, 0.3, 1.0], atol=1e-14)
    np.testing.assert_allclose([q1[0], v1[0], a1[0]], [1.0, -0.2, 0.5], atol=1e-13)
    check_derivatives(traj, np.linspace(0.05, 1.45, 9))


def test_holds_before_start_and_after_end():
    traj = QuinticTrajectory(Q_S, Q_E, 0.5, t0=0.2)
    for t in (0.0, 0.1999):
        q, v, a = traj(t)
        np.testing.assert_array_equal(q, Q_S)
        np.testing.assert_array_equal(v, 0.0)
        np.testing.assert_array_equal(a, 0.0)
    for t in (0.7001, 1.0, 100.0):
        q, v, a = traj(t)
        np.testing.assert_array_equal(q, Q_E)
        np.testing.assert_array_equal(v, 0.0)
        np.testing.assert_array_equal(a, 0.0)
    assert traj.t_end == pytest.approx(0.7)


def test_returned_arrays_are_independent_copies():
    traj = QuinticTrajectory([0.0], [1.0], 1.0)
    q, _, _ = traj(5.0)
    q[0] = 42.0
    assert traj(5.0)[0][0] == 1.0


def test_coefficients_of_rest_to_rest_are_10_15_6():
    c = quintic_coefficients(2.0, np.zeros(1), np.ones(1), *np.zeros((4, 1)))
    np.testing.assert_allclose(c[:, 0], [0, 0, 0, 10 / 8, -15 / 16, 6 / 32], rtol=1e-15)


def test_sample_matches_calls():
    traj = QuinticTrajectory(Q_S, Q_E, 0.5)
    ts = np.linspace(0, 1, 11)
    Q, V, A = traj.sample(ts)
    assert Q.shape == V.shape == A.shape == (11, 2)
    np.testing.assert_array_equal(V[3], traj(ts[3])[1])


@pytest.mark.parametrize("duration", [0.0, -1.0, np.nan, np.inf])
def test_bad_duration_raises(duration):
    with pytest.raises(InvalidInputError, match="duration must be a positive"):
        QuinticTrajectory([0.0], [1.0], duration)


def test_mismatched_end_points_raise_shape_error():
    with pytest.raises(ShapeError, match="q_end must have shape"):
        QuinticTrajectory([0.0, 1.0], [1.0], 1.0)


def test_nan_time_raises():
    with pytest.raises(InvalidInputError, match="finite number of seconds"):
        QuinticTrajectory([0.0], [1.0], 1.0)(np.nan)


@pytest.mark.parametrize(
    ("args", "error"),
    [((["abc", 1.0], [0.0, 0.0], 1.0), InvalidInputError),
     (([1j, 0.0], [0.0, 0.0], 1.0), InvalidInputError),
     (([], [], 1.0), ShapeError),
     (([0.0], [1.0], 1e300), InvalidInputError)],  # T^5 overflows (was OverflowError)
)  # fmt: skip
def test_strings_complex_empty_and_absurd_durations_are_refused(args, error):
    with pytest.raises(error):
        QuinticTrajectory(*args)
    with pytest.raises(InvalidInputError, match="time t must be a real number"):
        QuinticTrajectory([0.0], [1.0], 1.0)("abc")
