"""Momentum, C^T v - g and energy regressors: identities against Pinocchio to 1e-10."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from _control_helpers import TwoLinkGravityArm
from closed_chain_cases import load, random_states
from regressor_ctrl.dynamics.momentum import (
    coriolis_transpose_regressor,
    dissipation_regressor,
    energy_regressors,
    momentum_regressor,
    momentum_regressors_newton_euler,
    potential_energy_row,
)
from regressor_ctrl.exceptions import ModelError
from regressor_ctrl.models.mit_arm import PaperArmModel

TREES = ["panda", "ur5", "planar_arm", "random_revolute_tree", "multi_dof_tree"]


def _states(model, n, seed):
    rng = np.random.default_rng(seed)
    for _ in range(n):
        yield model.random_configuration(rng), rng.normal(0.0, 1.5, model.nv)


def _rel(x, y):
    return np.abs(x - y).max() / max(1.0, np.abs(y).max())


@pytest.mark.parametrize("name", TREES)
def test_momentum_and_coriolis_transpose_regressors_match_crba_and_coriolis_matrix(
    name, request
):
    model = request.getfixturevalue(name)
    pm, data = model.pinocchio_model, model.pinocchio_data
    pi = model.parameters
    for q, v in _states(model, 4, seed=1):
        Y_p = momentum_regressor(model, q, v)
        Y_L = coriolis_transpose_regressor(model, q, v)
        H = pin.crba(pm, data, q)
        H = np.triu(H) + np.triu(H, 1).T
        C = pin.computeCoriolisMatrix(pm, data, q, v)
        g = pin.computeGeneralizedGravity(pm, data, q)
        # measured: <= 1e-14 relative on every tree (rounding of the regressor calls)
        assert _rel(Y_p @ pi, H @ v) < 1e-10
        assert _rel(Y_L @ pi, C.T @ v - g) < 1e-10
        # the independent Newton-Euler construction agrees column by column
        Y_p2, Y_L2 = momentum_regressors_newton_euler(model, q, v)
        assert _rel(Y_p2, Y_p) < 1e-10
        assert _rel(Y_L2, Y_L) < 1e-10


def test_c_transpose_v_is_not_c_v(panda):
    # The identity is not trivial: C^T v and C v differ by O(1) (their difference is
    # (C^T - C) v, the skew part that dH/dt - 2C carries).
    q, v = next(_states(panda, 1, seed=2))
    Y_L = coriolis_transpose_regressor(panda, q, v)
    C = panda.coriolis_matrix(q, v)
    g = panda.gravity(q)
    assert np.abs(C.T @ v - C @ v).max() > 0.1
    assert _rel(Y_L @ panda.parameters, C.T @ v - g) < 1e-10


@pytest.mark.parametrize(
    "model", [PaperArmModel(), TwoLinkGravityArm()], ids=["paper", "two_link"]
)
def test_closed_form_models_identities(model):
    rng = np.random.default_rng(4)
    pi = model.parameters
    for _ in range(5):
        q = np.array([0.4, 1.9]) + rng.normal(0, 0.3, 2)
        v = rng.normal(0, 1.0, 2)
        assert _rel(momentum_regressor(model, q, v) @ pi, model.mass_matrix(q) @ v) < 1e-12
        target = model.coriolis_matrix(q, v).T @ v - model.gravity(q)
        assert _rel(coriolis_transpose_regressor(model, q, v) @ pi, target) < 1e-12


@pytest.mark.parametrize("name", ["mit_arm", "skewed_arm"])
def test_reduced_closed_chain_identities(name):
    model = load(name)
    pi = model.parameters
    for q, v, _, _ in random_states(model, 3, seed=3, scale=1.0):
        assert _rel(momentum_regressor(model, q, v) @ pi, model.mass_matrix(q) @ v) < 1e-10
        target = model.coriolis_matrix(q, v).T @ v - model.gravity(q)
        assert _rel(coriolis_transpose_regressor(model, q, v) @ pi, target) < 1e-10


def test_momentum_rate_along_the_motion(planar_arm):
    # p_dot = tau + C^T v - g: the derivative of Y_p pi along (q, v) under a torque tau,
    # by a 4th-order central difference (step 1e-3 s, error ~1e-11), equals
    # tau + Y_L pi. Measured mismatch 4e-12.
    model, pi = planar_arm, planar_arm.parameters
    q0, v0 = np.array([0.3, -0.7]), np.array([1.1, -0.4])
    tau = np.array([2.0, -1.0])

    def state(t):  # exact enough: RK4 with tiny steps from (q0, v0)
        q, v = q0.copy(), v0.copy()
        n = max(1, round(abs(t) / 1e-5))
        h = t / n
        for _ in range(n):
            f = lambda q, v: (v, model.forward_dynamics(q, v, tau))  # noqa: E731
            k1 = f(q, v)
            k2 = f(q + h / 2 * k1[0], v + h / 2 * k1[1])
            k3 = f(q + h / 2 * k2[0], v + h / 2 * k2[1])
            k4 = f(q + h * k3[0], v + h * k3[1])
            q = q + h / 6 * (k1[0] + 2 * k2[0] + 2 * k3[0] + k4[0])
            v = v + h / 6 * (k1[1] + 2 * k2[1] + 2 * k3[1] + k4[1])
        return q, v

    def p(t):
        q, v = state(t)
        return momentum_regressor(model, q, v) @ pi

    h = 1e-3
    pdot = (-p(2 * h) + 8 * p(h) - 8 * p(-h) + p(-2 * h)) / (12 * h)
    rhs = tau + coriolis_transpose_regressor(model, q0, v0) @ pi
    assert np.abs(pdot - rhs).max() < 1e-8


@pytest.mark.parametrize("name", ["panda", "ur5", "planar_arm"])
def test_energy_rows_match_pinocchio(name, request):
    model = request.getfixturevalue(name)
    pm, data = model.pinocchio_model, model.pinocchio_data
    for q, v in _states(model, 3, seed=5):
        t, u = energy_regressors(model, q, v)
        # T row: 1/2 v^T Y_p equals Pinocchio's kinetic energy regressor (1e-15 measured)
        assert _rel(t, pin.computeKineticEnergyRegressor(pm, data, q, v)) < 1e-12
        assert abs(t @ model.parameters - pin.computeKineticEnergy(pm, data, q, v)) < 1e-10
        assert abs(u @ model.parameters - pin.computePotentialEnergy(pm, data, q)) < 1e-10


def test_energy_rows_of_closed_form_and_missing_potential():
    t, u = energy_regressors(PaperArmModel(), np.array([0.3, 1.9]), np.array([1.0, -2.0]))
    model = PaperArmModel()
    H = model.mass_matrix(np.array([0.3, 1.9]))
    v = np.array([1.0, -2.0])
    assert abs(t @ model.parameters - 0.5 * v @ H @ v) < 1e-14
    np.testing.assert_array_equal(u, np.zeros(4))  # horizontal plane
    with pytest.raises(ModelError, match="potential_energy_regressor"):
        potential_energy_row(TwoLinkGravityArm(), np.zeros(2))


def test_dissipation_row_is_friction_power(panda):
    from regressor_ctrl.dynamics import RobotModel

    pm = panda.pinocchio_model.copy()
    pm.damping[:] = 0.3
    pm.friction[:] = 0.2
    model = RobotModel.from_pinocchio(pm, extra_columns=("viscous", "coulomb"))
    q, v = next(_states(model, 1, seed=6))
    d = dissipation_regressor(model, q, v)
    assert abs(d @ model.parameters - v @ model.friction(v)) < 1e-12
    # with friction columns, Y_L also carries -f(v)
    C = model.coriolis_matrix(q, v)
    target = C.T @ v - model.gravity(q) - model.friction(v)
    assert _rel(coriolis_transpose_regressor(model, q, v) @ model.parameters, target) < 1e-10
    with pytest.raises(ModelError, match="without extra columns"):
        momentum_regressors_newton_euler(model, q, v)
    # no friction columns: zero up to the rounding of the fast path's polarisation
    assert np.abs(dissipation_regressor(panda, q, v)).max() < 1e-12


def test_momentum_pair_picks_newton_euler_where_it_applies(panda):
    from regressor_ctrl.dynamics.momentum import momentum_pair, newton_euler_applies

    assert newton_euler_applies(panda)
    assert not newton_euler_applies(PaperArmModel())
    assert not newton_euler_applies(load("mit_arm"))
    q, v = next(_states(panda, 1, seed=7))
    Y_p, Y_L = momentum_pair(panda, q, v)
    assert _rel(Y_p, momentum_regressor(panda, q, v)) < 1e-12
    assert _rel(Y_L, coriolis_transpose_regressor(panda, q, v)) < 1e-12
