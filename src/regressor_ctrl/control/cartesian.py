"""Slotine-Li adaptive control with a Cartesian reference (paper, implementation aspects).

For a named frame with position ``x = p(q)`` (world axes, the components in ``axes``,
shape ``(r,)``), Jacobian ``J = dp/dq`` (``(r, nv)``) and the desired ``x_d``, ``xd_dot``,
``xd_ddot`` (shape ``(r,)``), with ``e_x = x - x_d``::

    w       = xd_dot - Lambda_x e_x                   (r,)  desired task velocity
    w_dot   = xd_ddot - Lambda_x (J v - xd_dot)       (r,)  its time derivative
    qr_dot  = J^+ w + (I - J^+ J) z                   (nv,) z = -K_0 (q - q_null)
    s       = v - qr_dot

and the same Slotine-Li law as in joint space,
``tau = Y(q, v, qr_dot, qr_ddot) a_hat - K_D s``, ``a_hat_dot = -Gamma Y^T s``, where
``qr_ddot`` is the exact time derivative of ``qr_dot`` (the Lyapunov argument needs it).
When ``s -> 0``, ``J v -> J qr_dot = w``, i.e. ``e_x_dot + Lambda_x e_x -> 0``.

Derivation of ``qr_ddot`` (``J`` of full row rank, ``J^+ = J^T M^-1``, ``M = J J^T``).
Write ``qr_dot = z + J^T mu`` with ``M mu = w - J z`` (this equals the form above). Then::

    qr_ddot = z_dot + Jdot^T mu + J^T mu_dot,
    M mu_dot = w_dot - Jdot z - J z_dot - Jdot J^T mu - J Jdot^T mu,

(from ``d/dt (M mu) = Mdot mu + M mu_dot`` and ``Mdot = Jdot J^T + J Jdot^T``), with
``z_dot = -K_0 v``. For a square ``J`` (``r == nv``) ``qr_dot = J^-1 w`` and the formula
reduces to ``qr_ddot = J^-1 (w_dot - Jdot qr_dot)`` (i.e. ``d(J^-1)/dt = -J^-1 Jdot J^-1``).

``Jdot u`` for any ``u`` comes from the model's ``frame_jacobian_dot_v(q, v)``
(``= Jdot(q, v) v = h(v, v)`` with ``h`` the symmetric bilinear form of the second
derivatives of ``p``) by polarisation: ``Jdot(q, v) u = h(v, u) =
[h(v + u, v + u) - h(v - u, v - u)] / 4``: two calls. The redundant case also needs
``Jdot^T mu``, i.e. the whole ``Jdot``, built column by column (``2 nv`` calls). A model
that offers ``frame_jacobian_dot(q, v, frame)`` (shape ``(3, nv)``; ``RobotModel`` and
``ClosedChainModel`` do) gives ``Jdot`` in one call, used in both cases.

Only the frame's position is controlled (no orientation); ``J`` must keep full row rank
along the motion (away from singularities), otherwise :class:`SingularJacobianError`.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike

from .._validation import as_gain_matrix, as_vector
from ..exceptions import InvalidInputError, ModelError, ShapeError, SingularJacobianError
from ..protocol import DynamicsModel, KinematicModel, implements
from .adaptation import AdaptationOptions
from .adaptive import AdaptiveController
from .base import StepInputs, check_step_inputs
from .robust import SlidingModeTerm

if TYPE_CHECKING:  # the layer below, for annotations only
    from ..parameterization import Parameterization

__all__ = ["CartesianAdaptiveController"]

_DESIRED = ("x_d", "xd_dot", "xd_ddot")


class CartesianAdaptiveController(AdaptiveController):
    """Adaptive controller tracking a frame position (see the module docstring).

    Parameters
    ----------
    parameterization : Parameterization or DynamicsModel
        As for :class:`AdaptiveController`; the model must also satisfy
        :class:`regressor_ctrl.protocol.KinematicModel`.
    frame : str
        Name of the controlled frame.
    Lambda_x : float or array_like, shape (r,) or (r, r)
        Task-space gain ``Lambda_x`` (1/s), symmetric positive definite.
    Kd : float or array_like or None
        ``K_D`` in joint space (N.m.s/rad), SPD; ``None`` with ``variant="remark3"``.
    Gamma : float or array_like, shape (m,) or (m, m)
        Adaptation gain, symmetric positive definite.
    axes : sequence of int
        Which world components of the frame position are controlled (default all three;
        ``(0, 1)`` for a planar arm in the x-y plane). ``r = len(axes) <= nv``.
    null_space_gain : float or array_like, shape (nv,) or (nv, nv), optional
        ``K_0`` (1/s, SPD) of the null-space term ``z = -K_0 (q - q_null)`` for a
        redundant arm (``r < nv``); default no null-space motion (``z = 0``).
    q_null : array_like, shape (nv,), optional
        Posture the null-space term attracts to; default the model's
        ``neutral_configuration()`` if it has one, else zeros.
    a_hat0, options, robust, variant, lam
        As for :class:`AdaptiveController` (``lam``: the scalar of ``K_D = lam H_hat``
        with ``variant="remark3"``). All parameters after ``Gamma`` are keyword-only.

    Notes
    -----
    ``__call__(t, q, v, x_d, xd_dot, xd_ddot)`` takes the desired frame position (m),
    velocity (m/s) and acceleration (m/s^2) in world axes, each of shape ``(3,)`` (the
    full world vector, whatever ``axes``: the controller selects the ``axes`` components
    itself, so :func:`regressor_ctrl.simulation.simulate` with a 3-D Cartesian trajectory
    drives a planar task directly) or all three of shape ``(r,)`` (the ``axes``
    components only). The same holds for :meth:`reference`.

    Raises
    ------
    ModelError
        The model has no kinematics (:class:`KinematicModel`).
    UnknownNameError
        ``frame`` is not in the model.
    GainError, ShapeError, InvalidInputError
        Bad gains, axes or shapes.
    """

    def __init__(
        self,
        parameterization: Parameterization | DynamicsModel,
        frame: str,
        Lambda_x: ArrayLike,
        Kd: ArrayLike | None,
        Gamma: ArrayLike,
        *,
        axes: Sequence[int] = (0, 1, 2),
        null_space_gain: ArrayLike | None = None,
        q_null: ArrayLike | None = None,
        a_hat0: ArrayLike | None = None,
        options: AdaptationOptions | None = None,
        robust: SlidingModeTerm | None = None,
        variant: str = "joint",
        lam: float | None = None,
    ) -> None:
        super().__init__(
            parameterization,
            Lambda=1.0,
            Kd=Kd,
            Gamma=Gamma,
            a_hat0=a_hat0,
            options=options,
            robust=robust,
            variant=variant,
            lam=lam,
        )
        self.Lambda = None  # type: ignore[assignment]  # no joint-space Lambda here
        model = self.model
        if not implements(model, KinematicModel):
            raise ModelError(
                f"{type(model).__name__} has no frame kinematics (frame_position, "
                "frame_jacobian, frame_jacobian_dot_v): it cannot do Cartesian control"
            )
        self.frame = str(frame)
        try:
            axes_arr = np.asarray(axes)
        except ValueError:  # a ragged list
            axes_arr = np.zeros(0)
        if (
            axes_arr.ndim != 1
            or axes_arr.size == 0
            or not np.issubdtype(axes_arr.dtype, np.integer)
            or np.any((axes_arr < 0) | (axes_arr > 2))
            or np.unique(axes_arr).size != axes_arr.size
        ):
            raise InvalidInputError(
                f"axes must be distinct indices among 0, 1, 2; got {axes!r}"
            )
        self.axes = axes_arr.astype(int)
        self.r = r = int(self.axes.size)
        n = self.nv
        if r > n:
            raise ShapeError(
                "axes", (f"<= {n}",), (r,), hint=f"a {n}-DoF arm controls at most {n} axes"
            )
        self.Lambda_x = as_gain_matrix("Lambda_x", Lambda_x, r)
        if q_null is None:
            neutral = getattr(model, "neutral_configuration", None)
            q_null = neutral() if callable(neutral) else np.zeros(n)
        self.q_null = as_vector("q_null", q_null, n)
        if null_space_gain is None:
            self.K0 = None
        else:
            if r == n:
                raise InvalidInputError(
                    "null_space_gain needs a redundant arm (fewer axes than joints)"
                )
            self.K0 = as_gain_matrix("null_space_gain", null_space_gain, n)
        # Fails early with UnknownNameError for a wrong frame name.
        model.frame_position(self.q_null, self.frame)
        jd = getattr(model, "frame_jacobian_dot", None)
        self._jdot_matrix = jd if callable(jd) else None

    # --- the Cartesian reference -----------------------------------------------------
    def _check(self, q: Any, v: Any, x_d: Any, xd_dot: Any, xd_ddot: Any) -> StepInputs:
        if self.r < 3 and np.shape(x_d) == np.shape(xd_dot) == np.shape(xd_ddot) == (3,):
            # full world-axis vectors (e.g. the simulator's 3-D Cartesian trajectories):
            # use their ``axes`` components. Mixed (3,)/(r,) shapes are an error.
            ax = self.axes
            x_d, xd_dot, xd_ddot = (np.asarray(x)[ax] for x in (x_d, xd_dot, xd_ddot))
        return check_step_inputs(
            self.nv, q, v, x_d, xd_dot, xd_ddot, desired=_DESIRED, m=self.r
        )

    def _jdot_times(self, q: np.ndarray, v: np.ndarray, u: np.ndarray) -> np.ndarray:
        """``Jdot(q, v) u`` by polarisation of ``frame_jacobian_dot_v``, shape ``(r,)``."""
        jdv = self.model.frame_jacobian_dot_v
        return 0.25 * (jdv(q, v + u, self.frame) - jdv(q, v - u, self.frame))[self.axes]

    def _jdot(self, q: np.ndarray, v: np.ndarray) -> np.ndarray:
        """Return the whole ``Jdot(q, v)``, shape ``(r, nv)``."""
        if self._jdot_matrix is not None:
            return np.asarray(self._jdot_matrix(q, v, self.frame))[self.axes]
        eye = np.eye(self.nv)
        return np.column_stack([self._jdot_times(q, v, eye[k]) for k in range(self.nv)])

    def _check_rank(self, J: np.ndarray, q: np.ndarray) -> None:
        sv = np.linalg.svd(J, compute_uv=False)
        if not sv[-1] > 1e-12 * sv[0]:
            cond = sv[0] / sv[-1] if sv[-1] > 0 else np.inf
            raise SingularJacobianError(q, self.frame, float(cond))

    def task_position(self, q: Any) -> np.ndarray:
        """Return the controlled components ``x = p(q)[axes]`` of the frame position (m)."""
        q = as_vector("q", q, self.nv)
        return np.asarray(self.model.frame_position(q, self.frame))[self.axes]

    def reference(
        self, q: Any, v: Any, x_d: Any, xd_dot: Any, xd_ddot: Any
    ) -> tuple[np.ndarray, np.ndarray]:
        """Joint reference ``(qr_dot, qr_ddot)`` from the Cartesian target, each ``(nv,)``.

        See the module docstring for the formulas. Inputs as for ``__call__``.

        Raises
        ------
        SingularJacobianError
            ``J`` has a condition number above 1e12 at ``q``.
        """
        return self._reference(*self._check(q, v, x_d, xd_dot, xd_ddot))

    def _reference(
        self,
        q: np.ndarray,
        v: np.ndarray,
        x_d: np.ndarray,
        xd_dot: np.ndarray,
        xd_ddot: np.ndarray,
    ) -> tuple[np.ndarray, np.ndarray]:
        model, frame, ax = self.model, self.frame, self.axes
        x = np.asarray(model.frame_position(q, frame))[ax]
        J = np.asarray(model.frame_jacobian(q, frame))[ax]
        Lx = self.Lambda_x
        w = xd_dot - Lx @ (x - x_d)
        w_dot = xd_ddot - Lx @ (J @ v - xd_dot)
        self._check_rank(J, q)
        if self.r == self.nv:
            qr_dot = np.linalg.solve(J, w)
            if self._jdot_matrix is not None:
                jdot_qr = self._jdot(q, v) @ qr_dot
            else:
                jdot_qr = self._jdot_times(q, v, qr_dot)
            qr_ddot = np.linalg.solve(J, w_dot - jdot_qr)
            return qr_dot, qr_ddot
        if self.K0 is None:
            z = z_dot = np.zeros(self.nv)
        else:
            z = -(self.K0 @ (q - self.q_null))
            z_dot = -(self.K0 @ v)
        M = J @ J.T
        mu = np.linalg.solve(M, w - J @ z)
        Jdot = self._jdot(q, v)
        Jt_mu = J.T @ mu
        Jdot_t_mu = Jdot.T @ mu
        rhs = w_dot - Jdot @ z - J @ z_dot - Jdot @ Jt_mu - J @ Jdot_t_mu
        mu_dot = np.linalg.solve(M, rhs)
        return z + Jt_mu, z_dot + Jdot_t_mu + J.T @ mu_dot

    def _position_noise_gain(self) -> np.ndarray:
        """``(||Lambda_x||_2 + ||K_0||_2) I``: bounds how encoder errors enter ``s``.

        A joint error ``n_q`` moves ``s = v - qr_dot`` by ``J^+ Lambda_x J n_q`` (plus
        ``(1 - J^+ J) K_0 n_q`` with a null-space gain), of norm at most this gain times
        ``||n_q||`` (exact for a square ``J`` and ``Lambda_x = lam I``).
        """
        gain = float(np.linalg.norm(self.Lambda_x, 2))
        if self.K0 is not None:
            gain += float(np.linalg.norm(self.K0, 2))
        return gain * np.eye(self.nv)

    def _signals(self, x: StepInputs) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Return ``(Y_full, Y, s)`` from the Cartesian ``qr_dot, qr_ddot`` (one regressor)."""
        q, v = x.q, x.v
        qr_dot, qr_ddot = self._reference(*x)
        s = v - qr_dot
        if self.lam:
            qr_ddot = qr_ddot - self.lam * s
        Y_full = self.model.regressor(q, v, qr_dot, qr_ddot)
        return Y_full, self.parameterization.project(Y_full), s

    def __repr__(self) -> str:
        return (
            f"CartesianAdaptiveController(frame={self.frame!r}, axes={self.axes.tolist()}, "
            f"nv={self.nv}, m={self.n_coordinates})"
        )
