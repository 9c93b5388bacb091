"""Extra parameter columns: armature, viscous and Coulomb friction per degree of freedom."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from regressor_ctrl.dynamics import COULOMB_EPS, RobotModel, coulomb_phi
from regressor_ctrl.exceptions import InvalidInputError, ModelError

ALL = ("armature", "viscous", "coulomb")


def _with_friction_urdf(urdf: str) -> str:
    # URDF <dynamics damping friction> -> pinocchio model.damping / model.friction
    return urdf.replace(
        '<axis xyz="0 -1 0"/>', '<axis xyz="0 -1 0"/><dynamics damping="0.3" friction="0.8"/>'
    )


@pytest.fixture(scope="module")
def arm_with_extras(planar_arm_urdf) -> RobotModel:
    return RobotModel.from_urdf(_with_friction_urdf(planar_arm_urdf), extra_columns=ALL)


def test_extra_columns_are_named_and_take_the_urdf_values(arm_with_extras):
    m = arm_with_extras
    assert m.extra_columns == ALL and m.n_params == 20 + 3 * 2
    assert m.parameter_names[20:] == [
        "shoulder.armature",
        "elbow.armature",
        "shoulder.viscous",
        "elbow.viscous",
        "shoulder.coulomb",
        "elbow.coulomb",
    ]
    assert np.array_equal(m.parameters[20:], [0.0, 0.0, 0.3, 0.3, 0.8, 0.8])


def test_extra_columns_are_stacked_in_canonical_order_whatever_the_request(planar_arm_urdf):
    m = RobotModel.from_urdf(planar_arm_urdf, extra_columns=["coulomb", "armature"])
    assert m.extra_columns == ("armature", "coulomb")
    assert m.parameter_names[-1] == "elbow.coulomb"


def test_identity_with_armature_and_friction(arm_with_extras, rng):
    # Y pi = H ar + C vr + g + armature*ar + fv*v + fc*phi(v), with H including armature.
    pi = arm_with_extras.parameters.copy()
    pi[20:22] = [0.05, 0.02]  # rotor inertias
    m = arm_with_extras.with_parameters(pi)
    assert np.array_equal(m.pinocchio_model.armature, [0.05, 0.02])
    for _ in range(5):
        q = m.random_configuration(rng)
        v, vr, ar = rng.normal(size=(3, 2))
        H = m.mass_matrix(q)  # includes diag(armature)
        rigid = m.with_parameters(np.concatenate([pi[:20], np.zeros(6)]))
        assert np.allclose(H - rigid.mass_matrix(q), np.diag([0.05, 0.02]), rtol=0, atol=1e-15)
        expected = (
            H @ ar
            + m.coriolis_matrix(q, v) @ vr
            + m.gravity(q)
            + 0.3 * v
            + 0.8 * np.tanh(v / COULOMB_EPS)
        )
        Y = m.regressor(q, v, vr, ar)
        assert Y.shape == (2, 26)
        assert np.abs(Y @ pi - expected).max() / np.abs(expected).max() < 1e-10
        # general path, same extra columns
        assert np.allclose(m.regressor(q, v, vr, ar, path="general"), Y, rtol=0, atol=1e-12)
        # inverse dynamics = regressor(q, v, v, a) @ pi, and forward dynamics inverts it
        tau = m.inverse_dynamics(q, v, ar)
        assert np.abs(m.regressor(q, v, v, ar) @ pi - tau).max() / np.abs(tau).max() < 1e-10
        assert np.allclose(m.forward_dynamics(q, v, tau), ar, rtol=0, atol=1e-9)
        assert np.allclose(m.friction(v), 0.3 * v + 0.8 * coulomb_phi(v), rtol=0, atol=1e-15)


def test_extra_columns_are_diagonal_blocks(arm_with_extras):
    q, v = np.zeros(2), np.array([0.5, -2.0])
    vr, ar = np.array([0.1, 0.2]), np.array([3.0, -4.0])
    Y = arm_with_extras.regressor(q, v, vr, ar)
    assert np.array_equal(Y[:, 20:22], np.diag(ar))
    assert np.array_equal(Y[:, 22:24], np.diag(v))
    assert np.array_equal(Y[:, 24:26], np.diag(np.tanh(v / COULOMB_EPS)))


def test_coulomb_model_is_a_smooth_sign_with_phi_zero_equal_zero():
    assert coulomb_phi(np.array([0.0]))[0] == 0.0
    assert np.allclose(coulomb_phi(np.array([-0.01, 0.01, 5.0])), [-1, 1, 1], atol=1e-8)
    assert 0.0 < coulomb_phi(np.array([COULOMB_EPS]))[0] < 1.0  # smooth near zero


def test_nonzero_armature_without_its_columns_is_refused():
    model = pin.buildSampleModelManipulator()
    model.armature[:] = 0.1
    with pytest.raises(
        ModelError, match=r"nonzero rotor inertia.*extra_columns=\(\"armature\",\)"
    ):
        RobotModel.from_pinocchio(model)
    m = RobotModel.from_pinocchio(model, extra_columns=["armature"])
    q = m.neutral_configuration()
    v = np.linspace(-1, 1, m.nv)
    tau = m.inverse_dynamics(q, v, v)  # pinocchio's rnea includes the armature
    assert np.allclose(m.regressor(q, v, v, v) @ m.parameters, tau, rtol=1e-12, atol=1e-12)


def test_unknown_extra_column_kind_lists_the_accepted_ones(planar_arm_urdf):
    with pytest.raises(InvalidInputError, match="unknown extra column kind 'stiction'"):
        RobotModel.from_urdf(planar_arm_urdf, extra_columns=["stiction"])


def test_extra_columns_on_multi_dof_joints_are_per_velocity_entry(multi_dof_tree, rng):
    m = RobotModel.from_pinocchio(
        multi_dof_tree.pinocchio_model, extra_columns=ALL, check_physics=False
    )  # random inertias (conftest.random_tree_model)
    assert m.parameter_names[m.n_params - 1] == f"{m.joint_names[-1]}[2].coulomb"
    pi = m.parameters.copy()
    pi[-3 * m.nv :] = rng.uniform(0.01, 0.1, 3 * m.nv)
    m = m.with_parameters(pi)
    q = m.random_configuration(rng)
    v, vr, ar = rng.normal(size=(3, m.nv))
    expected = (
        m.mass_matrix(q) @ ar + m.coriolis_matrix(q, v) @ vr + m.gravity(q) + m.friction(v)
    )
    Y = m.regressor(q, v, vr, ar)
    assert np.abs(Y @ pi - expected).max() / np.abs(expected).max() < 1e-10
