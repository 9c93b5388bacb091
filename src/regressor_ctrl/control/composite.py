r"""Composite (tracking + prediction-error) adaptation, Slotine & Li (Automatica 25(4), 1989).

The paper's law adapts on the tracking error alone, ``a_hat_dot = -Gamma Y^T s``. The
composite law adds the error of a *prediction* of the torque from the same parameters:

.. math::  \dot{\hat a} = -P\,(Y^T s + W^T R\, e), \qquad e = W \hat a - y,

where ``W a = y`` is a filtered, acceleration-free identity that holds for the true
parameters ``a`` (:class:`PredictionErrorFilter`). With ``a_tilde = a_hat - a`` it is
``e = W a_tilde`` and, along the closed loop of the joint law ``tau = Y a_hat - K_D s``,
the Lyapunov function ``V = 1/2 s^T H s + 1/2 a_tilde^T P^-1 a_tilde`` has

.. math::  \dot V = -s^T K_D s - e^T R e
           + \tfrac12 \tilde a^T \tfrac{d}{dt}(P^{-1})\, \tilde a .

Gains (``gain=``):

- ``"constant"``: ``P = Gamma``, ``dV/dt = -s^T K_D s - e^T R e``;
- ``"bgf"``: least squares with bounded-gain forgetting,
  ``d/dt P^-1 = -lambda(t) P^-1 + W^T R W``, ``lambda(t) = lambda_0 (1 - ||P||_2 / k_0)``
  (``P(0) = Gamma``, ``||Gamma||_2 <= k_0``), so ``||P|| <= k_0`` for all time and
  ``dV/dt = -s^T K_D s - 1/2 e^T R e - lambda/2 a_tilde^T P^-1 a_tilde``.

Sampled implementation (period ``dt_k`` between calls, like
:class:`~regressor_ctrl.control.adaptation.AdaptationLaw`): the tracking term is explicit
(the paper's one-sample lag), the prediction term implicit (a proximal step, stable for
any ``dt`` and any ``P W^T R W``):

.. math::  (P_k^{-1} + dt\, W^T R W)\,\hat a_k
           = P_k^{-1} \hat a_{k-1} - dt\,(Y^T s - W^T R y)

with ``Y, s, W, y`` of sample ``k-1`` and ``P_k^{-1} = e^{-\lambda dt} P_{k-1}^{-1} +
dt W^T R W`` (exact forgetting, positive definite at any step).

Which torque drives the prediction (``torque=``): ``y`` filters the torque that acted on
the arm. ``"commanded"`` uses the controller's own output (no sensor needed); it is
right when the actuators deliver what is commanded (no saturation, no delay, calibrated
gain). ``"applied"`` uses the torque the simulator (or a torque sensor, or a model of the
drive: saturation, delay) reports through :meth:`CompositeAdaptiveController.observe_torque`
(:func:`~regressor_ctrl.simulation.simulate` does it by the loop hook
``observe_applied_torque``);
it is right whenever the two differ: with a saturated or delayed actuator, the commanded
torque makes ``W a = y`` false and biases the estimates (``tests`` show both).

Robust by default, like :class:`~regressor_ctrl.control.AdaptiveController` (``options``,
an :class:`~regressor_ctrl.control.adaptation.AdaptationOptions` of which only
``dead_zone`` and ``saturation`` apply; ``AdaptationOptions.plain()`` is the published
law). With the noise declared (``declare_imperfections``, which
:func:`~regressor_ctrl.simulation.simulate` calls):

- the tracking term ``Y^T s`` is zero while ``||s|| <= delta`` (the tracking law's band,
  :func:`~regressor_ctrl.control.adaptation.noise_dead_zone`);
- the prediction term ``W^T R e`` is zero while ``||e||_R <= delta_e(q)``, its own noise
  floor (:meth:`CompositeAdaptiveController.prediction_floor`, ``dead_zone="auto"`` only):
  measured noise in ``W`` is a leak ``E[N^T R N] a_hat`` toward zero, which at a set
  point forgets the estimates;
- with a declared torque limit (``saturation="stop"``) a clipped sample's tracking term
  uses ``s_i = 0`` on the clipped joints.

Derivations and measurements: ``docs/robust_adaptation.md``, "Composite and natural laws".
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from typing import Any, cast

import numpy as np

from .._validation import as_gain_matrix, as_int, as_scalar, as_vector
from ..dynamics.momentum import dissipation_regressor, energy_regressors, momentum_pair
from ..exceptions import GainError, InvalidInputError, ModelError
from .adaptation import AdaptationOptions, noise_dead_zone
from .adaptive import AdaptiveController
from .base import StepInputs

__all__ = [
    "ROBUST_RULES",
    "SOURCES",
    "CompositeAdaptiveController",
    "PredictionErrorFilter",
    "check_robust_options",
]

#: Prediction-error sources of :class:`PredictionErrorFilter`.
SOURCES = ("momentum", "energy", "torque")
_GAINS = ("constant", "bgf")
_TORQUES = ("commanded", "applied")


class PredictionErrorFilter:
    r"""Filtered regressor ``W`` and target ``y`` with ``W a = y`` (no acceleration).

    The filter is ``lambda_f / (s + lambda_f)`` (``[x]_f`` below), run on the samples the
    controller sees. For the adapted coordinates ``a`` of a parameterisation
    ``pi = pi_known + S a``, every full-parameter row ``X pi`` splits as ``X S a + X
    pi_known``; the known part moves to ``y``.

    ``source="momentum"`` (``nv`` rows): with ``p = H v`` and ``p_dot = tau + Y_L pi``
    (:mod:`regressor_ctrl.dynamics.momentum`),
    ``[p_dot]_f = lambda_f (p - [p]_f)`` (filter state started at ``[p]_f(0) = p(0)``), so

    .. math:: W = \lambda_f (Y_p - [Y_p]_f) - [Y_L]_f, \qquad y = [\tau]_f .

    ``source="energy"`` (1 row): ``d/dt (T + U) = v^T tau - v^T f(v)``, so with the
    energy row ``E = t + u`` and the friction-power row ``d``,
    ``W = lambda_f (E - [E]_f) + [d]_f``, ``y = [v^T tau]_f``.

    ``source="torque"`` (``nv`` rows): the filtered plain dynamics
    ``W = [Y(q, v, v, a_fd)]_f``, ``y = [tau]_f`` with the acceleration ``a_fd`` a backward
    difference of the measured velocity. It is what a finite-difference implementation
    does and is *not* exact: the exact acceleration-free form of the filtered plain
    dynamics is the momentum source (``[H a + C v + g]_f = [p_dot - C^T v + g]_f``).

    Discretisation: the regressor signals are taken as linear between samples
    (first-order hold, exact for such inputs:
    ``z_k = alpha z_{k-1} + (1 - alpha) x_{k-1} + c (x_k - x_{k-1})``, ``alpha = e^{-lambda_f
    dt}``, ``c = 1 - (1 - alpha) / (lambda_f dt)``); the torque is held over the period (the
    zero-order hold of the actuators, exact: ``c = 0``). The residual ``W a - y`` is then
    of second order in ``dt`` on a smooth motion.

    Parameters
    ----------
    parameterization : Parameterization
        What is adapted (``project``, ``offset``, ``model``).
    source : {"momentum", "energy", "torque"}
    bandwidth : float
        ``lambda_f`` (rad/s), > 0.
    """

    def __init__(self, parameterization: Any, source: str, bandwidth: float) -> None:
        if source not in SOURCES:
            raise InvalidInputError(f"source must be one of {SOURCES}, got {source!r}")
        self.param = parameterization
        self.model = parameterization.model
        self.source = source
        self.bandwidth = as_scalar("bandwidth", bandwidth, positive=True, unit="rad/s")
        self.n_rows = 1 if source == "energy" else int(self.model.nv)
        offset = getattr(parameterization, "offset", None)
        self._offset = None if offset is None or not np.any(offset) else np.asarray(offset)
        if source == "energy" and not (
            hasattr(self.model, "potential_energy_regressor")
            or hasattr(self.model, "pinocchio_model")
        ):
            raise ModelError(
                f"source='energy' needs the potential energy of {type(self.model).__name__}: "
                "give the model a method potential_energy_regressor(q) -> (n_params,) with "
                "dU/dq = g(q), or use source='momentum'"
            )
        self.reset()

    def reset(self) -> None:
        """Forget every filter state (the next :meth:`update` starts the filters)."""
        self._prev: tuple | None = None
        self.W = np.zeros((self.n_rows, len(self.param.names)))
        self.y = np.zeros(self.n_rows)

    # columns [S | pi_known]: a full-parameter row block X becomes [X S, X pi_known]
    def _cols(self, X: np.ndarray) -> np.ndarray:
        A = self.param.project(X)
        b = np.zeros(X.shape[0]) if self._offset is None else X @ self._offset
        return np.column_stack([A, b])

    def _signals(self, q: np.ndarray, v: np.ndarray, v_prev: np.ndarray | None, dt: float):
        """Raw (unfiltered) signals at this sample: (differentiated, filtered-only)."""
        model = self.model
        if self.source == "momentum":
            Y_p, Y_L = momentum_pair(model, q, v)
            return self._cols(Y_p), self._cols(Y_L)
        if self.source == "energy":
            t, u = energy_regressors(model, q, v)
            d = dissipation_regressor(model, q, v)
            return self._cols((t + u)[None, :]), self._cols(-d[None, :])
        a_fd = np.zeros_like(v) if v_prev is None or dt <= 0 else (v - v_prev) / dt
        Y = model.regressor(q, v, v, a_fd)
        return None, self._cols(-Y)  # W = -[-Y]_f, below

    def update(
        self, t: float, q: np.ndarray, v: np.ndarray, tau_prev: np.ndarray | None
    ) -> tuple[np.ndarray, np.ndarray]:
        """Advance the filters to sample time ``t``; return ``(W, y)``, shapes (r, m), (r,).

        ``tau_prev`` is the torque that acted over the last period (``None`` at the first
        sample).
        """
        lam = self.bandwidth
        if self._prev is None:
            D, F = self._signals(q, v, None, 0.0)
            Df = None if D is None else D.copy()  # [x]_f(0) = x(0): W(0) = 0
            Ff = np.zeros_like(F)
            yf = np.zeros(self.n_rows)
        else:
            t0, v0, D0, F0, Df, Ff, yf, _ = self._prev
            dt = t - t0
            D, F = self._signals(q, v, v0, dt)
            if dt > 0:
                alpha = math.exp(-lam * dt)
                c = 1.0 - (1.0 - alpha) / (lam * dt) if lam * dt > 1e-8 else 0.5 * lam * dt
                if D is not None:
                    Df = alpha * Df + (1.0 - alpha) * D0 + c * (D - D0)
                if self.source == "torque":  # the peer's form: sampled values, ZOH
                    Ff = alpha * Ff + (1.0 - alpha) * F
                else:
                    Ff = alpha * Ff + (1.0 - alpha) * F0 + c * (F - F0)
                tau = np.zeros(int(self.model.nv)) if tau_prev is None else tau_prev
                if self.source == "energy":  # v^T tau with tau held: linear in v's FOH
                    y0, y1 = float(v0 @ tau), float(v @ tau)
                    yf = alpha * yf + (1.0 - alpha) * y0 + c * (y1 - y0)
                else:
                    yf = alpha * yf + (1.0 - alpha) * tau
        Wfull = -Ff if self.source == "torque" else lam * (D - Df) - Ff
        self.W = Wfull[:, :-1]
        self.y = yf - Wfull[:, -1]
        self._prev = (t, v.copy(), D, F, Df, Ff, yf, None)
        return self.W, self.y


#: The fields of :class:`~regressor_ctrl.control.adaptation.AdaptationOptions` that the
#: composite and natural laws honour (their update is their own; the other options belong
#: to :class:`~regressor_ctrl.control.adaptation.AdaptationLaw`).
ROBUST_RULES: tuple[str, ...] = ("dead_zone", "saturation")


def check_robust_options(options: Any, law: str) -> None:
    """Refuse options beyond the robust rules for ``law`` (a class name).

    Raises
    ------
    InvalidInputError
        ``options`` sets a field other than :data:`ROBUST_RULES` (bounds, sigma,
        freezing, continuous-time sampling, physical consistency, ...).
    """
    if not isinstance(options, AdaptationOptions):
        return  # AdaptiveController names the wrong type
    extra = [f for f in options.modified_fields() if f not in ROBUST_RULES]
    if extra:
        verb, it = ("belongs", "it") if len(extra) == 1 else ("belong", "them")
        raise InvalidInputError(
            f"{law} honours only the dead_zone and saturation of AdaptationOptions (its "
            f"update is its own); {', '.join(extra)} {verb} to the tracking law "
            f"(AdaptiveController): drop {it}"
        )


class AppliedTorqueObserver(ABC):
    """The torque hooks, robust rules and refusal of freezing of the prediction-error laws.

    The host class (an :class:`~regressor_ctrl.control.AdaptiveController`) sets ``nv``,
    ``torque_source`` (``"applied"`` or ``"commanded"``), ``_tau_prev``,
    ``_tau_observed``, and after each step ``s``, ``_Y`` (the sample's ``Y``) and
    ``_masked = False``; it defines the abstract ``_skip_clipped`` and
    ``_prediction_filter``. The dead zone is ``law.adapting`` of the
    :class:`~regressor_ctrl.control.adaptation.AdaptationLaw` the base class builds (sized
    by the inherited ``declare_imperfections``), the clipped joints are
    ``_clipped_joints`` of the base class: the same rules as the tracking law's.
    """

    nv: int
    torque_source: str
    _tau_prev: np.ndarray | None
    _tau_observed: bool
    _masked: bool
    _tracking_adapts: bool = True

    def _tracking_gradient(
        self, Y: np.ndarray, s: np.ndarray, adapting: bool | None = None
    ) -> np.ndarray:
        """``Y^T s`` (shape ``(m,)``), or zeros inside the dead zone ``||s|| <= delta``.

        ``adapting``: the dead-zone decision to use (default: decided now from ``s`` and
        remembered for the sample, so that the saturation rule keeps it).
        """
        if adapting is None:
            adapting = self._tracking_adapts = self.law.adapting(s)  # type: ignore[attr-defined]
        return Y.T @ s if adapting else np.zeros(Y.shape[1])

    def declare_imperfections(
        self,
        *,
        velocity_noise_std: Any = None,
        encoder_resolution: Any = None,
        torque_limit: Any = None,
    ) -> None:
        """As :meth:`AdaptiveController.declare_imperfections`, plus the prediction's floor.

        With ``dead_zone="auto"`` the velocity noise also sizes the noise floor of the
        prediction error (:meth:`prediction_floor`); a fixed ``dead_zone`` gates the
        tracking term only.
        """
        super().declare_imperfections(  # type: ignore[misc]
            velocity_noise_std=velocity_noise_std,
            encoder_resolution=encoder_resolution,
            torque_limit=torque_limit,
        )
        auto = isinstance(self.options.dead_zone, str)  # type: ignore[attr-defined]
        self._velocity_band = (
            noise_dead_zone(self.Lambda, velocity_noise_std)  # type: ignore[attr-defined]
            if auto and velocity_noise_std is not None
            else 0.0
        )

    _velocity_band: float = 0.0
    #: False when the last sample's prediction error was below its noise floor.
    predicting: bool = True

    def prediction_floor(self, q: Any, a_hat: np.ndarray | None = None) -> float:
        r"""Noise floor ``delta_e`` of ``||e||_R = sqrt(e^T R e)`` at ``q`` (0: no gate).

        With ``r_v = sigma_max sqrt(chi2_{n+2}^-1(1 - epsilon))`` (the velocity part of
        :func:`~regressor_ctrl.control.adaptation.noise_dead_zone`), ``H_hat(q)`` the
        inertia of the estimate and ``lambda_f`` the filter's bandwidth:

        - ``"momentum"``: ``delta_e = lambda_f ||R^{1/2} H_hat(q)||_2 r_v`` (the
          unfiltered ``lambda_f Y_p(q, v_m)`` carries ``lambda_f H n_v``);
        - ``"torque"``: ``sqrt(2)`` times that (``a_fd`` differences two noisy samples,
          ``(1 - e^{-lambda_f dt}) / dt <= lambda_f``);
        - ``"energy"``: ``lambda_f sqrt(R) ||H_hat(q)||_2 r_v^2 / 2`` (``T = v^T H v / 2``).

        Derivation: ``docs/robust_adaptation.md``, "Composite and natural laws". 0 without
        declared velocity noise, without a prediction, or with options other than
        ``dead_zone="auto"``.
        """
        r = self._velocity_band
        flt = self._prediction_filter()
        if r == 0.0 or flt is None:
            return 0.0
        q = as_vector("q", q, self.nv)
        a = self._a if a_hat is None else as_vector("a_hat", a_hat, self._a.size)  # type: ignore[attr-defined]
        return self._floor(q, a, flt, r)

    def _floor(
        self, q: np.ndarray, a: np.ndarray, flt: PredictionErrorFilter, r: float
    ) -> float:
        """:meth:`prediction_floor` on checked inputs (the step's own call)."""
        H = self._inertia_of(q, a)
        R = self.R  # type: ignore[attr-defined]
        lam = flt.bandwidth
        if flt.source == "energy":  # one row, R a 1x1; H symmetric: ||H||_2 = max |eig|
            h = float(np.abs(np.linalg.eigvalsh(H)).max())
            return 0.5 * lam * math.sqrt(float(R[0, 0])) * h * r * r
        # ||R^1/2 H||_2^2 = lambda_max(H^T R H), R symmetric positive definite
        top = float(np.linalg.eigvalsh(H.T @ R @ H)[-1])
        gain = math.sqrt(2.0) if flt.source == "torque" else 1.0
        return gain * lam * math.sqrt(max(top, 0.0)) * r

    def _inertia_of(self, q: np.ndarray, a: np.ndarray) -> np.ndarray:
        """Return ``H_hat(q)`` (``(nv, nv)``) of the estimate ``a``: ``nv + 1`` regressors."""
        n = self.nv
        model = self.model  # type: ignore[attr-defined]
        kernel = getattr(model, "regressor_unchecked", None) or model.regressor
        param = self.parameterization  # type: ignore[attr-defined]
        offset = self._offset  # type: ignore[attr-defined]
        z = np.zeros(n)

        def torque(acc: np.ndarray) -> np.ndarray:
            Y_full = kernel(q, z, z, acc)
            tau = param.project(Y_full) @ a
            return tau if offset is None else tau + Y_full @ offset

        bias = torque(z)
        return np.column_stack([torque(col) - bias for col in np.eye(n)])

    def _predicting(self, q: np.ndarray, e: np.ndarray) -> bool:
        """Return False when ``||e||_R <= prediction_floor(q)`` (the term sleeps)."""
        r = self._velocity_band
        flt = self._prediction_filter()
        if r == 0.0 or flt is None:
            return True
        norm = math.sqrt(float(e @ (self.R @ e)))  # type: ignore[attr-defined]
        return norm > self._floor(q, self._a, flt, r)  # type: ignore[attr-defined]

    @abstractmethod
    def _prediction_filter(self) -> PredictionErrorFilter | None:
        """Return the host's prediction-error filter (None: no prediction term)."""

    def _masked_tracking_gradient(self, clipped: np.ndarray) -> np.ndarray:
        """Return the last sample's tracking gradient, ``s_i = 0`` on the clipped joints."""
        s = np.where(clipped, 0.0, self.s)  # type: ignore[attr-defined]
        return self._tracking_gradient(self._Y, s, self._tracking_adapts)  # type: ignore[attr-defined]

    def freeze(self, mask: Any = True) -> None:
        """Not available: freezing is an option of the tracking law's AdaptationLaw."""
        raise InvalidInputError(
            f"{type(self).__name__} has no frozen estimates: freeze/unfreeze belong to "
            "AdaptiveController (the tracking law)"
        )

    unfreeze = freeze

    def observe_torque(self, tau: Any) -> None:
        """Report the torque applied over the period after the last step (N.m)."""
        self._tau_prev = np.array(tau, dtype=np.float64).reshape(self.nv)
        self._tau_observed = True

    def observe_applied_torque(self, tau: Any) -> None:
        """Take the applied torque (N.m): the loop hook of :mod:`regressor_ctrl.loop.hooks`.

        Recorded with ``torque="applied"``, ignored by the prediction with
        ``"commanded"`` (which predicts with the controller's own output).
        :func:`~regressor_ctrl.simulation.simulate` calls it after every step, so no
        callback is needed. With a declared torque limit and ``saturation="stop"`` (the
        default options), a sample clipped on some joints has its tracking term
        recomputed with those joints' ``s_i = 0``, as the tracking law does; a later report
        of the same period replaces it (one without a clipped joint restores ``Y^T s``).
        """
        if self.torque_source == "applied":
            self.observe_torque(tau)
        clipped = self._clipped_joints(np.asarray(tau, dtype=np.float64))  # type: ignore[attr-defined]
        if clipped is None:
            return
        if clipped.any() or self._masked:
            self._skip_clipped(clipped)
            self._masked = bool(clipped.any())

    @abstractmethod
    def _skip_clipped(self, clipped: np.ndarray) -> None:
        """Recompute the held rate with ``s_i = 0`` where ``clipped`` (shape ``(nv,)``)."""

    def simulation_callback(self, t: float, q: Any, v: Any, *, tau: Any, **_: Any) -> None:
        """``simulate(..., callback=ctrl.simulation_callback)``: feeds the applied torque."""
        self.observe_torque(tau)


class CompositeAdaptiveController(AppliedTorqueObserver, AdaptiveController):
    r"""Slotine-Li controller with composite adaptation (see the module docstring).

    ``tau = Y a_hat - K_D s`` (the joint law of :class:`AdaptiveController`), and
    ``a_hat_dot = -P (Y^T s + W^T R e)``.

    Parameters
    ----------
    parameterization : Parameterization or DynamicsModel
        What is adapted (as :class:`AdaptiveController`).
    Lambda, Kd : float or array_like
        As :class:`AdaptiveController` (joint law).
    Gamma : float or array_like, shape (m,) or (m, m)
        ``P`` (constant gain) or ``P(0)`` (bounded-gain forgetting), SPD.
    a_hat0 : array_like, shape (m,), optional
        Initial estimate (default zeros).
    source : {"momentum", "energy", "torque"}
        The prediction (:class:`PredictionErrorFilter`); default the exact momentum one.
    bandwidth : float, optional
        Filter bandwidth ``lambda_f`` (rad/s). Default: the smallest eigenvalue of
        ``Lambda``, the tracking loop's own bandwidth (the filter then passes what ``s``
        sees and rejects the velocity noise above it).
    R : float or array_like, optional
        Weight of the prediction error, SPD, ``(r,)`` or ``(r, r)`` (``r = nv``, or 1 for
        energy). Default ``K_D^-1`` for the torque rows (units (rad/s)/(N.m): a torque
        error of the size the feedback ``K_D s`` produces weighs as much as ``s``), and
        ``mean(diag K_D^-1)`` per (rad/s)^2 for the energy row.
    gain : {"constant", "bgf"}
    forgetting : float
        ``lambda_0`` (1/s) of bounded-gain forgetting; default 1.
    gain_bound : float, optional
        ``k_0`` (units of ``P``); default ``||Gamma||_2`` (the gain never exceeds its
        initial size, and recovers toward it when the excitation stops).
    history : int
        Concurrent learning: keep up to ``history`` recorded pairs ``(W_j, y_j)`` and add
        ``sum_j W_j^T R (W_j a_hat - y_j)`` to the gradient (0: off). A new pair is taken
        every ``history_interval`` s; once the stack is full it replaces the stored pair
        whose replacement most increases the smallest singular value ``sigma_min`` of
        the stacked ``W_j``, and is dropped if none does: ``sigma_min`` never decreases
        (:attr:`stack_sigma_min`). Past excitation keeps driving the estimate after the
        motion stops exciting; ``dV/dt`` gains ``-sum_j e_j^T R e_j``.
    history_interval : float, optional
        Seconds between candidate pairs; default ``2 / bandwidth``.
    torque : {"commanded", "applied"}
        Which torque the prediction filters; with "applied", call
        :meth:`observe_torque` (or pass :meth:`simulation_callback` as ``simulate``'s
        ``callback``) after each step.
    options : AdaptationOptions, optional
        The robust rules (default ``AdaptationOptions()``: dead zone sized from the
        declared noise, no update on clipped joints; ``AdaptationOptions.plain()`` is the
        published law). Only ``dead_zone`` and ``saturation`` apply; any other field set
        raises :class:`InvalidInputError`.

    Attributes
    ----------
    P : numpy.ndarray, shape (m, m)
        Current gain.
    prediction_error : numpy.ndarray, shape (r,)
        ``e = W a_hat - y`` at the last step (N.m, or W for energy).
    predicting : bool
        False when the last sample's ``||e||_R`` was within its noise floor.
    """

    def __init__(
        self,
        parameterization: Any,
        Lambda: Any,
        Kd: Any,
        Gamma: Any,
        a_hat0: Any = None,
        *,
        source: str = "momentum",
        bandwidth: float | None = None,
        R: Any = None,
        gain: str = "constant",
        forgetting: float = 1.0,
        gain_bound: float | None = None,
        torque: str = "commanded",
        robust: Any = None,
        history: int = 0,
        history_interval: float | None = None,
        options: AdaptationOptions | None = None,
    ) -> None:
        check_robust_options(options, "CompositeAdaptiveController")
        super().__init__(
            parameterization, Lambda, Kd, Gamma, a_hat0=a_hat0, options=options, robust=robust
        )
        self.history = as_int("history", history)
        if gain not in _GAINS:
            raise InvalidInputError(f"gain must be one of {_GAINS}, got {gain!r}")
        if torque not in _TORQUES:
            raise InvalidInputError(f"torque must be one of {_TORQUES}, got {torque!r}")
        self.gain, self.torque_source = gain, torque
        if bandwidth is None:
            bandwidth = float(np.linalg.eigvalsh(0.5 * (self.Lambda + self.Lambda.T))[0])
        self.filter = PredictionErrorFilter(self.parameterization, source, bandwidth)
        self.history_interval = (
            2.0 / self.filter.bandwidth
            if history_interval is None
            else as_scalar("history_interval", history_interval, positive=True, unit="s")
        )
        self.source = source
        r = self.filter.n_rows
        if R is None:
            Kinv = np.linalg.inv(cast(np.ndarray, self.Kd))
            R = Kinv if source != "energy" else np.mean(np.diag(Kinv))
        self.R = as_gain_matrix("R", R, r)
        self.forgetting = as_scalar("forgetting", forgetting, positive=True, unit="1/s")
        G = np.asarray(self.Gamma)
        self._P0inv = np.linalg.inv(G)
        self._P0inv = 0.5 * (self._P0inv + self._P0inv.T)
        norm0 = float(np.linalg.eigvalsh(G)[-1])
        self.gain_bound = (
            norm0 if gain_bound is None else as_scalar("gain_bound", gain_bound, positive=True)
        )
        if self.gain_bound < norm0 * (1 - 1e-12):
            raise GainError(
                "Gamma",
                G,
                f"must have ||Gamma||_2 <= gain_bound = {self.gain_bound:g} for bounded-gain "
                "forgetting (P stays below k_0 only if it starts below it)",
            )
        self.reset()

    # --- state ------------------------------------------------------------------------
    def reset(self) -> None:
        """Back to ``a_hat0`` and ``P(0) = Gamma``; forget the filters and held samples."""
        super().reset()
        if not hasattr(self, "filter"):
            return
        self.filter.reset()
        self._a = self.law.a_hat0.copy()
        self._rate = np.zeros_like(self._a)
        self._Pinv = self._P0inv.copy()
        self.P = np.asarray(self.Gamma, dtype=np.float64).copy()
        self._held: tuple | None = None  # (t, g = Y^T s, W, y) of the last sample
        self._tau_prev: np.ndarray | None = None
        self._tau_observed = True
        self.prediction_error = np.zeros(self.filter.n_rows)
        self.predicting = True
        m = self._a.size
        self.stack: list[tuple[np.ndarray, np.ndarray]] = []
        self.stack_sigma_min = 0.0
        self._zrz, self._zry = np.zeros((m, m)), np.zeros(m)
        self._next_record = -math.inf

    @property
    def a_hat(self) -> np.ndarray:
        """Current estimate, shape ``(m,)`` (a copy)."""
        return self._a.copy()

    @property
    def a_hat_dot(self) -> np.ndarray:
        """Continuous-time rate at the last sample, shape ``(m,)``."""
        return self._rate.copy()

    def set_a_hat(self, a_hat: Any) -> None:
        """Overwrite the estimate (shape ``(m,)``, finite); gain and filters are kept."""
        self._a = as_vector("a_hat", a_hat, self._a.size).copy()

    def forgetting_rate(self) -> float:
        """``lambda(t) = lambda_0 (1 - ||P||_2 / k_0)`` (1/s; 0 for the constant gain)."""
        if self.gain == "constant":
            return 0.0
        norm = 1.0 / float(np.linalg.eigvalsh(self._Pinv)[0])
        return max(0.0, self.forgetting * (1.0 - norm / self.gain_bound))

    # --- the law ----------------------------------------------------------------------
    def _step(self, t: float, x: StepInputs) -> np.ndarray:
        if self.torque_source == "applied" and not self._tau_observed:
            raise InvalidInputError(
                "torque='applied' needs the applied torque of every period: call "
                "observe_torque(tau) after each step, or pass callback="
                "ctrl.simulation_callback to simulate()"
            )
        Y_full, Y, s = self._signals(x)
        W, y = self.filter.update(t, x.q, x.v, self._tau_prev)
        if self._held is not None:
            t0, g0, W0, y0 = self._held
            dt = t - t0
            if dt < 0:
                raise InvalidInputError(
                    f"control time went backwards ({t} s after {t0} s); call reset() first"
                )
            if dt > 0:
                WR = W0.T @ self.R
                decay = math.exp(-self.forgetting_rate() * dt)
                rhs = decay * (self._Pinv @ self._a) - dt * (g0 - WR @ y0 - self._zry)
                Pinv = decay * self._Pinv + dt * (WR @ W0)
                Pinv = 0.5 * (Pinv + Pinv.T)
                self._a = np.linalg.solve(Pinv + dt * self._zrz, rhs)
                if self.gain == "bgf":
                    self._Pinv = Pinv
                    self.P = np.linalg.inv(Pinv)
        e = W @ self._a - y
        self.predicting = self._predicting(x.q, e)
        if self.history and self.predicting and t >= self._next_record and np.any(W):
            self._record(W, y)
            self._next_record = t + self.history_interval
        g = self._tracking_gradient(Y, s)
        stack_term = self._zrz @ self._a - self._zry
        prediction = W.T @ (self.R @ e)
        if not self.predicting:  # below its noise floor: it neither pulls, informs P^-1
            # nor enters the history stack
            prediction, W, y = np.zeros_like(prediction), np.zeros_like(W), np.zeros_like(y)
        self._rate = -(self.P @ (g + prediction + stack_term))
        self._held = (t, g, W, y)
        self._prediction_terms = (prediction, stack_term)
        self.prediction_error = e
        self.s = s
        self._Y = Y
        self._masked = False
        tau = self._torque(Y_full, Y, s, self._a)
        if self.torque_source == "commanded":
            self._tau_prev = tau.copy()
        else:
            self._tau_observed = False
        return tau

    def _prediction_filter(self) -> PredictionErrorFilter | None:
        return self.filter

    def _skip_clipped(self, clipped: np.ndarray) -> None:
        """Apply the saturation rule: the held ``Y^T s`` with ``s_i = 0`` where clipped.

        None clipped (a later, unclipped report): the sample's own rate again. The
        prediction term is kept: with ``torque="applied"`` it predicts the torque that
        acted, clipped or not (``docs/robust_adaptation.md``).
        """
        assert self._held is not None
        t, _, W, y = self._held
        g = self._masked_tracking_gradient(clipped)
        prediction, stack_term = self._prediction_terms
        self._rate = -(self.P @ (g + prediction + stack_term))
        self._held = (t, g, W, y)

    # --- concurrent learning ----------------------------------------------------------
    @staticmethod
    def _sigma_min(pairs: list[tuple[np.ndarray, np.ndarray]], m: int) -> float:
        Z = np.vstack([W for W, _ in pairs])
        if Z.shape[0] < m:
            return 0.0
        return float(np.linalg.svd(Z, compute_uv=False)[m - 1])

    def _record(self, W: np.ndarray, y: np.ndarray) -> None:
        """Add ``(W, y)`` to the stack, or swap it in where that raises ``sigma_min``."""
        m = self._a.size
        pair = (W.copy(), y.copy())
        if len(self.stack) < self.history:
            self.stack.append(pair)
        else:
            best, where = self.stack_sigma_min, None
            for i in range(len(self.stack)):
                trial = [*self.stack[:i], pair, *self.stack[i + 1 :]]
                sig = self._sigma_min(trial, m)
                if sig > best:
                    best, where = sig, i
            if where is None:
                return
            self.stack[where] = pair
        self.stack_sigma_min = self._sigma_min(self.stack, m)
        self._zrz = np.sum([Wj.T @ self.R @ Wj for Wj, _ in self.stack], axis=0)
        self._zry = np.sum([Wj.T @ (self.R @ yj) for Wj, yj in self.stack], axis=0)

    def continuous_law(  # type: ignore[override]
        self,
        q: np.ndarray,
        v: np.ndarray,
        q_d: np.ndarray,
        v_d: np.ndarray,
        a_d: np.ndarray,
        a_hat: np.ndarray,
        W: np.ndarray | None = None,
        y: np.ndarray | None = None,
        P: np.ndarray | None = None,
        stack: list[tuple[np.ndarray, np.ndarray]] | None = None,
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Continuous-time law at explicit states: ``(tau, a_hat_dot, d/dt P^-1)``.

        Stateless. ``W`` (``(r, m)``), ``y`` (``(r,)``) and ``P`` (``(m, m)``) default to
        zero prediction and ``Gamma``. ``d/dt P^-1 = -lambda(P) P^-1 + W^T R W`` for
        ``gain="bgf"``, ``0`` for the constant gain. ``stack``: recorded pairs
        ``(W_j, y_j)`` whose errors join the gradient (concurrent learning).
        """
        x = self._check(q, v, q_d, v_d, a_d)
        a_hat = np.asarray(a_hat, dtype=np.float64)
        m = a_hat.size
        r = self.filter.n_rows
        W = np.zeros((r, m)) if W is None else np.asarray(W, dtype=np.float64)
        y = np.zeros(r) if y is None else np.asarray(y, dtype=np.float64)
        P = np.asarray(self.Gamma if P is None else P, dtype=np.float64)
        Y_full, Y, s = self._signals(x)
        e = W @ a_hat - y
        grad = Y.T @ s + W.T @ (self.R @ e)
        for Wj, yj in stack or ():
            grad = grad + np.asarray(Wj).T @ (self.R @ (np.asarray(Wj) @ a_hat - yj))
        a_dot = -(P @ grad)
        if self.gain == "constant":
            Pinv_dot = np.zeros((m, m))
        else:
            Pinv = np.linalg.inv(P)
            lam = max(
                0.0, self.forgetting * (1.0 - np.linalg.eigvalsh(P)[-1] / self.gain_bound)
            )
            Pinv_dot = -lam * Pinv + W.T @ self.R @ W
        return self._torque(Y_full, Y, s, a_hat), a_dot, Pinv_dot

    def __repr__(self) -> str:
        kind = getattr(self.parameterization, "kind", "custom")
        return (
            f"CompositeAdaptiveController(source={self.source!r}, gain={self.gain!r}, "
            f"torque={self.torque_source!r}, parameters={kind!r}, nv={self.nv})"
        )
