"""Slotine-Li adaptive joint-space control (paper eqs. (5)-(8), Remark 3).

With ``e = q - q_d``, ``qr_dot = v_d - Lambda e``, ``qr_ddot = a_d - Lambda e_dot`` and
``s = v - qr_dot = e_dot + Lambda e``:

``variant="joint"`` (eqs. (6)-(7))::

    tau       = Y(q, v, qr_dot, qr_ddot) a_hat - K_D s   (+ robust term)
    a_hat_dot = -Gamma Y^T s

``variant="remark3"`` (``K_D = lam H_hat``, eq. (16); build it with
:meth:`AdaptiveController.remark3` or ``variant="remark3", lam=...``)::

    Y'        = Y(q, v, qr_dot, qr_ddot - lam s)
    tau       = Y' a_hat = H_hat (qr_ddot - lam s) + C_hat qr_dot + g_hat
    a_hat_dot = -Gamma Y'^T s

With ``Lambda = lam I`` the Remark-3 torque is the paper's
``H_hat (a_d - 2 lam e_dot - lam^2 e) + C_hat qr_dot + g_hat``, computed torque with
critically damped error dynamics. Both laws make
``V = 1/2 s^T H s + 1/2 a_tilde^T Gamma^-1 a_tilde`` (``a_tilde = a_hat - a``) decrease:
``Vdot = -s^T K_D s`` for the joint law and ``Vdot = -lam s^T H s`` (true ``H``) for
Remark 3, because ``H s_dot + C s = Y a_tilde - K_D s`` (resp. ``Y' a_tilde - lam H s``)
and ``dH/dt - 2C`` is skew-symmetric.

Names (one per concept, the same in every layer): ``Lambda`` the matrix gain of ``s``,
``lam`` the scalar of Remark 3, ``Kd`` only ever ``K_D`` (N.m.s/rad), ``Gamma`` the
adaptation gain, ``n_coordinates`` (``m``) the number of adapted coordinates.

A parameterisation ``pi = pi_known + S a`` (all, base or payload parameters) enters as
``tau = Y_full (pi_known + S a_hat) - K_D s`` with the adaptation driven by
``Y_full S``; one regressor call per step.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike

from .._validation import (
    as_broadcast,
    as_choice,
    as_gain_matrix,
    as_mask,
    as_positive_gain,
    as_vector,
    ndim_of,
)
from ..accel import AdaptiveStep, adaptive_step
from ..dynamics.inertial import INERTIAL_SUFFIXES, N_INERTIAL
from ..exceptions import GainError, InvalidInputError
from ..protocol import DynamicsModel
from ._parameters import as_parameterization
from .adaptation import AdaptationLaw, AdaptationOptions, noise_dead_zone
from .base import ControllerBase, StepInputs, check_time
from .robust import SlidingModeTerm

if TYPE_CHECKING:  # the layer below, for annotations only
    from ..parameterization import Parameterization

__all__ = ["AdaptiveController"]

_F64 = np.dtype(np.float64)
_NDARRAY = np.ndarray
_isfinite = math.isfinite
_mul, _sub = np.multiply, np.subtract

_VARIANTS = ("joint", "remark3")


def _dof_labels(model: Any) -> list[str] | None:
    """Joint names of the model's velocity coordinates, for error messages (or None)."""
    for attr in ("dof_names", "joint_names"):
        names = getattr(model, attr, None)
        if names is not None and len(names) == int(model.nv):
            return [str(n) for n in names]
    return None


def _inertial_blocks(param: Any) -> int | None:
    """Return the number of 10-vector inertial blocks of the adapted vector, or None.

    A payload parameterisation is one block; all the parameters of a model whose
    parameter vector is the stacked bodies' 10-vectors (names ``<body>.m, ..., <body>.Izz``
    and no extra columns) are one block per body. Anything else (base parameters, the
    paper's closed-form ``a1..a4``, friction columns) is not made of 10-vectors.
    """
    kind = getattr(param, "kind", "custom")
    m = int(param.n_coordinates)
    if kind == "payload" and m == N_INERTIAL:
        return 1
    if kind != "all" or m == 0 or m % N_INERTIAL:
        return None
    model = param.model
    if not hasattr(model, "extra_columns") or tuple(model.extra_columns):
        return None
    names = list(param.names)
    suffixes = [n.rsplit(".", 1)[-1] for n in names]
    if suffixes != list(INERTIAL_SUFFIXES) * (m // N_INERTIAL):
        return None
    return m // N_INERTIAL


def _diagonal_or_matrix(G: np.ndarray) -> np.ndarray:
    """Return the diagonal of ``G`` if it is diagonal (as a vector), else ``G``."""
    d = np.diag(G).copy()
    return d if np.array_equal(G, np.diag(d)) else G


class AdaptiveController(ControllerBase):
    """Slotine-Li adaptive controller on any model or parameterisation.

    Parameters
    ----------
    parameterization : Parameterization or DynamicsModel
        What is adapted: a :class:`regressor_ctrl.parameterization.Parameterization`
        (all, base or payload parameters), or a bare model (all its parameters).
    Lambda : float or array_like, shape (nv,) or (nv, nv)
        ``Lambda`` of ``s = e_dot + Lambda e`` (1/s), symmetric positive definite.
    Kd : float or array_like or None
        ``K_D`` (N.m.s/rad), symmetric positive definite, scalar, shape ``(nv,)`` or
        ``(nv, nv)``. ``None`` with ``variant="remark3"`` (which has no ``K_D`` of its
        own: it uses ``K_D = lam H_hat``).
    Gamma : float or array_like, shape (m,) or (m, m)
        Adaptation gain, symmetric positive definite.
    a_hat0 : array_like, shape (m,), optional
        Initial estimate; default zeros (the paper's ``a_hat(0) = 0``).
    options : AdaptationOptions, optional
        Dead zone, bounds, sigma-modification, stop-on-sign-change, freezing, sampling,
        physical-consistency projection (payload or all-parameters only).
    robust : SlidingModeTerm, optional
        Robust term ``-eta_i sat(s_i / phi_i)`` added to the torque.
    variant : {"joint", "remark3"}
        The control law (see the module docstring).
    lam : float, optional (keyword-only)
        ``variant="remark3"`` only: the positive scalar ``lam`` (1/s) of
        ``K_D = lam H_hat``. :meth:`remark3` is the named constructor.

    Attributes
    ----------
    a_hat : numpy.ndarray, shape (m,)
        Estimate used at the last step (a copy).
    a_hat_dot : numpy.ndarray, shape (m,)
        Adaptation rate computed at the last step.
    s : numpy.ndarray, shape (nv,)
        Sliding variable at the last step.
    Y : numpy.ndarray, shape (nv, m), or None
        Regressor (adapted columns) of the last step.
    parameter_names : list[str]
        Names of the adapted coordinates.

    Raises
    ------
    GainError, ShapeError, NonFiniteError, InvalidInputError, ModelError
        Bad gains, shapes, options, or an unusable model.

    Examples
    --------
    The paper's controller: ``AdaptiveController(PaperArmModel(), Lambda=[20, 15],
    Kd=2.0, Gamma=0.2)``; its Remark-3 variant:
    ``AdaptiveController.remark3(PaperArmModel(), Lambda=10.0, lam=10.0, Gamma=0.2)``.
    """

    def __init__(
        self,
        parameterization: Parameterization | DynamicsModel,
        Lambda: ArrayLike,
        Kd: ArrayLike | None,
        Gamma: ArrayLike,
        a_hat0: ArrayLike | None = None,
        options: AdaptationOptions | None = None,
        robust: SlidingModeTerm | None = None,
        variant: str = "joint",
        *,
        lam: float | None = None,
    ) -> None:
        as_choice("variant", variant, _VARIANTS)
        self.variant = variant
        self.parameterization = param = as_parameterization(parameterization)
        self.model = param.model
        n = self.nv = int(self.model.nv)
        m = self.n_coordinates = int(param.n_coordinates)
        dofs = _dof_labels(self.model)
        self.Lambda = as_gain_matrix("Lambda", Lambda, n, labels=dofs)
        self.Kd: np.ndarray | None
        if variant == "joint":
            if lam is not None:
                raise GainError(
                    "lam", lam, 'is the scalar of K_D = lam H_hat: only with variant="remark3"'
                )
            self.Kd = as_gain_matrix("Kd", Kd, n, labels=dofs)
            self.lam = 0.0
        else:
            if Kd is not None:
                raise GainError(
                    "Kd",
                    Kd,
                    'must be None with variant="remark3" (K_D = lam H_hat): give the '
                    "scalar as lam=",
                )
            if lam is None:
                raise GainError(
                    "lam", lam, 'is required with variant="remark3" (K_D = lam H_hat, 1/s)'
                )
            self.lam = as_positive_gain("lam", lam)
            self.Kd = None
        if robust is not None:
            if not isinstance(robust, SlidingModeTerm):
                raise InvalidInputError("robust must be a SlidingModeTerm or None")
            robust.check_size(n)
        self.robust = robust
        if options is not None and not isinstance(options, AdaptationOptions):
            raise InvalidInputError(
                f"options must be an AdaptationOptions, got {type(options).__name__}"
            )
        self.options = AdaptationOptions() if options is None else options
        a0 = np.zeros(m) if a_hat0 is None else as_vector("a_hat0", a_hat0, m)
        blocks = None
        if self.options.physical_consistency:
            blocks = _inertial_blocks(param)
            if blocks is None:
                raise InvalidInputError(
                    "AdaptationOptions(physical_consistency=True) needs an adapted vector "
                    "made of 10-vector inertial blocks [m, m c, I]: a payload "
                    "parameterisation, or all the parameters of a RobotModel without extra "
                    f"columns; got a {getattr(param, 'kind', 'custom')!r} parameterisation "
                    f"with {m} parameters"
                )
        if ndim_of(Gamma) == 2:  # name the parameters a bad gain is about
            as_gain_matrix("Gamma", Gamma, m, labels=list(param.names))
        self.law = AdaptationLaw(Gamma, a0, self.options, inertial_blocks=blocks)
        self.Gamma = self.law.Gamma
        self.parameter_names = list(param.names)
        offset = getattr(param, "offset", None)
        self._offset = None if offset is None or not np.any(offset) else np.asarray(offset)
        self.s = np.zeros(n)
        self._L = _diagonal_or_matrix(self.Lambda)
        self._Kd = None if self.Kd is None else _diagonal_or_matrix(self.Kd)
        self._Y: np.ndarray | None = None  # the last step's Y (saturation rule)
        self._masked = False  # the held rate was recomputed with clipped joints' s_i = 0
        self._clip_limit: np.ndarray | None = None  # declared torque limit ("stop")
        self._lean = self._lean_plan()
        self._compiled = self._compiled_plan()

    def _lean_plan(self) -> tuple[Any, ...] | None:
        """Constants of the one-function step of :meth:`__call__` (None: the layered one).

        Only for this class's own law (a subclass that overrides a layer of the step
        keeps the layered step): the model's unchecked regressor kernel where it has one
        (:meth:`RobotModel.regressor_unchecked`), the parameterisation's column layout
        (``column_map`` of :class:`~regressor_ctrl.parameterization.Parameterization`)
        and work vectors for the tracking errors.
        """
        cls = type(self)
        if (
            cls._step is not AdaptiveController._step
            or cls._signals is not AdaptiveController._signals
            or cls._torque is not AdaptiveController._torque
            or cls._check is not ControllerBase._check
        ):
            return None
        param, n = self.parameterization, self.nv
        kernel = getattr(self.model, "regressor_unchecked", None) or self.model.regressor
        # None (S = 1), (rows, block), or else any object's project(Y_full)
        columns = getattr(param, "column_map", param.project)
        L, Kd = self._L, self._Kd
        return (
            (n,),
            kernel,
            columns,
            L if L.ndim == 1 else None,
            None if L.ndim == 1 else L,
            None if Kd is None or Kd.ndim == 2 else Kd,
            None if Kd is None or Kd.ndim == 1 else Kd,
            np.empty(n),
            np.empty(n),
            np.empty(n),
            np.empty(n),
        )

    def _compiled_plan(self) -> AdaptiveStep | None:
        """Return this controller's compiled step (:mod:`regressor_ctrl.accel`), or None.

        On the lean step's ground (this class's own law), when the model runs the
        compiled regressor kernel (:attr:`RobotModel.compiled_kernel`), the adapted
        columns are a selection or a block (not a callable), and the law has none of
        ``bounds``, ``sigma`` or ``physical_consistency`` (their Python law runs then).
        The dead zone, freezing, Euler or trapezoid and every gain shape are covered.
        """
        lean = self._lean
        kernel = getattr(self.model, "compiled_kernel", None)
        law = self.law
        if lean is None or kernel is None or not law.linear_update:
            return None
        _, _, columns, Ld, Lm, Kdd, Kdm, *_ = lean
        if columns is None:
            picked, block = None, None
        elif type(columns) is tuple:
            rows, block = columns
            picked = np.arange(int(self.model.n_params))[rows]
        else:
            return None
        return adaptive_step(
            kernel,
            lambda_diag=Ld,
            lambda_full=Lm,
            kd_diag=Kdd,
            kd_full=Kdm,
            lam=self.lam,
            columns=picked,
            block=block,
            offset=self._offset,
            Gamma=law.Gamma,
            discrete=bool(law.options.discrete),
        )

    def __call__(self, t: float, q: Any, v: Any, q_d: Any, v_d: Any, a_d: Any) -> np.ndarray:
        """One control step at time ``t`` (s): torques ``tau``, shape ``(nv,)`` (N.m).

        The layered step of :class:`ControllerBase` (validate; ``_step``: ``_signals``,
        the law, ``_torque``) written as one function for float64 arrays of the right
        shapes, with the same arithmetic in the same order (bit for bit the same
        numbers, tested): the finiteness probe of
        :func:`~regressor_ctrl.control.base.check_step_inputs`, then the reference
        signals into work vectors, the model's unchecked regressor kernel, and the dot
        products. Anything else (lists, other dtypes or shapes, NaN/inf) takes the
        layered step, which raises the specific error.

        Raises
        ------
        ShapeError, NonFiniteError
            A measurement or desired vector has the wrong shape or holds NaN/inf.
        InvalidInputError
            ``t`` is not a real number, or is earlier than the previous step's (call
            ``reset()``).
        """
        compiled = self._compiled
        if compiled is not None:
            # the compiled step (same operations; None: inputs it does not take); the
            # law's state is read and written here, the one place outside the law
            if type(t) is not float or not _isfinite(t):
                t = check_time(t)
            law = self.law
            t_prev = law._t_prev
            dt = 0.0 if t_prev is None else t - t_prev
            frozen = law.frozen if law._any_frozen else None
            if dt >= 0.0 and (frozen is None or law._diag):
                out = compiled.step(
                    q, v, q_d, v_d, a_d, law.a_hat, law._rate_prev, frozen, law.dead_zone, dt
                )
                if out is not None:
                    tau, s, self._Y, law.a_hat, rate, law._adapting_last = out
                    law._rate_prev = law.a_hat_dot = rate
                    law._t_prev = t
                    self.s = s
                    self._masked = False
                    if self.robust is not None:
                        tau += self.robust(s)
                    return tau
        lean = self._lean
        if (
            lean is None
            or type(q) is not _NDARRAY
            or not (type(q) is type(v) is type(q_d) is type(v_d) is type(a_d))
            or not (q.dtype is v.dtype is q_d.dtype is v_d.dtype is a_d.dtype is _F64)
            or not (q.shape == v.shape == q_d.shape == v_d.shape == a_d.shape == lean[0])
            or not _isfinite(
                sum(q.tolist() + v.tolist() + q_d.tolist() + v_d.tolist() + a_d.tolist())
            )
        ):
            return self._step(check_time(t), self._check(q, v, q_d, v_d, a_d))
        if type(t) is not float or not _isfinite(t):
            t = check_time(t)  # a float, or the error
        _, kernel, columns, Ld, Lm, Kdd, Kdm, e, e_dot, Le, tmp = lean
        # _signals
        _sub(q, q_d, e)
        _sub(v, v_d, e_dot)
        if Ld is not None:
            _mul(Ld, e, Le)
            qr_dot = v_d - Le
            qr_ddot = a_d - _mul(Ld, e_dot, tmp)
        else:
            np.matmul(Lm, e, Le)
            qr_dot = v_d - Le
            qr_ddot = a_d - Lm @ e_dot
        s = e_dot + Le
        if self.lam:
            qr_ddot = qr_ddot - self.lam * s
        Y_full = kernel(q, v, qr_dot, qr_ddot)
        if columns is None:
            Y = Y_full
        elif type(columns) is tuple:
            rows, block = columns
            Y = Y_full[:, rows] if block is None else Y_full[:, rows] @ block
        else:
            Y = columns(Y_full)
        # the law, then _torque
        a_hat = self.law.step(t, s.dot(Y), s)
        self.s = s
        self._Y = Y
        self._masked = False
        tau = Y.dot(a_hat)
        offset = self._offset
        if offset is not None:
            tau += Y_full.dot(offset)
        if Kdd is not None:
            tau -= _mul(Kdd, s, tmp)
        elif Kdm is not None:
            tau -= Kdm.dot(s)
        robust = self.robust
        if robust is not None:
            tau += robust(s)
        return tau

    @classmethod
    def remark3(
        cls,
        parameterization: Parameterization | DynamicsModel,
        Lambda: ArrayLike,
        lam: float,
        Gamma: ArrayLike,
        *,
        a_hat0: ArrayLike | None = None,
        options: AdaptationOptions | None = None,
        robust: SlidingModeTerm | None = None,
    ) -> AdaptiveController:
        """Build the Remark-3 controller, ``K_D = lam H_hat`` (eq. (16), module docstring).

        ``lam`` is a positive scalar (1/s); the other arguments are those of the class.
        """
        return cls(
            parameterization,
            Lambda,
            None,
            Gamma,
            a_hat0=a_hat0,
            options=options,
            robust=robust,
            variant="remark3",
            lam=lam,
        )

    # --- state ------------------------------------------------------------------------
    @property
    def compiled_step(self) -> bool:
        """Whether the steps run in the compiled kernel (:mod:`regressor_ctrl.accel`).

        True when the model has the compiled regressor kernel and this controller is on
        its ground (see :meth:`_compiled_plan`); the torques agree with the Python step to
        rounding (``tests/test_accel.py``).
        """
        return self._compiled is not None

    @property
    def a_hat(self) -> np.ndarray:
        """Current estimate, shape ``(m,)`` (a copy)."""
        return self.law.a_hat.copy()

    @property
    def a_hat_dot(self) -> np.ndarray:
        """Adaptation rate at the last step, shape ``(m,)``."""
        return self.law.a_hat_dot.copy()

    @property
    def Y(self) -> np.ndarray | None:
        """Regressor of the last step, ``Y(q, v, qr_dot, qr_ddot) S``, shape ``(nv, m)``.

        The adapted columns only (``S`` of the parameterisation; a copy), the matrix of
        ``a_hat_dot = -Gamma Y^T s``; ``None`` before the first step and after
        :meth:`reset`.
        """
        return None if self._Y is None else self._Y.copy()

    def set_a_hat(self, a_hat: Any) -> None:
        """Overwrite the estimate (shape ``(m,)``, finite); the next step adapts from it.

        Used by a control loop's safety layer to hold the estimate inside its bounds
        (:class:`regressor_ctrl.loop.SafetyLimits`); the held sample and rates are kept.
        """
        self.law.a_hat = as_vector("a_hat", a_hat, self.n_coordinates).copy()

    def reset(self) -> None:
        """Back to ``a_hat0`` and the options' frozen mask; forget the held sample."""
        self.law.reset()
        self.s = np.zeros(self.nv)
        self._Y = None
        self._masked = False

    def freeze(self, mask: ArrayLike = True) -> None:
        """Freeze all estimates (``True``) or those where ``mask`` (shape ``(m,)``) is true."""
        self.law.set_frozen(self.law.frozen | as_mask("mask", mask, self.n_coordinates))

    def unfreeze(self) -> None:
        """Resume adapting every estimate (from the next sample on)."""
        self.law.set_frozen(False)

    # --- what the sensors and actuators do (robust adaptation) -----------------------
    def _position_noise_gain(self) -> np.ndarray:
        """``L`` of ``s = e_dot + L e`` through which encoder errors enter ``s``."""
        return self.Lambda

    @property
    def dead_zone(self) -> float:
        """Dead zone in force (rad/s): fixed, or sized from the declared noise."""
        return self.law.dead_zone

    def declare_imperfections(
        self,
        *,
        velocity_noise_std: ArrayLike | None = None,
        encoder_resolution: ArrayLike | None = None,
        torque_limit: ArrayLike | None = None,
    ) -> None:
        """Tell the adaptation what the sensors and actuators do (SI units, per joint).

        With ``AdaptationOptions(dead_zone="auto")`` (the default) the dead zone becomes
        :func:`~regressor_ctrl.control.adaptation.noise_dead_zone` of ``Lambda`` and the
        noise (0 when both are ``None``); with ``saturation="stop"`` (the default) the
        torque limit enables the no-update-on-clipped-joints rule (the applied torque
        comes through :meth:`observe_applied_torque`). Each call replaces the previous
        declaration. :func:`~regressor_ctrl.simulation.simulate` calls it with its
        :class:`~regressor_ctrl.simulation.Imperfections`; on hardware call it once.

        Parameters
        ----------
        velocity_noise_std : float or array_like, shape (nv,), optional
            Standard deviation of the velocity measurement (rad/s), ``>= 0``.
        encoder_resolution : float or array_like, shape (nv,), optional
            Position quantization step (rad), ``> 0``.
        torque_limit : float or array_like, shape (nv,), optional
            ``|tau_applied_i| <= torque_limit_i`` (N.m), ``> 0`` (``inf`` for a joint
            without one, as :meth:`~regressor_ctrl.loop.SafetyLimits.from_model` gives:
            ``declare_imperfections(torque_limit=limits.array("torque_limit"))`` for the
            clipping of a :class:`~regressor_ctrl.loop.ControlLoop`).
        """
        n = self.nv
        sigma = (
            None
            if velocity_noise_std is None
            else as_broadcast("velocity_noise_std", velocity_noise_std, n, non_negative=True)
        )
        step = (
            None
            if encoder_resolution is None
            else as_broadcast("encoder_resolution", encoder_resolution, n, positive=True)
        )
        limit = (
            None
            if torque_limit is None
            else as_broadcast(
                "torque_limit", torque_limit, n, positive=True, finite=False,
                note="inf for no limit",
            )
        )  # fmt: skip
        self.law.set_dead_zone(noise_dead_zone(self._position_noise_gain(), sigma, step))
        stop = self.options.saturation == "stop" and limit is not None
        self._clip_limit = limit if stop else None

    def observe_applied_torque(self, tau: np.ndarray) -> None:
        """Take the torque applied over the period after the last step (N.m, ``(nv,)``).

        With a declared torque limit and ``saturation="stop"``: where ``|tau_i|`` is at
        the limit (clipped), the held update of the last sample is recomputed with
        ``s_i = 0`` (the loop hook of :mod:`regressor_ctrl.loop.hooks`; nothing
        otherwise). Each report of a period replaces the previous one: a report without a
        clipped joint after one with restores the full update ``Y^T s``.
        """
        clipped = self._clipped_joints(tau)
        if clipped is None or self._Y is None:
            return
        if clipped.any():
            self.law.replace_rate(self._Y.T @ np.where(clipped, 0.0, self.s))
            self._masked = True
        elif self._masked:
            self.law.replace_rate(self._Y.T @ self.s)
            self._masked = False

    def _clipped_joints(self, tau: np.ndarray) -> np.ndarray | None:
        """Mask ``|tau_i| >= torque_limit_i`` of the last step (shape ``(nv,)``), or None.

        None without a declared limit, with ``saturation="ignore"``, or before the first
        step: the saturation rule has nothing to do.
        """
        limit = self._clip_limit
        if limit is None or self._Y is None:
            return None
        clipped: np.ndarray = np.abs(tau) >= limit
        return clipped

    # --- the law ----------------------------------------------------------------------
    def _signals(self, x: StepInputs) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Return ``(Y_full, Y, s)`` for validated inputs (one regressor call)."""
        q, v, q_d, v_d, a_d = x
        L = self._L
        e = q - q_d
        e_dot = v - v_d
        Le = L * e if L.ndim == 1 else L @ e  # diagonal gains as vectors (hot path)
        qr_dot = v_d - Le
        qr_ddot = a_d - (L * e_dot if L.ndim == 1 else L @ e_dot)
        s = e_dot + Le
        if self.lam:
            qr_ddot = qr_ddot - self.lam * s
        Y_full = self.model.regressor(q, v, qr_dot, qr_ddot)
        return Y_full, self.parameterization.project(Y_full), s

    def _torque(
        self, Y_full: np.ndarray, Y: np.ndarray, s: np.ndarray, a_hat: np.ndarray
    ) -> np.ndarray:
        tau = Y @ a_hat
        if self._offset is not None:
            tau = tau + Y_full @ self._offset
        Kd = self._Kd
        if Kd is not None:
            tau = tau - (Kd * s if Kd.ndim == 1 else Kd @ s)
        if self.robust is not None:
            tau = tau + self.robust(s)
        return tau

    def _step(self, t: float, x: StepInputs) -> np.ndarray:
        """Return ``Y a_hat - K_D s`` (+ robust term), shape ``(nv,)`` (N.m).

        ``a_hat`` is first updated to this sample (see
        :class:`regressor_ctrl.control.adaptation.AdaptationLaw`).
        """
        Y_full, Y, s = self._signals(x)
        a_hat = self.law.step(t, Y.T @ s, s)
        self.s = s
        self._Y = Y
        self._masked = False
        return self._torque(Y_full, Y, s, a_hat)

    def continuous_law(
        self,
        q: np.ndarray,
        v: np.ndarray,
        q_d: np.ndarray,
        v_d: np.ndarray,
        a_d: np.ndarray,
        a_hat: np.ndarray,
    ) -> tuple[np.ndarray, np.ndarray]:
        """Continuous-time law at an explicit estimate: ``(tau, a_hat_dot)``.

        Stateless (does not touch :attr:`a_hat`): the right-hand side for integrating the
        closed loop with ``a_hat`` as a state, e.g. to check the Lyapunov function.
        Shapes ``(nv,)`` and ``(m,)``.
        """
        x = self._check(q, v, q_d, v_d, a_d)
        a_hat = as_vector("a_hat", a_hat, self.n_coordinates)
        Y_full, Y, s = self._signals(x)
        return self._torque(Y_full, Y, s, a_hat), self.law.rate(a_hat, Y.T @ s, s)

    def __repr__(self) -> str:
        kind = getattr(self.parameterization, "kind", "custom")
        return (
            f"AdaptiveController(variant={self.variant!r}, parameters={kind!r}, "
            f"nv={self.nv}, m={self.n_coordinates})"
        )
