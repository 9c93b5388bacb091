"""The ``regressor-ctrl`` command line.

Subcommands:

``regressor-ctrl case-study``
    Reproduce section 4 of Slotine & Li (1988) on the simulated MIT arm, print the table,
    and with ``--out DIR`` write ``DIR/results.json`` and the figures.
``regressor-ctrl simulate ROBOT``
    Simulate a controller on any URDF (a path, or an example-robot-data name such as
    ``panda``), optionally carrying a payload the controller does not know; print the
    summary; with ``--out DIR`` write the log (``log.npz``), ``summary.json`` and figures.
    The adaptive controller's ``Gamma`` is
    :func:`regressor_ctrl.control.gain_design.rate_limited_gamma` along the desired
    trajectory: the scalar ``--gamma0`` (``Gamma_0``) where the parameters are weakly
    excited, the rate cap ``--gamma-max-rate`` (1/s, default ``2 lambda``) where a
    scalar gain on parameters of very different scales would make the sampled loop
    diverge.

``--viz`` on both shows the robot in Meshcat (a browser page whose address is printed)
as it is simulated, with the desired motion as a translucent ghost.

Errors of the user's making (unknown robot, link or file, bad numbers, an output folder
that cannot be written, a run that diverges) print one line ``regressor-ctrl: error: ...``
on stderr (with the closest names for a misspelt one, and what to change for a diverging
run) and exit with status 1 (2 for malformed arguments), without a traceback.
"""

from __future__ import annotations

import argparse
import contextlib
import difflib
import json
import math
import os
import sys
import tempfile
import time
from collections.abc import Callable, Iterator, Sequence
from pathlib import Path
from typing import Any, NoReturn

import numpy as np

from .exceptions import (
    InvalidInputError,
    RegressorCtrlError,
    SimulationDivergedError,
    UnknownNameError,
)

__all__ = ["build_parser", "main"]

PROG = "regressor-ctrl"


# --- argument parsing ----------------------------------------------------------------
class _HelpFormatter(argparse.ArgumentDefaultsHelpFormatter):
    """Append ``(default: X)`` to an option's help only where X says something."""

    def _get_help_string(self, action: argparse.Action) -> str | None:
        if action.default is None or action.default is False:
            return action.help
        return super()._get_help_string(action)


class _Parser(argparse.ArgumentParser):
    """ArgumentParser whose errors are one line on stderr (exit status 2)."""

    def error(self, message: str) -> NoReturn:
        self.exit(2, f"{PROG}: error: {message} (see '{self.prog} --help')\n")


def _float_option(accept: Callable[[float], bool], what: str) -> Callable[[str], float]:
    """Argparse ``type`` for a finite float with ``accept(value)`` true, else ``what``."""

    def parse(text: str) -> float:
        try:
            value = float(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not a number") from None
        if not (math.isfinite(value) and accept(value)):
            raise argparse.ArgumentTypeError(f"must be {what}, got {text}")
        return value

    return parse


_positive_float = _float_option(lambda x: x > 0, "a positive number")
_non_negative_float = _float_option(lambda x: x >= 0, "a non-negative number")
_finite_float = _float_option(lambda x: True, "a finite number")


def build_parser() -> argparse.ArgumentParser:
    """Return the argument parser of ``regressor-ctrl`` (all options documented)."""
    from .case_study import LARGE_LOAD_MASS

    fmt = _HelpFormatter
    parser = _Parser(
        prog=PROG,
        description="Slotine-Li adaptive control of robot manipulators from any URDF.",
        formatter_class=fmt,
    )
    from . import __version__

    parser.add_argument("--version", action="version", version=f"%(prog)s {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    sub.required = True

    cs = sub.add_parser(
        "case-study",
        help="reproduce the paper's experiment (section 4) on the simulated MIT arm",
        description=(
            "Reproduce section 4 of Slotine & Li (1988) in simulation: PD, computed torque "
            "and adaptive control of the MIT arm (reduced closed-chain model of "
            "urdf/mit_arm.urdf) with the real arm's imperfections, with no load, a large "
            "load, and the large load with the adaptive controller warm-started. Prints "
            "the table of errors (deg) and parameter estimates."
        ),
        formatter_class=fmt,
    )
    cs.add_argument("--out", metavar="DIR", help="write DIR/results.json and the figures")
    cs.add_argument(
        "--viz",
        action="store_true",
        help="show the runs live in Meshcat (real time; prints the viewer's address)",
    )
    cs.add_argument(
        "--no-realtime",
        action="store_true",
        help="with --viz, draw as fast as the simulation runs instead of pacing it to "
        "the wall clock",
    )
    cs.add_argument("--seed", type=int, default=0, help="seed of the sensor noise")
    cs.add_argument(
        "--load-mass",
        type=_non_negative_float,
        default=LARGE_LOAD_MASS,
        metavar="KG",
        help="large-load mass at the tip of link 2 (the paper gives none; the default "
        "keeps every controller under the 9 N.m limit)",
    )
    cs.add_argument(
        "--plant",
        choices=("reduced", "closed-form", "constraint"),
        default="reduced",
        help="simulated plant: the URDF's reduced closed chain; the paper's closed form "
        "with the same parameters (5x faster); or the URDF's closed tree on Pinocchio's "
        "constraint dynamics (an independent path)",
    )
    cs.add_argument(
        "--ideal",
        action="store_true",
        help="switch the imperfections off (no friction, noise, quantization, saturation)",
    )
    cs.add_argument(
        "--quiet",
        action="store_true",
        help="print only the table (and, with --viz, the viewer's address)",
    )
    cs.set_defaults(func=_cmd_case_study)

    sim = sub.add_parser(
        "simulate",
        help="simulate a controller on any URDF or example-robot-data robot",
        description=(
            "Simulate PD, computed torque or Slotine-Li adaptive control of a robot "
            "(a URDF file, or an example-robot-data name such as 'panda' or 'ur5'), "
            "optionally carrying a payload unknown to the controller. The adaptive "
            "controller estimates the payload's 10 inertial parameters when "
            "--payload-link is given, else the robot's base parameters, with a scalar "
            "gain capped by the regressor's excitation along the desired trajectory "
            "(see --gamma-max-rate). Angles and "
            "errors are in degrees, torques in N.m; for prismatic joints, mm and N."
        ),
        formatter_class=fmt,
    )
    sim.add_argument("robot", help="path to a .urdf file, or an example-robot-data name")
    sim.add_argument(
        "--locked-joints",
        nargs="+",
        default=None,
        metavar="JOINT",
        help="joints to lock at zero (default for 'panda': its two fingers)",
    )
    sim.add_argument(
        "--fixed-base",
        action="store_true",
        help="bolt the robot's root to the world: for arms that example-robot-data "
        "declares free-flying (e.g. so100, so101)",
    )
    sim.add_argument("--payload-link", metavar="LINK", help="link carrying the payload")
    sim.add_argument(
        "--payload-mass",
        type=_positive_float,
        default=1.0,
        metavar="KG",
        help="payload mass (used with --payload-link)",
    )
    sim.add_argument(
        "--payload-com",
        type=_finite_float,
        nargs=3,
        default=(0.0, 0.0, 0.0),
        metavar=("X", "Y", "Z"),
        help="payload centre of mass in the link frame (m)",
    )
    sim.add_argument(
        "--controller",
        choices=("pd", "computed-torque", "adaptive"),
        default="adaptive",
        help="pd: -Kd e_dot - Kp e; computed-torque: nominal model (payload ignored); "
        "adaptive: Slotine-Li",
    )
    sim.add_argument(
        "--trajectory",
        choices=("quintic", "sinusoid"),
        default="quintic",
        help="quintic: point-to-point in the first half of the run, then hold; sinusoid: "
        "two harmonics per joint around the start (persistently exciting)",
    )
    sim.add_argument(
        "--amplitude",
        type=_positive_float,
        default=20.0,
        metavar="DEG",
        help="motion amplitude per joint (deg; mm for prismatic joints)",
    )
    sim.add_argument(
        "--duration", type=_positive_float, default=2.0, metavar="S", help="simulated time"
    )
    sim.add_argument(
        "--control-rate",
        type=_positive_float,
        default=500.0,
        metavar="HZ",
        help="control rate",
    )
    sim.add_argument(
        "--plant-rate",
        type=_positive_float,
        default=None,
        metavar="HZ",
        help="integration rate, a multiple of the control rate (default 10x, the library's)",
    )
    sim.add_argument(
        "--kp",
        type=_positive_float,
        default=None,
        help="PD position gain (N.m/rad) times identity; default lambda^2 H(q0)",
    )
    sim.add_argument(
        "--kd",
        type=_positive_float,
        default=None,
        help="PD velocity gain and adaptive K_D (N.m.s/rad) times identity; default "
        "2 lambda H(q0), H(q0) the nominal inertia matrix at the start (every mode at "
        "lambda, so that light distal joints stay stable at the control rate)",
    )
    sim.add_argument(
        "--lambda",
        dest="Lambda",
        type=_positive_float,
        default=10.0,
        help="Lambda = lambda I of the adaptive controller and computed-torque bandwidth "
        "(1/s; k1 = 2 lambda, k2 = lambda^2)",
    )
    sim.add_argument(
        "--gamma0",
        type=_positive_float,
        default=1.0,
        help="adaptation gain Gamma_0 (scalar, in the parameters' SI units), used where "
        "the trajectory excites the parameters weakly; see --gamma-max-rate",
    )
    sim.add_argument(
        "--gamma-max-rate",
        type=_positive_float,
        default=None,
        metavar="RATE",
        help="cap on the adaptation rate (1/s, default 2 lambda): Gamma = (M / RATE + "
        "I / gamma0)^-1 with M = mean_k Y_k^T K_D^-1 Y_k, the regressor's excitation "
        "along the desired trajectory (201 samples), so that no parameter direction "
        "adapts faster than RATE (a plain scalar Gamma adapts the heavily excited "
        "directions, e.g. link masses under gravity, at hundreds of 1/s and the "
        "sampled update diverges); keep it well below the control rate",
    )
    sim.add_argument(
        "--torque-limit",
        type=_positive_float,
        default=None,
        metavar="NM",
        help="actuator saturation (N.m), none by default",
    )
    sim.add_argument(
        "--velocity-noise",
        type=_non_negative_float,
        default=0.0,
        metavar="RAD_S",
        help="standard deviation of the velocity-measurement noise (rad/s; m/s for "
        "prismatic joints)",
    )
    sim.add_argument(
        "--physical",
        action="store_true",
        help="with --payload-link (adaptive controller): keep the payload estimate "
        "physically consistent (pseudo-inertia positive definite), projecting it after "
        "each update in the metric Gamma^-1",
    )
    sim.add_argument("--seed", type=int, default=0, help="seed of the measurement noise")
    sim.add_argument("--out", metavar="DIR", help="write log.npz, summary.json and figures")
    sim.add_argument("--viz", action="store_true", help="show the run live in Meshcat")
    sim.add_argument(
        "--no-realtime",
        action="store_true",
        help="with --viz, draw as fast as the simulation runs instead of pacing it to "
        "the wall clock",
    )
    sim.add_argument("--no-progress", action="store_true", help="no progress bar")
    sim.add_argument(
        "--progress-after",
        type=_non_negative_float,
        default=2.0,
        metavar="S",
        help="draw the progress bar (on stderr) once the run has taken S seconds of wall "
        "time; shorter runs print none",
    )
    sim.set_defaults(func=_cmd_simulate)
    return parser


# --- helpers ---------------------------------------------------------------------------
def _prepare_out(folder: str | None) -> Path | None:
    """Create ``folder`` and check it can be written (raises OSError early)."""
    if folder is None:
        return None
    path = Path(folder)
    if path.exists() and not path.is_dir():
        raise OSError(
            f"cannot write to output folder {str(path)!r}: it is a file, not a folder"
        )
    try:
        path.mkdir(parents=True, exist_ok=True)
        with tempfile.NamedTemporaryFile(dir=path, prefix=".write-test-"):
            pass
    except OSError as exc:
        reason = exc.strerror or str(exc)
        raise OSError(f"cannot write to output folder {str(path)!r}: {reason}") from None
    return path


class _ProgressBar:
    """A one-line progress bar on stderr, drawn only once a run has taken ``delay`` s."""

    def __init__(self, duration: float, *, delay: float = 2.0, enabled: bool = True):
        self.duration, self.delay, self.enabled = duration, delay, enabled
        self.start = time.perf_counter()
        self.last_draw = -1.0
        self.drawn = False

    def update(self, t: float) -> None:
        if not self.enabled:
            return
        now = time.perf_counter() - self.start
        if now < self.delay or now - self.last_draw < 0.2:
            return
        self.last_draw = now
        frac = min(max(t / self.duration, 0.0), 1.0)
        width = 30
        bar = "#" * round(frac * width)
        sys.stderr.write(
            f"\r[{bar:<{width}}] {100 * frac:5.1f}%  t = {t:.2f} / {self.duration:.2f} s"
        )
        sys.stderr.flush()
        self.drawn = True

    def finish(self) -> None:
        if not self.drawn:
            return
        width = 30
        sys.stderr.write(
            f"\r[{'#' * width}] 100.0%  t = {self.duration:.2f} / {self.duration:.2f} s\n"
        )
        sys.stderr.flush()


def _chain(*callbacks: Callable[..., Any] | None) -> Callable[..., Any] | None:
    active = [c for c in callbacks if c is not None]
    if not active:
        return None

    def callback(t: float, q: Any, *args: Any, **kwargs: Any) -> None:
        for c in active:
            c(t, q, *args, **kwargs)

    return callback


def _open_viewer(model: Any, urdf: str | None) -> Any:
    from .viz import MeshcatViewer

    viewer = MeshcatViewer(model, urdf=urdf)
    print(f"Meshcat viewer: {viewer.url}  (open it in a browser)", file=sys.stderr)
    return viewer


def _wait_for_user(viewer: Any) -> None:
    if sys.stdin is not None and sys.stdin.isatty():
        with contextlib.suppress(EOFError, KeyboardInterrupt):
            input("Viewer still open; press Enter to close it. ")


@contextlib.contextmanager
def _viewer_session(
    enabled: bool, model_and_urdf: Callable[[], tuple[Any, str | None]]
) -> Iterator[Any]:
    """Yield a Meshcat viewer (or None if not ``enabled``), closed however the block ends.

    After a block that succeeds, an interactive user is asked to press Enter first.
    """
    if not enabled:
        yield None
        return
    viewer = _open_viewer(*model_and_urdf())
    try:
        yield viewer
        _wait_for_user(viewer)
    finally:
        viewer.close()


def _fmt(x: Any, digits: int = 3) -> str:
    return "[" + ", ".join(f"{v:.{digits}f}" for v in np.asarray(x, dtype=float)) + "]"


# --- case-study ------------------------------------------------------------------------
def _cmd_case_study(args: argparse.Namespace) -> int:
    from .case_study import CaseStudyConfig, run_case_study

    out = _prepare_out(args.out)
    extra: dict[str, Any] = {"imperfections": None} if args.ideal else {}
    config = CaseStudyConfig(
        seed=args.seed, plant=args.plant.replace("-", "_"), load_mass=args.load_mass, **extra
    )

    def mit_arm() -> tuple[Any, str]:
        from .dynamics import RobotModel
        from .models.mit_arm import MIT_ARM_URDF

        return RobotModel.from_urdf(MIT_ARM_URDF), str(MIT_ARM_URDF)

    def on_run(run: Any) -> None:
        if not args.quiet:
            print(
                f"  {run.scenario:<16} {run.controller:<16} done "
                f"(max |e| {_fmt(run.max_error_deg, 2)} deg)",
                file=sys.stderr,
            )

    with _viewer_session(args.viz, mit_arm) as viewer:
        callback_factory = None
        if viewer is not None:

            def callback_factory(scenario: str, controller: str, plant: Any) -> Any:
                if not args.quiet:
                    print(f"  showing {scenario} / {controller}", file=sys.stderr)
                return viewer.live_callback(fps=30, realtime=not args.no_realtime)

        results = run_case_study(config, callback_factory=callback_factory, on_run=on_run)
        print(results.table())
        if out is not None:
            paths = results.save(out)
            print(f"\nwrote {len(paths)} files to {out}/ (results.json and figures)")
        if not args.quiet:
            print(f"({results.wall_time:.1f} s of computation)", file=sys.stderr)
    return 0


# --- simulate --------------------------------------------------------------------------
def _load_robot(
    name: str, locked: Sequence[str] | None, fixed_base: bool = False
) -> tuple[Any, str | None]:
    """Return ``(model, urdf_path)`` for a URDF path or an example-robot-data name.

    ``fixed_base`` drops the free-flyer root example-robot-data declares for some arms
    (a URDF file is always loaded with a fixed base here).
    """
    from .dynamics import RobotModel

    if os.path.isdir(name):
        raise InvalidInputError(f"{name!r} is a folder; pass a .urdf file or a robot name")
    looks_like_path = (
        name.endswith((".urdf", ".xml")) or os.sep in name or os.path.exists(name)
    )
    if looks_like_path:
        return RobotModel.from_urdf(name, locked_joints=locked or ()), name
    model = RobotModel.from_example_robot_data(
        name, locked_joints=locked, floating_base=False if fixed_base else None
    )
    urdf = None
    with contextlib.suppress(Exception):
        import example_robot_data as erd
        from example_robot_data.utils import getModelPath

        loader = erd.ROBOTS[name]
        rel = os.path.join(loader.path, loader.urdf_subpath, loader.urdf_filename)
        urdf = os.path.join(loader.model_path or getModelPath(rel), rel)
    return model, urdf


_PRISMATIC = {"JointModelPX", "JointModelPY", "JointModelPZ", "JointModelPrismaticUnaligned"}


def _prismatic_joints(model: Any) -> np.ndarray:
    """Mask over ``v``, shape ``(nv,)``: True where the coordinate is a length (m)."""
    mask = np.zeros(model.nv, dtype=bool)
    pm = getattr(model, "pinocchio_model", None)
    if pm is None:
        return mask
    names = list(model.joint_names)
    for jid in range(1, pm.njoints):
        joint = pm.joints[jid]
        if (
            joint.shortname() not in _PRISMATIC
            and joint.shortname() != "JointModelTranslation"
        ):
            continue
        if pm.nv == model.nv:  # a tree: v is the model's
            mask[joint.idx_v : joint.idx_v + joint.nv] = True
        elif pm.names[jid] in names:  # a closed chain: v holds its independent joints
            mask[names.index(pm.names[jid])] = True
    return mask


def _start_configuration(model: Any) -> np.ndarray:
    """Middle of the joint limits (tree models) or the model's neutral configuration."""
    q0 = np.asarray(model.neutral_configuration(), dtype=float)
    pm = getattr(model, "pinocchio_model", None)
    if pm is not None and pm.nq == model.nq and not hasattr(model, "tree_configuration"):
        lo, hi = np.asarray(pm.lowerPositionLimit), np.asarray(pm.upperPositionLimit)
        bounded = np.isfinite(lo) & np.isfinite(hi) & (np.abs(lo) < 1e10) & (np.abs(hi) < 1e10)
        q0 = np.where(bounded, 0.5 * (lo + hi), q0)
    return q0


def _trajectory(args: argparse.Namespace, model: Any, q0: np.ndarray) -> Any:
    from .trajectories import QuinticTrajectory, SinusoidTrajectory

    n = model.nv
    scale = np.where(_prismatic_joints(model), 1e-3, np.pi / 180.0)  # mm or deg -> SI
    amp = args.amplitude * scale * np.where(np.arange(n) % 2 == 0, 1.0, -1.0)
    if args.trajectory == "quintic":
        return QuinticTrajectory(q0, q0 + amp, 0.5 * args.duration)
    # Two harmonics per joint at incommensurate frequencies; the phases make v_d(0) = 0
    # impossible in general, so the start is on the trajectory (q0 = q_d(0)).
    base = 1.0 / max(args.duration, 1.0)
    freqs = np.array([base, 2.7 * base])
    amps = np.column_stack([0.7 * np.abs(amp), 0.3 * np.abs(amp)])
    phases = np.column_stack([np.zeros(n), 0.5 + np.arange(n)])
    return SinusoidTrajectory(amps, freqs, phases=phases, offset=q0)


def _feedback_gains(args: argparse.Namespace, nominal: Any) -> tuple[np.ndarray, np.ndarray]:
    """``(Kp, Kd)`` matrices: the user's scalars times I, or scaled by the nominal ``H(q0)``.

    ``Kp = lambda^2 H(q0)``, ``Kd = 2 lambda H(q0)`` place every mode of the linearised
    loop at ``lambda`` at the start, however ill-conditioned ``H`` is there (light distal
    joints, nearly coaxial axes), which keeps the sampled loop stable.
    """
    n = nominal.nv
    H = nominal.mass_matrix(_start_configuration(nominal))
    H = 0.5 * (H + H.T)
    lam = args.Lambda
    kp = args.kp * np.eye(n) if args.kp is not None else lam**2 * H
    kd = args.kd * np.eye(n) if args.kd is not None else 2.0 * lam * H
    return kp, kd


def _gain_text(args: argparse.Namespace) -> str:
    kp = f"{args.kp:g} I" if args.kp is not None else f"{args.Lambda**2:g} H(q0)"
    kd = f"{args.kd:g} I" if args.kd is not None else f"{2 * args.Lambda:g} H(q0)"
    return f"Kp = {kp}, Kd = {kd}" if args.controller == "pd" else f"K_D = {kd}"


def _controller(args: argparse.Namespace, nominal: Any, trajectory: Any) -> tuple[Any, str]:
    from .control import AdaptiveController, ComputedTorqueController, PDController

    kp, kd = _feedback_gains(args, nominal)
    if args.controller == "pd":
        return PDController(Kp=kp, Kd=kd), f"PD ({_gain_text(args)})"
    if args.controller == "computed-torque":
        lam = args.Lambda
        return ComputedTorqueController(nominal, 2 * lam, lam**2), (
            f"computed torque on the nominal model (k1 = {2 * lam:g}, k2 = {lam**2:g})"
        )
    from .control.adaptation import AdaptationOptions
    from .control.gain_design import rate_limited_gamma
    from .parameterization import base_parameters, payload_parameters

    if args.payload_link:
        param = payload_parameters(nominal, args.payload_link)
        a0 = np.zeros(param.n_coordinates)
        what = f"the {param.n_coordinates} payload parameters of {args.payload_link!r}"
    else:
        param = base_parameters(nominal)
        a0 = param.coordinates_of(nominal.parameters)
        what = f"the {param.n_coordinates} base parameters (from the nominal values)"
    rate = _gamma_max_rate(args)
    times = np.linspace(0.0, args.duration, _GAMMA_SAMPLES)
    Gamma = rate_limited_gamma(param, trajectory, kd, times, gamma0=args.gamma0, max_rate=rate)
    options = AdaptationOptions(physical_consistency=bool(args.physical))
    controller = AdaptiveController(
        param, Lambda=args.Lambda, Kd=kd, Gamma=Gamma, a_hat0=a0, options=options
    )
    projected = ", projected onto the physically consistent set" if args.physical else ""
    return controller, (
        f"Slotine-Li adaptive on {what}{projected} (Lambda = {args.Lambda:g}, "
        f"{_gain_text(args)}, Gamma = (M / {rate:g} + I / {args.gamma0:g})^-1, M the "
        "excitation along the trajectory)"
    )


#: Samples of the desired trajectory for the excitation matrix M of Gamma.
_GAMMA_SAMPLES = 201


def _gamma_max_rate(args: argparse.Namespace) -> float:
    """Cap on the adaptation rate (1/s): ``--gamma-max-rate``, or ``2 lambda``."""
    return args.gamma_max_rate if args.gamma_max_rate is not None else 2.0 * args.Lambda


def _cmd_simulate(args: argparse.Namespace) -> int:
    from .simulation import Imperfections, simulate

    if args.physical and not (args.payload_link and args.controller == "adaptive"):
        raise InvalidInputError(
            "--physical projects the adaptive controller's payload estimate: give "
            "--payload-link LINK (and the adaptive controller)"
        )

    out = _prepare_out(args.out)
    nominal, urdf = _load_robot(args.robot, args.locked_joints, args.fixed_base)
    _require_joint_coordinates(args.robot, nominal)
    plant = nominal
    if args.payload_link:
        from .dynamics import add_payload

        plant = add_payload(nominal, args.payload_link, args.payload_mass, args.payload_com)
    q0 = _start_configuration(nominal)
    trajectory = _trajectory(args, nominal, q0)
    controller, description = _controller(args, nominal, trajectory)
    imperfections = Imperfections(
        torque_limit=args.torque_limit,
        velocity_noise_std=args.velocity_noise or None,
    )
    name = getattr(nominal, "name", args.robot)
    print(f"robot: {name} ({nominal.nv} DoF), controller: {description}")
    if args.payload_link:
        print(
            f"plant payload: {args.payload_mass:g} kg on {args.payload_link!r} at "
            f"{list(args.payload_com)} m (unknown to the controller)"
        )
    prismatic = _prismatic_joints(nominal)
    unit = "deg (mm on prismatic joints)" if prismatic.any() else "deg"
    print(
        f"trajectory: {args.trajectory}, amplitude {args.amplitude:g} {unit}, "
        f"{args.duration:g} s at {args.control_rate:g} Hz"
    )
    progress = _ProgressBar(
        args.duration, delay=args.progress_after, enabled=not args.no_progress
    )
    with _viewer_session(args.viz, lambda: (nominal, urdf)) as viewer:
        live = (
            None
            if viewer is None
            else viewer.live_callback(fps=30, realtime=not args.no_realtime)
        )
        try:
            log = simulate(
                plant,
                controller,
                trajectory,
                args.duration,
                control_rate=args.control_rate,
                plant_rate=args.plant_rate,
                imperfections=imperfections,
                q0=trajectory(0.0)[0],
                v0=trajectory(0.0)[1],
                seed=args.seed,
                callback=_chain(lambda t, *a, **k: progress.update(t), live),
            )
        except SimulationDivergedError as err:
            progress.finish()
            raise RegressorCtrlError(f"{err}; {_divergence_hint(args)}") from err
        progress.finish()
        summary = _summary(log, prismatic)
        _print_summary(summary)
        if out is not None:
            _write_outputs(out, log, summary, args, prismatic)
    return 0


def _require_joint_coordinates(robot: str, model: Any) -> None:
    """Refuse a model whose ``q`` is not one coordinate per DoF, naming the joints."""
    from .dynamics.coordinates import non_euclidean_joints

    if int(model.nq) == int(model.nv):
        return
    joints = non_euclidean_joints(model)
    listed = ", ".join(f"{name!r} ({kind})" for name, kind in joints) or "joints"
    fixes = []
    if joints and joints[0] == ("root_joint", "free-flyer"):
        fixes.append(
            "the free-flyer root is example-robot-data's declaration: if the robot is a "
            "fixed-base arm, run it with --fixed-base"
        )
    others = [name for name, _ in joints if name != "root_joint"]
    if others:
        fixes.append(f"lock the others with --locked-joints {' '.join(others)}")
    raise InvalidInputError(
        f"robot {robot!r} has {listed}, whose configuration is not one coordinate per "
        f"degree of freedom (nq={model.nq}, nv={model.nv}); the controllers and the "
        f"simulator need joint angles and lengths: {'; '.join(fixes) or 'reduce it'}"
    )


def _divergence_hint(args: argparse.Namespace) -> str:
    """Say what to change when a run diverges (its sampled loop is unstable)."""
    slower = (
        f"a longer --duration (now {args.duration:g} s), a smaller --amplitude "
        f"(now {args.amplitude:g}) or a higher --control-rate (now {args.control_rate:g} Hz)"
    )
    if args.controller == "adaptive":
        # The discrete adaptation a <- a - T Gamma Y^T s has a loop gain growing with
        # Gamma |Y|^2 / H; Gamma caps it along the desired trajectory, but large gains or
        # a motion far off that trajectory can still break it.
        return (
            "the sampled adaptation is too fast: try a smaller --gamma0 "
            f"(now {args.gamma0:g}) or --gamma-max-rate (now {_gamma_max_rate(args):g}/s), "
            f"{slower}"
        )
    return f"try {slower}, or other gains"


def _summary(log: Any, prismatic: np.ndarray) -> dict[str, Any]:
    """Errors per joint in deg (mm for ``prismatic`` joints), peak torques, estimates."""
    e = np.asarray(log.q) - np.asarray(log.q_d)
    err = np.where(prismatic, 1e3 * e, np.rad2deg(e))
    half = len(log.t) // 2
    out: dict[str, Any] = {
        "max_error_deg": np.abs(err).max(axis=0).tolist(),
        "max_error_deg_second_half": np.abs(err[half:]).max(axis=0).tolist(),
        "rms_error_deg": np.sqrt(np.mean(err**2, axis=0)).tolist(),
        "final_error_deg": np.abs(err[-1]).tolist(),
        "peak_torque": np.abs(np.asarray(log.tau_applied)).max(axis=0).tolist(),
        "error_units": ["mm" if p else "deg" for p in prismatic],
    }
    a_hat = getattr(log, "a_hat", None)
    if a_hat is not None:
        out["a_hat_final"] = _clean(np.asarray(a_hat)[-1])
        out["parameter_names"] = list(getattr(log, "parameter_names", []) or [])
        a_true = getattr(log, "a_true", None)
        out["a_true"] = None if a_true is None else _clean(a_true)
    return out


def _clean(x: Any) -> list[float]:
    """Round-off (below 1e-12 of the largest entry, or 1e-15) shown as exact zeros."""
    x = np.asarray(x, dtype=float)
    tiny = max(1e-15, 1e-12 * float(np.abs(x).max(initial=0.0)))
    return np.where(np.abs(x) < tiny, 0.0, x).tolist()


def _print_summary(summary: dict[str, Any]) -> None:
    mm = [i + 1 for i, unit in enumerate(summary["error_units"]) if unit == "mm"]
    note = f"; joint(s) {', '.join(map(str, mm))}: mm and N" if mm else ""
    if note:
        print(f"units: deg and N.m{note} (prismatic)")
    print(f"max |e| (deg)             {_fmt(summary['max_error_deg'])}")
    print(f"max |e| 2nd half (deg)    {_fmt(summary['max_error_deg_second_half'])}")
    print(f"rms e (deg)               {_fmt(summary['rms_error_deg'])}")
    print(f"final |e| (deg)           {_fmt(summary['final_error_deg'])}")
    print(f"peak |tau| (N.m)          {_fmt(summary['peak_torque'], 2)}")
    if "a_hat_final" in summary:
        estimates = summary["a_hat_final"]
        names = summary["parameter_names"] or [f"a{i + 1}" for i in range(len(estimates))]
        true = summary.get("a_true")
        # names last: a base parameter's name can be a long combination
        print("parameter estimates at the end:")
        print(f"  {'estimate':>12}  {'true' if true else '':>12}  parameter")
        for i, name in enumerate(names):
            truth = "" if true is None else f"{true[i]:.5g}"
            print(f"  {estimates[i]:>12.5g}  {truth:>12}  {name}")


def _write_outputs(
    out: Path,
    log: Any,
    summary: dict[str, Any],
    args: argparse.Namespace,
    prismatic: np.ndarray,
) -> None:
    from .plotting import plot_parameter_estimates, plot_torques, plot_tracking_errors

    log.save(out / "log.npz")
    (out / "summary.json").write_text(
        json.dumps({"command": vars_for_json(args), **summary}, indent=2) + "\n",
        encoding="utf-8",
    )
    label = {"pd": "PD", "computed-torque": "computed torque", "adaptive": "adaptive"}
    logs = {label[args.controller]: log}
    marks = [0.5 * args.duration] if args.trajectory == "quintic" else []
    plot_tracking_errors(
        logs, out / "tracking_errors.png", mark_times=marks, prismatic=prismatic
    )
    plot_torques(
        logs,
        out / "torques.png",
        torque_limit=args.torque_limit,
        mark_times=marks,
        prismatic=prismatic,
    )
    written = ["log.npz", "summary.json", "tracking_errors.png", "torques.png"]
    if getattr(log, "a_hat", None) is not None:
        plot_parameter_estimates(log, out / "parameter_estimates.png", mark_times=marks)
        written.append("parameter_estimates.png")
    print(f"wrote {', '.join(written)} to {out}/")


def vars_for_json(args: argparse.Namespace) -> dict[str, Any]:
    """Return the parsed options as JSON-serialisable values (without the handler)."""
    return {
        k: (list(v) if isinstance(v, tuple) else v)
        for k, v in vars(args).items()
        if k != "func"
    }


# --- entry point -----------------------------------------------------------------------
def _one_line(exc: BaseException) -> str:
    text = " ".join(str(exc).split())
    if isinstance(exc, UnknownNameError):
        close = difflib.get_close_matches(str(exc.name), exc.available, n=2)
        head = f"unknown {exc.kind} {exc.name!r}"
        if close and text.startswith(head):
            suggestion = f" (did you mean {' or '.join(map(repr, close))}?)"
            text = head + suggestion + text[len(head) :]
    return text or type(exc).__name__


def main(argv: Sequence[str] | None = None) -> int:
    """Run ``regressor-ctrl``; return the exit status (0 success, 1 error, 2 usage)."""
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        status = int(args.func(args))
        sys.stdout.flush()  # a closed pipe shows here, not at interpreter exit
        return status
    except BrokenPipeError:
        # the reader of stdout went away (e.g. `| head`): stop quietly, as cat does
        with contextlib.suppress(OSError):
            os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 141
    except (RegressorCtrlError, OSError) as exc:
        sys.stdout.flush()
        print(f"{PROG}: error: {_one_line(exc)}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print(f"{PROG}: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
