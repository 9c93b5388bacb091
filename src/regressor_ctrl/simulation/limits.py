"""The size of a simulation, checked before anything is allocated or integrated.

:func:`~regressor_ctrl.simulation.simulate` preallocates its log (one row per control
instant) and integrates the plant by fixed RK4 steps. A duration or a rate given by
mistake (``duration=1e12``, ``plant_rate=5e9``) would otherwise ask the operating system
for petabytes, or integrate for days, before failing. :class:`RunLimits` bounds both, and
the run is refused up front with the estimate and the way to raise the limit:

- **memory of the log**: ``rows * row_bytes``, with ``rows = floor(duration *
  control_rate) + 1`` and the bytes the log holds per control instant, 8 per float64
  column: time; true and measured ``q``, ``v`` (``4 nv``); desired ``q_d``, ``v_d``,
  ``a_d`` (``3 dim``, ``dim = nv`` in joint space, 3 for a Cartesian trajectory);
  commanded and applied torques (``2 nv``); the frame position of a Cartesian trajectory
  (3); the estimate ``a_hat`` (``m``), its growth flag (1) and the sliding variable ``s``
  (``nv``) of an adaptive controller; the rate of a time-scaled trajectory (1); and 1 per
  joint for the saturation flags (bool) with a torque limit. Default cap
  :data:`DEFAULT_MAX_LOG_BYTES`, 2 GiB: about 2.6 h of a 7-DoF adaptive run on 70
  parameters at 200 Hz (1.1 kB per row); 1 h of the MIT arm at 200 Hz takes 0.15 GB.
- **integration steps**: ``(rows - 1) * plant_rate / control_rate`` RK4 steps. Default
  cap :data:`DEFAULT_MAX_PLANT_STEPS`, 1e9 (hours of computation at ~10 us a step; a 1 h
  run at a 10 kHz plant rate is 3.6e7); and at most :data:`MAX_STEPS_PER_PERIOD` (1e6)
  RK4 steps in one control period, also for :meth:`RK4Plant.step` called directly.

Raise them for one run with ``simulate(..., limits=RunLimits(max_log_bytes=16e9))``
(on the command line: ``regressor-ctrl simulate --max-log-gib 16 --max-plant-steps 1e10``).
The refusal names the cap it hit (:attr:`RunTooLargeError.option`) and ends with
:data:`RAISE_WITH` for that cap, so a front end can say it in its own terms.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from .._validation import as_scalar
from ..exceptions import RunTooLargeError

__all__ = [
    "DEFAULT_MAX_LOG_BYTES",
    "DEFAULT_MAX_PLANT_STEPS",
    "MAX_STEPS_PER_PERIOD",
    "RAISE_WITH",
    "RunLimits",
    "log_bytes",
]

#: Largest log (bytes) :func:`simulate` allocates unless told otherwise: 2 GiB.
DEFAULT_MAX_LOG_BYTES: float = 2.0 * 1024**3
#: Most RK4 steps of the built-in plant in one run unless told otherwise.
DEFAULT_MAX_PLANT_STEPS: float = 1e9
#: Most RK4 steps in one control period (``plant_rate / control_rate``).
MAX_STEPS_PER_PERIOD: int = 10**6
#: How a refusal says to raise the cap ``option`` (a :class:`RunLimits` field name).
RAISE_WITH = "simulate(..., limits=RunLimits({option}=...))"


def log_bytes(rows: int, row_bytes: int) -> float:
    """Memory (bytes) of ``rows`` rows of ``row_bytes`` bytes."""
    return float(rows) * float(row_bytes)


def _size(x: float) -> str:
    """``x`` bytes in words: "1.5 GB", "3.2e+06 TB"."""
    for unit, scale in (("TB", 1e12), ("GB", 1e9), ("MB", 1e6), ("kB", 1e3)):
        if x >= scale:
            value = x / scale
            return f"{value:.3g} {unit}" if value < 1e4 else f"{value:.2g} {unit}"
    return f"{x:.0f} B"


@dataclass(frozen=True)
class RunLimits:
    """Caps on the size of one :func:`~regressor_ctrl.simulation.simulate` run.

    Parameters
    ----------
    max_log_bytes : float
        Largest log to allocate (bytes, > 0); default :data:`DEFAULT_MAX_LOG_BYTES`
        (2 GiB).
    max_plant_steps : float
        Most RK4 steps of the built-in plant in the run (> 0); default
        :data:`DEFAULT_MAX_PLANT_STEPS` (1e9).

    Raises
    ------
    InvalidInputError
        A cap that is not a positive finite number.
    """

    max_log_bytes: float = DEFAULT_MAX_LOG_BYTES
    max_plant_steps: float = DEFAULT_MAX_PLANT_STEPS

    def __post_init__(self) -> None:
        as_scalar("RunLimits.max_log_bytes", self.max_log_bytes, positive=True, unit="bytes")
        as_scalar("RunLimits.max_plant_steps", self.max_plant_steps, positive=True)

    def check(
        self,
        *,
        rows: int,
        row_bytes: int,
        duration: float,
        control_rate: float,
        steps_per_period: int | None,
    ) -> None:
        """Refuse a run whose log or integration would exceed the caps.

        Parameters
        ----------
        rows : int
            Control instants of the run (rows of the log).
        row_bytes : int
            Bytes the log holds per row.
        duration, control_rate : float
            The run's (s, Hz), for the message.
        steps_per_period : int or None
            RK4 steps per control period of the built-in plant (None: another plant).

        Raises
        ------
        RunTooLargeError
            With the estimate (``estimate``, bytes or steps) and the cap (``limit``).
        """
        need = log_bytes(rows, row_bytes)
        if need > self.max_log_bytes:
            raise RunTooLargeError(
                f"the log of this run would take {_size(need)} ({rows:.3g} control instants "
                f"of {row_bytes} bytes: {duration:g} s at {control_rate:g} Hz), above the "
                f"limit of {_size(self.max_log_bytes)}: shorten the run or lower the control "
                f"rate, or raise the limit with {RAISE_WITH.format(option='max_log_bytes')}",
                estimate=need,
                limit=self.max_log_bytes,
                option="max_log_bytes",
            )
        if steps_per_period is not None:
            steps = float(max(rows - 1, 1)) * steps_per_period
            if steps > self.max_plant_steps:
                raise RunTooLargeError(
                    f"this run would take {steps:.3g} RK4 steps of the plant ({rows - 1:.3g} "
                    f"control periods of {steps_per_period} steps), above the limit of "
                    f"{self.max_plant_steps:.3g}: lower plant_rate or shorten the run, or "
                    f"raise the limit with {RAISE_WITH.format(option='max_plant_steps')}",
                    estimate=steps,
                    limit=self.max_plant_steps,
                    option="max_plant_steps",
                )


def check_steps_per_period(ratio: float, control_rate: float) -> None:
    """Refuse more than :data:`MAX_STEPS_PER_PERIOD` RK4 steps in one control period.

    Raises
    ------
    RunTooLargeError
        ``ratio = plant_rate / control_rate`` above the cap (or not finite).
    """
    if not (math.isfinite(ratio) and ratio <= MAX_STEPS_PER_PERIOD):
        raise RunTooLargeError(
            f"{ratio:.3g} RK4 steps per control period (plant rate {ratio * control_rate:.3g}"
            f" Hz for a control rate of {control_rate:.3g} Hz) is above the limit of "
            f"{MAX_STEPS_PER_PERIOD:.0e}: lower plant_rate (or the period dt)",
            estimate=ratio,
            limit=float(MAX_STEPS_PER_PERIOD),
        )
