"""The parameter adaptation law ``a_hat_dot = -Gamma Y^T s`` (paper eq. (7)) and its options.

:class:`AdaptationOptions` chooses the modifications; :class:`AdaptationLaw` holds the
estimate ``a_hat`` (shape ``(m,)``) and advances it once per control step. The law is
written with the product ``Y^T s`` (shape ``(m,)``) that the controller computes, so the
joint-space, Remark-3 and Cartesian controllers share it.

Continuous-time rate, before the bounds are applied::

    r(a_hat) = 0                                             if |s| <= delta
    r(a_hat) = -Gamma (Y^T s + sigma (a_hat - a_hat0))       otherwise,
    r_i = 0 for frozen parameters i (the free ones F use the sub-block Gamma_FF).

Sampling (``discrete=True``, the paper's implementation): explicit Euler with the control
period, the estimate held between samples. The estimate used at sample ``k`` is
``a_k = a_{k-1} + dt_k r_{k-1}`` with ``dt_k = t_k - t_{k-1}``, the time between the two
calls (so the control period need not be given and the estimate lags the measurements by
one sample, as on a real controller). ``discrete=False`` integrates the same
continuous-time law by the explicit trapezoidal rule (Heun): ``a_k = a_{k-1} +
dt_k / 2 (r_{k-1} + r_k(a_{k-1} + dt_k r_{k-1}))``, which uses the current sample and is
second-order accurate; :meth:`AdaptationLaw.rate` gives the continuous-time rate itself
for integrating ``a_hat`` together with the plant.

Robust by default: ``delta`` is ``dead_zone`` when it is a number; with the default
``dead_zone="auto"`` it is sized from the measurement noise the controller is told about
(:meth:`AdaptationLaw.set_dead_zone`, called by
:meth:`~regressor_ctrl.control.AdaptiveController.declare_imperfections`, which
:func:`~regressor_ctrl.simulation.simulate` calls with its
:class:`~regressor_ctrl.simulation.Imperfections`)::

    delta = sigma_max sqrt(chi2_{n+2}^-1(1 - epsilon))
          + sqrt(sum_i (sum_j |L_ij| Delta_j / 2)^2)

(:func:`noise_dead_zone`; ``sigma`` the velocity-noise standard deviations, ``Delta``
the encoder steps, ``L`` the gain on the position error in ``s``, ``epsilon`` =
:data:`NOISE_TAIL`): noise alone leaves the band with at most a share ``epsilon`` of its
second moment, so the noise-driven drift ``~ Gamma lambda sigma^2`` of the plain law is
cut by that factor (derivation: ``docs/robust_adaptation.md``). No noise known: ``delta =
0``, the paper's law. ``AdaptationOptions.plain()`` is the paper's law whatever the noise.

Saturation (``saturation="stop"``, the default): when the controller is told the torque
limit and the applied torque of a sample is clipped on joint ``i``, that sample's update
uses ``s`` with ``s_i`` set to 0 (conditional integration: the rows of the clipped joints,
whose torque equation the clipping broke, do not adapt).

Physical consistency (``physical_consistency=True``): when ``a`` is made of 10-vectors of
inertial parameters (a payload, or every body of a model), each block is projected after
every update onto ``{phi : J(phi) >= eps 1}`` (``J`` the pseudo-inertia, Wensing, Kim &
Slotine 2018), in the metric ``Gamma^-1`` of the Lyapunov function
(:func:`regressor_ctrl.dynamics.inertial.project_physically_consistent`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields
from typing import Any, Literal

import numpy as np

from .._validation import (
    as_box,
    as_broadcast,
    as_flag,
    as_gain_matrix,
    as_mask,
    as_real_array,
    as_scalar,
    as_vector,
)
from ..dynamics.inertial import N_INERTIAL, ConsistencyProjector
from ..exceptions import GainError, InvalidInputError, format_value

__all__ = [
    "ADAPTATIONS",
    "NOISE_TAIL",
    "AdaptationLaw",
    "AdaptationOptions",
    "chi2_isf",
    "chi2_sf",
    "noise_dead_zone",
]

#: Names of the adaptation presets (:meth:`AdaptationOptions.named`): ``"robust"`` (the
#: default options: noise-sized dead zone, no update on clipped joints) and ``"plain"``
#: (the paper's law, eq. (7), unmodified).
ADAPTATIONS: tuple[str, ...] = ("robust", "plain")

#: ``epsilon``: share of the velocity noise's second moment allowed outside the "auto"
#: dead zone (:func:`noise_dead_zone`). 1e-3 cuts the plain law's noise-driven drift a
#: thousandfold.
NOISE_TAIL: float = 1e-3

_SATURATION = ("stop", "ignore")


def chi2_sf(x: float, k: int) -> float:
    """Survival function ``P(X > x)`` of a chi-square variable with ``k >= 1`` dof.

    Closed forms: ``k = 2m``: ``exp(-x/2) sum_{j<m} (x/2)^j / j!``; ``k = 2m + 1``:
    ``erfc(sqrt(x/2)) + exp(-x/2) sum_{j=1..m} (x/2)^(j-1/2) / Gamma(j + 1/2)``.
    """
    if x <= 0:
        return 1.0
    h = 0.5 * x
    if k % 2 == 0:
        term, total = 1.0, 1.0
        for j in range(1, k // 2):
            term *= h / j
            total += term
        return math.exp(-h) * total
    total = math.erfc(math.sqrt(h))
    term = math.sqrt(h) / math.gamma(1.5)
    for j in range(1, (k - 1) // 2 + 1):
        total += math.exp(-h) * term
        term *= h / (j + 0.5)
    return total


def chi2_isf(p: float, k: int) -> float:
    """Return ``x`` with ``P(X > x) = p`` for ``X ~ chi2_k`` (bisection to 1e-12 relative)."""
    lo, hi = 0.0, max(1.0, float(k))
    while chi2_sf(hi, k) > p:
        hi *= 2.0
    while hi - lo > 1e-12 * hi:
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if chi2_sf(mid, k) > p else (lo, mid)
    return 0.5 * (lo + hi)


def noise_dead_zone(
    position_gain: Any,
    velocity_noise_std: Any = None,
    encoder_resolution: Any = None,
    *,
    tail: float = NOISE_TAIL,
) -> float:
    """Dead zone ``delta`` (rad/s) that measurement noise alone can leave only rarely.

    The measured ``s = e_dot + L e`` carries ``n = n_v + L n_q``: the velocity noise
    ``n_v`` (independent, ``N(0, sigma_i^2)``) and the encoder error ``n_q`` (``|n_q,j| <=
    Delta_j / 2``). Then::

        delta = sigma_max sqrt(chi2_{n+2}^-1(1 - tail))
              + sqrt(sum_i (sum_j |L_ij| Delta_j / 2)^2)

    The second term bounds ``||L n_q||`` for every encoder error; the first is the radius
    ``r`` with ``E[||n_v||^2 1{||n_v|| > r}] <= tail E[||n_v||^2]`` (for equal ``sigma``
    exactly: ``E[X 1{X > c}] = n P(chi2_{n+2} > c)`` for ``X ~ chi2_n``; unequal ``sigma``
    are bounded by ``sigma_max``). By the triangle inequality ``||n|| > delta`` needs
    ``||n_v|| > r``. See ``docs/robust_adaptation.md``.

    Parameters
    ----------
    position_gain : array_like, shape (n, n) or (n,)
        ``L``, the gain of the position error in ``s`` (``Lambda``; a vector is a diagonal).
    velocity_noise_std : float or array_like, shape (n,), optional
        ``sigma`` (rad/s), ``>= 0``.
    encoder_resolution : float or array_like, shape (n,), optional
        ``Delta`` (rad), ``> 0``.
    tail : float
        ``epsilon`` in ``(0, 1)``; default :data:`NOISE_TAIL`.

    Returns
    -------
    float
        ``delta >= 0`` (0 when neither noise is given).
    """
    L = np.asarray(position_gain, dtype=np.float64)
    if L.ndim == 1:
        L = np.diag(L)
    n = L.shape[0]
    tail = as_scalar("tail", tail, positive=True)
    if tail >= 1:
        raise InvalidInputError(f"tail must be in (0, 1), got {tail}")
    delta = 0.0
    if velocity_noise_std is not None:
        sigma = as_broadcast("velocity_noise_std", velocity_noise_std, n, non_negative=True)
        smax = float(sigma.max())
        if smax > 0:
            delta += smax * math.sqrt(chi2_isf(tail, n + 2))
    if encoder_resolution is not None:
        step = as_broadcast("encoder_resolution", encoder_resolution, n, positive=True)
        delta += float(np.linalg.norm(np.abs(L) @ (0.5 * step)))
    return delta


_PER_PARAMETER = "a scalar or one per parameter"


@dataclass(frozen=True)
class AdaptationOptions:
    """Modifications of the adaptation law (robust by default: see the module docstring).

    The defaults are the robust law: a dead zone sized from the measurement noise the
    controller is told about (none: the paper's law) and no update on clipped joints
    (torque limit told: see
    :meth:`~regressor_ctrl.control.AdaptiveController.declare_imperfections`).
    :meth:`plain` is the paper's law, eq. (7), whatever the noise.

    Parameters
    ----------
    dead_zone : float or "auto"
        ``delta >= 0`` (rad/s): no adaptation while ``||s||_2 <= delta``. Stops noise and
        friction-induced residuals from driving the estimates (a robustness fix that
        leaves a bounded tracking error of order ``delta``). ``"auto"`` (default):
        ``delta`` from the declared noise (:func:`noise_dead_zone`), 0 without.
    saturation : {"stop", "ignore"}
        ``"stop"`` (default): a sample whose applied torque is clipped on some joints
        adapts with those joints' ``s_i`` set to 0 (needs the torque limit declared;
        the loop hook ``observe_applied_torque`` reports the applied torque);
        ``"ignore"``: the paper's law, which winds up while the actuator saturates.
    bounds : tuple of (array_like, array_like), optional
        ``(lower, upper)``, each a scalar or shape ``(m,)`` (``-inf``/``inf`` allowed):
        the estimates are kept in this box. By default by projection: after each update
        the estimate is clipped to the box (in continuous time, a component at a bound
        stops while its rate points outward). Needs a diagonal ``Gamma``: clipping
        component by component is the projection onto the box in the metric
        ``Gamma^-1`` of the Lyapunov function only when ``Gamma`` is diagonal, so a
        non-diagonal ``Gamma`` with bounds raises :class:`GainError`.
    sigma : float or array_like, shape (m,)
        ``sigma >= 0`` (1/s scaled by ``Gamma^-1``): sigma-modification, the rate gets
        ``-Gamma sigma (a_hat - a_hat0)``, which pulls the estimates toward ``a_hat0``
        and bounds drift at the price of a bias.
    stop_on_sign_change : bool
        The paper's implementation remark, "stop adapting the parameters and resume as
        soon as the signs of their derivatives change". Our reading (it needs ``bounds``):
        when an update would take an estimate ``a_hat_i`` out of its bounds, adaptation of
        that parameter stops, leaving it at its last value inside the box (it is not
        clipped to the bound); it resumes at the first sample where the sign of its
        update has changed, i.e. points back into the box. Projection, by contrast,
        moves the estimate onto the bound and lets it leave as soon as the update points
        inward. Like ``bounds``, needs a diagonal ``Gamma``.
    frozen : bool or array_like of bool, shape (m,)
        Freeze all (``True``) or some estimates: their rate is zero. The free estimates
        ``F`` follow the law of the reduced parameter vector, ``r_F = -Gamma_FF g_F``
        with the sub-block ``Gamma_FF`` of ``Gamma`` (for a diagonal ``Gamma`` this is
        zeroing the frozen rates; for a full ``Gamma`` it keeps
        ``V = 1/2 s^T H s + 1/2 a_tilde_F^T Gamma_FF^-1 a_tilde_F`` a Lyapunov function
        when the frozen estimates are exact, which zeroing rows of ``-Gamma g`` would not).
        A controller started with ``frozen=True`` and ``a_hat0`` set is a
        fixed-parameter controller with the same structure.
    discrete : bool
        ``True``: explicit Euler at the control rate (the paper's implementation);
        ``False``: trapezoidal integration of the continuous-time law (see the module
        docstring).
    physical_consistency : bool
        Keep every 10-vector block of the estimate physically consistent: after each
        update (and on the initial estimate ``a_hat0``, which is replaced by its
        projection, e.g. the default zeros of a payload by a tiny consistent body), each
        block ``phi`` whose pseudo-inertia ``J`` has an eigenvalue below
        ``consistency_margin`` is replaced by the nearest ``phi'`` with
        ``J(phi') >= consistency_margin 1`` in the metric ``Gamma_bb^-1`` (``Gamma_bb``
        the block's 10x10 block of ``Gamma``), which is the metric of the Lyapunov
        function ``V = 1/2 s^T H s + 1/2 a_tilde^T Gamma^-1 a_tilde``: for a true payload
        in the set, the projection never increases ``V`` (it is non-expansive toward
        every point of the convex set). Solved iteratively
        (:func:`~regressor_ctrl.dynamics.inertial.project_physically_consistent` with
        ``metric``, about 60 iterations, ~1 ms, when the block is outside the set; no
        cost otherwise). Only for an adapted vector made of 10-vector blocks: a payload
        parameterisation, or all parameters of a model without extra (friction, rotor)
        columns; the controller raises :class:`InvalidInputError` otherwise. With
        several blocks ``Gamma`` must be block-diagonal (no gain coupling two bodies),
        else :class:`GainError` (like ``bounds`` with a non-diagonal ``Gamma``: the
        blockwise projection is the ``Gamma^-1`` one only then). Not with ``bounds``
        (two successive projections are not the projection onto the intersection). A
        block with a frozen estimate is not projected, neither at the start nor after an
        update (frozen values never change).
        :meth:`AdaptationLaw.rate` (the continuous-time rate) does not include it.
    consistency_margin : float
        ``eps > 0`` of ``J >= eps 1``, in the SI units of ``J`` (kg in the mass entry,
        kg.m^2 in the second moments ``Sigma``); default ``1e-6``.
    """

    dead_zone: float | Literal["auto"] = "auto"
    saturation: Literal["stop", "ignore"] = "stop"
    bounds: tuple[Any, Any] | None = None
    sigma: Any = 0.0
    stop_on_sign_change: bool = False
    frozen: Any = False
    discrete: bool = True
    physical_consistency: bool = False
    consistency_margin: float = 1e-6

    def __post_init__(self) -> None:
        for flag in ("stop_on_sign_change", "discrete", "physical_consistency"):
            as_flag(flag, getattr(self, flag))
        if not (isinstance(self.dead_zone, str) and self.dead_zone == "auto"):
            if isinstance(self.dead_zone, str):
                raise InvalidInputError(
                    f"dead_zone must be 'auto' or a number >= 0 (rad/s), got "
                    f"{self.dead_zone!r}"
                )
            as_scalar("dead_zone (rad/s)", self.dead_zone, non_negative=True)
        if not (isinstance(self.saturation, str) and self.saturation in _SATURATION):
            raise InvalidInputError(
                f"saturation must be one of {_SATURATION}, got {format_value(self.saturation)}"
            )
        try:
            sigma = as_real_array("sigma", self.sigma, ("m",))
        except InvalidInputError:
            sigma = np.array(np.nan)
        if sigma.ndim > 1 or not np.all(np.isfinite(sigma)) or np.any(sigma < 0):
            raise InvalidInputError(
                f"sigma must be a finite scalar or vector >= 0, got {format_value(self.sigma)}"
            )
        if self.bounds is not None and (
            isinstance(self.bounds, (str, bytes)) or not _is_pair(self.bounds)
        ):
            raise InvalidInputError(
                f"bounds must be a pair (lower, upper) of scalars or vectors, got "
                f"{format_value(self.bounds)}"
            )
        if self.stop_on_sign_change and self.bounds is None:
            raise InvalidInputError(
                "stop_on_sign_change stops an estimate at its bounds: give bounds=(lo, hi)"
            )
        as_scalar(
            "consistency_margin", self.consistency_margin, positive=True,
            unit="SI units of the pseudo-inertia",
        )  # fmt: skip
        if self.physical_consistency and self.bounds is not None:
            raise InvalidInputError(
                "physical_consistency and bounds cannot be combined (clipping to the box and "
                "projecting onto the consistent set, one after the other, is not the "
                "projection onto their intersection): drop one of them"
            )

    @classmethod
    def plain(cls, **changes: Any) -> AdaptationOptions:
        """Return the paper's law, eq. (7): no dead zone, adapting through saturation.

        Other fields (``bounds``, ``sigma``, ...) may be given as keywords.
        """
        return cls(**{"dead_zone": 0.0, "saturation": "ignore", **changes})

    @classmethod
    def named(cls, name: str, **changes: Any) -> AdaptationOptions:
        """Return the preset ``name`` of :data:`ADAPTATIONS`: ``"robust"`` or ``"plain"``."""
        if name == "robust":
            return cls(**changes)
        if name == "plain":
            return cls.plain(**changes)
        raise InvalidInputError(f"adaptation must be one of {ADAPTATIONS}, got {name!r}")

    def modified_fields(self) -> tuple[str, ...]:
        """Names of the fields set away from their defaults, in the order of the fields.

        For the laws that honour only some of the options (the composite and natural
        controllers take ``dead_zone`` and ``saturation``): a scalar default compares
        with every entry of a vector value (``sigma=np.zeros(m)`` is the default).
        """
        return tuple(
            f.name for f in fields(self) if _differs(getattr(self, f.name), f.default)
        )

    @property
    def robust(self) -> bool:
        """True unless these are the paper's law's options (no dead zone, ``"ignore"``)."""
        return not (self.dead_zone == 0 and self.saturation == "ignore")


def _differs(value: Any, default: Any) -> bool:
    """Tell whether an option's ``value`` is not its ``default`` (``modified_fields``)."""
    if default is None:
        return value is not None
    if isinstance(value, str) or isinstance(default, str):
        return bool(value != default)
    return bool(np.any(np.asarray(value, dtype=np.float64) != float(default)))


def _is_pair(x: Any) -> bool:
    try:
        return len(x) == 2
    except TypeError:
        return False


class AdaptationLaw:
    """State and update of the estimate ``a_hat`` (see the module docstring).

    Parameters
    ----------
    Gamma : float or array_like, shape (m,) or (m, m)
        Adaptation gain, symmetric positive definite.
    a_hat0 : array_like, shape (m,)
        Initial estimate (SI units of the parameters).
    options : AdaptationOptions
        Modifications of the law.
    inertial_blocks : int, optional
        Number of 10-vector blocks of inertial parameters making up ``a`` (``m == 10 *
        inertial_blocks``); required by ``options.physical_consistency``.

    Raises
    ------
    GainError
        ``Gamma`` not symmetric positive definite, or not diagonal while
        ``options.bounds`` (or ``stop_on_sign_change``) is set: the component-wise box
        is a projection only in a diagonal metric.
    ShapeError, NonFiniteError, InvalidInputError
        Bad shapes, bounds with ``lower > upper``, ``a_hat0`` outside the bounds, or
        ``physical_consistency`` without ``inertial_blocks`` matching ``m``.
    """

    def __init__(
        self,
        Gamma: Any,
        a_hat0: Any,
        options: AdaptationOptions,
        *,
        inertial_blocks: int | None = None,
    ) -> None:
        self.a_hat0 = as_vector("a_hat0", a_hat0, np.size(a_hat0))
        m = self.m = self.a_hat0.size
        self.options = options
        self._n_blocks = 0
        if options.physical_consistency:
            if inertial_blocks is None or N_INERTIAL * int(inertial_blocks) != m:
                raise InvalidInputError(
                    "physical_consistency needs an estimate made of 10-vector blocks of "
                    f"inertial parameters; got m = {m} parameters and inertial_blocks = "
                    f"{inertial_blocks!r}: adapt a payload (payload_parameters) or all the "
                    "parameters of a model without extra columns, or turn the option off"
                )
            self._n_blocks = int(inertial_blocks)
        self.Gamma = as_gain_matrix("Gamma", Gamma, m)
        self.options = options
        self._diag = bool(np.count_nonzero(self.Gamma - np.diag(np.diag(self.Gamma))) == 0)
        self._gdiag = np.diag(self.Gamma).copy()
        if options.bounds is not None and not self._diag:
            what = "stop_on_sign_change" if options.stop_on_sign_change else "bounds"
            raise GainError(
                "Gamma",
                self.Gamma,
                f"must be diagonal when the adaptation has {what}: clipping each estimate "
                "to its interval is the projection onto the box (in the metric Gamma^-1 "
                "of the Lyapunov function) only for a diagonal Gamma; use a diagonal "
                "Gamma (a vector, shape (m,)) or drop the bounds",
            )
        self._sigma = as_broadcast("sigma", options.sigma, m, hint=_PER_PARAMETER)
        self._has_sigma = bool(np.any(self._sigma > 0))
        self._frozen0 = as_mask("frozen", options.frozen, m)
        if options.bounds is None:
            self.lower = np.full(m, -np.inf)
            self.upper = np.full(m, np.inf)
        else:
            self.lower, self.upper = as_box("bounds", options.bounds, m)
            outside = np.flatnonzero((self.a_hat0 < self.lower) | (self.a_hat0 > self.upper))
            if outside.size:
                raise InvalidInputError(
                    f"a_hat0 is outside the bounds at index {outside.tolist()}: "
                    "start the estimates inside the box"
                )
        self._bounded = options.bounds is not None
        # -Gamma_ii: the diagonal rate (-Gamma_ii) g_i is bit for bit -(Gamma_ii g_i), one
        # NumPy call instead of two
        self._neg_gdiag = -self._gdiag
        self._auto_dz = isinstance(options.dead_zone, str)
        #: Dead zone in force (rad/s): ``options.dead_zone``, or the declared noise's band.
        self.dead_zone = 0.0 if self._auto_dz else float(options.dead_zone)
        self._adapting_last = True
        if self._n_blocks:
            self._projectors = [
                ConsistencyProjector(M, float(self.options.consistency_margin))
                for M in self._block_metrics()
            ]
            self.a_hat0 = self._project(self.a_hat0, self._frozen0)
        self.reset()

    @property
    def linear_update(self) -> bool:
        """Whether the update is ``a_hat += dt r`` (or the trapezoid), ``r = -Gamma Y^T s``.

        False with bounds, sigma-modification or the physical-consistency projection
        (the compiled step of :mod:`regressor_ctrl.accel` covers only the linear update;
        the dead zone and freezing are in it).
        """
        return not (self._bounded or self._has_sigma or self._n_blocks)

    @property
    def inertial_blocks(self) -> int:
        """Number of 10-vector blocks projected onto the physically consistent set (0: off)."""
        return self._n_blocks

    # --- state ------------------------------------------------------------------------
    def reset(self) -> None:
        """Back to ``a_hat0``, the options' frozen mask, no sample held."""
        self.a_hat = self.a_hat0.copy()
        self.frozen = self._frozen0.copy()
        self._update_free_block()
        self.stopped = np.zeros(self.m, dtype=bool)
        self._stop_sign = np.zeros(self.m)
        self._t_prev: float | None = None
        self._rate_prev = np.zeros(self.m)
        #: Rate ``r`` computed at the last sample (units of ``a`` per second).
        self.a_hat_dot = np.zeros(self.m)

    # --- the law ----------------------------------------------------------------------
    def _raw_rate(self, a: np.ndarray, Yts: np.ndarray, adapting: bool) -> np.ndarray:
        if not adapting:
            return np.zeros(self.m)
        g = Yts + self._sigma * (a - self.a_hat0) if self._has_sigma else Yts
        if self._diag:
            r = self._neg_gdiag * g
            if self._any_frozen:  # (a boolean-mask assignment costs ~3 vector operations)
                r[self.frozen] = 0.0
        elif self._free is None:
            r = -(self.Gamma @ g)
        else:  # the reduced law on the free estimates: r_F = -Gamma_FF g_F
            r = np.zeros(self.m)
            r[self._free] = -(self._gamma_ff @ g[self._free])
        return r

    def _update_free_block(self) -> None:
        """Cache the free indices ``F`` and ``Gamma_FF`` (non-diagonal Gamma only)."""
        self._any_frozen = bool(self.frozen.any())
        if self._diag or not self._any_frozen:
            self._free: np.ndarray | None = None
            return
        self._free = np.flatnonzero(~self.frozen)
        self._gamma_ff = self.Gamma[np.ix_(self._free, self._free)]

    def set_dead_zone(self, delta: float) -> None:
        """Set the band of ``dead_zone="auto"`` (rad/s, ``>= 0``); a fixed one is kept.

        Called once at set-up (e.g. with :func:`noise_dead_zone` of the declared noise).
        """
        if self._auto_dz:
            self.dead_zone = as_scalar("dead zone (rad/s)", delta, non_negative=True)

    def adapting(self, s: np.ndarray) -> bool:
        """Return False inside the dead zone ``||s|| <= delta``, else True."""
        dz = self.dead_zone
        # math.sqrt of the dot product: bit for bit float(np.sqrt(s @ s)), half the cost
        return dz == 0.0 or math.sqrt(s.dot(s)) > dz

    def replace_rate(self, Yts: np.ndarray) -> None:
        """Recompute the held rate of the last sample from another ``Y^T s`` (shape ``(m,)``).

        For the saturation rule: the controller passes ``Y^T s`` with the clipped joints'
        ``s_i`` zeroed; the dead-zone decision of the sample is kept.
        """
        self._rate_prev = self._raw_rate(self.a_hat, Yts, self._adapting_last)
        self.a_hat_dot = self._rate_prev

    def rate(self, a: np.ndarray, Yts: np.ndarray, s: np.ndarray) -> np.ndarray:
        """Continuous-time rate ``a_hat_dot`` at the estimate ``a``, shape ``(m,)``.

        Includes the dead zone, sigma-modification, freezing and the projection onto the
        bounds (a component at a bound with an outward rate is zeroed; for
        ``stop_on_sign_change`` this is its continuous-time limit). Stateless: for
        integrating ``a_hat`` together with the plant.
        """
        r = self._raw_rate(a, Yts, self.adapting(s))
        if self._bounded:
            r[((a >= self.upper) & (r > 0)) | ((a <= self.lower) & (r < 0))] = 0.0
        return r

    def step(self, t: float, Yts: np.ndarray, s: np.ndarray) -> np.ndarray:
        """Advance the estimate to sample time ``t`` and return it (the value to use now).

        Parameters
        ----------
        t : float
            Sample time (s); must not decrease between calls (call :meth:`reset` first).
        Yts : numpy.ndarray, shape (m,)
            ``Y^T s`` at this sample.
        s : numpy.ndarray, shape (nv,)
            Sliding variable at this sample (for the dead zone).

        Raises
        ------
        InvalidInputError
            If ``t`` is earlier than the previous sample.
        """
        adapting = self._adapting_last = self.adapting(s)
        if self._t_prev is not None:
            dt = t - self._t_prev
            if dt < 0:
                raise InvalidInputError(
                    f"control time went backwards ({t} s after {self._t_prev} s); "
                    "call reset() before restarting a run"
                )
            if dt > 0:
                inc = dt * self._rate_prev
                if not self.options.discrete:
                    r_now = self._raw_rate(self.a_hat + inc, Yts, adapting)
                    inc = 0.5 * (inc + dt * r_now)
                self._apply(inc)
        self._t_prev = t
        self._rate_prev = self._raw_rate(self.a_hat, Yts, adapting)
        self.a_hat_dot = self._rate_prev
        return self.a_hat

    def set_frozen(self, mask: Any) -> None:
        """Freeze the estimates where ``mask`` (bool, scalar or shape ``(m,)``) is true.

        Takes effect at once: a pending update of a newly frozen estimate is dropped.
        """
        self.frozen = as_mask("mask", mask, self.m)
        self._update_free_block()
        self._rate_prev = np.where(self.frozen, 0.0, self._rate_prev)

    def _block_metrics(self) -> list[np.ndarray]:
        """``Gamma_bb^-1`` of each 10-vector block; Gamma must be block-diagonal."""
        n = N_INERTIAL
        off = self.Gamma.copy()
        for b in range(self._n_blocks):
            off[n * b : n * (b + 1), n * b : n * (b + 1)] = 0.0
        if np.any(off != 0.0):
            raise GainError(
                "Gamma",
                self.Gamma,
                "must be block-diagonal in 10x10 blocks (one per body) with "
                "physical_consistency: projecting each body's 10-vector separately is the "
                "projection in the metric Gamma^-1 of the Lyapunov function only when no "
                "gain couples two bodies",
            )
        metrics = []
        for b in range(self._n_blocks):
            G = self.Gamma[n * b : n * (b + 1), n * b : n * (b + 1)]
            M = np.linalg.inv(G)
            metrics.append(0.5 * (M + M.T))
        return metrics

    def _project(self, a: np.ndarray, frozen: np.ndarray) -> np.ndarray:
        """Each 10-vector block without frozen entries projected onto ``J >= eps 1``."""
        out = a.copy()
        for b, project in enumerate(self._projectors):
            sl = slice(N_INERTIAL * b, N_INERTIAL * (b + 1))
            if not frozen[sl].any():
                out[sl] = project(a[sl])
        return out

    def _apply(self, inc: np.ndarray) -> None:
        a_new = self.a_hat + inc
        if self._n_blocks:
            self.a_hat = self._project(a_new, self.frozen)
            return
        if not self._bounded:
            self.a_hat = a_new
            return
        if not self.options.stop_on_sign_change:
            self.a_hat = np.clip(a_new, self.lower, self.upper)
            return
        sign = np.sign(inc)
        resume = self.stopped & (sign != 0) & (sign == -self._stop_sign)
        self.stopped &= ~resume
        leaving = ~self.stopped & ((a_new < self.lower) | (a_new > self.upper))
        self._stop_sign[leaving] = sign[leaving]
        self.stopped |= leaving
        inc = np.where(self.stopped, 0.0, inc)
        self.a_hat = self.a_hat + inc
