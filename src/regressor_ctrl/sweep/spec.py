"""The description of a sweep: a TOML file (or the same content as a dictionary).

A sweep is the product of **scenarios** and **controllers**. A scenario fixes everything
the plant and the sensors see: one payload (mass, centre of mass, inertia), one trajectory,
one set of imperfections and one noise seed. Every controller runs every scenario with the
SAME noise sequence (paired comparison). Runs are numbered
``run_id = scenario_id * n_controllers + controller_index`` with scenarios in the order
payload, trajectory, imperfections, seed (the seed varying fastest).

File format (TOML; read with :mod:`tomllib` on Python >= 3.11, the ``tomli`` package on
3.10). Every key, its unit and its default::

    name = "my_sweep"          # label (default: the file's stem)
    seed = 0                   # root of numpy.random.SeedSequence (payload draws, noise)
    duration = 1.0             # s, length of every run
    control_rate = 200.0       # Hz
    plant_rate = 2000.0        # Hz, an integer multiple of control_rate (default 10x)
    split_time = 0.5           # s: also report max errors over [0, T] and [T, duration]
                               # (default: the quintic's motion_time, none otherwise)
    max_velocity = 1000.0      # rad/s: a faster joint ends the run as "diverged"

    [robot]
    name = "mit_arm"           # "mit_arm", or an example-robot-data name ("panda", "ur5")
    # urdf = "arm.urdf"        # or a URDF file (relative to the spec file); not with name
    plant = "closed_form"      # mit_arm only: "closed_form" | "reduced" | "constraint"
    locked_joints = []         # URDF / example-robot-data: joints to lock
    check_physics = true       # refuse physically impossible inertial data (the default;
                               # false, or `sweep --no-physics-check`, loads it anyway)

    [payload]                  # optional; without it every scenario is unloaded
    link = "link2"             # link the payload is attached to (frame of com, inertia)
    mass = {uniform = [0.0, 1.0]}   # kg: a number, a list (grid) or {uniform = [lo, hi]}
    com = {uniform = [[-0.05, -0.0125, 0.0], [0.34, 0.0125, 0.0]]}  # m, in the link frame:
                               # [x, y, z], a list of [x, y, z] (grid) or a uniform box
    inertia = [0.0, 0.0, 0.0]  # kg.m^2, principal moments about the com (link axes),
                               # same forms as com; default: a point mass
    samples = 200              # number of random draws (needed when any entry is random)

    [trajectory]               # or [[trajectories]] with a name each
    kind = "quintic"           # "quintic": q_start_deg, q_end_deg, motion_time (s)
    q_start_deg = [20.0, 100.0]
    q_end_deg = [70.0, 160.0]
    motion_time = 0.5
    # kind = "sinusoid": amplitude_deg, frequency_hz (per joint), offset_deg, phase_deg
                               # (the *_deg entries of a prismatic joint are in mm)

    [imperfections]            # or [[imperfections]] with a name each; default: ideal
    preset = "mit_arm"         # "ideal" | "mit_arm"; the fields below override it
    # torque_limit (N.m), gain_error, viscous (N.m.s/rad), coulomb (N.m),
    # coulomb_velocity (rad/s), encoder_resolution_deg, velocity_noise_std (rad/s),
    # delay_steps, static_friction (N.m, stick-slip), stribeck_velocity (rad/s): a number
    # (every joint) or one per joint

    [seeds]                    # noise seeds of the scenarios
    count = 5                  # spawned: SeedSequence(seed).spawn(2)[1].spawn(count)
    # values = [0, 1, 2]       # or explicit seeds given to simulate(seed=...)

    [[controllers]]            # one table per controller (names unique)
    name = "pd"
    kind = "pd"                # Kp (N.m/rad), Kd (N.m.s/rad): number or one per joint
    Kp = [40.0, 30.0]
    Kd = 2.0

    [[controllers]]
    name = "computed_torque"
    kind = "computed_torque"   # k1 (1/s), k2 (1/s^2); or Lambda + Kd: matched gains
    Lambda = [20.0, 15.0]      #   k1 = Lambda + Kd / diag(H_hat(q_d(0))),
    Kd = 2.0                   #   k2 = Lambda Kd / diag(H_hat(q_d(0)))
    parameters = "nominal"     # the controller model's own, or a list (adapted coords)

    [[controllers]]
    name = "adaptive"
    kind = "adaptive"          # Slotine-Li: Lambda (1/s), Kd (N.m.s/rad), Gamma
    Lambda = [20.0, 15.0]
    Kd = 2.0
    Gamma = 0.2                # number (times I) or one per adapted parameter
    a_hat0 = "zeros"           # "zeros" | "nominal" | a list
    adapt = "payload"          # URDF robots: "payload" | "all" | "base" (mit_arm: the
                               # paper's 4 parameters, key not used)
    grid = {Gamma = [0.1, 0.2]}   # optional: one controller per value ("adaptive[Gamma=0.1]")
    # warm_from = "adaptive"   # start from the final estimates of that controller's run
    #                          # on the same scenario (computed torque: use them as its
    #                          # fixed parameters, gains re-matched)
    adaptation = "robust"      # "robust" (default: dead zone sized from the noise, no
                               # update on clipped joints) | "plain" (the paper's law)
    [controllers.options]      # AdaptationOptions, every field written out by the sweep
    discrete = true
    dead_zone = "auto"         # rad/s, or "auto" (default of "robust"; "plain": 0.0)
    saturation = "stop"        # "stop" (default of "robust") | "ignore" ("plain")
    sigma = 0.0
    physical_consistency = false

Every error names the offending key (:class:`~regressor_ctrl.exceptions.SweepSpecError`).
The controllers of the MIT arm use the paper's closed-form model
(:class:`~regressor_ctrl.models.mit_arm.PaperArmModel`, drawing parameters as nominal);
those of a URDF robot use the robot without payload as their model.
"""

from __future__ import annotations

import dataclasses
import hashlib
import itertools
import json
import os
import sys
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, TypeVar

import numpy as np

from .._validation import (
    as_choice,
    as_flag,
    as_int,
    as_scalar,
    as_seed,
    as_text,
    reason_of,
)
from ..exceptions import InvalidInputError, SweepSpecError

_T = TypeVar("_T")

__all__ = [
    "ADAPTATION_OPTION_DEFAULTS",
    "ControllerSpec",
    "Distribution",
    "ImperfectionsSpec",
    "PayloadSpec",
    "RobotSpec",
    "SweepSpec",
    "TrajectorySpec",
    "load_spec",
]

#: Every :class:`~regressor_ctrl.control.AdaptationOptions` field a sweep passes, with the
#: value used when the spec does not give it. The sweep always passes all of them, so a
#: change of the library's defaults does not change a sweep's results silently.
#: ``dead_zone`` and ``saturation`` are those of ``adaptation = "robust"`` (the default);
#: ``adaptation = "plain"`` makes them ``0.0`` and ``"ignore"`` unless given.
ADAPTATION_OPTION_DEFAULTS: dict[str, Any] = {
    "discrete": True,
    "dead_zone": "auto",
    "saturation": "stop",
    "sigma": 0.0,
    "bounds": None,
    "stop_on_sign_change": False,
    "frozen": False,
    "physical_consistency": False,
    "consistency_margin": 1e-6,
}

_MIT_PLANTS = ("closed_form", "reduced", "constraint")
_KINDS = ("pd", "computed_torque", "adaptive")
_IMPERFECTION_FIELDS = (
    "torque_limit",
    "gain_error",
    "viscous",
    "coulomb",
    "coulomb_velocity",
    "encoder_resolution_deg",
    "velocity_noise_std",
    "delay_steps",
    "static_friction",
    "stribeck_velocity",
)


# --- reading helpers --------------------------------------------------------------------
def _join(path: str, key: str) -> str:
    return f"{path}.{key}" if path else key


def _check_keys(table: Mapping[str, Any], allowed: Sequence[str], path: str) -> None:
    if not isinstance(table, Mapping):
        raise SweepSpecError(path or "<top level>", f"must be a table, got {table!r}")
    for key in table:
        if key not in allowed:
            raise SweepSpecError(
                _join(path, str(key)), f"unknown key (expected one of {sorted(allowed)})"
            )


def _read(check: Callable[..., _T], key: str, value: Any, **rule: Any) -> _T:
    """``check(key, value, **rule)``, a rule of :mod:`regressor_ctrl._validation`.

    Its :class:`InvalidInputError` comes back as a :class:`SweepSpecError` at ``key``
    (the key path, e.g. ``controllers[2].Gamma``), with the rule's own wording.
    """
    try:
        return check(key, value, **rule)
    except InvalidInputError as err:
        raise SweepSpecError(key, reason_of(err, key)) from err


def _number(value: Any, key: str, *, positive: bool = False, nonneg: bool = False) -> float:
    return _read(as_scalar, key, value, positive=positive, non_negative=nonneg)


def _int(value: Any, key: str, *, minimum: int = 0) -> int:
    return _read(as_int, key, value, minimum=minimum)


def _numbers(
    value: Any, key: str, *, length: int | None = None, positive: bool = False
) -> tuple[float, ...]:
    """Return a number or a list of numbers as a tuple (one entry for a number)."""
    items = value if isinstance(value, (list, tuple)) else [value]
    out = tuple(
        _number(v, f"{key}[{i}]" if len(items) > 1 else key, positive=positive)
        for i, v in enumerate(items)
    )
    if not out:
        raise SweepSpecError(key, "must not be empty")
    if length is not None and len(out) != length:
        raise SweepSpecError(key, f"must have {length} numbers, got {len(out)}")
    return out


def _string(value: Any, key: str, choices: Sequence[str] | None = None) -> str:
    if choices is not None:
        return _read(as_choice, key, value, choices=choices)
    return _read(as_text, key, value)


def _bool(value: Any, key: str) -> bool:
    return _read(as_flag, key, value, strict=True)  # (TOML's true/false, not 0/1)


def _gain(value: Any, key: str) -> float | tuple[float, ...]:
    """Return a positive number, or a tuple of them (one per joint or parameter)."""
    vals = _numbers(value, key, positive=True)
    return vals[0] if not isinstance(value, (list, tuple)) else vals


# --- distributions ----------------------------------------------------------------------
@dataclass(frozen=True)
class Distribution:
    """A payload quantity: fixed, a grid of values, or uniform between two bounds.

    Attributes
    ----------
    kind : {"fixed", "grid", "uniform"}
    values : tuple
        ``fixed``: ``(value,)``; ``grid``: the values; ``uniform``: ``(low, high)``. A value
        is a float (mass) or a tuple of 3 floats (centre of mass, principal inertia).
    """

    kind: str
    values: tuple[Any, ...]

    @property
    def is_random(self) -> bool:
        """``True`` for a uniform distribution (drawn once per sample)."""
        return self.kind == "uniform"

    def draw(self, rng: np.random.Generator) -> Any:
        """One uniform draw (``rng.uniform(low, high)``; shape of ``low``)."""
        low, high = (np.asarray(v, dtype=float) for v in self.values)
        out = np.asarray(rng.uniform(low, high))
        return float(out) if out.ndim == 0 else tuple(float(x) for x in out)


def _distribution(value: Any, key: str, dim: int | None) -> Distribution:
    """Parse a number/vector (fixed), a list (grid) or ``{uniform = [lo, hi]}``."""

    def point(v: Any, k: str) -> Any:
        if dim is None:
            return _number(v, k, nonneg=True)
        return _numbers(v, k, length=dim)

    if isinstance(value, Mapping):
        _check_keys(value, ["uniform"], key)
        if "uniform" not in value:
            raise SweepSpecError(key, "a table must be {uniform = [low, high]}")
        bounds = value["uniform"]
        k = f"{key}.uniform"
        if not isinstance(bounds, (list, tuple)) or len(bounds) != 2:
            raise SweepSpecError(k, f"must be [low, high], got {bounds!r}")
        low, high = point(bounds[0], f"{k}[0]"), point(bounds[1], f"{k}[1]")
        if np.any(np.asarray(high) < np.asarray(low)):
            raise SweepSpecError(k, f"needs low <= high, got {bounds!r}")
        return Distribution("uniform", (low, high))
    if dim is None:
        if isinstance(value, (list, tuple)):
            if not value:
                raise SweepSpecError(key, "a grid must not be empty")
            return Distribution(
                "grid", tuple(point(v, f"{key}[{i}]") for i, v in enumerate(value))
            )
        return Distribution("fixed", (point(value, key),))
    if isinstance(value, (list, tuple)) and value and isinstance(value[0], (list, tuple)):
        return Distribution(
            "grid", tuple(point(v, f"{key}[{i}]") for i, v in enumerate(value))
        )
    return Distribution("fixed", (point(value, key),))


# --- the parts of a sweep ---------------------------------------------------------------
@dataclass(frozen=True)
class RobotSpec:
    """The robot: ``name`` (``"mit_arm"`` or example-robot-data) or a ``urdf`` file."""

    name: str | None = "mit_arm"
    urdf: str | None = None
    plant: str = "closed_form"
    locked_joints: tuple[str, ...] = ()
    check_physics: bool = True

    @property
    def is_mit_arm(self) -> bool:
        """``True`` for the MIT arm (closed-form controllers, paper parameters)."""
        return self.name == "mit_arm"

    @property
    def label(self) -> str:
        """Name or URDF file of the robot."""
        return self.name if self.name is not None else str(self.urdf)


@dataclass(frozen=True)
class PayloadSpec:
    """Payload distributions (see the module docstring); ``link=None``: no payload."""

    link: str | None = None
    mass: Distribution = Distribution("fixed", (0.0,))
    com: Distribution = Distribution("fixed", ((0.0, 0.0, 0.0),))
    inertia: Distribution | None = None
    samples: int = 1

    @property
    def is_random(self) -> bool:
        """``True`` when some quantity is drawn at random."""
        parts = (self.mass, self.com, self.inertia)
        return any(d is not None and d.is_random for d in parts)

    def points(self, rng: np.random.Generator) -> list[tuple[float, tuple, tuple | None]]:
        """All payloads ``(mass, com, inertia)``: the grids' product, times ``samples``.

        Grid values vary in the order mass, com, inertia (inertia fastest); for each grid
        point the random quantities are drawn ``samples`` times from ``rng`` in the order
        mass, com, inertia.
        """
        parts = [self.mass, self.com, self.inertia]
        grids = [
            [None] if d is None else list(d.values) if not d.is_random else [None]
            for d in parts
        ]
        n = self.samples if self.is_random else 1
        out = []
        for combo in itertools.product(*grids):
            for _ in range(n):
                vals = [
                    d.draw(rng) if d is not None and d.is_random else c
                    for d, c in zip(parts, combo, strict=True)
                ]
                mass, com, inertia = vals
                assert mass is not None and com is not None  # both always drawn or given
                out.append(
                    (
                        float(mass),
                        tuple(com),
                        None if inertia is None else tuple(inertia),
                    )
                )
        return out


@dataclass(frozen=True)
class TrajectorySpec:
    """A desired motion: ``kind`` ``"quintic"`` or ``"sinusoid"`` and its settings."""

    name: str
    kind: str
    settings: dict[str, Any] = field(default_factory=dict, hash=False)

    @property
    def motion_time(self) -> float | None:
        """The quintic's duration (s), ``None`` for other kinds."""
        return self.settings["motion_time"] if self.kind == "quintic" else None

    def build(self, linear: Any = None) -> Any:
        """Return the :class:`~regressor_ctrl.trajectories.Trajectory` (SI: rad, m).

        Parameters
        ----------
        linear : array_like of bool, shape (nv,), optional
            True for the prismatic joints (:func:`~regressor_ctrl.simulation.units.
            linear_coordinates`): their ``q_start_deg``, ``q_end_deg``, ``amplitude_deg``
            and ``offset_deg`` entries are in mm (``x 1e-3``), the others in deg
            (``x pi/180``); ``phase_deg`` is an angle for every joint. ``None`` (or a
            length that is not the trajectory's, reported by the caller): all deg.
        """
        from ..trajectories import QuinticTrajectory, SinusoidTrajectory

        s = self.settings

        def si(values: Any) -> np.ndarray:
            v = np.asarray(values, dtype=float)
            if linear is None or np.shape(linear) != v.shape:
                return np.deg2rad(v)
            return np.where(np.asarray(linear, dtype=bool), 1e-3 * v, np.deg2rad(v))

        if self.kind == "quintic":
            return QuinticTrajectory(
                si(s["q_start_deg"]), si(s["q_end_deg"]), s["motion_time"]
            )
        column = (-1, 1)  # one sinusoid per joint
        return SinusoidTrajectory(
            amplitudes=si(s["amplitude_deg"]).reshape(column),
            frequencies=np.asarray(s["frequency_hz"], dtype=float).reshape(column),
            phases=np.deg2rad(s["phase_deg"]).reshape(column),
            offset=si(s["offset_deg"]),
        )


@dataclass(frozen=True)
class ImperfectionsSpec:
    """A preset (``"ideal"`` or ``"mit_arm"``) and field overrides (SI, encoder in deg)."""

    name: str = "ideal"
    preset: str = "ideal"
    overrides: dict[str, Any] = field(default_factory=dict, hash=False)

    def build(self) -> Any:
        """Return the :class:`~regressor_ctrl.simulation.Imperfections`."""
        from ..simulation import Imperfections

        kw: dict[str, Any] = {}
        for key, value in self.overrides.items():
            if key == "encoder_resolution_deg":
                kw["encoder_resolution"] = np.deg2rad(np.asarray(value, dtype=float))
            elif key == "delay_steps":
                kw[key] = int(value)
            else:
                kw[key] = float(value[0]) if len(value) == 1 else np.asarray(value, float)
        base = Imperfections.mit_arm() if self.preset == "mit_arm" else Imperfections()
        return base.replace(**kw) if kw else base


@dataclass(frozen=True)
class ControllerSpec:
    """One controller of the sweep (after grid expansion).

    Attributes
    ----------
    name : str
        Unique name, e.g. ``"adaptive"`` or ``"adaptive[Gamma=0.1]"``.
    kind : {"pd", "computed_torque", "adaptive"}
    gains : dict
        ``Kp``, ``Kd`` (PD); ``k1``, ``k2`` or ``Lambda``, ``Kd``, and ``parameters``
        (computed torque); ``Lambda``, ``Kd``, ``Gamma``, ``a_hat0``, ``adapt``
        (adaptive): the keyword names of the controllers. Numbers or tuples of numbers,
        SI units.
    options : dict
        Every :data:`ADAPTATION_OPTION_DEFAULTS` key (adaptive only, else empty).
    warm_from : str or None
        Name of the controller whose final estimates this one starts from.
    swept : dict
        The grid values that made this controller (``{}`` without a grid).
    base_name : str
        The name before grid expansion.
    """

    name: str
    kind: str
    gains: dict[str, Any] = field(default_factory=dict, hash=False)
    options: dict[str, Any] = field(default_factory=dict, hash=False)
    warm_from: str | None = None
    swept: dict[str, Any] = field(default_factory=dict, hash=False)
    base_name: str = ""


@dataclass(frozen=True)
class SweepSpec:
    """A whole sweep (see the module docstring for the file format).

    Build it with :meth:`from_dict` or :func:`load_spec`; :meth:`scenarios` and
    :meth:`runs` (in :mod:`regressor_ctrl.sweep.runs`) expand it.
    """

    name: str
    robot: RobotSpec
    controllers: tuple[ControllerSpec, ...]
    trajectories: tuple[TrajectorySpec, ...]
    imperfections: tuple[ImperfectionsSpec, ...] = (ImperfectionsSpec(),)
    payload: PayloadSpec = PayloadSpec()
    seed: int = 0
    seed_values: tuple[int, ...] | None = (0,)
    seed_count: int | None = None
    duration: float = 1.0
    control_rate: float = 200.0
    plant_rate: float | None = None
    split_time: float | None = None
    max_velocity: float = 1e3
    source: dict[str, Any] = field(default_factory=dict, hash=False, compare=False)

    # --- construction -------------------------------------------------------------------
    @classmethod
    def from_dict(
        cls,
        data: Mapping[str, Any],
        *,
        base_dir: str | os.PathLike | None = None,
        name: str | None = None,
    ) -> SweepSpec:
        """Parse and check a spec (the TOML content as a dictionary).

        Parameters
        ----------
        data : mapping
            The spec (see the module docstring).
        base_dir : path, optional
            Folder that a relative ``robot.urdf`` is relative to (default: cwd).
        name : str, optional
            Name used when ``data`` has none.

        Raises
        ------
        SweepSpecError
            A missing, unknown or bad key (the message names it).
        """
        return _parse(data, Path(base_dir) if base_dir is not None else Path.cwd(), name)

    # --- derived values -------------------------------------------------------------------
    @property
    def controller_names(self) -> list[str]:
        """Names of the controllers, in run order."""
        return [c.name for c in self.controllers]

    def seed_sequences(self) -> tuple[np.random.SeedSequence, np.random.SeedSequence]:
        """``(payload, noise)``: the two children of ``SeedSequence(seed)``."""
        payload_ss, noise_ss = np.random.SeedSequence(self.seed).spawn(2)
        return payload_ss, noise_ss

    def noise_seeds(self) -> list[int]:
        """Return the noise seeds: ``values``, or one per child of the noise sequence.

        A spawned child gives ``int(child.generate_state(1)[0])`` (a 32-bit integer that
        seeds ``numpy.random.default_rng`` in the simulator).
        """
        if self.seed_values is not None:
            return list(self.seed_values)
        _, noise = self.seed_sequences()
        return [int(child.generate_state(1)[0]) for child in noise.spawn(self.seed_count or 1)]

    def effective_split_time(self) -> float | None:
        """``split_time``, or the quintic's motion time when every trajectory has one."""
        if self.split_time is not None:
            return self.split_time
        times = {t.motion_time for t in self.trajectories}
        if len(times) == 1 and None not in times:
            (t,) = times
            return t if t is not None and t < self.duration else None
        return None

    def digest(self) -> str:
        """SHA-256 of the parsed spec: the identity a resumed sweep must match."""
        text = json.dumps(self.to_dict(), sort_keys=True, default=str)
        return hashlib.sha256(text.encode()).hexdigest()[:16]

    def to_dict(self) -> dict[str, Any]:
        """Return the parsed spec as plain values (every default written out)."""
        out = dataclasses.asdict(self)
        out.pop("source")
        return out


# --- the parser -------------------------------------------------------------------------
_TOP_KEYS = (
    "name",
    "seed",
    "duration",
    "control_rate",
    "plant_rate",
    "split_time",
    "max_velocity",
    "robot",
    "payload",
    "trajectory",
    "trajectories",
    "imperfections",
    "seeds",
    "controllers",
)


def _parse(data: Mapping[str, Any], base_dir: Path, name: str | None) -> SweepSpec:
    _check_keys(data, _TOP_KEYS, "")
    robot = _parse_robot(data.get("robot", {"name": "mit_arm"}), base_dir)
    duration = _number(data.get("duration", 1.0), "duration", positive=True)
    control_rate = _number(data.get("control_rate", 200.0), "control_rate", positive=True)
    plant_rate = data.get("plant_rate")
    if plant_rate is not None:
        plant_rate = _number(plant_rate, "plant_rate", positive=True)
        ratio = plant_rate / control_rate
        if abs(ratio - round(ratio)) > 1e-9 * ratio or round(ratio) < 1:
            raise SweepSpecError(
                "plant_rate",
                f"must be an integer multiple of control_rate, got {plant_rate:g}",
            )
    split_time = data.get("split_time")
    if split_time is not None:
        split_time = _number(split_time, "split_time", positive=True)
        if split_time >= duration:
            raise SweepSpecError("split_time", f"must be < duration ({duration:g} s)")
    seed = _read(as_seed, "seed", data.get("seed", 0))

    if "trajectory" in data and "trajectories" in data:
        raise SweepSpecError("trajectories", "give [trajectory] or [[trajectories]], not both")
    if "trajectories" in data:
        raw = data["trajectories"]
        if not isinstance(raw, list) or not raw:
            raise SweepSpecError("trajectories", "must be a non-empty array of tables")
        trajectories = tuple(
            _parse_trajectory(t, f"trajectories[{i}]", None) for i, t in enumerate(raw)
        )
    elif "trajectory" in data:
        trajectories = (_parse_trajectory(data["trajectory"], "trajectory", "default"),)
    else:
        raise SweepSpecError("trajectory", "missing: give the desired motion")
    _unique([t.name for t in trajectories], "trajectories")

    imp_raw = data.get("imperfections", {"preset": "ideal"})
    if isinstance(imp_raw, list):
        if not imp_raw:
            raise SweepSpecError("imperfections", "must not be empty")
        imps = tuple(
            _parse_imperfections(t, f"imperfections[{i}]", None) for i, t in enumerate(imp_raw)
        )
    else:
        imps = (_parse_imperfections(imp_raw, "imperfections", None),)
    _unique([i.name for i in imps], "imperfections")

    seed_values, seed_count = _parse_seeds(data.get("seeds", {"values": [0]}))
    payload = _parse_payload(data.get("payload"))
    controllers = _parse_controllers(data.get("controllers"), robot)
    max_velocity = _number(data.get("max_velocity", 1e3), "max_velocity", positive=True)
    spec_name = data.get("name", name or "sweep")
    spec = SweepSpec(
        name=_string(spec_name, "name"),
        robot=robot,
        controllers=controllers,
        trajectories=trajectories,
        imperfections=imps,
        payload=payload,
        seed=seed,
        seed_values=seed_values,
        seed_count=seed_count,
        duration=duration,
        control_rate=control_rate,
        plant_rate=plant_rate,
        split_time=split_time,
        max_velocity=max_velocity,
        source=dict(data),
    )
    from .runs import check_spec

    check_spec(spec)
    return spec


def _unique(names: list[str], key: str) -> None:
    seen = set()
    for n in names:
        if n in seen:
            raise SweepSpecError(key, f"name {n!r} is used twice")
        seen.add(n)


def _parse_robot(raw: Any, base_dir: Path) -> RobotSpec:
    _check_keys(raw, ["name", "urdf", "plant", "locked_joints", "check_physics"], "robot")
    check = _bool(raw.get("check_physics", True), "robot.check_physics")
    if ("name" in raw) == ("urdf" in raw):
        raise SweepSpecError("robot", "give exactly one of robot.name and robot.urdf")
    locked = raw.get("locked_joints", [])
    if not isinstance(locked, list) or not all(isinstance(j, str) for j in locked):
        raise SweepSpecError(
            "robot.locked_joints", f"must be a list of joint names, got {locked!r}"
        )
    if "urdf" in raw:
        path = Path(_string(raw["urdf"], "robot.urdf"))
        path = path if path.is_absolute() else base_dir / path
        if not path.is_file():
            raise SweepSpecError("robot.urdf", f"no such file: {path}")
        if "plant" in raw:
            raise SweepSpecError("robot.plant", "only for robot.name = 'mit_arm'")
        return RobotSpec(
            name=None,
            urdf=str(path.resolve()),
            plant="model",
            locked_joints=tuple(locked),
            check_physics=check,
        )
    name = _string(raw["name"], "robot.name")
    if name == "mit_arm":
        if locked:
            raise SweepSpecError("robot.locked_joints", "the MIT arm has no joint to lock")
        plant = _string(raw.get("plant", "closed_form"), "robot.plant", _MIT_PLANTS)
        return RobotSpec(name=name, plant=plant, check_physics=check)
    if "plant" in raw:
        raise SweepSpecError("robot.plant", "only for robot.name = 'mit_arm'")
    return RobotSpec(
        name=name, plant="model", locked_joints=tuple(locked), check_physics=check
    )


def _parse_payload(raw: Any) -> PayloadSpec:
    if raw is None:
        return PayloadSpec()
    _check_keys(raw, ["link", "mass", "com", "inertia", "samples"], "payload")
    if "link" not in raw:
        raise SweepSpecError("payload.link", "missing: the link the payload is attached to")
    if "mass" not in raw:
        raise SweepSpecError("payload.mass", "missing: a number, a list or {uniform=[lo, hi]}")
    spec = PayloadSpec(
        link=_string(raw["link"], "payload.link"),
        mass=_distribution(raw["mass"], "payload.mass", None),
        com=_distribution(raw.get("com", [0.0, 0.0, 0.0]), "payload.com", 3),
        inertia=None
        if "inertia" not in raw
        else _distribution(raw["inertia"], "payload.inertia", 3),
        samples=_int(raw.get("samples", 1), "payload.samples", minimum=1),
    )
    if spec.inertia is not None:
        for i, v in enumerate(spec.inertia.values):
            if min(v) < 0:
                raise SweepSpecError(f"payload.inertia[{i}]", f"moments must be >= 0, got {v}")
    if spec.is_random and "samples" not in raw:
        raise SweepSpecError("payload.samples", "missing: how many random payloads to draw")
    return spec


def _parse_trajectory(raw: Any, key: str, default_name: str | None) -> TrajectorySpec:
    if not isinstance(raw, Mapping):
        raise SweepSpecError(key, f"must be a table, got {raw!r}")
    kind = _string(raw.get("kind", "quintic"), f"{key}.kind", ("quintic", "sinusoid"))
    if kind == "quintic":
        allowed = ["name", "kind", "q_start_deg", "q_end_deg", "motion_time"]
    else:
        allowed = ["name", "kind", "amplitude_deg", "frequency_hz", "offset_deg", "phase_deg"]
    _check_keys(raw, allowed, key)
    name = raw.get("name", default_name)
    if name is None:
        raise SweepSpecError(f"{key}.name", "missing: each of several trajectories needs one")
    name = _string(name, f"{key}.name")
    settings: dict[str, Any] = {}
    if kind == "quintic":
        for k in ("q_start_deg", "q_end_deg", "motion_time"):
            if k not in raw:
                raise SweepSpecError(f"{key}.{k}", "missing")
        settings["q_start_deg"] = _numbers(raw["q_start_deg"], f"{key}.q_start_deg")
        n = len(settings["q_start_deg"])
        settings["q_end_deg"] = _numbers(raw["q_end_deg"], f"{key}.q_end_deg", length=n)
        settings["motion_time"] = _number(
            raw["motion_time"], f"{key}.motion_time", positive=True
        )
    else:
        for k in ("amplitude_deg", "frequency_hz"):
            if k not in raw:
                raise SweepSpecError(f"{key}.{k}", "missing")
        settings["amplitude_deg"] = _numbers(raw["amplitude_deg"], f"{key}.amplitude_deg")
        n = len(settings["amplitude_deg"])
        for k in ("frequency_hz", "offset_deg", "phase_deg"):
            vals = _numbers(raw.get(k, 0.0), f"{key}.{k}", positive=k == "frequency_hz")
            if len(vals) not in (1, n):
                raise SweepSpecError(
                    f"{key}.{k}", f"must have 1 or {n} numbers, got {len(vals)}"
                )
            settings[k] = vals if len(vals) == n else vals * n
    return TrajectorySpec(name=name, kind=kind, settings=settings)


def _parse_imperfections(raw: Any, key: str, default_name: str | None) -> ImperfectionsSpec:
    _check_keys(raw, ["name", "preset", *_IMPERFECTION_FIELDS], key)
    preset = _string(raw.get("preset", "ideal"), f"{key}.preset", ("ideal", "mit_arm"))
    name = _string(raw.get("name", default_name or preset), f"{key}.name")
    overrides: dict[str, Any] = {}
    for k in _IMPERFECTION_FIELDS:
        if k not in raw:
            continue
        if k == "delay_steps":
            overrides[k] = _int(raw[k], f"{key}.{k}")
        else:
            overrides[k] = _numbers(raw[k], f"{key}.{k}")
    spec = ImperfectionsSpec(name=name, preset=preset, overrides=overrides)
    try:
        spec.build()
    except Exception as err:  # the library's message, with the key in front
        raise SweepSpecError(key, str(err)) from None
    return spec


def _parse_seeds(raw: Any) -> tuple[tuple[int, ...] | None, int | None]:
    _check_keys(raw, ["values", "count"], "seeds")
    if ("values" in raw) == ("count" in raw):
        raise SweepSpecError("seeds", "give exactly one of seeds.values and seeds.count")
    if "count" in raw:
        return None, _int(raw["count"], "seeds.count", minimum=1)
    vals = raw["values"]
    if not isinstance(vals, list) or not vals:
        raise SweepSpecError(
            "seeds.values", f"must be a non-empty list of integers, got {vals!r}"
        )
    out = tuple(_read(as_seed, f"seeds.values[{i}]", v) for i, v in enumerate(vals))
    if len(set(out)) != len(out):
        raise SweepSpecError("seeds.values", f"has repeated seeds {list(out)}")
    return out, None


_CONTROLLER_KEYS = {
    "pd": ("Kp", "Kd"),
    "computed_torque": ("k1", "k2", "Lambda", "Kd", "parameters"),
    "adaptive": ("Lambda", "Kd", "Gamma", "a_hat0", "adapt", "adaptation", "options"),
}


def _parse_controllers(raw: Any, robot: RobotSpec) -> tuple[ControllerSpec, ...]:
    if raw is None:
        raise SweepSpecError("controllers", "missing: add at least one [[controllers]] table")
    if not isinstance(raw, list) or not raw:
        raise SweepSpecError("controllers", "must be a non-empty array of tables")
    out: list[ControllerSpec] = []
    base: dict[str, ControllerSpec] = {}
    for i, table in enumerate(raw):
        key = f"controllers[{i}]"
        if not isinstance(table, Mapping):
            raise SweepSpecError(key, f"must be a table, got {table!r}")
        kind = _string(table.get("kind"), f"{key}.kind", _KINDS)
        _check_keys(table, ["name", "kind", "grid", "warm_from", *_CONTROLLER_KEYS[kind]], key)
        name = _string(table.get("name", kind), f"{key}.name")
        grid = table.get("grid", {})
        _check_keys(grid, [k for k in _CONTROLLER_KEYS[kind] if k != "options"], f"{key}.grid")
        for gk, gv in grid.items():
            if not isinstance(gv, list) or not gv:
                raise SweepSpecError(f"{key}.grid.{gk}", "must be a non-empty list of values")
            if gk in table:
                raise SweepSpecError(
                    f"{key}.grid.{gk}", f"{gk} is also given as a fixed value"
                )
        combos = list(itertools.product(*grid.values())) if grid else [()]
        for combo in combos:
            swept = dict(zip(grid.keys(), combo, strict=True))
            merged = {**table, **swept}
            gains = _parse_gains(kind, merged, key, robot, swept)
            options = (
                _parse_options(
                    merged.get("options", {}),
                    f"{key}.options",
                    _string(
                        merged.get("adaptation", "robust"), f"{key}.adaptation", _ADAPTATIONS
                    ),
                )
                if kind == "adaptive"
                else {}
            )
            label = (
                name
                if not swept
                else name + "[" + ",".join(f"{k}={_fmt(v)}" for k, v in swept.items()) + "]"
            )
            warm = table.get("warm_from")
            if warm is not None:
                warm = _string(warm, f"{key}.warm_from")
                if kind == "pd":
                    raise SweepSpecError(
                        f"{key}.warm_from", "a PD controller has no parameters"
                    )
                src = base.get(warm)
                if src is None:
                    raise SweepSpecError(
                        f"{key}.warm_from",
                        f"{warm!r} is not an adaptive controller defined above "
                        f"(known: {sorted(base)})",
                    )
            spec = ControllerSpec(
                name=label,
                kind=kind,
                gains=gains,
                options=options,
                warm_from=warm,
                swept=swept,
                base_name=name,
            )
            out.append(spec)
            if kind == "adaptive" and not swept and warm is None:
                base[label] = spec
    _unique([c.name for c in out], "controllers")
    return tuple(out)


def _fmt(v: Any) -> str:
    return json.dumps(v) if not isinstance(v, float) else f"{v:g}"


def _parse_gains(
    kind: str, t: Mapping[str, Any], key: str, robot: RobotSpec, swept: Mapping[str, Any]
) -> dict[str, Any]:
    def where(k: str) -> str:
        return f"{key}.grid.{k}" if k in swept else f"{key}.{k}"

    def need(k: str) -> Any:
        if k not in t:
            raise SweepSpecError(f"{key}.{k}", "missing")
        return _gain(t[k], where(k))

    gains: dict[str, Any] = {}
    if kind == "pd":
        gains["Kp"], gains["Kd"] = need("Kp"), need("Kd")
    elif kind == "computed_torque":
        explicit = "k1" in t or "k2" in t
        matched = "Lambda" in t or "Kd" in t
        if explicit == matched:
            raise SweepSpecError(
                key, "give either k1 and k2, or Lambda and Kd (matched gains)"
            )
        names = ("k1", "k2") if explicit else ("Lambda", "Kd")
        for k in names:
            gains[k] = need(k)
        gains["parameters"] = _parameters(
            t.get("parameters", "nominal"), where("parameters"), ("nominal",)
        )
    else:
        for k in ("Lambda", "Kd", "Gamma"):
            gains[k] = need(k)
        gains["a_hat0"] = _parameters(
            t.get("a_hat0", "zeros"), where("a_hat0"), ("zeros", "nominal")
        )
        adapt = t.get("adapt", "paper" if robot.is_mit_arm else "payload")
        choices = ("paper",) if robot.is_mit_arm else ("payload", "all", "base")
        gains["adapt"] = _string(adapt, where("adapt"), choices)
    return gains


def _parameters(value: Any, key: str, words: Sequence[str]) -> str | tuple[float, ...]:
    if isinstance(value, str):
        return _string(value, key, words)
    return _numbers(value, key)


_ADAPTATIONS = ("robust", "plain")


def _parse_options(raw: Any, key: str, adaptation: str = "robust") -> dict[str, Any]:
    _check_keys(raw, list(ADAPTATION_OPTION_DEFAULTS), key)
    out = dict(ADAPTATION_OPTION_DEFAULTS)
    if adaptation == "plain":
        out.update(dead_zone=0.0, saturation="ignore")
    for k, v in raw.items():
        k_path = f"{key}.{k}"
        if k == "dead_zone" and v == "auto":
            out[k] = "auto"
        elif k == "saturation":
            out[k] = _string(v, k_path, ("stop", "ignore"))
        elif k in ("discrete", "stop_on_sign_change", "physical_consistency"):
            out[k] = _bool(v, k_path)
        elif k == "frozen":
            out[k] = (
                _bool(v, k_path)
                if isinstance(v, bool)
                else tuple(_bool(x, f"{k_path}[{i}]") for i, x in enumerate(v))
            )
        elif k == "bounds":
            if not isinstance(v, list) or len(v) != 2:
                raise SweepSpecError(k_path, "must be [lower, upper] (numbers or lists)")
            out[k] = tuple(_numbers(b, f"{k_path}[{i}]") for i, b in enumerate(v))
        elif k == "sigma":
            vals = _numbers(v, k_path)
            out[k] = vals[0] if not isinstance(v, list) else vals
        else:
            out[k] = _number(v, k_path, nonneg=True)
    from ..control import AdaptationOptions

    try:
        AdaptationOptions(**_option_kwargs(out))
    except Exception as err:
        raise SweepSpecError(key, str(err)) from None
    return out


def _option_kwargs(options: Mapping[str, Any]) -> dict[str, Any]:
    """Keyword arguments of AdaptationOptions (tuples as arrays)."""
    kw = dict(options)
    if kw.get("bounds") is not None:
        kw["bounds"] = tuple(np.asarray(b, dtype=float) for b in kw["bounds"])
    if isinstance(kw.get("frozen"), tuple):
        kw["frozen"] = np.asarray(kw["frozen"], dtype=bool)
    if isinstance(kw.get("sigma"), tuple):
        kw["sigma"] = np.asarray(kw["sigma"], dtype=float)
    return kw


# --- files ------------------------------------------------------------------------------
def _toml_module() -> Any:
    if sys.version_info >= (3, 11):
        import tomllib

        return tomllib
    try:
        import tomli
    except ImportError:  # pragma: no cover - Python 3.10 without the extra
        from ..exceptions import SweepError

        raise SweepError(
            "reading a TOML sweep spec on Python 3.10 needs tomli: "
            "pip install 'regressor_ctrl[sweep]'"
        ) from None
    return tomli


def load_spec(path: str | os.PathLike, *, check_physics: bool | None = None) -> SweepSpec:
    """Read a TOML sweep spec (see the module docstring).

    ``check_physics`` (if given) replaces the file's ``robot.check_physics`` (the
    command line's ``--no-physics-check``).

    Raises
    ------
    SweepSpecError
        The file is missing, not valid TOML (with the line), or a key is bad.
    """
    path = Path(path)
    if not path.is_file():
        raise SweepSpecError(str(path), "no such spec file")
    toml = _toml_module()
    try:
        data = toml.loads(path.read_text(encoding="utf-8"))
    except toml.TOMLDecodeError as err:
        raise SweepSpecError(str(path), f"not valid TOML: {err}") from None
    if check_physics is not None and isinstance(data.get("robot", {}), dict):
        data["robot"] = {
            **data.get("robot", {"name": "mit_arm"}),
            "check_physics": check_physics,
        }
    return SweepSpec.from_dict(data, base_dir=path.parent, name=path.stem)
