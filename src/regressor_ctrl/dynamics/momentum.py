r"""Exact regressors of the generalized momentum, of ``C^T v - g`` and of the energy.

For ``H(q) a + C(q, v) v + g(q) + f(v) = tau`` with ``dH/dt = C + C^T`` (every model of the
library), the generalized momentum ``p = H(q) v`` obeys

.. math::  \dot p = \dot H v + H a = \tau + C(q, v)^T v - g(q) - f(v)

(``dH/dt v - C v = C^T v``), with no acceleration on the right. Both sides are linear in
the parameters ``pi``; this module gives the two regressors

- :func:`momentum_regressor`: ``Y_p(q, v) pi = H(q) v``;
- :func:`coriolis_transpose_regressor`: ``Y_L(q, v) pi = C(q, v)^T v - g(q) - f(v)``;

and the energy rows of :func:`energy_regressors`: ``T = 1/2 v^T H v = t(q, v) pi``,
``U(q) = u(q) pi`` (``dU/dq = g``), and the friction power ``v^T f(v) = d(q, v) pi``, so
that ``d/dt (T + U) = v^T tau - v^T f(v)``.

Construction from the Slotine-Li regressor (any model, exact)
-------------------------------------------------------------
``Y(q, v, vr, ar) pi = H ar + C(q, v) vr + g + f(v)`` is linear in ``(vr, ar)``, so

- ``Y_p = Y(q, 0, 0, v) - Y(q, 0, 0, 0)`` (``f(0) = 0``): two calls;
- with ``Y_0 = Y(q, v, 0, 0)`` (``pi -> g + f(v)``) and the unit vectors ``e_i``,
  ``[Y(q, v, e_i, 0) - Y_0] pi = C(q, v) e_i`` is the i-th column of ``C``, hence
  ``(C^T v)_i = v^T C e_i = v^T [Y(q, v, e_i, 0) - Y_0] pi``: row ``i`` of the ``C^T v``
  regressor is ``v^T [Y(q, v, e_i, 0) - Y_0]``, and ``Y_L`` subtracts ``Y_0``. ``nv + 1``
  calls, no symmetry of ``C`` assumed (only that the regressor's ``C`` is the model's).

Newton-Euler construction (:class:`~regressor_ctrl.dynamics.RobotModel`, independent)
-------------------------------------------------------------------------------------
With Pinocchio's LOCAL joint Jacobians ``J_i`` and their time derivatives ``Jd_i``, body
twists ``V_i = J_i v`` and spatial inertias ``I_i`` (``I_i x = K(x) phi_i``,
:func:`~regressor_ctrl.dynamics.slotine_li.body_regressor_matrix`):
``p = sum_i J_i^T I_i V_i``, ``H = sum J_i^T I_i J_i``,
``dH/dt = sum (Jd_i^T I_i J_i + J_i^T I_i Jd_i)`` and ``C v = sum J_i^T (I_i Jd_i v + V_i
x* I_i V_i)``, so

.. math::  C^T v = \dot H v - C v = \sum_i \left(\dot J_i^T - J_i^T (V_i \times^*)\right)
           I_i V_i = \sum_i \left(\dot J_i^T + J_i^T A(V_i)^T\right) K(V_i)\,\phi_i

(``x x* = -A(x)^T``). The tests check both constructions against each other and against
``crba(q) @ v`` and ``computeCoriolisMatrix(q, v).T @ v - computeGeneralizedGravity(q)``.
On trees of 1-DoF joints, ``C^T v = dT/dq`` (Lagrange's ``d/dt dL/dv = dL/dq + tau``).
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pinocchio as pin

from ..exceptions import ModelError
from .slotine_li import _A_TABLE, _K_TABLE

__all__ = [
    "coriolis_transpose_regressor",
    "dissipation_regressor",
    "energy_regressors",
    "momentum_pair",
    "momentum_regressor",
    "momentum_regressors_newton_euler",
    "newton_euler_applies",
    "potential_energy_row",
]


def momentum_regressor(model: Any, q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Regressor ``Y_p`` of the generalized momentum: ``Y_p(q, v) @ pi == H(q) v``.

    Parameters
    ----------
    model : DynamicsModel
        Any model with a Slotine-Li ``regressor(q, v, vr, ar)`` (``nq == nv``).
    q : numpy.ndarray, shape (nq,)
        Configuration (rad, m).
    v : numpy.ndarray, shape (nv,)
        Joint velocity (rad/s, m/s).

    Returns
    -------
    numpy.ndarray, shape (nv, p)
        Generalized momentum (N.m.s or N.s) per unit of each parameter. Built as
        ``Y(q, 0, 0, v) - Y(q, 0, 0, 0)`` (two calls, exact).
    """
    z = np.zeros(model.nv)
    return model.regressor(q, z, z, v) - model.regressor(q, z, z, z)


def coriolis_transpose_regressor(model: Any, q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Regressor ``Y_L`` with ``Y_L(q, v) @ pi == C(q, v)^T v - g(q) - f(v)``.

    ``f`` is the model's own friction (zero unless it carries friction columns). Exact,
    from ``nv + 1`` Slotine-Li regressor calls (see the module docstring); no finite
    differences.

    Parameters
    ----------
    model : DynamicsModel
        Any model with a Slotine-Li ``regressor(q, v, vr, ar)`` (``nq == nv``).
    q, v : numpy.ndarray, shape (nv,)
        Configuration (rad) and velocity (rad/s).

    Returns
    -------
    numpy.ndarray, shape (nv, p)
        Generalized force (N.m or N) per unit of each parameter: ``p_dot = tau + Y_L pi``.
    """
    n = model.nv
    z = np.zeros(n)
    Y0 = model.regressor(q, v, z, z)
    rows = np.empty_like(Y0)
    e = np.zeros(n)
    for i in range(n):
        e[i] = 1.0
        rows[i] = v @ (model.regressor(q, v, e, z) - Y0)
        e[i] = 0.0
    return rows - Y0


def momentum_regressors_newton_euler(model: Any, q: np.ndarray, v: np.ndarray):
    """``(Y_p, Y_L)`` of a :class:`RobotModel` by Newton-Euler (see the module docstring).

    An independent construction of :func:`momentum_regressor` and
    :func:`coriolis_transpose_regressor` from Pinocchio's joint Jacobians and their time
    variation (one ``computeJointJacobiansTimeVariation`` and one
    ``computeJointTorqueRegressor`` for gravity); exact for every joint of the general
    regressor path.

    Parameters
    ----------
    model : RobotModel
        A model without extra (rotor, friction) columns.
    q : numpy.ndarray, shape (nq,)
    v : numpy.ndarray, shape (nv,)

    Returns
    -------
    tuple of numpy.ndarray, each shape (nv, 10 N)
        ``Y_p`` (``Y_p pi = H v``) and ``Y_L`` (``Y_L pi = C^T v - g``).

    Raises
    ------
    ModelError
        Not a Pinocchio-tree :class:`RobotModel`, or a model with extra columns.
    """
    pm: Any = getattr(model, "pinocchio_model", None)  # checked by newton_euler_applies
    if not newton_euler_applies(model):
        raise ModelError(
            "momentum_regressors_newton_euler needs a RobotModel (a Pinocchio tree) without "
            "extra columns or mimic couplings; use momentum_regressor / "
            "coriolis_transpose_regressor instead"
        )
    data = model.pinocchio_data
    nb, nv = pm.njoints - 1, pm.nv
    q = np.asarray(q, dtype=np.float64)
    v = np.asarray(v, dtype=np.float64)
    pin.computeJointJacobiansTimeVariation(pm, data, q, v)
    J = np.empty((nb, 6, nv))
    Jd = np.empty((nb, 6, nv))
    local = pin.ReferenceFrame.LOCAL
    for i in range(1, nb + 1):
        J[i - 1] = pin.getJointJacobian(pm, data, i, local)
        Jd[i - 1] = pin.getJointJacobianTimeVariation(pm, data, i, local)
    V = J @ v
    KV = (V @ _K_TABLE).reshape(nb, 6, 10)  # I_i V_i = KV_i phi_i
    AV = (V @ _A_TABLE).reshape(nb, 6, 6)  # V_i x .
    Y_p = np.einsum("bjn,bjk->nbk", J, KV).reshape(nv, 10 * nb)
    lhs = Jd + AV @ J  # (Jd^T + J^T A^T)^T = Jd + A J
    z = np.zeros(nv)
    G = pin.computeJointTorqueRegressor(pm, data, q, z, z)
    Y_L = np.einsum("bjn,bjk->nbk", lhs, KV).reshape(nv, 10 * nb) - G
    return Y_p, Y_L


def newton_euler_applies(model: Any) -> bool:
    """Whether :func:`momentum_regressors_newton_euler` applies to ``model``.

    True for a :class:`RobotModel` whose ``q`` is its Pinocchio tree's (no closed-chain
    reduction, no mimic coupling) and without extra (rotor, friction) columns.
    """
    return not (
        getattr(model, "pinocchio_model", None) is None
        or tuple(getattr(model, "extra_columns", ("?",)))
        or hasattr(model, "reduction")  # a closed chain
        or getattr(model, "mimic_joints", ())  # q is not the tree's
    )


def momentum_pair(model: Any, q: np.ndarray, v: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Return ``(Y_p, Y_L)``, both shape ``(nv, p)``, by the fastest exact construction.

    Newton-Euler where it applies (:func:`newton_euler_applies`; 3.4x faster on the
    Panda), else the regressor construction (:func:`momentum_regressor`,
    :func:`coriolis_transpose_regressor`).
    """
    if newton_euler_applies(model):
        return momentum_regressors_newton_euler(model, q, v)
    return momentum_regressor(model, q, v), coriolis_transpose_regressor(model, q, v)


def dissipation_regressor(model: Any, q: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Row ``d`` with ``d(q, v) @ pi == v^T f(v)``, the friction power (W), shape ``(p,)``.

    Zero for a model without friction columns. Built as
    ``v^T [Y(q, v, 0, 0) - Y(q, 0, 0, 0)]``.
    """
    z = np.zeros(model.nv)
    return v @ (model.regressor(q, v, z, z) - model.regressor(q, z, z, z))


def potential_energy_row(model: Any, q: np.ndarray) -> np.ndarray:
    """Row ``u`` with ``u(q) @ pi == U(q)`` and ``dU/dq == g(q)``, shape ``(p,)`` (J).

    A model's own ``potential_energy_regressor(q)`` if it has one; else, for a model
    built on a Pinocchio tree (``pinocchio_model``; a closed chain evaluated at its tree
    configuration), ``pinocchio.computePotentialEnergyRegressor`` with zeros for the extra
    columns.

    Raises
    ------
    ModelError
        A model with neither.
    """
    own = getattr(model, "potential_energy_regressor", None)
    if own is not None:
        return np.asarray(own(q), dtype=np.float64)
    pm = getattr(model, "pinocchio_model", None)
    if pm is None:
        raise ModelError(
            f"{type(model).__name__} has no potential energy regressor: give it a method "
            "potential_energy_regressor(q) -> (n_params,) with dU/dq = g(q), or use the "
            "momentum prediction error"
        )
    to_tree = getattr(model, "tree_configuration", None)
    q_tree = q if to_tree is None else to_tree(q)
    u = pin.computePotentialEnergyRegressor(pm, model.pinocchio_data, q_tree)
    out = np.zeros(int(model.n_params))
    out[: u.size] = u
    return out


def energy_regressors(
    model: Any, q: np.ndarray, v: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Rows ``(t, u)`` of the kinetic and potential energy: ``T = t @ pi``, ``U = u @ pi``.

    ``t = 1/2 v^T Y_p(q, v)`` (so the rotor-inertia columns of a model that has them are
    included); on a :class:`RobotModel` it equals Pinocchio's
    ``computeKineticEnergyRegressor`` on the inertial columns (tested). ``u`` is
    :func:`potential_energy_row`. Shapes ``(p,)`` each, units J per unit parameter.
    """
    t = 0.5 * (v @ momentum_regressor(model, q, v))
    return t, potential_energy_row(model, q)
