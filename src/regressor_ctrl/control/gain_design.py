"""A scale-aware adaptation gain: a scalar ``Gamma`` capped by the regressor's excitation.

A scalar ``Gamma`` treats parameters of very different sizes alike. On a 7-DoF arm the
regressor's columns span decades (a heavy link's gravity column is ~100 N.m per unit,
a wrist inertia's ~0.01), so with the ``Gamma = 1`` (SI units) that adapts a payload in
a second or two, the strongly excited directions adapt at hundreds of 1/s, which the
sampled (Euler) update cannot follow: the loop diverges within tens of milliseconds.
:func:`rate_limited_gamma` keeps the scalar gain where it is slow enough and caps the
adaptation rate where it is not.

Derivation. With ``a_tilde = a_hat - a`` the closed loop of the joint law is::

    H s_dot + (C + K_D) s = Y a_tilde,        a_tilde_dot = -Gamma Y^T s.

When the parameters adapt slowly compared with the sliding variable (which settles at the
rate ``K_D / H``, ``2 lambda`` for ``K_D = 2 lambda H``), ``s`` follows
``s ~ K_D^-1 Y a_tilde``, so ``a_tilde_dot ~ -Gamma Y^T K_D^-1 Y a_tilde``; averaged over
the desired trajectory, ``a_tilde_dot ~ -Gamma M a_tilde`` with the excitation matrix::

    M = 1/N sum_k Y_k^T K_D^-1 Y_k,     Y_k = Y(q_d(t_k), v_d(t_k), v_d(t_k), a_d(t_k))

(``Y`` at the desired states, where ``qr = q_d`` since the error is zero). A gain
``Gamma_0`` (scalar or diagonal) gives the rates ``eig(Gamma_0 M)``, unbounded as the
excitation grows. The gain::

    Gamma = (M / r_max + Gamma_0^-1)^-1

is the harmonic combination of ``Gamma_0`` and ``r_max M^-1``: for ``Gamma_0 = g I`` and
an eigenvector of ``M`` with excitation ``mu`` the rate is
``g mu r_max / (g mu + r_max) <= min(g mu, r_max)``: the scalar gain's rate ``g mu``
where that is small, the cap ``r_max`` (1/s) where the scalar gain would be too fast.
``Gamma`` is symmetric positive definite, equals ``Gamma_0`` when nothing is excited, and
is covariant: in other parameter units ``a' = C^-1 a`` (``Y' = Y C``) with
``Gamma_0' = C^-1 Gamma_0 C^-1`` it is ``C^-1 Gamma C^-1``, the same physical law.

The weakly excited directions (a payload's rotational inertia on a slow motion) keep the
modest ``Gamma_0``: normalising them to the cap too would make their estimates swing by
orders of magnitude on the residuals of the other parameters, and an inertia estimate far
above the joint's true inertia turns the ``-Lambda e_dot`` part of ``qr_ddot`` into a
derivative gain the sampled loop cannot take.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from .._validation import (
    as_broadcast,
    as_gain_matrix,
    as_gain_vector,
    as_int,
    as_scalar,
    as_vector,
    check_callable,
    check_model,
)
from ..dynamics.inertial import check_mass_matrix
from ..exceptions import InvalidInputError, RegressorCtrlError
from ._parameters import as_parameterization

#: Most trajectory samples :func:`design_gains` evaluates (each costs a regressor).
MAX_SAMPLES = 100_000

__all__ = [
    "DEFAULT_LENGTH_SCALE",
    "SAMPLING_MARGIN",
    "GainDesign",
    "body_length_scales",
    "design_gains",
    "excitation_matrix",
    "gamma0_weights",
    "rate_limited_gamma",
]


def excitation_matrix(
    parameterization: Any,
    trajectory: Callable[[float], tuple[Any, Any, Any]],
    Kd: Any,
    times: Any,
) -> np.ndarray:
    """Return ``M = 1/N sum_k Y_k^T K_D^-1 Y_k`` along the desired trajectory, (m, m).

    Parameters
    ----------
    parameterization : Parameterization or DynamicsModel
        What is adapted (as for :class:`AdaptiveController`); ``Y_k`` has its ``m``
        columns.
    trajectory : callable
        ``trajectory(t) -> (q_d, v_d, a_d)``, each shape ``(nv,)`` (rad, rad/s, rad/s^2).
    Kd : float or array_like, shape (nv,) or (nv, nv), or callable
        The controller's ``K_D`` (N.m.s/rad), symmetric positive definite; or
        ``Kd(q) -> (nv, nv)`` for a configuration-dependent one (Remark 3's
        ``lam H(q)``), taken at each ``q_d(t_k)``.
    times : array_like, shape (N,)
        Sample times (s), at least one.

    Returns
    -------
    numpy.ndarray, shape (m, m)
        Symmetric positive semi-definite. For ``a`` in the parameters' units,
        ``a^T M a`` is the mean of ``(Y a)^T K_D^-1 (Y a)`` (N.m.rad/s), and for a gain
        ``Gamma`` the eigenvalues of ``Gamma M`` are adaptation rates (1/s).

    Raises
    ------
    ShapeError, InvalidInputError
        ``times`` empty, not a vector, or not finite.
    GainError, ShapeError
        Bad ``Kd``.
    """
    param = as_parameterization(parameterization)
    model = param.model
    nv = int(model.nv)
    check_callable("trajectory", trajectory, "trajectory(t) -> (q_d, v_d, a_d)")
    K_of_q = Kd if callable(Kd) else None
    K_chol = None if K_of_q is not None else np.linalg.cholesky(as_gain_matrix("Kd", Kd, nv))
    ts = as_broadcast("times", times, None, min_size=1, note="s")
    m = int(param.n_coordinates)
    M = np.zeros((m, m))
    for t in ts:
        q_d, v_d, a_d = trajectory(float(t))
        if K_of_q is not None:
            K_chol = np.linalg.cholesky(as_gain_matrix("Kd", K_of_q(q_d), nv))
        Y = param.project(model.regressor(q_d, v_d, v_d, a_d))
        assert K_chol is not None
        W = np.linalg.solve(K_chol, Y)  # W^T W = Y^T K^-1 Y
        M += W.T @ W
    M /= ts.size
    return 0.5 * (M + M.T)


def rate_limited_gamma(
    parameterization: Any,
    trajectory: Callable[[float], tuple[Any, Any, Any]],
    Kd: Any,
    times: Any,
    *,
    gamma0: Any = 1.0,
    max_rate: float = 20.0,
) -> np.ndarray:
    """Return ``Gamma = (M / max_rate + Gamma_0^-1)^-1`` (see the module docstring), (m, m).

    Parameters
    ----------
    parameterization, trajectory, Kd, times
        As for :func:`excitation_matrix`.
    gamma0 : float or array_like, shape (m,)
        ``Gamma_0``, the scalar (or diagonal) gain in the parameters' SI units, used
        where the trajectory excites the parameters weakly.
    max_rate : float
        ``r_max`` (1/s), the cap on the adaptation rate of any direction along the
        desired trajectory; keep it well below the control rate (the default 20/s is
        ``2 lambda`` for the default ``lambda = 10``, the sliding variable's bandwidth).

    Returns
    -------
    numpy.ndarray, shape (m, m)
        Symmetric positive definite, in general not diagonal: pass it as ``Gamma`` to
        :class:`AdaptiveController` (without ``bounds``). ``Gamma M`` has its eigenvalues
        below ``max_rate``.

    Raises
    ------
    InvalidInputError
        ``max_rate`` not positive.
    GainError
        ``gamma0`` not positive finite (a scalar or ``(m,)``).
    """
    max_rate = as_scalar("max_rate", max_rate, positive=True, unit="1/s")
    M = excitation_matrix(parameterization, trajectory, Kd, times)
    g = as_gain_vector("gamma0", gamma0, M.shape[0])  # Gamma_0's diagonal
    G = np.linalg.inv(M / max_rate + np.diag(1.0 / g))
    return 0.5 * (G + G.T)


# --- the default gains of a robot ------------------------------------------------------
#: Length power of each inertial suffix: m -> kg, m c -> kg.m, I -> kg.m^2.
_LENGTH_POWER = {"m": 0, "mcx": 1, "mcy": 1, "mcz": 1}
_LENGTH_POWER.update({s: 2 for s in ("Ixx", "Ixy", "Iyy", "Ixz", "Iyz", "Izz", "armature")})
#: Length scale (m) used when no body of the model has a mass to measure one from.
DEFAULT_LENGTH_SCALE = 0.1
#: Sampled-loop margin: the fastest mode of the feedback at the start, times the control
#: period, must stay below this (see :func:`design_gains`). On
#: ``tests/data/light_wrist_arm.urdf`` at 500 Hz the adaptive loop ran with
#: ``T (2 lambda + lambda) = 1.8`` (lambda = 300) and diverged at 2.4 (lambda = 400): 0.5
#: is a factor of about 4 below the measured limit.
SAMPLING_MARGIN = 0.5


def body_length_scales(model: Any) -> dict[str, float]:
    """RMS distance (m) of each body's mass from its joint's origin, by body name.

    ``r_j = sqrt(tr(I_j) / (2 m_j))`` with ``I_j`` the body's rotational inertia about the
    joint origin (``tr I_o = 2 sum m_k |x_k|^2`` for any mass distribution). Bodies without
    mass get the median of the others, or :data:`DEFAULT_LENGTH_SCALE` (0.1 m) when no
    body has a mass. Keys are the bodies' names (the URDF child links of the joints, see
    :func:`regressor_ctrl.dynamics.inertial.body_names`); a model without a Pinocchio tree
    gives an empty dict.
    """
    from ..dynamics.inertial import body_names

    pm = getattr(model, "pinocchio_model", None)
    if pm is None:
        return {}
    names = body_names(pm)
    radii: list[float | None] = []
    for j in range(1, pm.njoints):
        inertia = pm.inertias[j]
        m = float(inertia.mass)
        if m <= 0.0:
            radii.append(None)
            continue
        c = np.asarray(inertia.lever)
        I_o = np.asarray(inertia.inertia) + m * (float(c @ c) * np.eye(3) - np.outer(c, c))
        radii.append(float(np.sqrt(max(np.trace(I_o), 0.0) / (2.0 * m))))
    known = [r for r in radii if r is not None and r > 0.0]
    fill = float(np.median(known)) if known else DEFAULT_LENGTH_SCALE
    return {
        n: (r if r is not None and r > 0.0 else fill)
        for n, r in zip(names, radii, strict=True)
    }


def gamma0_weights(
    parameterization: Any, lengths: dict[str, float] | None = None
) -> np.ndarray:
    """Dimensionally consistent diagonal of ``Gamma_0``, relative to a mass: shape (m,).

    A parameter of unit ``kg.m^k`` gets the weight ``r^(2k)`` (``r`` in m), so that
    ``Gamma_0 = gamma0 * diag(weights)`` moves every parameter of a body by the same
    relative amount: a mass gets ``gamma0``, a first moment ``gamma0 r^2``, an inertia (or
    a rotor inertia) ``gamma0 r^4``. ``r`` is the length scale of the body the parameter
    belongs to (:func:`body_length_scales`; a payload takes that of the body carrying its
    link). Parameters whose unit cannot be read from their name (friction columns,
    custom names) get the weight 1.

    Parameters
    ----------
    parameterization : Parameterization or DynamicsModel
        What is adapted; the names are ``"<body>.<suffix>"`` (all parameters),
        ``"<body>.<suffix> + ..."`` (base parameters: the first term gives the unit) or
        ``"payload@<link>.<suffix>"``.
    lengths : dict, optional
        Body name -> length scale (m); default :func:`body_length_scales` of the model.
    """
    param = as_parameterization(parameterization)
    model = param.model
    if lengths is None:
        lengths = body_length_scales(model)
    fallback = float(np.median(list(lengths.values()))) if lengths else DEFAULT_LENGTH_SCALE
    weights = np.ones(int(param.n_coordinates))
    for i, name in enumerate(param.names):
        lead = str(name).split(" ", 1)[0]
        owner, _, suffix = lead.rpartition(".")
        power = _LENGTH_POWER.get(suffix)
        if power is None:
            continue
        if owner.startswith("payload@"):
            r = _carrier_length(model, owner[len("payload@") :], lengths, fallback)
        else:
            r = lengths.get(owner, fallback)
        weights[i] = r ** (2 * power)
    return weights


def _carrier_length(
    model: Any, link: str, lengths: dict[str, float], fallback: float
) -> float:
    """Length scale of the body that carries ``link`` (a payload's)."""
    from ..dynamics.inertial import body_names
    from ..dynamics.payload import link_attachment

    pm = getattr(model, "pinocchio_model", None)
    if pm is None:
        return fallback
    try:
        joint_id = link_attachment(model, link).joint_id
    except RegressorCtrlError:
        return fallback
    return lengths.get(body_names(pm)[joint_id - 1], fallback)


@dataclass(frozen=True, eq=False)
class GainDesign:
    """The gains :func:`design_gains` derives for a robot, a trajectory and what is adapted.

    Attributes
    ----------
    Lambda : float
        ``lambda`` (1/s): ``Lambda = lambda I`` of ``s = e_dot + Lambda e``, the
        computed-torque bandwidth, and every mode of the linearised PD loop.
    Kd : numpy.ndarray, shape (nv, nv)
        The constant ``K_D`` (N.m.s/rad): PD's velocity gain, and the adaptive law's when
        ``lam`` is ``None``.
    lam : float or None
        ``lam`` (1/s) of the adaptive law's ``K_D = lam H_hat(q)`` (Remark 3, ``2 lambda``);
        ``None`` when the adaptive law takes the constant ``Kd`` (a ``Kd`` given, or a
        nominal model without masses).
    Kp : numpy.ndarray, shape (nv, nv)
        PD's position gain (N.m/rad).
    k1, k2 : float
        Computed-torque gains ``2 lambda`` (1/s) and ``lambda^2`` (1/s^2).
    Gamma : numpy.ndarray or None, shape (m, m)
        ``(M / max_rate + Gamma_0^-1)^-1`` (see :func:`rate_limited_gamma`); ``None``
        without a parameterisation.
    gamma0 : numpy.ndarray or None, shape (m,)
        The diagonal of ``Gamma_0 = gain * gamma0_weights(parameterization)``.
    max_rate : float
        Cap on the adaptation rates (1/s).
    min_control_rate : float
        Lowest control rate (Hz) at which the sampled loop keeps the margin
        :data:`SAMPLING_MARGIN`: ``max(eig(H(q0)^-1 K_D) + lambda, max_rate) /
        SAMPLING_MARGIN`` with the adaptive law's ``K_D`` at the start (``lam H(q0)`` or
        ``Kd``; ``inf`` when ``H(q0)`` is singular).
    parameterization : Parameterization or None
        What ``Gamma`` adapts.
    q0 : numpy.ndarray, shape (nv,)
        The configuration whose mass matrix scaled ``K_D`` and ``K_P``.
    """

    Lambda: float
    Kd: np.ndarray
    Kp: np.ndarray
    k1: float
    k2: float
    Gamma: np.ndarray | None
    gamma0: np.ndarray | None
    max_rate: float
    min_control_rate: float
    lam: float | None = None
    parameterization: Any = None
    q0: np.ndarray | None = None

    def adaptive_controller(self, *, a_hat0: Any = None, options: Any = None) -> Any:
        """Return the :class:`AdaptiveController` with these gains (``a_hat0`` default 0).

        ``K_D = lam H_hat(q)`` (Remark 3) when :attr:`lam` is set, else the constant
        :attr:`Kd` (the joint law).
        """
        from .adaptive import AdaptiveController

        if self.parameterization is None or self.Gamma is None:
            raise InvalidInputError(
                "these gains were designed without a parameterisation: pass one to "
                "design_gains(model, trajectory, parameterization) for an adaptive controller"
            )
        if self.lam is not None:
            return AdaptiveController.remark3(
                self.parameterization,
                Lambda=self.Lambda,
                lam=self.lam,
                Gamma=self.Gamma,
                a_hat0=a_hat0,
                options=options,
            )
        return AdaptiveController(
            self.parameterization,
            Lambda=self.Lambda,
            Kd=self.Kd,
            Gamma=self.Gamma,
            a_hat0=a_hat0,
            options=options,
        )

    def pd_controller(self) -> Any:
        """Return the :class:`PDController` ``-K_D e_dot - K_P e`` with these gains."""
        from .pd import PDController

        return PDController(Kp=self.Kp, Kd=self.Kd)

    def computed_torque_controller(self, model: Any, parameters: Any = None) -> Any:
        """Return the :class:`ComputedTorqueController` of ``model`` with ``k1``, ``k2``."""
        from .computed_torque import ComputedTorqueController

        return ComputedTorqueController(model, self.k1, self.k2, parameters)


def design_gains(
    model: Any,
    trajectory: Callable[[float], tuple[Any, Any, Any]],
    parameterization: Any = None,
    *,
    duration: float | None = None,
    Lambda: float = 10.0,
    Kd: Any = None,
    Kp: Any = None,
    gamma0: float = 1.0,
    max_rate: float | None = None,
    q0: Any = None,
    inertia_model: Any = None,
    samples: int = 201,
    feedback: str = "inertia",
) -> GainDesign:
    r"""Derive every gain of the controllers from the robot's own numbers (the CLI's rule).

    The rule, for the nominal mass matrix ``H0 = H(q0)`` at the start:

    1. ``K_P = lambda^2 H0`` and ``K_D = 2 lambda H0`` (PD), ``Lambda = lambda I``:
       every mode of the linearised PD loop at ``lambda`` at the start however
       ill-conditioned ``H0`` is (light wrists); computed torque ``k1 = 2 lambda``,
       ``k2 = lambda^2``.
    2. The adaptive law's ``K_D`` is ``lam H_hat(q)`` with ``lam = 2 lambda`` (Remark 3
       of the paper: ``tau = H_hat (qr_ddot - lam s) + C_hat qr_dot + g_hat``, which
       makes ``Vdot = -lam s^T H s``): every mode at ``lambda`` at *every*
       configuration, with the current estimate, not only at ``q0``. A constant
       ``2 lambda H0`` is not enough where ``H(q)`` changes much along the motion:
       kinova's wrist starts with joints 4 and 6 almost parallel (``H0``'s smallest
       eigenvalue 8.8e-5 kg.m^2, 4.3e-4 at the end of the 20 deg move, its direction
       turned), and the slowest mode of ``H(q)^-1 2 lambda H0`` falls from 20/s to
       0.1/s (payload run: 28.5 deg, computed torque 19.5, ``lam H_hat(q)`` 6.2). A
       ``Kd`` given, or a nominal model without masses (``H_hat(q0) = 0``), gives the
       joint law with the constant ``Kd``.
    3. ``Gamma_0 = gamma0 * diag(w)`` with the dimensionally consistent weights of
       :func:`gamma0_weights`: a mass ``1``, a first moment ``r^2``, an inertia ``r^4``,
       ``r`` the RMS distance of the body's mass from its joint (for a payload, that of
       the body carrying it). A uniform ``Gamma_0`` (one gain for kg and kg.m^2) lets
       the weakly excited inertia estimates of a payload swing by orders of magnitude
       more than the wrist's own inertia; the estimated ``H_hat`` of a light wrist then
       turns ``-H_hat Lambda e_dot`` into a derivative gain the sampled loop cannot take
       (it needs ``T (K_D + lambda H_hat_ii) / H_ii < 2`` at the control period ``T``).
    4. ``Gamma = (M / max_rate + Gamma_0^-1)^-1`` along the desired trajectory
       (:func:`rate_limited_gamma` with the adaptive law's ``K_D`` at each sample,
       ``max_rate = 2 lambda`` by default): no parameter direction adapts faster than
       the sliding variable settles.
    5. The control rate must keep ``T max(eig(H0^-1 K_D) + lambda, max_rate)`` below
       :data:`SAMPLING_MARGIN` (0.5), ``K_D`` the adaptive law's at the start:
       ``min_control_rate`` is that bound (60 Hz for the default ``lambda = 10``; a
       user's ``Kd = k I`` on a light wrist raises it, to 8.4 kHz for ``Kd = 1`` on a
       2.4e-4 kg.m^2 wrist).

    Parameters
    ----------
    model : DynamicsModel
        The nominal model (the controller's).
    trajectory : callable
        ``trajectory(t) -> (q_d, v_d, a_d)`` (rad, rad/s, rad/s^2), shape ``(nv,)`` each.
    parameterization : Parameterization, optional
        What is adapted; without it ``Gamma`` is ``None`` (PD and computed torque only).
    duration : float, optional
        Length of the trajectory (s) sampled for ``M``; default 2 s.
    Lambda : float
        The scalar ``lambda`` of ``Lambda = lambda I`` (1/s).
    Kd, Kp : float or array_like, optional
        ``K_D`` (N.m.s/rad) and PD's ``K_P`` (N.m/rad) instead of the ``H0``-scaled
        defaults: a scalar (times the identity), a diagonal or a matrix. A ``Kd`` given
        is also the adaptive law's (joint law, no Remark 3).
    gamma0 : float
        The scalar of ``Gamma_0`` (SI units of a mass: kg^2 / J).
    max_rate : float, optional
        Cap on the adaptation rates (1/s); default ``2 lambda``.
    q0 : array_like, shape (nv,), optional
        The configuration for ``H0``; default ``q_d(0)``.
    inertia_model : DynamicsModel, optional
        The model whose ``H(q0)`` scales ``K_D`` and ``K_P`` (default ``model``); e.g. the
        plant when the nominal model has no masses (the adaptive law then takes this
        constant ``K_D``).
    samples : int
        Number of trajectory samples for ``M`` (1 to :data:`MAX_SAMPLES` = 100000).
    feedback : {"inertia", "constant"}
        The adaptive law's ``K_D``: ``"inertia"`` for ``2 lambda H_hat(q)`` (rule 2,
        where it applies), ``"constant"`` for the joint law with ``Kd`` (e.g. for laws
        without a Remark-3 form: composite, natural).

    Returns
    -------
    GainDesign

    Raises
    ------
    SingularMassMatrixError
        ``H(q0)`` of ``inertia_model`` is singular and ``Kd``/``Kp`` are not both given
        (the message names the bodies without mass).
    InvalidInputError, GainError
        Non-positive ``Lambda``, ``gamma0``, ``max_rate``, ``duration`` or ``samples``;
        ``Kd`` or ``Kp`` not symmetric positive definite; unknown ``feedback``.
    """
    if feedback not in ("inertia", "constant"):
        raise InvalidInputError(f"feedback must be 'inertia' or 'constant', got {feedback!r}")
    check_model("model", model, ("nv", "mass_matrix"), "a robot model (e.g. a RobotModel)")
    check_callable("trajectory", trajectory, "trajectory(t) -> (q_d, v_d, a_d)")
    lam = as_scalar("Lambda", Lambda, positive=True, unit="1/s")
    gamma0 = as_scalar("gamma0", gamma0, positive=True)
    duration = 2.0 if duration is None else as_scalar("duration", duration, positive=True,
                                                        unit="s")  # fmt: skip
    samples = as_int("samples", samples, minimum=1, maximum=MAX_SAMPLES)
    rate = 2.0 * lam if max_rate is None else as_scalar("max_rate", max_rate, positive=True)
    nv = int(model.nv)
    q_start = as_vector("q0" if q0 is not None else "trajectory(0)[0]",
                        trajectory(0.0)[0] if q0 is None else q0, nv)  # fmt: skip
    source = model if inertia_model is None else inertia_model
    H = None
    if Kd is None or Kp is None:
        H = np.asarray(source.mass_matrix(q_start), dtype=float)
        H = 0.5 * (H + H.T)
        check_mass_matrix(
            source,
            H,
            what=f"{getattr(source, 'name', 'the model')!r}",
            fix="the default gains scale with H(q0): pass Kd= and Kp=, or inertia_model= "
            "a model with masses (e.g. the plant)",
        )
    user_kd = Kd
    dofs = getattr(model, "dof_names", None)
    H0 = np.zeros((nv, nv)) if H is None else H  # H is None only if both gains are given
    with np.errstate(over="ignore", invalid="ignore"):  # checked below
        Kd = as_gain_matrix("Kd", Kd, nv, labels=dofs) if Kd is not None else 2.0 * lam * H0
        Kp = as_gain_matrix("Kp", Kp, nv, labels=dofs) if Kp is not None else lam * lam * H0
    if not (np.all(np.isfinite(Kd)) and np.all(np.isfinite(Kp))):
        raise InvalidInputError(
            f"Lambda = {lam:g} 1/s is too large: the default gains K_D = 2 Lambda H(q0), "
            "K_P = Lambda^2 H(q0) overflow"
        )
    # Remark 3 (K_D = 2 lambda H_hat(q)) unless K_D is the user's or the nominal model
    # has no masses to give H_hat (its estimate would start at 0: no feedback)
    remark3 = feedback == "inertia" and user_kd is None and _has_mass(model, q_start)
    adaptive_kd: Any = (
        (lambda q: 2.0 * lam * _symmetric(model.mass_matrix(q))) if remark3 else Kd
    )
    Gamma = weights = None
    if parameterization is not None:
        weights = gamma0 * gamma0_weights(parameterization)
        times = np.linspace(0.0, duration, samples)
        Gamma = rate_limited_gamma(
            parameterization, trajectory, adaptive_kd, times, gamma0=weights, max_rate=rate
        )
    H_rate = np.asarray(source.mass_matrix(q_start), dtype=float) if H is None else H
    K_start = Kd if not remark3 else 2.0 * lam * H_rate
    try:
        fastest = float(np.max(np.real(np.linalg.eigvals(np.linalg.solve(H_rate, K_start)))))
    except np.linalg.LinAlgError:
        fastest = float("inf")
    min_rate = max(fastest + lam, rate) / SAMPLING_MARGIN
    return GainDesign(
        Lambda=lam, Kd=Kd, lam=2.0 * lam if remark3 else None, Kp=Kp, k1=2.0 * lam,
        k2=lam**2, Gamma=Gamma, gamma0=weights, max_rate=rate, min_control_rate=min_rate,
        parameterization=parameterization, q0=q_start,
    )  # fmt: skip


def _has_mass(model: Any, q: np.ndarray) -> bool:
    """Whether ``model``'s ``H(q)`` is positive definite (it has masses to scale with)."""
    from ..exceptions import SingularMassMatrixError

    try:
        check_mass_matrix(model, _symmetric(model.mass_matrix(q)))
    except SingularMassMatrixError:
        return False
    return True


def _symmetric(H: Any) -> np.ndarray:
    A = np.asarray(H, dtype=float)
    return 0.5 * (A + A.T)
