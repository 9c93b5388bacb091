import numpy as np
import pytest

from regressor_ctrl.exceptions import InvalidInputError, ShapeError
from regressor_ctrl.trajectories import SinusoidTrajectory
from simulation_support import check_derivatives


def make():
    return SinusoidTrajectory(
        [[0.3, 0.1], [0.2, 0.05]],
        [0.5, 1.7],
        phases=[[0.0, 1.0], [0.5, 2.0]],
        offset=[0.5, 1.8],
    )


def test_value_is_the_sum_of_sinusoids():
    traj = make()
    t = 0.37
    expected0 = 0.5 + 0.3 * np.sin(np.pi * t) + 0.1 * np.sin(2 * np.pi * 1.7 * t + 1.0)
    assert traj(t)[0][0] == pytest.approx(expected0, rel=1e-15)


def test_derivatives_match_finite_differences():
    check_derivatives(make(), np.linspace(-1.0, 3.0, 13))


def test_per_coordinate_frequencies_and_1d_amplitudes():
    traj = SinusoidTrajectory([1.0, 2.0], [[1.0], [2.0]])
    assert traj.dim == 2
    np.testing.assert_allclose(traj(0.0)[1], [2 * np.pi, 2.0 * 4 * np.pi], rtol=1e-15)
    check_derivatives(traj, [0.1, 0.2])


def test_bad_inputs():
    with pytest.raises(InvalidInputError, match="frequencies must be positive"):
        SinusoidTrajectory([[1.0]], [0.0])
    with pytest.raises(ShapeError, match="phases"):
        SinusoidTrajectory([[1.0, 1.0]], [1.0, 2.0], phases=[0.0, 1.0, 2.0])
    with pytest.raises(ShapeError, match="offset"):
        SinusoidTrajectory([[1.0]], [1.0], offset=[0.0, 1.0])
    with pytest.raises(InvalidInputError, match="finite"):
        SinusoidTrajectory([[np.nan]], [1.0])
