import numpy as np
import pytest

from regressor_ctrl.exceptions import InvalidInputError, ShapeError
from regressor_ctrl.trajectories import MultiSegment, QuinticTrajectory, SinusoidTrajectory
from simulation_support import check_derivatives

W = np.deg2rad([[20.0, 100.0], [70.0, 160.0], [40.0, 120.0], [60.0, 110.0]])
D = [0.5, 0.3, 0.4]


def test_passes_through_waypoints_at_switching_times():
    traj = MultiSegment.through_waypoints(W, D, t0=0.1)
    np.testing.assert_allclose(traj.switch_times, [0.1, 0.6, 0.9, 1.3])
    for k, t in enumerate(traj.switch_times):
        np.testing.assert_allclose(traj(t)[0], W[k], atol=1e-14)


@pytest.mark.parametrize("via", ["zero", "smooth"])
def test_continuous_in_position_velocity_acceleration_at_joins(via):
    traj = MultiSegment.through_waypoints(W, D, via_velocities=via)
    eps = 1e-10
    for t in traj.switch_times[1:-1]:
        before, after = traj(t - eps), traj(t + eps)
        for x0, x1 in zip(before, after, strict=True):
            # a jump would be O(1); a C2 join changes by at most jerk * eps ~ 1e3 * 1e-10
            np.testing.assert_allclose(x0, x1, atol=1e-6)


def test_derivatives_inside_segments_match_finite_differences():
    traj = MultiSegment.through_waypoints(W, D, via_velocities="smooth")
    ts = [0.05, 0.3, 0.55, 0.7, 0.85, 1.0, 1.15]
    check_derivatives(traj, ts)


def test_smooth_via_velocity_is_mean_slope_or_zero_on_reversal():
    traj = MultiSegment.through_waypoints(W, D, via_velocities="smooth")
    slopes = np.diff(W, axis=0) / np.asarray(D)[:, None]
    v1 = traj(0.5)[1]
    # waypoint 1: joint 0 goes up then down (zero), joint 1 up then down (zero)
    np.testing.assert_allclose(v1, 0.0, atol=1e-12)
    v2 = traj(0.8)[1]
    # waypoint 2: joint 0 down then up -> 0; joint 1 down then down -> mean slope
    np.testing.assert_allclose(v2, [0.0, 0.5 * (slopes[1, 1] + slopes[2, 1])], atol=1e-12)


def test_holds_last_waypoint_after_the_end_and_first_before_start():
    traj = MultiSegment.through_waypoints(W, D, t0=0.5)
    np.testing.assert_array_equal(traj(10.0)[0], W[-1])
    np.testing.assert_array_equal(traj(10.0)[1], 0.0)
    np.testing.assert_array_equal(traj(0.0)[0], W[0])


def test_generic_segments_are_evaluated_on_local_time():
    s = SinusoidTrajectory([0.2], [1.0])  # q = 0.2 sin(2 pi t): back at 0 after 1 s
    q = QuinticTrajectory([0.0], [1.0], 1.0, v_start=[0.2 * 2 * np.pi])
    traj = MultiSegment([s, q], [1.0, 1.0])
    np.testing.assert_allclose(traj(1.5)[0], q(0.5)[0])
    assert traj.segment_index(0.99) == 0 and traj.segment_index(1.0) == 1


def test_discontinuous_segments_raise():
    a = QuinticTrajectory([0.0], [1.0], 1.0)
    b = QuinticTrajectory([2.0], [3.0], 1.0)
    with pytest.raises(InvalidInputError, match="segment 0 ends at q"):
        MultiSegment([a, b], [1.0, 1.0])
    MultiSegment([a, b], [1.0, 1.0], check_continuity=False)  # allowed on request


def test_bad_inputs():
    with pytest.raises(InvalidInputError, match="2 segments but 1 durations"):
        MultiSegment([QuinticTrajectory([0.0], [1.0], 1.0)] * 2, [1.0])
    with pytest.raises(ShapeError, match="segments"):
        MultiSegment(
            [QuinticTrajectory([0.0], [1.0], 1.0), QuinticTrajectory([1.0, 0], [1.0, 0], 1.0)],
            [1.0, 1.0],
            check_continuity=False,
        )
    with pytest.raises(InvalidInputError, match="4 waypoints need 3 leg durations"):
        MultiSegment.through_waypoints(W, [1.0])
    with pytest.raises(InvalidInputError, match="positive"):
        MultiSegment.through_waypoints(W, [1.0, -1.0, 1.0])
    with pytest.raises(InvalidInputError, match="via_velocities must be"):
        MultiSegment.through_waypoints(W, D, via_velocities="fast")
    with pytest.raises(InvalidInputError, match="at least one segment"):
        MultiSegment([], [])
