"""Bad input to the public API raises only the package's errors (property-based).

Every public constructor and function of ``regressor_ctrl.__all__`` (and the main methods
of the objects they return) is listed in :func:`_cases` with valid baseline arguments on a
tiny 2-DoF arm. Hypothesis replaces ONE argument at a time by a generated bad value
(wrong types, shapes and dtypes, NaN/inf, negative, zero, complex, strings, huge numbers,
ragged lists, ...) and the call must either succeed (the value was acceptable after all,
e.g. ``None`` for an optional argument) or raise a
:class:`~regressor_ctrl.exceptions.RegressorCtrlError`. Anything else (``TypeError``,
``ValueError``, ``AttributeError``, ``MemoryError``, a ``RuntimeWarning`` turned into an
error by the test configuration, ...) fails the test with the call that raised it.

The run is derandomized (the same examples every time) and counted: the last test checks
the number of bad inputs tried and prints the outcome classes (with ``-s``; the README's
"Reliability" section quotes them).
"""

from __future__ import annotations

import collections
import contextlib
import os
import shutil
import tempfile
from collections.abc import Callable
from dataclasses import dataclass, field
from functools import cache
from pathlib import Path
from typing import Any

import numpy as np
import pytest

hypothesis = pytest.importorskip("hypothesis")
from hypothesis import HealthCheck, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

import regressor_ctrl as rc  # noqa: E402
from closed_chain_cases import ROUNDED_RODS, rounded_rods_ignored  # noqa: E402
from conftest import PLANAR_ARM_URDF  # noqa: E402
from regressor_ctrl.exceptions import RegressorCtrlError  # noqa: E402

#: Examples per callable (each example is one bad input). A deeper search, e.g. before a
#: release: REGRESSOR_CTRL_BAD_INPUT_EXAMPLES=500 pytest tests/test_exceptions_bad_input.py
EXAMPLES = int(os.environ.get("REGRESSOR_CTRL_BAD_INPUT_EXAMPLES", "20"))

#: Outcome of every bad input tried: the exception class name, or "accepted".
OUTCOMES: collections.Counter[str] = collections.Counter()


@dataclass
class Case:
    """A public callable with valid baseline arguments."""

    name: str
    call: Callable[..., Any]
    args: tuple[Any, ...] = ()
    kwargs: dict[str, Any] = field(default_factory=dict)

    def slots(self) -> list[int | str]:
        return [*range(len(self.args)), *self.kwargs]


@cache
def _context() -> dict[str, Any]:
    """The tiny arm and the valid objects the baselines are built from (built once)."""
    arm = rc.RobotModel.from_urdf(PLANAR_ARM_URDF)
    param = rc.all_parameters(arm)
    traj = rc.QuinticTrajectory([0.0, 0.0], [0.1, 0.2], 0.02)
    pd = rc.PDController([10.0, 10.0], [1.0, 1.0])
    adaptive = rc.AdaptiveController(param, Lambda=5.0, Kd=2.0, Gamma=0.1)
    log = rc.simulate(arm, pd, traj, 0.02)
    folder = Path(tempfile.mkdtemp(prefix="regressor_ctrl_bad_input_"))
    log.save(folder / "run.npz")
    design = rc.design_gains(arm, traj, param, samples=5)
    with rounded_rods_ignored():  # built at collection, outside any filterwarnings mark
        closed = rc.ClosedChainModel.from_urdf(
            Path(__file__).parent / "data" / "crank_rocker.urdf"
        )
    x0 = arm.frame_position(np.array([0.3, 0.4]), "tip")
    return {
        "arm": arm, "param": param, "traj": traj, "pd": pd, "adaptive": adaptive,
        "log": log, "folder": folder, "design": design, "closed": closed, "x0": x0,
    }  # fmt: skip


@cache
def _cases() -> dict[str, Case]:
    c = _context()
    arm, param, traj, pd, log = c["arm"], c["param"], c["traj"], c["pd"], c["log"]
    x0, folder = c["x0"], c["folder"]
    q, v = np.array([0.3, 0.4]), np.array([0.1, -0.2])
    design = c["design"]
    cases = [
        # --- control ------------------------------------------------------------------
        Case("AdaptationOptions", rc.AdaptationOptions, (), dict(
            dead_zone=0.0, saturation="stop", bounds=None, sigma=0.0,
            stop_on_sign_change=False, frozen=False, discrete=True,
            physical_consistency=False, consistency_margin=1e-6)),
        Case("AdaptiveController", rc.AdaptiveController, (param,), dict(
            Lambda=5.0, Kd=2.0, Gamma=0.1, a_hat0=None, options=None, robust=None,
            variant="joint")),
        Case("AdaptiveController.remark3", rc.AdaptiveController.remark3, (param,),
             dict(Lambda=5.0, lam=1.0, Gamma=0.1, a_hat0=None, options=None)),
        Case("AdaptiveController.__call__", c["adaptive"], (0.0, q, v, q, v, v)),
        Case("CartesianAdaptiveController", rc.CartesianAdaptiveController, (param,),
             dict(frame="tip", Lambda_x=5.0, Kd=2.0, Gamma=0.1, axes=(0, 2),
                  null_space_gain=None, q_null=None)),
        Case("ComputedTorqueController", rc.ComputedTorqueController, (arm,),
             dict(k1=10.0, k2=20.0, parameters=None)),
        Case("PDController", rc.PDController, ([10.0, 10.0], [1.0, 1.0]), dict(nv=None)),
        Case("PDController.__call__", pd, (0.0, q, v, q, v, v)),
        Case("SlidingModeTerm", rc.SlidingModeTerm, (0.1,), dict(boundary_layer=0.01)),
        Case("GainDesign", rc.GainDesign, (), dict(
            Lambda=design.Lambda, Kd=design.Kd, Kp=design.Kp, k1=design.k1, k2=design.k2,
            Gamma=design.Gamma, gamma0=design.gamma0, max_rate=design.max_rate,
            min_control_rate=design.min_control_rate)),
        Case("design_gains", rc.design_gains, (arm, traj), dict(
            parameterization=param, duration=None, Lambda=10.0, Kd=None, Kp=None,
            gamma0=1.0, max_rate=None, q0=None, samples=5)),
        Case("rate_limited_gamma", rc.rate_limited_gamma, (param, traj, 2.0, [0.0, 0.01]),
             dict(gamma0=1.0, max_rate=20.0)),
        # --- models and parameterisations ---------------------------------------------
        Case("RobotModel.from_urdf", rc.RobotModel.from_urdf, (PLANAR_ARM_URDF,), dict(
            locked_joints=(), extra_columns=(), floating_base=False, gravity=None,
            check_physics=True)),
        Case("RobotModel.from_pinocchio", rc.RobotModel.from_pinocchio,
             (arm.pinocchio_model,), dict(extra_columns=(), name=None, check_physics=True)),
        Case("RobotModel.from_example_robot_data", rc.RobotModel.from_example_robot_data,
             ("double_pendulum",), dict(locked_joints=None, extra_columns=(),
                                         floating_base=None, gravity=None,
                                         check_physics=True)),
        Case("RobotModel.regressor", arm.regressor, (q, v, v, v)),
        Case("RobotModel.forward_dynamics", arm.forward_dynamics, (q, v, v)),
        Case("RobotModel.with_parameters", arm.with_parameters, (arm.parameters,),
             dict(check_physics=None)),
        Case("RobotModel.frame_position", arm.frame_position, (q, "tip")),
        Case("ClosedChainModel.from_urdf", rc.ClosedChainModel.from_urdf,
             (Path(__file__).parent / "data" / "crank_rocker.urdf",),
             dict(locked_joints=(), independent_joints=None, reference=None,
                  check_limits=True, check_physics=True)),
        Case("load_model", rc.load_model, (PLANAR_ARM_URDF,), dict(
            locked_joints=None, extra_columns=(), floating_base=None, gravity=None,
            check_physics=True)),
        Case("Payload", rc.Payload, (0.5,), dict(com=(0.0, 0.0, 0.05), inertia=None)),
        Case("Payload.from_dynamic_parameters", rc.Payload.from_dynamic_parameters,
             (np.array([0.5, 0, 0, 0.025, 1e-3, 0, 0, 1e-3, 0, 1e-3]),)),
        Case("add_payload", rc.add_payload, (arm, "link2", 0.5),
             dict(com=(0.0, 0.0, 0.0), inertia=None)),
        Case("all_parameters", rc.all_parameters, (arm,)),
        Case("base_parameters", rc.base_parameters, (arm,),
             dict(n_samples=None, seed=0, rtol=1e-4, column_rtol=1e-7)),
        Case("payload_parameters", rc.payload_parameters, (arm, "link2")),
        Case("Parameterization", rc.Parameterization, (
            arm, param.selection, param.offset, list(param.names)),
             dict(coordinate_map=None, kind="custom")),
        # --- trajectories ------------------------------------------------------------
        Case("QuinticTrajectory", rc.QuinticTrajectory, ([0.0, 0.0], [0.1, 0.2], 0.5),
             dict(t0=0.0, v_start=None, v_end=None, a_start=None, a_end=None)),
        Case("QuinticTrajectory.__call__", traj, (0.01,)),
        Case("SinusoidTrajectory", rc.SinusoidTrajectory, ([[0.1], [0.2]], [1.0]),
             dict(phases=0.0, offset=0.0)),
        Case("MultiSegment", rc.MultiSegment, (
            [rc.QuinticTrajectory([0.0], [1.0], 1.0),
             rc.QuinticTrajectory([1.0], [0.0], 1.0, t0=1.0)], [1.0, 1.0]),
             dict(t0=0.0, check_continuity=True, continuity_tol=1e-9)),
        Case("MultiSegment.through_waypoints", rc.MultiSegment.through_waypoints,
             ([[0.0, 0.0], [0.1, 0.2], [0.0, 0.1]], [0.5, 0.5]),
             dict(t0=0.0, via_velocities="zero")),
        Case("TimeScaledTrajectory", rc.TimeScaledTrajectory, (traj, 5.0), dict(
            threshold=0.8, min_rate=0.2, rate_slope=10.0, recovery_time=0.2, t0=0.0)),
        Case("CartesianQuintic", rc.CartesianQuintic, (x0, x0 + 0.01, 0.5, "tip"),
             dict(t0=0.0)),
        Case("CartesianCircle", rc.CartesianCircle, (x0, 0.02, 1.0, "tip"),
             dict(normal=(0.0, 1.0, 0.0), turns=1.0, start_angle=0.0, t0=0.0)),
        Case("CartesianSinusoid", rc.CartesianSinusoid,
             (x0, [0.01, 0.0, 0.01], [1.0, 1.0, 1.0], "tip"), dict(phases=0.0)),
        Case("CartesianTrajectory", rc.CartesianTrajectory,
             (rc.QuinticTrajectory(x0, x0 + 0.01, 0.5), "tip")),
        Case("CartesianWaypoints", rc.CartesianWaypoints,
             ([x0, x0 + 0.01, x0], [0.5, 0.5], "tip"), dict(t0=0.0, via_velocities="zero")),
        # --- simulation and loop -----------------------------------------------------
        Case("simulate", rc.simulate, (arm, pd, traj, 0.02), dict(
            control_rate=200.0, plant_rate=None, imperfections=None, q0=None, v0=None,
            seed=0, progress=False, callback=None, dynamics="reduced", a_true="auto",
            max_velocity=1e3, safety=None)),
        Case("Imperfections", rc.Imperfections, (), dict(
            torque_limit=9.0, gain_error=0.05, viscous=0.02, coulomb=0.05,
            coulomb_velocity=0.01, encoder_resolution=1e-3, velocity_noise_std=0.01,
            delay_steps=0, seed=None, static_friction=0.08, stribeck_velocity=0.01)),
        Case("Imperfections.mit_arm", rc.Imperfections.mit_arm, (),
             dict(stiction=False, torque_limit=9.0, delay_steps=0, seed=None)),
        Case("RK4Plant", rc.RK4Plant, (arm, 1000.0), dict(friction=None, max_velocity=1e3)),
        Case("RK4Plant.step", _reset(rc.RK4Plant(arm, 1000.0), q, v).step, (v, 0.005)),
        Case("SafetyLimits", rc.SafetyLimits, (2,), dict(
            torque_limit=9.0, velocity_limit=10.0, position_lower=-3.0, position_upper=3.0,
            max_age=None, stale_steps=None, estimate_bounds=None, stop_damping=0.0,
            stop_model=None)),
        Case("SafetyLimits.from_model", rc.SafetyLimits.from_model, (arm,),
             dict(stop_time=0.05, position_margin=0.0)),
        Case("ControlLoop", rc.ControlLoop, (pd, traj), dict(nv=2, safety=None,
                                                             period=None)),
        Case("ControlLoop.step", _loop(pd, traj).step, (0.0, q, v), dict(stamp=None)),
        Case("SimulationLog", rc.SimulationLog, (
            log.t, log.q, log.v, log.q_d, log.v_d, log.a_d, log.tau_cmd, log.tau_applied),
             dict(a_hat=None, parameter_names=None, joint_names=None, control_rate=200.0,
                  extras={}, metadata={})),
        Case("SimulationLog.load", rc.SimulationLog.load, (folder / "run.npz",)),
        Case("SimulationLog.save", log.save, (folder / "out.npz",)),
        Case("SimulationLog.max_error", log.max_error, (0.0,)),
    ]  # fmt: skip
    return {case.name: case for case in cases}


def _reset(plant: Any, q: np.ndarray, v: np.ndarray) -> Any:
    plant.reset(q, v)
    return plant


def _loop(controller: Any, trajectory: Any) -> Any:
    loop = rc.ControlLoop(controller, trajectory, nv=2)
    loop.reset()
    return loop


# --- the bad values -------------------------------------------------------------------
_FIXED = [
    None, "abc", "", "1.5", b"\x00", 1j, 1 + 2j, float("nan"), float("inf"), float("-inf"),
    -1, -1.5, 0, 0.0, 1.5, 1e12, 1e300, -1e300, 2**63, 10**30, True, False, [], [[]], (),
    {}, {"a": 1}, [[1.0, 2.0], [3.0]], [float("nan"), 1.0], ["a", "b"], [1j, 2.0],
    np.zeros((3, 3)), np.zeros(7), np.zeros((0,)), np.array([1 + 1j, 2]), np.array(["x"]),
    np.array([None, 1.0], dtype=object), np.full(2, np.inf), object(),
]  # fmt: skip

_NUMBERS = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.integers(min_value=-(2**70), max_value=2**70),
    st.complex_numbers(allow_nan=True, allow_infinity=True),
)
BAD = st.one_of(
    st.sampled_from(_FIXED),
    _NUMBERS,
    st.text(max_size=6),
    st.lists(_NUMBERS, max_size=4),
    st.lists(st.lists(st.floats(allow_nan=True), max_size=3), max_size=3),  # ragged too
    st.builds(
        lambda n, m, x: np.full((n, m), x), st.integers(0, 4), st.integers(0, 4), _NUMBERS
    ),
)


def _describe(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 80 else text[:77] + "..."


@pytest.mark.parametrize("name", sorted(_cases()))
# accepted with a warning, as designed: the crank-rocker baseline's rounded rods, and
# RobotModel.from_urdf(floating_base=True) making the planar arm's root a massless body
@pytest.mark.filterwarnings(ROUNDED_RODS)
@pytest.mark.filterwarnings("ignore::regressor_ctrl.exceptions.MissingInertiaWarning")
@settings(
    max_examples=EXAMPLES,
    deadline=None,
    derandomize=True,
    database=None,
    suppress_health_check=list(HealthCheck),
)
@given(data=st.data())
def test_bad_input_raises_only_the_packages_errors(name, data):
    case = _cases()[name]
    slot = data.draw(st.sampled_from(case.slots()), label="argument")
    bad = data.draw(BAD, label="value")
    args, kwargs = list(case.args), dict(case.kwargs)
    if isinstance(slot, int):
        args[slot] = bad
    else:
        kwargs[slot] = bad
    try:
        # in the scratch folder: a generated file name is written there, not in the tree
        with contextlib.chdir(_context()["folder"]):
            case.call(*args, **kwargs)
    except RegressorCtrlError as exc:
        OUTCOMES[type(exc).__name__] += 1
    except Exception as exc:  # the point of the test: nothing else may escape
        where = f"argument {slot}" if isinstance(slot, int) else f"{slot}="
        raise AssertionError(
            f"{name}({where}{_describe(bad)}) raised {type(exc).__name__}: {exc}"
        ) from exc
    else:
        OUTCOMES["accepted"] += 1


@pytest.fixture(scope="module", autouse=True)
def _remove_the_scratch_folder():
    yield
    if _context.cache_info().currsize:
        shutil.rmtree(_context()["folder"], ignore_errors=True)


def test_every_bad_input_was_counted_with_its_outcome_class():
    # Runs after the property test above (same module, file order): the outcomes are the
    # README's "Bad input" figures. Each callable gets EXAMPLES distinct bad inputs
    # (derandomized: the same ones on every run).
    total = sum(OUTCOMES.values())
    if total == 0:
        pytest.skip("run with the property test (it fills the counts)")
    print(f"\n{total} bad inputs to {len(_cases())} callables:",
          ", ".join(f"{n} {name}" for name, n in OUTCOMES.most_common()))  # fmt: skip
    assert total >= 0.95 * EXAMPLES * len(_cases())
    assert all(name == "accepted" or name.endswith(("Error", "Warning")) for name in OUTCOMES)
