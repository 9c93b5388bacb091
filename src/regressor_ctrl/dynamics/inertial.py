"""Inertial parameters of rigid bodies: the 10-vector convention, names, consistency.

Convention (Pinocchio's ``Inertia.toDynamicParameters``): each moving body ``i`` carries

    phi_i = [m, m*cx, m*cy, m*cz, Ixx, Ixy, Iyy, Ixz, Iyz, Izz]

in SI units (kg, kg.m, kg.m^2), with the centre of mass ``c`` and the rotational inertia
``I`` expressed in the frame of the joint that moves the body, **about the joint frame
origin** (not about the centre of mass). A body is everything rigidly attached to its
joint: links fixed to it in the URDF are merged into it. The model's parameter vector
stacks ``phi_1, ..., phi_N`` in joint order (Pinocchio's joint index 1..N).

A 10-vector is physically consistent iff its 4x4 pseudo-inertia

    J = [[Sigma, h], [h^T, m]],  Sigma = 1/2 tr(I) 1 - I,  h = m c

is positive definite (Wensing, Kim, Slotine, RA-L 2018).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
import pinocchio as pin

from .._validation import as_gain_matrix, as_int, as_scalar, as_vector
from ..exceptions import ModelError, SingularMassMatrixError

__all__ = [
    "INERTIAL_SUFFIXES",
    "N_INERTIAL",
    "ConsistencyProjector",
    "body_names",
    "check_mass_matrix",
    "inertial_parameter_names",
    "inertial_parameters_of_pseudo_inertia",
    "is_physically_consistent",
    "massless_bodies",
    "model_inertial_parameters",
    "project_physically_consistent",
    "pseudo_inertia",
    "set_model_inertial_parameters",
]

#: Number of inertial parameters per body.
N_INERTIAL = 10
#: Suffixes of the per-body parameter names, in the order of the 10-vector.
INERTIAL_SUFFIXES: tuple[str, ...] = (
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


def body_names(model: pin.Model) -> list[str]:
    """Name of the body moved by each joint 1..N (the URDF child link of the joint).

    The name is that of the first BODY frame attached directly to the joint; a joint
    without one (e.g. a model built by hand) is named after the joint itself.
    """
    names = [model.names[j] for j in range(1, model.njoints)]
    found = [False] * (model.njoints - 1)
    for frame in model.frames:
        j = frame.parentJoint
        if j == 0 or frame.type != pin.FrameType.BODY or found[j - 1]:
            continue
        if frame.placement.isIdentity():
            names[j - 1] = frame.name
            found[j - 1] = True
    for frame in model.frames:  # bodies whose frame is offset from the joint
        j = frame.parentJoint
        if j and frame.type == pin.FrameType.BODY and not found[j - 1]:
            names[j - 1] = frame.name
            found[j - 1] = True
    return names


def massless_bodies(model: pin.Model) -> list[str]:
    """Names of the moving bodies whose mass is zero (no ``<inertial>`` in the URDF).

    A body is what a joint moves, links fixed to it included (see :func:`body_names`);
    its mass is ``model.inertias[j].mass``. Names are in joint order.
    """
    names = body_names(model)
    return [names[j - 1] for j in range(1, model.njoints) if model.inertias[j].mass <= 0.0]


def check_mass_matrix(model: Any, H: Any = None, *, what: str = "", fix: str = "") -> None:
    """Raise :class:`SingularMassMatrixError` when ``H`` (default ``H(q0)``) is singular.

    Singular means ``eig_min(H) <= 1e-12 eig_max(H)`` (or ``H = 0``). The message names
    the moving bodies without mass (:func:`massless_bodies`) and
    the joints along the null directions.
    """
    if H is None:
        H = model.mass_matrix(model.neutral_configuration())
    H = np.asarray(H, dtype=float)
    H = 0.5 * (H + H.T)
    eig, vecs = np.linalg.eigh(H)
    top = float(np.abs(eig).max(initial=0.0))
    if eig.size and eig[0] > 1e-12 * top and top > 0.0:
        return
    pm = getattr(model, "pinocchio_model", None)
    bodies = massless_bodies(pm) if pm is not None else []
    dofs = list(getattr(model, "dof_names", None) or [f"index {i}" for i in range(H.shape[0])])
    null = eig <= 1e-12 * top if top > 0.0 else np.ones(eig.size, dtype=bool)
    weight = np.abs(vecs[:, null]).max(axis=1)
    joints = [dofs[i] for i in np.flatnonzero(weight >= 0.3 * weight.max())]
    raise SingularMassMatrixError(what or "the model", bodies, joints, fix or "give it masses")


def inertial_parameter_names(bodies: Sequence[str]) -> list[str]:
    """``["<body>.m", "<body>.mcx", ..., "<body>.Izz", ...]`` for each body in order."""
    return [f"{b}.{s}" for b in bodies for s in INERTIAL_SUFFIXES]


def model_inertial_parameters(model: pin.Model) -> np.ndarray:
    """Stacked 10-vectors of the model's bodies, shape ``(10 * (njoints - 1),)``."""
    if model.njoints <= 1:
        return np.zeros(0)
    return np.concatenate(
        [model.inertias[j].toDynamicParameters() for j in range(1, model.njoints)]
    )


def set_model_inertial_parameters(
    model: pin.Model, pi: np.ndarray, *, allow_negative_mass: bool = False
) -> None:
    """Write stacked 10-vectors into ``model.inertias`` (in place).

    ``allow_negative_mass=True`` stores a negative mass too (a model whose physical
    consistency was deliberately not checked, see :mod:`.consistency`). A body of mass 0
    with a zero first moment (a link without ``<inertial>``, whose 10-vector a payload
    left unchanged) is stored as such: mass 0, its rotational inertia (zero for such a
    link).

    Raises
    ------
    ModelError
        If a body's mass is 0 with a non-zero first moment, or negative without
        ``allow_negative_mass`` (Pinocchio stores ``c = h / m``).
    """
    n = model.njoints - 1
    pi = as_vector("pi", pi, N_INERTIAL * n)
    for j in range(1, model.njoints):
        phi = pi[N_INERTIAL * (j - 1) : N_INERTIAL * j]
        if phi[0] == 0.0 and not np.any(phi[1:4]):
            ixx, ixy, iyy, ixz, iyz, izz = phi[4:]
            inertia = np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
            model.inertias[j] = pin.Inertia(0.0, np.zeros(3), inertia)
            continue
        if not (phi[0] > 0.0 or (allow_negative_mass and phi[0] < 0.0)):
            raise ModelError(
                f"body {j} ({model.names[j]}) would get mass {float(phi[0])!r}; every body "
                "needs a positive mass, or mass 0 with a zero first moment (a link without "
                "<inertial>): Pinocchio stores the centre of mass as h / m"
            )
        model.inertias[j] = pin.Inertia.FromDynamicParameters(phi.copy())


def pseudo_inertia(phi: np.ndarray) -> np.ndarray:
    """4x4 pseudo-inertia ``J(phi)`` of a 10-vector (see the module docstring)."""
    phi = as_vector("phi", phi, N_INERTIAL)
    m, hx, hy, hz, ixx, ixy, iyy, ixz, iyz, izz = phi
    inertia = np.array([[ixx, ixy, ixz], [ixy, iyy, iyz], [ixz, iyz, izz]])
    J = np.empty((4, 4))
    J[:3, :3] = 0.5 * np.trace(inertia) * np.eye(3) - inertia
    J[:3, 3] = J[3, :3] = (hx, hy, hz)
    J[3, 3] = m
    return J


def is_physically_consistent(phi: np.ndarray, *, tol: float = 0.0) -> bool:
    """Return whether the pseudo-inertia of ``phi`` is positive definite (eig > tol)."""
    return bool(np.linalg.eigvalsh(pseudo_inertia(phi)).min() > tol)


def inertial_parameters_of_pseudo_inertia(J: np.ndarray) -> np.ndarray:
    """Return the 10-vector ``phi`` of a symmetric 4x4 pseudo-inertia ``J``.

    The inverse of :func:`pseudo_inertia`: ``m = J[3, 3]``, ``h = J[:3, 3]``,
    ``I = tr(Sigma) 1 - Sigma`` with ``Sigma = J[:3, :3]``.
    """
    sigma = J[:3, :3]
    inertia = np.trace(sigma) * np.eye(3) - sigma
    return np.array(
        [
            J[3, 3],
            J[0, 3],
            J[1, 3],
            J[2, 3],
            inertia[0, 0],
            inertia[0, 1],
            inertia[1, 1],
            inertia[0, 2],
            inertia[1, 2],
            inertia[2, 2],
        ]
    )


#: ``dJ/dphi`` as a (16, 10) matrix: ``pseudo_inertia(phi).ravel() == _DJ @ phi``.
_DJ = np.column_stack([pseudo_inertia(e).ravel() for e in np.eye(N_INERTIAL)])
#: The Frobenius metric of ``J`` on the 10-vector, ``W = _DJ^T _DJ``.
_W = _DJ.T @ _DJ


def project_physically_consistent(
    phi: np.ndarray,
    eps: float = 1e-6,
    *,
    metric: np.ndarray | None = None,
    tol: float = 1e-10,
    max_iter: int = 2000,
) -> np.ndarray:
    """Nearest 10-vector whose pseudo-inertia satisfies ``J >= eps 1``, shape ``(10,)``.

    The set ``{phi : J(phi) >= eps 1}`` is convex (``J`` is linear in ``phi``), so the
    nearest point in a quadratic metric is unique.

    ``metric=None``: the Frobenius norm of the pseudo-inertia, ``||J(phi') - J(phi)||_F``,
    i.e. the fixed metric ``W = dJ/dphi^T dJ/dphi`` on ``phi`` (weight 1 on ``m``, 2 on
    each ``h_i`` and each off-diagonal ``I_ij``, ``1/4 [[3, -1, -1], [-1, 3, -1],
    [-1, -1, 3]]`` on ``(Ixx, Iyy, Izz)``). Closed form: eigenvalue clipping,
    ``J = V diag(lambda) V^T -> V diag(max(lambda, eps')) V^T``, mapped back by
    :func:`inertial_parameters_of_pseudo_inertia`.

    ``metric=M`` (symmetric positive definite, (10, 10)): the nearest point in
    ``(phi' - phi)^T M (phi' - phi)``, e.g. ``M = Gamma^-1`` of an adaptive law's
    Lyapunov function. No closed form: solved by :class:`ConsistencyProjector` (ADMM in
    length-scaled coordinates, see there), which this function sets up for one call; an
    adaptive law projecting at every step keeps one projector per body instead.

    ``eps'`` is ``eps`` plus a few rounding units of ``||J||`` so that the result passes
    the membership test ``min eig J >= eps`` despite the rounding of the reconstruction;
    a vector that already passes it is returned unchanged (an exact copy), which makes
    the projection exactly idempotent.

    Parameters
    ----------
    phi : array_like, shape (10,)
        ``[m, m cx, m cy, m cz, Ixx, Ixy, Iyy, Ixz, Iyz, Izz]`` (SI; inertia about the
        frame origin).
    eps : float
        Margin ``> 0`` on the eigenvalues of ``J``, in the SI units of ``J`` (kg for the
        mass entry, kg.m^2 for ``Sigma``). The default ``1e-6`` is far below any real
        body's second moments and keeps the result strictly consistent.
    metric : array_like, shape (10, 10), optional
        ``M``; default the Frobenius metric of ``J`` (closed form).
    tol, max_iter : float, int
        Stopping rule of the iterative solver (``metric`` given only).

    Raises
    ------
    ShapeError, NonFiniteError
        ``phi`` not a finite vector of 10.
    InvalidInputError
        ``eps`` not a finite positive number.
    GainError
        ``metric`` not symmetric positive definite.
    """
    if metric is not None:
        projector = ConsistencyProjector(metric, eps, tol=tol, max_iter=max_iter)
        return projector(as_vector("phi", phi, N_INERTIAL))
    phi = as_vector("phi", phi, N_INERTIAL)
    eps = as_scalar("eps", eps, positive=True)
    J = pseudo_inertia(phi)
    lam = np.linalg.eigvalsh(J)
    if lam[0] >= eps:
        return phi.copy()
    return inertial_parameters_of_pseudo_inertia(_clip_above(J, _floor(eps, lam) * np.eye(4)))


def _floor(eps: float, lam: np.ndarray) -> float:
    """``eps'``: ``eps`` plus 64 rounding units of the largest ``|eig J|``."""
    return eps + 64.0 * np.finfo(float).eps * max(float(np.abs(lam).max()), eps)


def _clip_above(Y: np.ndarray, L: np.ndarray) -> np.ndarray:
    """Frobenius projection of the symmetric ``Y`` onto ``{Z : Z >= L}``.

    ``L`` is a fixed symmetric 4x4 matrix; ``>=`` is the Loewner order.
    """
    w, U = np.linalg.eigh(Y - L)
    Zc = (U * np.maximum(w, 0.0)) @ U.T
    return 0.5 * (Zc + Zc.T) + L


#: Candidate length scales ``r`` (m) of :class:`ConsistencyProjector`: 1 mm to 1 km.
_LENGTH_SCALES = np.logspace(-3.0, 3.0, 61)


class ConsistencyProjector:
    r"""Projection onto ``{phi : J(phi) >= eps 1}`` in a fixed metric ``M``, set up once.

    Solves ``min (x - phi)^T M (x - phi)`` subject to ``J(x) >= eps' 1`` (``eps'`` as in
    :func:`project_physically_consistent`) by ADMM on the splitting ``D J(x) D = Z``,
    ``Z >= eps' D^2`` with the length scaling ``D = diag(1/r, 1/r, 1/r, 1)``:

    - ``x``-step: ``x = (2 M + rho A^T A)^-1 (2 M phi + rho A^T vec(Z - U))``, where
      ``A vec``-maps ``x`` to ``D J(x) D`` (``(16, 10)``; the inverse is precomputed);
    - ``Z``-step: ``Z = eps' D^2 + V max(w, 0) V^T`` with ``V w V^T`` the eigen-
      decomposition of ``A x + U - eps' D^2`` (the exact Frobenius projection onto the
      shifted cone);
    - dual step ``U += A x - Z``; stopped when ``||A x - Z||_F`` and ``||Z_k - Z_(k-1)||_F``
      are below ``tol (||D J(phi) D||_F + eps)`` or after ``max_iter`` iterations. The
      result is built from ``Z`` (``J = D^-1 Z D^-1 >= eps' 1``), so it is in the set even
      if the iteration stopped early; only its optimality is to the tolerance.

    Why the scaling: ``J``'s blocks carry kg, kg.m and kg.m^2, and a metric from a
    unit-scaled adaptation gain (``Gamma_0 = diag(1, r^2, r^4)``, see
    :mod:`~regressor_ctrl.control.gain_design`) weighs them by ``1, r^-2, r^-4``; against
    the unscaled Frobenius norm of ``J`` the problem's condition number is then in the
    thousands and ADMM needs hundreds to thousands of iterations. Expressing lengths in
    the unit ``r`` (the congruence ``D J D``: the constraint is the same, since
    ``D J D >= eps' D^2`` iff ``J >= eps' 1``) makes the metric and the splitting's
    norm alike. ``r`` is the candidate of ``1 mm .. 1 km`` (61 log-spaced values)
    minimising the condition number ``kappa`` of the pencil ``(M, A^T A)``, and
    ``rho = sqrt(lambda_min lambda_max)`` of that pencil (the step minimising the
    contraction factor for a strongly convex quadratic). Measured on the Panda payload
    run with the default gains (``M = Gamma^-1``, ``kappa`` 5220 unscaled, 8.3 at
    ``r = 0.17 m``): 22-170 iterations instead of 360-3400.

    Parameters
    ----------
    metric : array_like, shape (10, 10)
        ``M``, symmetric positive definite.
    eps : float
        Margin ``> 0`` on the eigenvalues of ``J`` (SI units of ``J``).
    tol, max_iter : float, int
        Stopping rule.

    Attributes
    ----------
    length_scale : float
        ``r`` (m).
    condition : float
        ``kappa`` of the scaled problem.
    iterations : int
        ADMM iterations of the last call (0 when ``phi`` was already in the set).

    Raises
    ------
    InvalidInputError
        ``eps`` not a finite positive number, ``tol``/``max_iter`` not positive.
    GainError
        ``metric`` not symmetric positive definite.
    """

    def __init__(
        self,
        metric: np.ndarray,
        eps: float = 1e-6,
        *,
        tol: float = 1e-10,
        max_iter: int = 2000,
    ) -> None:
        self.metric = as_gain_matrix("metric", metric, N_INERTIAL)
        self.eps = as_scalar("eps", eps, positive=True)
        self.tol = as_scalar("tol", tol, positive=True)
        self.max_iter = as_int("max_iter", max_iter, minimum=1)
        M = self.metric
        best: tuple[float, float, np.ndarray, float] | None = None
        for r in _LENGTH_SCALES:
            A = _scaled_map(float(r))
            lam = _pencil_eigenvalues(M, A.T @ A)
            kappa = float(lam[-1] / lam[0])
            if best is None or kappa < best[0]:
                best = (kappa, float(r), A, float(np.sqrt(lam[0] * lam[-1])))
        assert best is not None
        self.condition, self.length_scale, self._A, self._rho = best
        d = np.array([1.0 / self.length_scale] * 3 + [1.0])
        self._d = d
        self._d2 = np.diag(d * d)
        self._K = np.linalg.inv(2.0 * M + self._rho * (self._A.T @ self._A))
        self._rho_At = self._rho * self._A.T
        self.iterations = 0

    def __call__(self, phi: np.ndarray) -> np.ndarray:
        """Return the projection of the 10-vector ``phi`` (a copy if already in the set)."""
        J = pseudo_inertia(phi)
        lam = np.linalg.eigvalsh(J)
        self.iterations = 0
        if lam[0] >= self.eps:
            return np.array(phi, dtype=np.float64)
        d = self._d
        L = _floor(self.eps, lam) * self._d2
        JD = J * np.outer(d, d)
        Z = _clip_above(JD, L)
        A, K, rho_At = self._A, self._K, self._rho_At
        b = 2.0 * (self.metric @ phi)
        U = np.zeros((4, 4))
        stop = self.tol * (float(np.linalg.norm(JD)) + self.eps)
        iterations = 0
        for _ in range(self.max_iter):
            iterations += 1
            x = K @ (b + rho_At @ (Z - U).ravel())
            Ax = (A @ x).reshape(4, 4)
            Z_prev = Z
            Z = _clip_above(Ax + U, L)
            U += Ax - Z
            if np.linalg.norm(Ax - Z) <= stop and np.linalg.norm(Z - Z_prev) <= stop:
                break
        self.iterations = iterations
        return inertial_parameters_of_pseudo_inertia(Z / np.outer(d, d))

    def __repr__(self) -> str:
        return (
            f"ConsistencyProjector(length_scale={self.length_scale:.3g} m, "
            f"condition={self.condition:.3g}, eps={self.eps:g})"
        )


def _scaled_map(r: float) -> np.ndarray:
    """``(16, 10)`` matrix of ``x -> vec(D J(x) D)``, ``D = diag(1/r, 1/r, 1/r, 1)``."""
    d = np.array([1.0 / r] * 3 + [1.0])
    return _DJ * np.outer(d, d).ravel()[:, None]


def _pencil_eigenvalues(M: np.ndarray, W: np.ndarray) -> np.ndarray:
    """Ascending eigenvalues of ``M x = lambda W x`` (``W`` SPD), by Cholesky of ``W``."""
    Lw = np.linalg.cholesky(W)
    Li = np.linalg.inv(Lw)
    S = Li @ M @ Li.T
    return np.linalg.eigvalsh(0.5 * (S + S.T))
