import numpy as np
import pytest

from regressor_ctrl.exceptions import InvalidInputError, ShapeError
from regressor_ctrl.trajectories import QuinticTrajectory, Trajectory, sample


class UserTrajectory:
    """A user's own trajectory: no base class, just dim and __call__."""

    dim = 2

    def __call__(self, t):
        return np.array([t, 2 * t]), np.array([1.0, 2.0]), np.zeros(2)


class WrongShape:
    dim = 2

    def __call__(self, t):
        return np.zeros(3), np.zeros(2), np.zeros(2)


def test_protocol_is_structural():
    assert isinstance(UserTrajectory(), Trajectory)
    assert isinstance(QuinticTrajectory([0.0], [1.0], 1.0), Trajectory)
    assert not isinstance(object(), Trajectory)


def test_sample_stacks_rows():
    Q, V, A = sample(UserTrajectory(), [0.0, 0.5, 1.0])
    np.testing.assert_array_equal(Q, [[0, 0], [0.5, 1.0], [1.0, 2.0]])
    np.testing.assert_array_equal(V, [[1, 2]] * 3)
    assert A.shape == (3, 2)


def test_sample_rejects_wrong_shapes_and_nonfinite_times():
    with pytest.raises(ShapeError, match=r"WrongShape\(t\)\[0\] must have shape \(2,\)"):
        sample(WrongShape(), [0.0])
    with pytest.raises(ShapeError, match="times"):
        sample(UserTrajectory(), np.zeros((2, 2)))
    with pytest.raises(InvalidInputError, match="finite"):
        sample(UserTrajectory(), [0.0, np.nan])
