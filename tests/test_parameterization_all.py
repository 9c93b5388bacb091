"""Tests of all_parameters: adapting the full parameter vector."""

from __future__ import annotations

import numpy as np
import pytest

from parameterization_support import example_robot, planar_arm, random_states
from regressor_ctrl.parameterization import all_parameters


@pytest.mark.parametrize("model", [planar_arm(), example_robot("ur5")], ids=["2r", "ur5"])
def test_all_parameters_is_the_identity(model) -> None:
    par = all_parameters(model)
    assert par.kind == "all"
    assert par.n_coordinates == model.n_params
    assert par.names == list(model.parameter_names)
    assert par.is_selection
    rng = np.random.default_rng(0)
    for q, v, vr, ar in random_states(model, rng, 2):
        assert np.array_equal(par.regressor(q, v, vr, ar), model.regressor(q, v, vr, ar))
    pi = model.parameters
    assert np.array_equal(par.full_parameters(pi), pi)
    assert np.array_equal(par.coordinates_of(pi), pi)
