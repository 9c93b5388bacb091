r"""Natural (log-det Bregman) adaptation (Lee, Kwon & Park 2018; Wensing & Slotine 2020).

Each body's 10-vector ``phi_i`` of the adapted vector is represented by its pseudo-inertia
``J_i = J(phi_i)`` (4x4, positive definite iff ``phi_i`` is physically consistent;
:func:`regressor_ctrl.dynamics.pseudo_inertia`). With ``f(phi) = -log det J(phi)`` and the
Bregman divergence ``d_f(a || a_hat) = f(a) - f(a_hat) - grad f(a_hat)^T (a - a_hat)``,
i.e. per body

.. math::  d_f(J \| \hat J) = \log\det(\hat J J^{-1}) + \operatorname{tr}(\hat J^{-1} J) - 4,

the Lyapunov function ``V = 1/2 s^T H s + sum_i d_f(phi_i || phi_hat_i) / gamma_i`` and the
law (mirror descent on the Slotine-Li gradient ``g = Y^T s``)

.. math::  \dot{\hat\phi}_i = -\gamma_i\, \nabla^2 f(\hat\phi_i)^{-1} g_i
           \quad\Longleftrightarrow\quad
           \dot{\hat J}_i = -\gamma_i\, \hat J_i \Psi_i \hat J_i

give ``dV/dt = -s^T K_D s`` (because ``d/dt d_f(a || a_hat) = (a_hat - a)^T
grad^2 f(a_hat) a_hat_dot``). ``Psi_i`` is the pseudo-inertia image of the gradient
block: the symmetric 4x4 matrix with ``tr(Psi_i dJ/dphi_k) = g_{i,k}`` for each of the 10
coordinates, ``Psi_i = J(W^-1 g_i)`` with ``W = (dJ/dphi)^T dJ/dphi``. (The Hessian
``grad^2 f(phi)_kl = tr(J^-1 E_k J^-1 E_l)``, ``E_k = dJ/dphi_k``, is the affine-invariant
metric of SPD(4); ``J Psi J`` is the gradient of ``tr(Psi X)`` in that metric.)

Sampled step: the Riemannian exponential map of that metric,

.. math::  \hat J_k = \hat J^{1/2}
           \exp\!\left(-\gamma\, dt\, \hat J^{1/2} \Psi \hat J^{1/2}\right)
           \hat J^{1/2}, \qquad \hat J = \hat J_{k-1},

which is positive definite for ANY step size (a congruence of a matrix exponential) and
agrees with the continuous law to first order in ``dt``: no projection is ever needed.

Prior and implicit regularisation (Boffi & Slotine 2021): ``d/dt grad f(a_hat) =
grad^2 f(a_hat) a_hat_dot = -gamma Y^T s``, so ``grad f(a_hat(t)) - grad f(a_hat(0))``
stays in the span of the regressor rows seen so far. In the mirror coordinates
``grad f``, every direction the data never excited stays exactly at the prior
``a_hat(0)``; when the adaptation converges on data it fits exactly, the limit is the
consistent parameter closest to the prior in ``d_f`` among those that fit. The prior is
therefore a modelling choice: the URDF's own values for all parameters, a payload guess
(e.g. a sphere of the expected mass) for a payload. It must be strictly consistent.

Composite + natural (``prediction=``): the gradient becomes ``g = Y^T s + W^T R e``
(:class:`~regressor_ctrl.control.composite.PredictionErrorFilter`); the same ``V`` gives
``dV/dt = -s^T K_D s - e^T R e`` (provably stable: the Bregman term's rate is linear in
``g``). A time-varying (least-squares) gain is *not* offered here: ``d_f`` has no
``P^-1(t)`` to forget, and scaling the metric in time breaks the identity.

Robust by default (``options``): the tracking gradient ``Y^T s`` is zero inside the
tracking law's dead zone (the exponential-map step is then the identity), the prediction
term inside its own noise floor, and a clipped joint's ``s_i`` is zeroed, as for
:class:`~regressor_ctrl.control.composite.CompositeAdaptiveController`
(``docs/robust_adaptation.md``, "Composite and natural laws").
"""

from __future__ import annotations

from typing import Any, cast

import numpy as np

from .._validation import as_gain_vector, as_vector
from ..dynamics.inertial import (
    _DJ,
    _W,
    N_INERTIAL,
    inertial_parameters_of_pseudo_inertia,
    pseudo_inertia,
)
from ..exceptions import InvalidInputError
from .adaptation import AdaptationOptions
from .adaptive import AdaptiveController, _inertial_blocks
from .base import StepInputs
from .composite import AppliedTorqueObserver, PredictionErrorFilter, check_robust_options

__all__ = [
    "NaturalAdaptiveController",
    "bregman_divergence",
    "euclidean_gain_at",
    "exp_map_step",
    "gradient_image",
    "log_det_gradient",
]

_W_INV = np.linalg.inv(_W)
#: Largest ``|h w|`` of one exponential-map step (``w`` the eigenvalues of
#: ``J^{1/2} Psi J^{1/2}``): an eigenvalue of ``J`` changes by at most ``e^12 = 1.6e5``
#: per step, so the result stays finite and numerically positive definite (its
#: eigenvalue ratio within float64's reach) however large the step. Never active at
#: usable gains (``|h w| << 1``).
_MAX_EXPONENT = 12.0


def gradient_image(g: np.ndarray) -> np.ndarray:
    """``Psi`` (4x4 symmetric) with ``tr(Psi dJ/dphi_k) == g_k`` for a 10-vector ``g``."""
    return pseudo_inertia(_W_INV @ g)


def _sqrt_spd(J: np.ndarray) -> np.ndarray:
    w, U = np.linalg.eigh(J)
    return (U * np.sqrt(w)) @ U.T


def exp_map_step(J: np.ndarray, Psi: np.ndarray, h: float) -> np.ndarray:
    r"""``J^{1/2} expm(-h J^{1/2} Psi J^{1/2}) J^{1/2}``: SPD for every ``h >= 0``.

    Parameters
    ----------
    J : numpy.ndarray, shape (4, 4)
        Current pseudo-inertia, symmetric positive definite.
    Psi : numpy.ndarray, shape (4, 4)
        Symmetric gradient image (:func:`gradient_image`).
    h : float
        ``gamma dt`` (dimension of ``1 / (Psi J)``).

    Notes
    -----
    Computed as ``B diag(exp(-h w)) B^T`` with ``J^{1/2} Psi J^{1/2} = U diag(w) U^T``
    and ``B = J^{1/2} U``: a Gram form, positive definite by construction. The exponent
    is clipped to ``+-12`` (see ``_MAX_EXPONENT``) so that a huge step stays finite.
    """
    R = _sqrt_spd(J)
    w, U = np.linalg.eigh(R @ Psi @ R)
    B = R @ U
    out = (B * np.exp(np.clip(-h * w, -_MAX_EXPONENT, _MAX_EXPONENT))) @ B.T
    return 0.5 * (out + out.T)


def log_det_gradient(phi: np.ndarray) -> np.ndarray:
    """``grad f(phi)`` of ``f = -log det J(phi)``: ``-tr(J^-1 E_k)``, shape ``(10,)``."""
    Jinv = np.linalg.inv(pseudo_inertia(phi))
    return -(_DJ.T @ Jinv.ravel())


def bregman_divergence(phi: np.ndarray, phi_hat: np.ndarray) -> float:
    """``d_f(phi || phi_hat) = log det(J_hat J^-1) + tr(J_hat^-1 J) - 4`` (>= 0)."""
    J, Jh = pseudo_inertia(phi), pseudo_inertia(phi_hat)
    s1, ld = np.linalg.slogdet(J)
    s2, ldh = np.linalg.slogdet(Jh)
    if s1 <= 0 or s2 <= 0:
        raise InvalidInputError(
            "bregman_divergence needs two physically consistent 10-vectors"
        )
    return float(ldh - ld + np.trace(np.linalg.solve(Jh, J)) - 4.0)


def euclidean_gain_at(phi: np.ndarray, gamma: float) -> np.ndarray:
    """``gamma grad^2 f(phi)^-1`` (10x10): the Euclidean gain the natural law has at ``phi``.

    Use it to compare gains: at the prior, the natural law moves like the paper's law with
    ``Gamma = euclidean_gain_at(a_hat0, gamma)``.
    """
    Jinv = np.linalg.inv(pseudo_inertia(phi))
    E = _DJ.reshape(4, 4, N_INERTIAL)
    A = np.einsum("ij,jkl->ikl", Jinv, E)  # J^-1 E_l
    Hess = np.einsum("ijk,jil->kl", A, A)  # tr(J^-1 E_k J^-1 E_l)
    return gamma * np.linalg.inv(0.5 * (Hess + Hess.T))


class NaturalAdaptiveController(AppliedTorqueObserver, AdaptiveController):
    r"""Slotine-Li controller with natural (log-det) adaptation (see the module docstring).

    ``tau = Y a_hat - K_D s``; each 10-vector block adapts by
    ``J_hat_dot = -gamma_i J_hat Psi_i J_hat`` with the exponential-map step.

    Parameters
    ----------
    parameterization : Parameterization or DynamicsModel
        A payload parameterisation (one block) or all the parameters of a model without
        extra columns (one block per body). Base parameters (or any vector not made of
        10-vectors) raise :class:`InvalidInputError`: consistency is not defined there.
    Lambda, Kd : float or array_like
        As :class:`AdaptiveController` (joint law).
    gamma : float or array_like, shape (n_blocks,)
        ``gamma_i > 0`` per block. At an estimate ``phi`` the law moves like a Euclidean
        law with gain ``gamma grad^2 f(phi)^-1`` (:func:`euclidean_gain_at`), which scales
        like ``J^2``: a light prior adapts slowly in absolute terms, a heavy one fast.
    a_hat0 : array_like, shape (m,), optional
        The prior, strictly consistent. Default: the model's own parameters for all
        parameters; required for a payload (e.g. ``pinocchio.Inertia.FromSphere(m, r)
        .toDynamicParameters()``, expressed in the payload's frame).
    prediction : PredictionErrorFilter, optional
        Adds the composite term ``W^T R e`` to the gradient (same Lyapunov function).
    R : float or array_like, optional
        Weight of the prediction error (default ``K_D^-1``, as the composite controller).
    torque : {"commanded", "applied"}
        Torque filtered by ``prediction`` (see
        :class:`~regressor_ctrl.control.composite.CompositeAdaptiveController`).
    options : AdaptationOptions, optional
        The robust rules (default ``AdaptationOptions()``: dead zone sized from the
        declared noise, no update on clipped joints; ``AdaptationOptions.plain()`` is the
        published law). Only ``dead_zone`` and ``saturation`` apply; any other field set
        raises :class:`InvalidInputError`.

    Attributes
    ----------
    J_hat : list of numpy.ndarray, each (4, 4)
        Current pseudo-inertias (always positive definite).
    gradient : numpy.ndarray, shape (m,), or None
        The natural gradient's ``g`` held from the last sample.
    """

    def __init__(
        self,
        parameterization: Any,
        Lambda: Any,
        Kd: Any,
        gamma: Any,
        a_hat0: Any = None,
        *,
        prediction: PredictionErrorFilter | None = None,
        R: Any = None,
        torque: str = "commanded",
        robust: Any = None,
        options: AdaptationOptions | None = None,
    ) -> None:
        from ._parameters import as_parameterization

        check_robust_options(options, "NaturalAdaptiveController")

        param = as_parameterization(parameterization)
        blocks = _inertial_blocks(param)
        if blocks is None:
            raise InvalidInputError(
                "natural adaptation needs an adapted vector made of 10-vector inertial "
                "blocks (a payload parameterisation, or all the parameters of a RobotModel "
                f"without extra columns); got a {getattr(param, 'kind', 'custom')!r} "
                "parameterisation: physical consistency (J > 0) is not defined for base "
                "parameters or other combinations; use AdaptiveController or "
                "CompositeAdaptiveController there"
            )
        m = N_INERTIAL * blocks
        if a_hat0 is None:
            if getattr(param, "kind", "") != "all":
                raise InvalidInputError(
                    "natural adaptation needs a prior a_hat0 (a physically consistent "
                    "payload guess, e.g. pinocchio.Inertia.FromSphere(mass, radius)."
                    "toDynamicParameters()); the zero vector is not consistent"
                )
            a_hat0 = np.asarray(param.model.parameters, dtype=np.float64)[:m]
        a0 = as_vector("a_hat0", a_hat0, m)
        for b in range(blocks):
            lam_min = np.linalg.eigvalsh(
                pseudo_inertia(a0[N_INERTIAL * b : N_INERTIAL * (b + 1)])
            )[0]
            if not lam_min > 0:
                raise InvalidInputError(
                    f"a_hat0 block {b} ({param.names[N_INERTIAL * b].rsplit('.', 1)[0]}) is "
                    f"not physically consistent (smallest pseudo-inertia eigenvalue "
                    f"{lam_min:.3g}); "
                    "the prior of natural adaptation must be a consistent body"
                )
        super().__init__(param, Lambda, Kd, 1.0, a_hat0=a0, options=options, robust=robust)
        self.gamma = as_gain_vector("gamma", gamma, blocks)
        self.n_blocks = blocks
        if torque not in ("commanded", "applied"):
            raise InvalidInputError(f"torque must be 'commanded' or 'applied', got {torque!r}")
        self.torque_source = torque
        self.prediction = prediction
        self.R = None
        if prediction is not None:
            if not isinstance(prediction, PredictionErrorFilter):
                raise InvalidInputError("prediction must be a PredictionErrorFilter or None")
            from .._validation import as_gain_matrix

            self.R = as_gain_matrix(
                "R",
                (
                    np.linalg.inv(cast(np.ndarray, self.Kd))
                    if prediction.n_rows > 1
                    else np.mean(1 / np.diag(cast(np.ndarray, self.Kd)))
                )
                if R is None
                else R,
                prediction.n_rows,
            )
        self._a0 = a0.copy()
        self.reset()

    # --- state ------------------------------------------------------------------------
    def reset(self) -> None:
        """Back to the prior; forget held samples and filters."""
        super().reset()
        if not hasattr(self, "_a0"):
            return
        self.J_hat = [
            pseudo_inertia(self._a0[N_INERTIAL * b : N_INERTIAL * (b + 1)])
            for b in range(self.n_blocks)
        ]
        self._a = self._a0.copy()
        self._rate = np.zeros_like(self._a)
        self._held: tuple | None = None
        self._tau_prev: np.ndarray | None = None
        self._tau_observed = True
        self.predicting = True
        if self.prediction is not None:
            self.prediction.reset()
        self.prediction_error = np.zeros(
            0 if self.prediction is None else self.prediction.n_rows
        )

    @property
    def a_hat(self) -> np.ndarray:
        """Current estimate, shape ``(m,)`` (a copy)."""
        return self._a.copy()

    @property
    def a_hat_dot(self) -> np.ndarray:
        """Continuous-time rate at the last sample, shape ``(m,)``."""
        return self._rate.copy()

    @property
    def prior(self) -> np.ndarray:
        """The prior ``a_hat(0)``, shape ``(m,)``."""
        return self._a0.copy()

    @property
    def gradient(self) -> np.ndarray | None:
        """The gradient ``g`` held from the last sample, shape ``(m,)`` (a copy).

        ``g = Y^T s`` (zero inside the dead zone, ``s_i = 0`` on a clipped joint) plus
        ``W^T R e`` with a prediction: what the exponential-map step integrates until
        the next sample. ``None`` before the first step and after :meth:`reset`.
        """
        return None if self._held is None else self._held[1].copy()

    def set_a_hat(self, a_hat: Any) -> None:
        """Overwrite the estimate (shape ``(m,)``); every block must be consistent.

        Raises
        ------
        InvalidInputError
            A block whose pseudo-inertia is not positive definite (the natural law's
            state is the pseudo-inertia: it cannot hold an inconsistent body).
        """
        a = as_vector("a_hat", a_hat, self._a.size)
        J = [
            pseudo_inertia(a[N_INERTIAL * b : N_INERTIAL * (b + 1)])
            for b in range(self.n_blocks)
        ]
        bad = [b for b, Jb in enumerate(J) if not np.linalg.eigvalsh(Jb)[0] > 0]
        if bad:
            raise InvalidInputError(
                f"set_a_hat: block(s) {bad} not physically consistent; natural adaptation "
                "keeps consistent bodies only"
            )
        self._a, self.J_hat = a.copy(), J

    # --- the law ----------------------------------------------------------------------
    def rate_at(self, a_hat: np.ndarray, g: np.ndarray) -> np.ndarray:
        """Continuous-time rate ``-gamma grad^2 f(a_hat)^-1 g`` (blockwise), shape ``(m,)``."""
        out = np.empty(a_hat.size)
        for b in range(self.n_blocks):
            sl = slice(N_INERTIAL * b, N_INERTIAL * (b + 1))
            J = pseudo_inertia(a_hat[sl])
            Jdot = -self.gamma[b] * (J @ gradient_image(g[sl]) @ J)
            out[sl] = inertial_parameters_of_pseudo_inertia(Jdot)
        return out

    def _gradient(self, Y: np.ndarray, s: np.ndarray, t: float, x: StepInputs) -> np.ndarray:
        """``g = Y^T s`` (zero inside the dead zone) ``+ W^T R e`` with a prediction."""
        g = self._tracking_gradient(Y, s)
        self._prediction_term: np.ndarray | None = None
        if self.prediction is not None:
            W, y = self.prediction.update(t, x.q, x.v, self._tau_prev)
            e = W @ self._a - y
            self.prediction_error = e
            self._prediction_term = W.T @ (self.R @ e)
            self.predicting = self._predicting(x.q, e)
            if not self.predicting:  # below its noise floor (prediction_floor)
                self._prediction_term = np.zeros_like(self._prediction_term)
            g = g + self._prediction_term
        return g

    def _prediction_filter(self) -> PredictionErrorFilter | None:
        return self.prediction

    def _skip_clipped(self, clipped: np.ndarray) -> None:
        """Apply the saturation rule: the held ``Y^T s`` with ``s_i = 0`` where clipped.

        None clipped (a later, unclipped report): the sample's own rate again.
        """
        assert self._held is not None
        g = self._masked_tracking_gradient(clipped)
        if self._prediction_term is not None:
            g = g + self._prediction_term
        self._rate = self.rate_at(self._a, g)
        self._held = (self._held[0], g)

    def _step(self, t: float, x: StepInputs) -> np.ndarray:
        applied = self.prediction is not None and self.torque_source == "applied"
        if applied and not self._tau_observed:
            raise InvalidInputError(
                "torque='applied' needs observe_torque(tau) after each step (or "
                "callback=ctrl.simulation_callback in simulate())"
            )
        Y_full, Y, s = self._signals(x)
        if self._held is not None:
            t0, g0 = self._held
            dt = t - t0
            if dt < 0:
                raise InvalidInputError(
                    f"control time went backwards ({t} s after {t0} s); call reset() first"
                )
            if dt > 0:
                for b in range(self.n_blocks):
                    sl = slice(N_INERTIAL * b, N_INERTIAL * (b + 1))
                    if not np.any(g0[sl]):
                        continue  # exp(0) = 1: an unexcited block stays exactly where it is
                    self.J_hat[b] = exp_map_step(
                        self.J_hat[b], gradient_image(g0[sl]), self.gamma[b] * dt
                    )
                    self._a[sl] = inertial_parameters_of_pseudo_inertia(self.J_hat[b])
        g = self._gradient(Y, s, t, x)
        self._rate = self.rate_at(self._a, g)
        self._held = (t, g)
        self.s = s
        self._Y = Y
        self._masked = False
        tau = self._torque(Y_full, Y, s, self._a)
        if self.prediction is not None:
            if self.torque_source == "commanded":
                self._tau_prev = tau.copy()
            else:
                self._tau_observed = False
        return tau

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
    ) -> tuple[np.ndarray, np.ndarray]:
        """Continuous-time law at an explicit estimate: ``(tau, a_hat_dot)`` (stateless).

        ``W``, ``y``: a prediction pair (only with ``prediction``); default none.
        """
        x = self._check(q, v, q_d, v_d, a_d)
        a_hat = as_vector("a_hat", a_hat, self._a.size)
        Y_full, Y, s = self._signals(x)
        g = Y.T @ s
        if W is not None:
            R = self.R if self.R is not None else np.eye(np.shape(W)[0])
            g = g + np.asarray(W).T @ (R @ (np.asarray(W) @ a_hat - np.asarray(y)))
        return self._torque(Y_full, Y, s, a_hat), self.rate_at(a_hat, g)

    def __repr__(self) -> str:
        kind = getattr(self.parameterization, "kind", "custom")
        extra = "" if self.prediction is None else f", prediction={self.prediction.source!r}"
        return (
            f"NaturalAdaptiveController(parameters={kind!r}, blocks={self.n_blocks}"
            f"{extra}, nv={self.nv})"
        )
