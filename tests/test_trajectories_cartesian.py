import numpy as np
import pytest

from regressor_ctrl.exceptions import InvalidInputError, ShapeError
from regressor_ctrl.trajectories import (
    CartesianCircle,
    CartesianQuintic,
    CartesianSinusoid,
    CartesianTrajectory,
    CartesianWaypoints,
    QuinticTrajectory,
    is_cartesian,
)
from simulation_support import check_derivatives


def test_quintic_line_goes_straight_with_quintic_timing():
    xs, xe = np.array([0.4, 0.2, 0.0]), np.array([0.1, 0.5, 0.0])
    traj = CartesianQuintic(xs, xe, 0.8, "end_effector", t0=0.1)
    assert traj.frame == "end_effector" and traj.dim == 3 and is_cartesian(traj)
    for t in np.linspace(0.0, 1.0, 11):
        x, _, _ = traj(t)
        u = np.clip((t - 0.1) / 0.8, 0, 1)
        s = 10 * u**3 - 15 * u**4 + 6 * u**5
        np.testing.assert_allclose(x, xs + s * (xe - xs), atol=1e-15)
    check_derivatives(traj, np.linspace(0.15, 0.85, 8))


def test_waypoints_pass_through_points():
    W = np.array([[0.4, 0.2, 0.0], [0.3, 0.4, 0.0], [0.1, 0.4, 0.1]])
    traj = CartesianWaypoints(W, [0.5, 0.5], "tip", via_velocities="smooth")
    for k, t in enumerate([0.0, 0.5, 1.0]):
        np.testing.assert_allclose(traj(t)[0], W[k], atol=1e-14)
    check_derivatives(traj, [0.2, 0.7])


def test_sinusoid_about_center():
    traj = CartesianSinusoid([0.3, 0.3, 0.0], [[0.05], [0.02], [0.0]], [1.0], "tip")
    np.testing.assert_allclose(traj(0.25)[0], [0.35, 0.32, 0.0], atol=1e-15)
    check_derivatives(traj, [0.1, 0.6])


@pytest.mark.parametrize("normal", [(0, 0, 1), (1, 0, 0), (1, 1, 1)])
def test_circle_stays_on_circle_and_starts_and_ends_at_rest(normal):
    c = np.array([0.3, 0.2, 0.1])
    traj = CartesianCircle(c, 0.05, 1.0, "tip", normal=normal, turns=1.0, start_angle=0.3)
    n = np.asarray(normal, float) / np.linalg.norm(normal)
    for t in np.linspace(0, 1, 9):
        x, _, _ = traj(t)
        assert np.linalg.norm(x - c) == pytest.approx(0.05, rel=1e-14)
        assert abs((x - c) @ n) < 1e-15
    np.testing.assert_allclose(traj(0.0)[0], traj(1.0)[0], atol=1e-15)  # one full turn
    np.testing.assert_allclose(traj(0.0)[1], 0.0, atol=1e-15)
    np.testing.assert_allclose(traj(1.0)[1:], 0.0, atol=1e-12)
    check_derivatives(traj, np.linspace(0.05, 0.95, 7))


def test_wrapper_requires_3d_profile_and_a_frame_name():
    with pytest.raises(ShapeError, match=r"profile\.dim"):
        CartesianTrajectory(QuinticTrajectory([0.0, 0.0], [1.0, 1.0], 1.0), "tip")
    with pytest.raises(InvalidInputError, match="frame must be"):
        CartesianTrajectory(QuinticTrajectory(np.zeros(3), np.ones(3), 1.0), "")
    with pytest.raises(InvalidInputError, match="radius"):
        CartesianCircle(np.zeros(3), -1.0, 1.0, "tip")
    with pytest.raises(ShapeError, match="x_start"):
        CartesianQuintic([0.0, 0.0], [1.0, 1.0, 1.0], 1.0, "tip")
    assert not is_cartesian(QuinticTrajectory([0.0], [1.0], 1.0))
