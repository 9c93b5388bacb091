"""The real arm's imperfections, as the simulator applies them (paper, section 4.4).

Each field is off when ``None`` (or 0 for ``delay_steps``); scalars apply to every joint,
vectors are per joint (shape ``(nv,)``). SI units: N.m, rad, rad/s.

Signal path at each control instant ``t_k`` (period ``dt``)::

    measured q  = quantize(q(t_k))               encoder_resolution (rad per count)
    measured v  = v(t_k) + N(0, velocity_noise_std^2)     (tachometer noise)
    tau_cmd     = controller(t_k, measured q, measured v, desired ...)
    tau_applied = clip((1 + gain_error) tau_cmd[k - delay_steps], +-torque_limit)

and the plant integrates ``H a + C v + g = tau_applied - tau_friction(v)``, held constant
over the control period (zero-order hold), with the plant's own friction

    tau_friction(v) = viscous * v + coulomb * tanh(v / coulomb_velocity)

(unknown to the controller). With ``static_friction`` set, the friction is stick-slip
instead (:class:`~regressor_ctrl.simulation.StickSlipFriction`, ``docs/stiction.md``): a
joint at rest stays at rest while the torque needed to hold it is within
``static_friction`` (the friction then balances it exactly), and slides against

    tau_f = sign(v) (coulomb + (static_friction - coulomb) exp(-(v / stribeck_velocity)^2))
            + viscous * v

otherwise (no Stribeck term, i.e. ``tau_f = coulomb sign(v) + viscous v``, when
``stribeck_velocity`` is ``None``; ``coulomb_velocity`` is not used then). Notes on each
choice:

- Saturation is applied after the gain error: ``torque_limit`` is what the motor can
  physically deliver (9 N.m on the MIT arm).
- Without ``static_friction``, Coulomb friction is smoothed by ``tanh`` with a small
  velocity ``coulomb_velocity`` (default 0.01 rad/s) so that the fixed-step RK4 stays
  accurate; at 0.1 rad/s the smoothed force is within 1e-8 of the discontinuous one.
  Nothing sticks: the smoothed force vanishes at rest. With ``static_friction`` the plant
  integrates the stick-slip switches as events (``docs/stiction.md``).
- Encoders round to the nearest count (a mid-tread quantizer: error within half a count)
  relative to ``q = 0``.
- The delay holds the first ``delay_steps`` commands at zero torque.
- The noise generator is seeded by ``seed`` (or the simulator's ``seed`` when ``None``), so
  runs are reproducible.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .._validation import as_broadcast, as_int, as_scalar, as_seed, check_not_below, ndim_of
from ..exceptions import InvalidInputError

__all__ = [
    "MIT_ARM_ENCODER_RESOLUTION",
    "MIT_ARM_STATIC_FRICTION",
    "MIT_ARM_STRIBECK_VELOCITY",
    "Imperfections",
]

#: The MIT arm's encoder step, 0.045 deg as the paper prints it (in rad). (The paper's
#: "12 bits/180 deg" would be 0.0439 deg; the printed 0.045 deg is used.)
MIT_ARM_ENCODER_RESOLUTION: float = float(np.deg2rad(180.0 / 4000.0))

#: Break-away (static friction) torque of the MIT arm's joints in the stick-slip preset
#: (``Imperfections.mit_arm(stiction=True)``), N.m. The paper gives no friction numbers;
#: this is 1.5 times the preset's Coulomb level of 0.05 N.m (a break-away torque above
#: the sliding level is what makes friction stick; 1.5 is a chosen ratio, documented in
#: ``docs/stiction.md``). With the paper's feedback ``K_D Lambda = [40, 30]`` N.m/rad it
#: holds the arm at rest for errors up to 0.075 / 40 rad = 0.107 deg (joint 1) and
#: 0.143 deg (joint 2), 2.4 and 3.2 encoder counts: "small steady-state errors".
MIT_ARM_STATIC_FRICTION: float = 0.075
#: Stribeck velocity of the stick-slip preset (rad/s): the friction falls from the
#: break-away level to the Coulomb level within a few times 0.01 rad/s, the speed the
#: smooth model already treats as "near rest" (its ``coulomb_velocity``) and the
#: tachometer noise's standard deviation.
MIT_ARM_STRIBECK_VELOCITY: float = 0.01


def _per_joint(name: str, value: Any, nv: int, *, positive: bool = False) -> np.ndarray:
    """One value per joint (a scalar is repeated), finite, ``> 0`` or ``>= 0``."""
    return as_broadcast(
        f"Imperfections.{name}", value, nv, positive=positive, non_negative=not positive
    )


@dataclass(frozen=True, eq=False)
class Imperfections:
    """Configurable, seeded plant and sensor imperfections (see the module docstring).

    Parameters
    ----------
    torque_limit : float or array_like (nv,), optional
        Saturation ``|tau_applied| <= torque_limit`` (N.m), ``> 0``.
    gain_error : float or array_like (nv,), optional
        Relative actuator gain error: the motor delivers ``(1 + gain_error) tau_cmd``
        (e.g. 0.05 for a motor 5 % stronger than the controller believes); ``> -1``.
    viscous : float or array_like (nv,), optional
        Viscous friction coefficient of the plant (N.m.s/rad), ``>= 0``.
    coulomb : float or array_like (nv,), optional
        Coulomb friction level of the plant (N.m), ``>= 0``.
    coulomb_velocity : float, optional
        Smoothing velocity of the Coulomb term (rad/s), ``> 0``; default 0.01.
    encoder_resolution : float or array_like (nv,), optional
        Position quantization step (rad), ``> 0``; the MIT arm's is
        :data:`MIT_ARM_ENCODER_RESOLUTION` (0.045 deg).
    velocity_noise_std : float or array_like (nv,), optional
        Standard deviation of the Gaussian velocity-measurement noise (rad/s), ``>= 0``.
    delay_steps : int, optional
        Computation delay in control periods (0: the torque computed at ``t_k`` acts from
        ``t_k``; 1: from ``t_{k+1}``).
    seed : int, optional
        Seed of the noise; ``None`` uses the simulator's ``seed``.
    static_friction : float or array_like (nv,), optional
        Break-away torque ``F_s`` (N.m), ``>= coulomb`` on every joint: switches the
        plant's friction to stick-slip (see the module docstring and
        ``docs/stiction.md``); the Coulomb term is then exact (``sign(v)``, no ``tanh``).
    stribeck_velocity : float or array_like (nv,), optional
        Stribeck velocity ``v_s`` (rad/s), ``> 0``: the sliding friction falls from
        ``static_friction`` at rest to ``coulomb`` as ``exp(-(v / v_s)^2)``. Needs
        ``static_friction``; ``None``: it drops to ``coulomb`` as soon as the joint slides.
    """

    torque_limit: float | np.ndarray | None = None
    gain_error: float | np.ndarray | None = None
    viscous: float | np.ndarray | None = None
    coulomb: float | np.ndarray | None = None
    coulomb_velocity: float = 0.01
    encoder_resolution: float | np.ndarray | None = None
    velocity_noise_std: float | np.ndarray | None = None
    delay_steps: int = 0
    seed: int | None = None
    static_friction: float | np.ndarray | None = None
    stribeck_velocity: float | np.ndarray | None = None
    _validated: dict = field(default_factory=dict, init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        as_int("Imperfections.delay_steps", self.delay_steps)
        as_scalar(
            "Imperfections.coulomb_velocity",
            self.coulomb_velocity,
            positive=True,
            unit="rad/s",
        )
        as_seed("Imperfections.seed", self.seed, allow_none=True)
        # scalar sanity checks now; per-joint shapes are checked by resolve(nv)
        self.resolve(1 if self._all_scalar() else self._guess_nv())

    def _sizes(self) -> list[int]:
        out = []
        for f in (
            "torque_limit",
            "gain_error",
            "viscous",
            "coulomb",
            "encoder_resolution",
            "velocity_noise_std",
            "static_friction",
            "stribeck_velocity",
        ):
            val = getattr(self, f)
            if val is not None and ndim_of(val) != 0:  # (-1: not an array, refused later)
                out.append(int(np.size(val)) if ndim_of(val) > 0 else -1)
        return out

    def _all_scalar(self) -> bool:
        return not self._sizes()

    def _guess_nv(self) -> int:
        sizes = [n for n in self._sizes() if n >= 0] or [1]  # (resolve names a non-array)
        if len(set(sizes)) > 1:
            raise InvalidInputError(
                f"Imperfections: per-joint fields have different lengths {sizes}"
            )
        return sizes[0]

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, Imperfections):
            return NotImplemented
        return all(
            np.array_equal(np.asarray(getattr(self, f.name), dtype=object),
                           np.asarray(getattr(other, f.name), dtype=object))
            if f.init else True
            for f in dataclasses.fields(self)
        )  # fmt: skip

    __hash__ = None  # type: ignore[assignment]  # fields may be arrays

    # --- presets ------------------------------------------------------------------
    @classmethod
    def ideal(cls) -> Imperfections:
        """No imperfection at all (perfect actuators and sensors, no friction)."""
        return cls()

    @classmethod
    def mit_arm(cls, *, stiction: bool = False, **overrides: Any) -> Imperfections:
        """Return the MIT arm of the paper (sections 3.1, 4.4); keywords override fields.

        ``stiction=True`` adds the stick-slip friction of the paper's remark in 4.1
        ("small steady-state errors due to static friction"): break-away torque
        :data:`MIT_ARM_STATIC_FRICTION` (0.075 N.m, 1.5 times the Coulomb level) and
        Stribeck velocity :data:`MIT_ARM_STRIBECK_VELOCITY` (0.01 rad/s) on each joint.

        From the paper: 9 N.m saturation per motor, encoders of 0.045 deg. Not given in
        the paper, chosen here as plausible for the hardware and documented as choices:

        - actuator gain error ``[+0.05, -0.05]``: the 1.12 N.m/V motor+amplifier constant
          taken as known to within 5 %;
        - viscous friction 0.02 N.m.s/rad and Coulomb friction 0.05 N.m per joint (the
          paper neglects both in the controller and notes small steady-state errors due to
          the motors' static friction);
        - tachometer noise of standard deviation 0.01 rad/s (0.6 deg/s);
        - no computation delay (``delay_steps=1`` to study one).
        """
        params: dict[str, Any] = {
            "torque_limit": 9.0,
            "gain_error": np.array([0.05, -0.05]),
            "viscous": 0.02,
            "coulomb": 0.05,
            "encoder_resolution": MIT_ARM_ENCODER_RESOLUTION,
            "velocity_noise_std": 0.01,
            "delay_steps": 0,
        }
        if not isinstance(stiction, (bool, np.bool_)):
            raise InvalidInputError(f"stiction must be True or False, got {stiction!r}")
        if stiction:
            params["static_friction"] = MIT_ARM_STATIC_FRICTION
            params["stribeck_velocity"] = MIT_ARM_STRIBECK_VELOCITY
        params.update(overrides)
        return cls(**params)

    def replace(self, **changes: Any) -> Imperfections:
        """Return a copy with some fields changed."""
        return dataclasses.replace(self, **changes)

    # --- resolved per-joint arrays (used by the simulator) ---------------------------
    def resolve(self, nv: int) -> _Resolved:
        """Per-joint arrays for a plant of ``nv`` joints (raises on shape mismatch)."""
        get = self._validated.get(nv)
        if get is not None:
            return get
        gain = None
        if self.gain_error is not None:
            g = as_broadcast(
                "Imperfections.gain_error", self.gain_error, nv, above=-1.0,
                note="the motor delivers (1 + gain_error) tau_cmd",
            )  # fmt: skip
            gain = 1.0 + g
        coulomb = None if self.coulomb is None else _per_joint("coulomb", self.coulomb, nv)
        res = _Resolved(
            torque_limit=None
            if self.torque_limit is None
            else _per_joint("torque_limit", self.torque_limit, nv, positive=True),
            gain=gain,
            viscous=None if self.viscous is None else _per_joint("viscous", self.viscous, nv),
            coulomb=coulomb,
            coulomb_velocity=float(self.coulomb_velocity),
            encoder_resolution=None
            if self.encoder_resolution is None
            else _per_joint("encoder_resolution", self.encoder_resolution, nv, positive=True),
            velocity_noise_std=None
            if self.velocity_noise_std is None
            else _per_joint("velocity_noise_std", self.velocity_noise_std, nv),
            delay_steps=int(self.delay_steps),
            **self._resolve_stiction(nv, coulomb),
        )
        self._validated[nv] = res
        return res

    def _resolve_stiction(
        self, nv: int, coulomb: np.ndarray | None
    ) -> dict[str, np.ndarray | None]:
        """``static_friction`` (>= coulomb per joint) and ``stribeck_velocity`` (> 0)."""
        static = None
        if self.static_friction is not None:
            static = _per_joint("static_friction", self.static_friction, nv)
            check_not_below(
                "Imperfections.static_friction",
                static,
                np.zeros(nv) if coulomb is None else coulomb,
                "Imperfections.coulomb (the break-away torque is at least the sliding "
                "friction)",
            )
        stribeck = None
        if self.stribeck_velocity is not None:
            if static is None:
                raise InvalidInputError(
                    "Imperfections.stribeck_velocity shapes the fall from the break-away "
                    "torque to the Coulomb level: give static_friction too (or leave "
                    "stribeck_velocity=None)"
                )
            stribeck = _per_joint(
                "stribeck_velocity", self.stribeck_velocity, nv, positive=True
            )
        return {"static_friction": static, "stribeck_velocity": stribeck}


@dataclass(frozen=True)
class _Resolved:
    """Per-joint arrays of an :class:`Imperfections` for one plant size (internal)."""

    torque_limit: np.ndarray | None
    gain: np.ndarray | None
    viscous: np.ndarray | None
    coulomb: np.ndarray | None
    coulomb_velocity: float
    encoder_resolution: np.ndarray | None
    velocity_noise_std: np.ndarray | None
    delay_steps: int
    static_friction: np.ndarray | None = None
    stribeck_velocity: np.ndarray | None = None

    @property
    def has_friction(self) -> bool:
        return (
            self.viscous is not None
            or self.coulomb is not None
            or self.static_friction is not None
        )

    def actuate(self, tau_cmd: np.ndarray) -> np.ndarray:
        """``clip((1 + gain_error) tau_cmd, -limit, limit)`` (N.m)."""
        tau = tau_cmd if self.gain is None else self.gain * tau_cmd
        if self.torque_limit is not None:
            tau = np.clip(tau, -self.torque_limit, self.torque_limit)
        return tau

    def friction(self, v: np.ndarray) -> np.ndarray:
        """Return the smooth plant friction ``viscous v + coulomb tanh(v / v_c)`` (N.m).

        Without ``static_friction`` only; the stick-slip friction is the plant's
        (:class:`~regressor_ctrl.simulation.StickSlipFriction`).
        """
        out: np.ndarray = np.zeros_like(v) if self.viscous is None else self.viscous * v
        if self.coulomb is not None:
            out = out + self.coulomb * np.tanh(v * (1.0 / self.coulomb_velocity))
        return out

    def measure(
        self, q: np.ndarray, v: np.ndarray, rng: np.random.Generator
    ) -> tuple[np.ndarray, np.ndarray]:
        """Return the encoder reading of ``q`` and the noisy tachometer reading of ``v``."""
        if self.encoder_resolution is not None:
            q = np.round(q / self.encoder_resolution) * self.encoder_resolution
        else:
            q = q.copy()
        if self.velocity_noise_std is not None:
            v = v + self.velocity_noise_std * rng.standard_normal(v.shape[0])
        else:
            v = v.copy()
        return q, v
