"""The 10-vector convention, names, stacking and physical consistency."""

from __future__ import annotations

import numpy as np
import pinocchio as pin
import pytest

from regressor_ctrl.dynamics import (
    INERTIAL_SUFFIXES,
    is_physically_consistent,
    model_inertial_parameters,
    pseudo_inertia,
)
from regressor_ctrl.dynamics.inertial import (
    body_names,
    inertial_parameter_names,
    set_model_inertial_parameters,
)
from regressor_ctrl.exceptions import ModelError, ShapeError


def test_convention_is_about_the_joint_origin(planar_arm):
    # link 2: m = 0.6, c = (0.15, -0.01, -0.025), I_c from the URDF; Iyy about the origin
    # = Iyy_c + m (cx^2 + cz^2) (parallel axis)
    phi = planar_arm.parameters[10:20]
    m, (cx, cy, cz) = 0.6, (0.15, -0.01, -0.025)
    assert np.allclose(phi[:4], [m, m * cx, m * cy, m * cz], rtol=1e-15)
    assert np.isclose(phi[6], 0.0065 + m * (cx**2 + cz**2), rtol=1e-14)
    assert np.isclose(phi[5], -0.0005 - m * cx * cy, rtol=1e-14)  # Ixy = Ixy_c - m cx cy
    assert INERTIAL_SUFFIXES == (
        "m",
        "mcx",
        "mcy",
        "mcz",
        "Ixx",
        "Ixy",
        "Iyy",
        "Ixz",
        "Iyz",
        "Izz",
    )


def test_names_use_the_link_names(planar_arm):
    assert body_names(planar_arm.pinocchio_model) == ["link1", "link2"]
    assert inertial_parameter_names(["a"])[5] == "a.Ixy"
    assert planar_arm.parameter_names[16] == "link2.Iyy"


def test_stacking_round_trip(ur5, rng):
    model = ur5.pinocchio_model.copy()
    pi = model_inertial_parameters(model)
    pi2 = pi * rng.uniform(0.5, 1.5, pi.size)
    pi2[0::10] = np.abs(pi2[0::10])
    set_model_inertial_parameters(model, pi2)
    assert np.allclose(model_inertial_parameters(model), pi2, rtol=1e-13, atol=1e-15)
    with pytest.raises(ShapeError):
        set_model_inertial_parameters(model, pi2[:-1])
    pi2[0] = -1.0
    with pytest.raises(ModelError, match="positive mass"):
        set_model_inertial_parameters(model, pi2)


def _point_cloud_parameters(rng, n=6):
    """10-vector of n random point masses: physically consistent by construction."""
    masses, pts = rng.uniform(0.1, 1.0, n), rng.normal(size=(n, 3))
    h = masses @ pts
    inertia = sum(
        mk * (pk @ pk * np.eye(3) - np.outer(pk, pk))
        for mk, pk in zip(masses, pts, strict=True)
    )
    (ixx, ixy, ixz), (_, iyy, iyz), (_, _, izz) = inertia
    return np.array([masses.sum(), *h, ixx, ixy, iyy, ixz, iyz, izz])


def test_pseudo_inertia_matches_pinocchio(rng):
    for _ in range(5):
        inertia = pin.Inertia.Random()
        J = pseudo_inertia(inertia.toDynamicParameters())
        assert np.allclose(J, inertia.toPseudoInertia().toMatrix(), rtol=0, atol=1e-14)


def test_physical_consistency_is_pseudo_inertia_positive_definiteness(rng):
    # J = sum_k m_k [p_k; 1][p_k; 1]^T for point masses: positive definite
    for _ in range(5):
        assert is_physically_consistent(_point_cloud_parameters(rng))
    # a rod violating the triangle inequality: Ixx > Iyy + Izz
    assert not is_physically_consistent(np.array([1.0, 0, 0, 0, 1.0, 0, 0.1, 0, 0, 0.1]))
    assert not is_physically_consistent(np.array([-1.0, 0, 0, 0, 1, 0, 1, 0, 0, 1]))


def test_urdf_bodies_of_ur5_are_physically_consistent(ur5):
    for k in range(ur5.pinocchio_model.njoints - 1):
        assert is_physically_consistent(ur5.parameters[10 * k : 10 * k + 10])


def test_massless_bodies_and_the_singular_mass_matrix_name_the_links(
    massless_arm, light_wrist_arm
):
    from regressor_ctrl.dynamics.inertial import check_mass_matrix, massless_bodies
    from regressor_ctrl.exceptions import SingularMassMatrixError

    pm = massless_arm.pinocchio_model
    assert massless_bodies(pm) == ["upper", "forearm", "wrist"]
    assert massless_bodies(light_wrist_arm.pinocchio_model) == []
    q = np.zeros(3)
    with pytest.raises(SingularMassMatrixError) as info:
        check_mass_matrix(massless_arm, massless_arm.mass_matrix(q), what="arm", fix="fix it")
    message = str(info.value)
    assert message == (
        "arm: its mass matrix is singular (bodies without mass or inertial data: upper, "
        "forearm, wrist); fix it"
    )
    assert info.value.bodies == ["upper", "forearm", "wrist"]
    assert info.value.joints == ["yaw", "pitch", "roll"]  # H = 0: every direction
    check_mass_matrix(light_wrist_arm, light_wrist_arm.mass_matrix(q))  # no error
    # a singular H with masses everywhere names the joint of its null direction
    H = light_wrist_arm.mass_matrix(q)
    H[2, :] = H[:, 2] = 0.0
    with pytest.raises(SingularMassMatrixError, match=r"no inertia along joint\(s\) roll"):
        check_mass_matrix(light_wrist_arm, H)
