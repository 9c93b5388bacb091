r"""The exact Slotine-Li regressor of a Pinocchio kinematic tree.

The regressor :math:`Y(q, \dot q, \dot q_r, \ddot q_r)` (shape ``(nv, 10 N)``) satisfies

.. math::  Y \pi = H(q)\,\ddot q_r + C(q, \dot q)\,\dot q_r + g(q)

for the stacked inertial parameters ``pi`` (see :mod:`.inertial`), with ``C`` the
Coriolis matrix of ``pinocchio.computeCoriolisMatrix`` (skew-consistent:
:math:`\dot H - 2C` is skew-symmetric). ``pinocchio.computeJointTorqueRegressor(q, w, a)``
is :math:`Y_P(q, w, a)\pi = H a + C(q, w) w + g`: the same velocity in both slots of
``C``, which is not the Slotine-Li form. Two exact constructions are provided.

Fast path (trees of 1-DoF joints: revolute, continuous, prismatic, helical)
    There ``C`` is the Christoffel matrix and :math:`C(q,x)y = C(q,y)x`, so the
    quadratic velocity term polarises. With :math:`t = \dot q_r / 4`,

    .. math::  Y = Y_P(q, \dot q + t, \ddot q_r) - Y_P^{0}(q, \dot q - t, 0)

    where :math:`Y_P^{0}` is the raw regressor of the same model with zero gravity:
    :math:`C(\dot q + t)(\dot q + t) - C(\dot q - t)(\dot q - t) = 4 C(\dot q) t`
    (derived in ``docs/derivations.md``, section 1). Two raw calls and four vector/matrix
    operations; exact up to rounding (the rounding error relative to :math:`C \dot q_r`
    grows like :math:`\epsilon\,|\dot q| / |\dot q_r|`).

General path (any mix of 1-DoF, spherical, planar, translation and free-flyer joints)
    A Newton-Euler form. With the body twist :math:`V_i = J_i \dot q`, the reference
    twist :math:`V_{r,i} = J_i \dot q_r`, and the reference acceleration
    :math:`A_{r,i} = J_i \ddot q_r + \dot J_i \dot q_r - a_{g,i}` (local frames, Pinocchio's
    ``LOCAL`` Jacobians, :math:`a_{g,i}` gravity in body ``i``'s frame), body ``i`` needs
    the wrench

    .. math::  F_i = I_i A_{r,i} + \tfrac12\left[V_i \times^* I_i V_{r,i}
               + I_i (V_i \times V_{r,i}) + V_{r,i} \times^* I_i V_i\right]

    and :math:`\tau = \sum_i J_i^T F_i`. The bracket is
    :math:`B(I_i, V_i) V_{r,i}` with :math:`B` skew-symmetric and :math:`B(I, V) V = V
    \times^* I V`, so :math:`C = \sum_i J_i^T (I_i \dot J_i + B(I_i, V_i) J_i)` satisfies
    :math:`C \dot q` = Coriolis/centrifugal torque and :math:`\dot H = C + C^T` (this is
    the factorisation Pinocchio's ``computeCoriolisMatrix`` computes; the tests check
    both). Each term is linear in the body's 10-vector: ``F_i = K_i pi_i``.
    It needs :math:`\dot J_i` exact, hence joints whose motion subspace is constant in
    the joint frame (not ``SphericalZYX``, ``Universal``, composite or mimic joints).
"""

from __future__ import annotations

import numpy as np
import pinocchio as pin

from ..exceptions import UnsupportedJointError

__all__ = [
    "FAST_PATH_JOINTS",
    "GENERAL_PATH_JOINTS",
    "SlotineLiRegressor",
    "body_regressor_matrix",
    "check_supported_joints",
    "fast_path_applies",
    "motion_action_matrix",
]

#: Pinocchio joint types (``shortname()``) of the fast path (1-DoF, Christoffel C).
FAST_PATH_JOINTS: frozenset[str] = frozenset(
    "JointModel" + s
    for s in (
        "RX",
        "RY",
        "RZ",
        "RevoluteUnaligned",
        "RUBX",
        "RUBY",
        "RUBZ",
        "RevoluteUnboundedUnaligned",
        "PX",
        "PY",
        "PZ",
        "PrismaticUnaligned",
        "HX",
        "HY",
        "HZ",
        "HelicalUnaligned",
    )
)
#: Joint types the general path is exact for (constant motion subspace in the joint frame).
GENERAL_PATH_JOINTS: frozenset[str] = FAST_PATH_JOINTS | frozenset(
    {
        "JointModelSpherical",
        "JointModelFreeFlyer",
        "JointModelPlanar",
        "JointModelTranslation",
    }
)


def check_supported_joints(model: pin.Model) -> None:
    """Raise :class:`UnsupportedJointError` on a joint not in :data:`GENERAL_PATH_JOINTS`."""
    for j in range(1, model.njoints):
        kind = model.joints[j].shortname()
        if kind not in GENERAL_PATH_JOINTS:
            raise UnsupportedJointError(
                model.names[j],
                kind,
                "the exact Slotine-Li regressor needs joints whose motion subspace is "
                "constant in the joint frame (revolute, continuous, prismatic, helical, "
                "spherical, planar, translation, free-flyer); replace it by a chain of such "
                "joints, or lock it with locked_joints=[...]",
            )


def fast_path_applies(model: pin.Model) -> bool:
    """Return whether every joint is a 1-DoF joint of :data:`FAST_PATH_JOINTS`."""
    return all(
        model.joints[j].shortname() in FAST_PATH_JOINTS for j in range(1, model.njoints)
    )


def _skew(w: np.ndarray) -> np.ndarray:
    """Batched cross-product matrices, ``(..., 3) -> (..., 3, 3)``."""
    S = np.zeros((*w.shape[:-1], 3, 3))
    S[..., 0, 1], S[..., 0, 2] = -w[..., 2], w[..., 1]
    S[..., 1, 0], S[..., 1, 2] = w[..., 2], -w[..., 0]
    S[..., 2, 0], S[..., 2, 1] = -w[..., 1], w[..., 0]
    return S


def body_regressor_matrix(x: np.ndarray) -> np.ndarray:
    """Matrix ``K(x)`` with ``K(x) @ phi == I(phi) @ x`` for a spatial motion ``x``.

    Parameters
    ----------
    x : numpy.ndarray, shape (..., 6)
        Spatial motion(s) ``[linear, angular]`` (Pinocchio's order).

    Returns
    -------
    numpy.ndarray, shape (..., 6, 10)
        ``phi`` in the order of :mod:`.inertial`; the spatial inertia about the frame
        origin is ``[[m 1, -[h]x], [[h]x, I]]``.
    """
    v, w = x[..., :3], x[..., 3:]
    K = np.zeros((*x.shape[:-1], 6, 10))
    K[..., :3, 0] = v
    K[..., :3, 1:4] = _skew(w)
    K[..., 3:, 1:4] = -_skew(v)
    wx, wy, wz = w[..., 0], w[..., 1], w[..., 2]
    K[..., 3, 4], K[..., 3, 5], K[..., 3, 7] = wx, wy, wz
    K[..., 4, 5], K[..., 4, 6], K[..., 4, 8] = wx, wy, wz
    K[..., 5, 7], K[..., 5, 8], K[..., 5, 9] = wx, wy, wz
    return K


def motion_action_matrix(x: np.ndarray) -> np.ndarray:
    """Matrix ``A(x)`` of the spatial motion cross product, ``A(x) @ y == x x y``.

    Parameters
    ----------
    x : numpy.ndarray, shape (..., 6)
        Spatial motion(s) ``[linear, angular]``.

    Returns
    -------
    numpy.ndarray, shape (..., 6, 6)
        ``[[ [w]x, [v]x ], [0, [w]x ]]``; the force cross product is ``x x* = -A(x)^T``.
    """
    Sv, Sw = _skew(x[..., :3]), _skew(x[..., 3:])
    A = np.zeros((*x.shape[:-1], 6, 6))
    A[..., :3, :3] = Sw
    A[..., 3:, 3:] = Sw
    A[..., :3, 3:] = Sv
    return A


# Both maps are linear in x: tabulate them on the unit motions once, then a batch costs
# one matrix product: K(x) = x @ _K_TABLE, A(x) = x @ _A_TABLE.
_K_TABLE = np.stack([body_regressor_matrix(e) for e in np.eye(6)]).reshape(6, 60)
_A_TABLE = np.stack([motion_action_matrix(e) for e in np.eye(6)]).reshape(6, 36)


class SlotineLiRegressor:
    """Evaluator of the inertial Slotine-Li regressor of one Pinocchio model.

    Parameters
    ----------
    model : pinocchio.Model
        The tree; its joints must be in :data:`GENERAL_PATH_JOINTS`. Treated as read-only.
    data : pinocchio.Data, optional
        Work data (created if omitted).

    Notes
    -----
    Inputs are not validated here (see :class:`~regressor_ctrl.dynamics.RobotModel`).
    """

    def __init__(self, model: pin.Model, data: pin.Data | None = None):
        check_supported_joints(model)
        self.model = model
        self.data = model.createData() if data is None else data
        self.model_no_gravity = model.copy()
        self.model_no_gravity.gravity = pin.Motion.Zero()
        self.fast_valid = fast_path_applies(model)
        self._zero = np.zeros(model.nv)
        self._nb = model.njoints - 1

    def fast(self, q: np.ndarray, v: np.ndarray, vr: np.ndarray, ar: np.ndarray) -> np.ndarray:
        """Fast path (valid iff :attr:`fast_valid`), shape ``(nv, 10 N)``."""
        t = 0.25 * vr
        Y = pin.computeJointTorqueRegressor(self.model, self.data, q, v + t, ar)
        Y -= pin.computeJointTorqueRegressor(
            self.model_no_gravity, self.data, q, v - t, self._zero
        )
        return Y

    def general(
        self, q: np.ndarray, v: np.ndarray, vr: np.ndarray, ar: np.ndarray
    ) -> np.ndarray:
        """General path (any supported joint), shape ``(nv, 10 N)``."""
        model, data, nb = self.model, self.data, self._nb
        nv = model.nv
        pin.computeJointJacobiansTimeVariation(model, data, q, v)
        J = np.empty((nb, 6, nv))
        Jd = np.empty((nb, 6, nv))
        R = np.empty((nb, 3, 3))
        local = pin.ReferenceFrame.LOCAL
        for i in range(1, nb + 1):
            J[i - 1] = pin.getJointJacobian(model, data, i, local)
            Jd[i - 1] = pin.getJointJacobianTimeVariation(model, data, i, local)
            R[i - 1] = data.oMi[i].rotation
        V = J @ v
        Vr = J @ vr
        Ar = J @ ar + Jd @ vr
        Ar[:, :3] -= np.einsum("bji,j->bi", R, model.gravity.linear)  # a_0 = -g
        AV = (V @ _A_TABLE).reshape(nb, 6, 6)  # V x .
        AVr = (Vr @ _A_TABLE).reshape(nb, 6, 6)
        X = Ar + 0.5 * np.einsum("bij,bj->bi", AV, Vr)  # A_r + 1/2 V x V_r
        K = (X @ _K_TABLE).reshape(nb, 6, 10)
        KV = (V @ _K_TABLE).reshape(nb, 6, 10)
        KVr = (Vr @ _K_TABLE).reshape(nb, 6, 10)
        # + 1/2 [V x* (I V_r) + V_r x* (I V)], with x x* = -A(x)^T
        K -= 0.5 * (AV.transpose(0, 2, 1) @ KVr + AVr.transpose(0, 2, 1) @ KV)
        return np.einsum("bjn,bjk->nbk", J, K).reshape(nv, 10 * nb)

    def __call__(
        self, q: np.ndarray, v: np.ndarray, vr: np.ndarray, ar: np.ndarray
    ) -> np.ndarray:
        r"""Slotine-Li regressor ``Y`` with ``Y @ pi == H(q) ar + C(q, v) vr + g(q)``.

        Uses :meth:`fast` where valid (:attr:`fast_valid`), else :meth:`general`; both are
        exact up to rounding.

        Parameters
        ----------
        q : numpy.ndarray, shape (nq,)
            Configuration (rad for revolute, m for prismatic coordinates; unit quaternions
            for spherical and free-flyer joints, as Pinocchio stores them).
        v : numpy.ndarray, shape (nv,)
            Joint velocity :math:`\dot q` (rad/s or m/s; Pinocchio's tangent-space
            convention, local-frame twists, for multi-DoF joints).
        vr : numpy.ndarray, shape (nv,)
            Reference velocity :math:`\dot q_r` (same units as ``v``).
        ar : numpy.ndarray, shape (nv,)
            Reference acceleration :math:`\ddot q_r` (rad/s^2 or m/s^2).

        Returns
        -------
        numpy.ndarray, shape (nv, 10 N)
            ``N = model.njoints - 1`` bodies, 10 columns each in Pinocchio's order
            ``[m, mc_x, mc_y, mc_z, I_xx, I_xy, I_yy, I_xz, I_yz, I_zz]`` (kg, kg.m,
            kg.m^2; first moment and inertia about the joint frame origin, in its axes):
            entry ``(i, j)`` is the generalised force on DoF ``i`` (N.m or N) per unit
            of parameter ``j``.

        Notes
        -----
        Inputs are not validated (float64 arrays of the right shapes are assumed);
        :meth:`regressor_ctrl.dynamics.RobotModel.regressor` validates them.
        """
        if self.fast_valid:
            return self.fast(q, v, vr, ar)
        return self.general(q, v, vr, ar)
