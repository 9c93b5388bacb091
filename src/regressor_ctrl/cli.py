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
import functools
import math
import os
import sys
import warnings
from collections.abc import Callable, Sequence
from typing import Any, NoReturn

import numpy as np

from ._validation import as_fraction, as_scalar, as_seed
from .exceptions import (
    InvalidInputError,
    MimicJointError,
    RegressorCtrlError,
    RunTooLargeError,
    SimulationDivergedError,
    UnknownNameError,
)
from .simulation.imperfections import MIT_ARM_STRIBECK_VELOCITY
from .simulation.units import linear_coordinates
from .workflow import (
    ProgressBar,
    chain_callbacks,
    demo_trajectory,
    folder_option,
    load_robot,
    option_type,
    prepare_output_folder,
    run_summary,
    start_configuration,
    viewer_session,
    write_run,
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


# argparse types: the library's own rules (regressor_ctrl._validation) on the parsed text
_positive_float = option_type(functools.partial(as_scalar, positive=True))
_non_negative_float = option_type(functools.partial(as_scalar, non_negative=True))
_finite_float = option_type(as_scalar)
_fraction = option_type(as_fraction)
_seed = option_type(as_seed, int, "an integer")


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
            "mit_arm.urdf) with the real arm's imperfections, with no load, a large "
            "load, and the large load with the adaptive controller warm-started. Prints "
            "the table of errors (deg) and parameter estimates."
        ),
        formatter_class=fmt,
    )
    cs.add_argument(
        "--out", metavar="DIR", type=folder_option,
        help="write DIR/results.json and the figures",
    )  # fmt: skip
    cs.add_argument(
        "--viz",
        action="store_true",
        help="show the runs live in Meshcat (real time; prints the viewer's address)",
    )
    _add_viz_host(cs)
    cs.add_argument(
        "--no-realtime",
        action="store_true",
        help="with --viz, draw as fast as the simulation runs instead of pacing it to "
        "the wall clock",
    )
    cs.add_argument("--seed", type=_seed, default=0, help="seed of the sensor noise")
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
        choices=("reduced", "closed-form", "constraint", "mujoco"),
        default="reduced",
        help="simulated plant: the URDF's reduced closed chain; the paper's closed form "
        "with the same parameters (5x faster); the URDF's closed tree on Pinocchio's "
        "constraint dynamics (an independent path); or MuJoCo (the closed tree with the "
        "four-bar as an equality constraint, RK4 at 10 kHz; needs the 'mujoco' extra)",
    )
    cs.add_argument(
        "--frictionloss",
        type=_non_negative_float,
        default=0.0,
        metavar="N.M",
        help="with --plant mujoco: MuJoCo's dry friction per joint (it sticks below this "
        "torque), in place of the smooth Coulomb friction of the imperfections",
    )
    cs.add_argument(
        "--stiction",
        action="store_true",
        help="stick-slip friction on the built-in plant: the joints stick at rest until "
        "the torque exceeds a break-away level of 0.075 N.m (1.5x the Coulomb level; "
        "Stribeck velocity 0.01 rad/s), the paper's 4.1 static friction (not with --plant "
        "mujoco: use --frictionloss there)",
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
    cs.add_argument(
        "--law",
        choices=("tracking", "composite", "natural"),
        default="tracking",
        help="adaptation law of the adaptive controller: the paper's (tracking); composite "
        "(momentum prediction, bounded-gain forgetting); natural (the URDF's 40 inertial "
        "parameters in the log-det geometry, from the file's values; reported as a1..a4)",
    )
    cs.add_argument(
        "--adaptation", choices=("robust", "plain"), default="robust",
        help=_ADAPTATION_HELP + "; in the case study, the tracking law's only (--law "
        "composite and natural run as published)",
    )  # fmt: skip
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
    sim.add_argument(
        "--no-physics-check",
        action="store_true",
        help="load ROBOT (and --plant-urdf) even if its inertial data are physically "
        "impossible: negative mass, inertia not positive semi-definite or violating the "
        "triangle inequality, a zero joint axis (refused by default; see "
        "docs/physical_consistency.md)",
    )
    sim.add_argument(
        "--plant-urdf",
        metavar="FILE",
        help="simulate this URDF as the true robot (same joints as ROBOT, its own masses); "
        "ROBOT then only gives the controllers their structure, e.g. a URDF without "
        "<inertial> data whose base parameters the adaptive controller learns from 0",
    )
    sim.add_argument(
        "--adapt",
        choices=("base", "all"),
        default="base",
        help="without --payload-link, what the adaptive controller estimates: the base "
        "parameters (identifiable combinations) or all 10 parameters of every body; "
        "from ROBOT's values (0 for a URDF without <inertial>)",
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
        help="integration rate, a multiple of the control rate (default: the library's "
        "accuracy rule, at most 16x)",
    )
    sim.add_argument(
        "--max-log-gib",
        type=_positive_float,
        default=None,
        metavar="GIB",
        help="largest log the run may allocate (GiB; default 2): a longer or faster run "
        "is refused before it starts, with its size",
    )
    sim.add_argument(
        "--max-plant-steps",
        type=_positive_float,
        default=None,
        metavar="N",
        help="most RK4 steps the built-in plant may take in the run (default 1e9, hours "
        "of computation): a run that needs more is refused before it starts",
    )
    sim.add_argument(
        "--plant",
        choices=("builtin", "mujoco"),
        default="builtin",
        help="builtin: the robot's own model integrated by RK4; mujoco: MuJoCo compiling "
        "the same URDF (needs the 'mujoco' extra), with the unmodelled dynamics below",
    )
    mj = sim.add_argument_group(
        "MuJoCo plant (with --plant mujoco; unknown to the controller)"
    )
    mj.add_argument(
        "--damping", type=_non_negative_float, default=None, metavar="N.M.S/RAD",
        help="viscous joint damping on every joint",
    )  # fmt: skip
    mj.add_argument(
        "--armature", type=_non_negative_float, default=None, metavar="KG.M2",
        help="rotor inertia on every joint",
    )  # fmt: skip
    mj.add_argument(
        "--frictionloss", type=_non_negative_float, default=None, metavar="N.M",
        help="MuJoCo's dry friction on every joint (static below this torque)",
    )  # fmt: skip
    mj.add_argument(
        "--floor", type=float, default=None, metavar="Z",
        help="a floor plane at height Z (m) the robot collides with (contacts on)",
    )  # fmt: skip
    mj.add_argument(
        "--mujoco-timestep", type=_positive_float, default=None, metavar="S",
        help="MuJoCo's RK4 step (default 1e-4 s); must divide the control period",
    )  # fmt: skip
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
        "--stiction",
        type=_positive_float,
        default=None,
        metavar="N.M",
        help="stick-slip friction on the built-in plant (unknown to the controller): the "
        "joints stick at rest until the torque exceeds this break-away level (N.m; N on "
        "prismatic joints), sliding against a Coulomb level 1/1.5 of it with a Stribeck "
        "velocity of 0.01 rad/s: case-study --stiction's model (there 0.075 N.m). Not "
        "with --plant mujoco (use --frictionloss there)",
    )
    sim.add_argument(
        "--physical",
        action="store_true",
        help="with --payload-link (adaptive controller): keep the payload estimate "
        "physically consistent (pseudo-inertia positive definite), projecting it after "
        "each update in the metric Gamma^-1",
    )
    sim.add_argument(
        "--law",
        choices=("tracking", "composite", "natural"),
        default="tracking",
        help="adaptation law of the adaptive controller: tracking (the paper's, "
        "-Gamma Y^T s); composite (+ the error of an exact momentum/energy prediction, "
        "least squares with bounded-gain forgetting from Gamma); natural (log-det "
        "geometry, estimates physically consistent by construction; the payload, or all "
        "parameters without "
        "--payload-link). See docs/adaptation_laws.md",
    )
    sim.add_argument(
        "--adaptation", choices=("robust", "plain"), default="robust", help=_ADAPTATION_HELP
    )
    sim.add_argument(
        "--prediction",
        choices=("momentum", "energy", "torque"),
        default="momentum",
        help="with --law composite: the prediction error's source (torque: filtered "
        "dynamics with a finite-difference acceleration)",
    )
    sim.add_argument(
        "--base-rtol",
        type=_fraction,
        default=None,
        metavar="TOL",
        help="relative rank tolerance of the base parameters the adaptive controller "
        "adapts without --payload-link (regressor_ctrl.base_parameters(rtol=...)); by "
        "default placed in [1e-4, 1e-3] away from the sampled singular values, which "
        "ignores dependencies broken only by geometry rounded in the file",
    )
    sim.add_argument("--seed", type=_seed, default=0, help="seed of the measurement noise")
    sim.add_argument(
        "--out", metavar="DIR", type=folder_option,
        help="write log.npz, summary.json and figures",
    )  # fmt: skip
    sim.add_argument("--viz", action="store_true", help="show the run live in Meshcat")
    _add_viz_host(sim)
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

    from .sweep.command import add_parser as add_sweep_parser

    add_sweep_parser(sub, fmt)
    return parser


# --- helpers ---------------------------------------------------------------------------
def _add_viz_host(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--viz-host",
        default="127.0.0.1",
        metavar="ADDR",
        help="with --viz, the interface the viewer's web server listens on; the default "
        "lets only this machine connect. 0.0.0.0 (or an address of this machine) opens "
        "the scene to the network, unauthenticated: anyone reaching the port can watch "
        "it and send it drawing commands",
    )


def _fmt(x: Any, digits: int = 3) -> str:
    return "[" + ", ".join(f"{v:.{digits}f}" for v in np.asarray(x, dtype=float)) + "]"


# --- case-study ------------------------------------------------------------------------
_ADAPTATION_HELP = (
    "the adaptation's options: robust (default: no update inside a dead zone sized from "
    "the measurement noise, none on joints whose torque is clipped; for --law composite "
    "and natural the prediction term also has its own noise floor; "
    "docs/robust_adaptation.md) or plain (the published laws, which drift under noise "
    "and wind up under saturation)"
)


def _cmd_case_study(args: argparse.Namespace) -> int:
    from .case_study import CaseStudyConfig, run_case_study

    out = prepare_output_folder(args.out)
    extra: dict[str, Any] = {"imperfections": None} if args.ideal else {}
    config = CaseStudyConfig(
        seed=args.seed, plant=args.plant.replace("-", "_"), load_mass=args.load_mass,
        frictionloss=args.frictionloss, law=args.law, stiction=args.stiction,
        adaptation=args.adaptation, **extra,
    )  # fmt: skip

    def mit_arm() -> tuple[Any, str]:
        from .closed_chain import ClosedChainModel
        from .models.mit_arm import MIT_ARM_URDF

        return ClosedChainModel.from_urdf(MIT_ARM_URDF), str(MIT_ARM_URDF)

    def on_run(run: Any) -> None:
        if not args.quiet:
            print(
                f"  {run.scenario:<16} {run.controller:<16} done "
                f"(max |e| {_fmt(run.max_error_deg, 2)} deg)",
                file=sys.stderr,
            )

    with viewer_session(args.viz, mit_arm, args.viz_host) as viewer:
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
def _mimic_message(err: MimicJointError, locked: Sequence[str] | None) -> str:
    """Say the library's mimic error in command-line terms (``--locked-joints a b``)."""
    followers = ", ".join(repr(f) for f in err.followers)
    leaders = ", ".join(repr(f) for f in err.leaders)
    given = list(locked or ())
    if set(err.followers) <= set(given):  # followers locked without their leaders
        fix = [n for n in given if n not in err.followers] + list(err.leaders)
        one, one_leader = len(err.followers) == 1, len(err.leaders) == 1
        return (
            f"{followers} {'mimics' if one else 'mimic'} {leaders}, which "
            f"{'stays' if one_leader else 'stay'} free: a mimic follower cannot be locked "
            f"alone; lock {'its leader' if one_leader else 'the leaders'}, which also locks "
            f"the followers: --locked-joints {' '.join(dict.fromkeys(fix))}"
        )
    fix = given + list(err.followers)
    return (
        f"mimic joint(s) {followers} copy {leaders}, not a moving joint of the robot "
        f"(absent from the URDF, fixed, or locked); fix the file's <mimic joint=...> "
        f"names, or lock the followers: --locked-joints {' '.join(dict.fromkeys(fix))}"
    )


def _design(
    args: argparse.Namespace, nominal: Any, trajectory: Any, param: Any = None, **kw: Any
) -> Any:
    """Return the gains of :func:`regressor_ctrl.control.design_gains` for the options."""
    from .control.gain_design import design_gains

    return design_gains(
        nominal,
        trajectory,
        param,
        duration=args.duration,
        Lambda=args.Lambda,
        Kd=args.kd,
        Kp=args.kp,
        gamma0=args.gamma0,
        max_rate=args.gamma_max_rate,
        q0=start_configuration(nominal),
        samples=_GAMMA_SAMPLES,
        **kw,
    )


def _gain_text(args: argparse.Namespace, gains: Any = None) -> str:
    kp = f"{args.kp:g} I" if args.kp is not None else f"{args.Lambda**2:g} H(q0)"
    kd = f"{args.kd:g} I" if args.kd is not None else f"{2 * args.Lambda:g} H(q0)"
    if gains is not None and gains.lam is not None:  # Remark 3: K_D = lam H_hat(q)
        kd = f"{gains.lam:g} H_hat(q)"
    return f"Kp = {kp}, Kd = {kd}" if args.controller == "pd" else f"K_D = {kd}"


def _controller(
    args: argparse.Namespace, nominal: Any, trajectory: Any, **kw: Any
) -> tuple[Any, str, Any]:
    """Return the controller of the options, its description and its ``GainDesign``.

    The design is ``None`` for computed torque (its gains are ``2 lambda``, ``lambda^2``).
    """
    from .control import ComputedTorqueController

    if args.controller == "pd":
        gains = _design(args, nominal, trajectory, **kw)
        _warn_sampling(args, gains)
        return gains.pd_controller(), f"PD ({_gain_text(args)})", gains
    if args.controller == "computed-torque":
        lam = args.Lambda
        return (
            ComputedTorqueController(nominal, 2 * lam, lam**2),
            (f"computed torque on the nominal model (k1 = {2 * lam:g}, k2 = {lam**2:g})"),
            None,
        )
    from .adaptation_study import adaptive_controller_for_law
    from .control.adaptation import AdaptationOptions
    from .parameterization import all_parameters, base_parameters, payload_parameters

    law = args.law
    a0: np.ndarray | None
    if args.payload_link:
        param = payload_parameters(nominal, args.payload_link)
        a0 = np.zeros(param.n_coordinates)
        what = f"the {param.n_coordinates} payload parameters of {args.payload_link!r}"
        if law == "natural":
            a0, what = None, what + " (prior: the carrying body's own 10-vector)"
    elif law == "natural":  # base parameters have no pseudo-inertia: all parameters
        param, a0 = all_parameters(nominal), None
        what = f"all {param.n_coordinates} parameters (prior: the file's values)"
    else:
        param = (
            base_parameters(nominal, rtol=args.base_rtol)
            if args.adapt == "base"
            else all_parameters(nominal)
        )
        a0 = param.coordinates_of(nominal.parameters)
        start = "from 0" if not np.any(a0) else "from the nominal values"
        kind = "base parameters" if args.adapt == "base" else "parameters of every body"
        what = f"the {param.n_coordinates} {kind} ({start})"
    # the tracking law takes K_D = 2 lambda H_hat(q) (Remark 3); the others a constant K_D
    feedback = "inertia" if law == "tracking" else "constant"
    gains = _design(args, nominal, trajectory, param, feedback=feedback, **kw)
    _warn_sampling(args, gains)
    # every law takes the robust rules (dead zone, saturation); the projection is the
    # tracking law's (--physical with another law is refused above)
    extra = {"physical_consistency": True} if args.physical else {}
    options = AdaptationOptions.named(args.adaptation, **extra)
    if gains.lam is not None:
        controller = gains.adaptive_controller(a_hat0=a0, options=options)
    else:
        controller = adaptive_controller_for_law(
            law, param, Lambda=args.Lambda, Kd=gains.Kd, Gamma=gains.Gamma, a_hat0=a0,
            options=options, prediction=args.prediction,
        )  # fmt: skip
    projected = ", projected onto the physically consistent set" if args.physical else ""
    kind = {
        "tracking": "Slotine-Li adaptive",
        "natural": "natural (log-det) adaptive",
        "composite": f"composite adaptive ({args.prediction} prediction, BGF gain)",
    }[law]
    return (
        controller,
        (
            f"{kind} on {what}{projected} (Lambda = {args.Lambda:g}, "
            f"{_gain_text(args, gains)}, Gamma = (M / {gains.max_rate:g} + Gamma_0^-1)^-1, "
            "Gamma_0 = "
            f"{args.gamma0:g} diag(1, r^2, r^4) for masses, first moments, inertias, M the "
            "excitation along the trajectory)"
        ),
        gains,
    )


def _warn_sampling(args: argparse.Namespace, gains: Any) -> None:
    """One warning line when the control rate is below the design's minimum."""
    if args.control_rate < gains.min_control_rate:
        print(
            f"{PROG}: warning: --control-rate {args.control_rate:g} Hz is below the "
            f"{gains.min_control_rate:.3g} Hz these gains need for a stable sampled loop "
            "with margin (control period x fastest mode < 0.5)",
            file=sys.stderr,
        )


#: Samples of the desired trajectory for the excitation matrix M of Gamma.
_GAMMA_SAMPLES = 201


def _gamma_max_rate(args: argparse.Namespace) -> float:
    """Cap on the adaptation rate (1/s): ``--gamma-max-rate``, or ``2 lambda``."""
    return args.gamma_max_rate if args.gamma_max_rate is not None else 2.0 * args.Lambda


def _cmd_simulate(args: argparse.Namespace) -> int:
    from .simulation import Imperfections, simulate

    if args.law != "tracking" and args.controller != "adaptive":
        raise InvalidInputError(
            f"--law {args.law} is an adaptation law: use it with --controller adaptive"
        )
    if args.physical and args.law != "tracking":
        raise InvalidInputError(
            "--physical is the projection of the tracking law; --law natural keeps the "
            "estimate consistent by itself, --law composite has no projection: drop one"
        )
    if args.physical and not (args.payload_link and args.controller == "adaptive"):
        raise InvalidInputError(
            "--physical projects the adaptive controller's payload estimate: give "
            "--payload-link LINK (and the adaptive controller)"
        )

    out = prepare_output_folder(args.out)
    try:
        nominal, urdf = _warn_once(
            lambda: load_robot(
                args.robot,
                args.locked_joints,
                fixed_base=args.fixed_base,
                check_physics=not args.no_physics_check,
            )
        )
    except MimicJointError as err:
        raise InvalidInputError(_mimic_message(err, args.locked_joints)) from None
    _require_joint_coordinates(args.robot, nominal)
    plant = nominal if args.plant_urdf is None else _load_plant(args, nominal)
    if args.plant == "mujoco":
        if args.plant_urdf is not None:
            raise InvalidInputError("give --plant-urdf FILE or --plant mujoco, not both")
        plant = _mujoco_plant(args, nominal)
    else:
        _refuse_mujoco_options(args)
        if args.payload_link:
            from .dynamics import add_payload

            plant = add_payload(plant, args.payload_link, args.payload_mass, args.payload_com)
    q0 = start_configuration(nominal)
    _check_plant(args, plant, q0)
    trajectory = demo_trajectory(nominal, args.trajectory, args.amplitude, args.duration, q0)
    gains_from = {}
    if args.plant_urdf is not None and not _has_inertia(nominal, q0):
        gains_from = {"inertia_model": plant}  # the nominal has no masses to scale with
    controller, description, gains = _controller(args, nominal, trajectory, **gains_from)
    if gains_from:
        description += "; K_D and K_P scaled by the plant's H(q0) (ROBOT has no masses)"
    imperfections = Imperfections(
        torque_limit=args.torque_limit,
        velocity_noise_std=args.velocity_noise or None,
        **_stiction(args),
    )
    print(f"robot: {_robot_label(args, nominal)}, controller: {description}")
    if args.plant == "mujoco":
        print(f"plant: {plant!r}; unmodelled: {_unmodelled_text(args)}")
    if args.plant_urdf is not None:
        print(f"plant: {args.plant_urdf} (its own inertial data)")
    if args.stiction is not None:
        print(
            f"plant friction: stick-slip, break-away {args.stiction:g} N.m, Coulomb "
            f"{args.stiction / STICTION_RATIO:.4g} N.m, Stribeck velocity "
            f"{MIT_ARM_STRIBECK_VELOCITY:g} rad/s (unknown to the controller)"
        )
    if args.payload_link:
        print(
            f"plant payload: {args.payload_mass:g} kg on {args.payload_link!r} at "
            f"{list(args.payload_com)} m (unknown to the controller)"
        )
    prismatic = linear_coordinates(nominal)
    unit = "deg (mm on prismatic joints)" if prismatic.any() else "deg"
    print(
        f"trajectory: {args.trajectory}, amplitude {args.amplitude:g} {unit}, "
        f"{args.duration:g} s at {args.control_rate:g} Hz"
    )
    progress = ProgressBar(
        args.duration, delay=args.progress_after, enabled=not args.no_progress
    )
    with viewer_session(args.viz, lambda: (nominal, urdf), args.viz_host) as viewer:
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
                callback=chain_callbacks(lambda t, *a, **k: progress.update(t), live),
                limits=_run_limits(args),
            )
        except RunTooLargeError as err:
            raise _cli_run_too_large(err) from None
        except SimulationDivergedError as err:
            progress.finish()
            hint = _divergence_hint(
                args, err, controller=controller, plant=plant,
                min_control_rate=None if gains is None else gains.min_control_rate,
            )  # fmt: skip
            raise RegressorCtrlError(f"{err}; {hint}") from err
        progress.finish()
        summary = run_summary(log)
        _print_summary(summary)
        if out is not None:
            label = {"pd": "PD", "computed-torque": "computed torque", "adaptive": "adaptive"}
            written = write_run(
                out,
                log,
                summary,
                command=vars_for_json(args),
                label=label[args.controller],
                mark_times=[0.5 * args.duration] if args.trajectory == "quintic" else [],
                torque_limit=args.torque_limit,
            )
            print(f"wrote {', '.join(written)} to {out}/")
    return 0


#: Break-away over Coulomb level of ``--stiction``: the MIT-arm preset's ratio
#: (``MIT_ARM_STATIC_FRICTION`` = 0.075 N.m over its Coulomb 0.05 N.m, docs/stiction.md).
STICTION_RATIO = 1.5


def _stiction(args: argparse.Namespace) -> dict[str, Any]:
    """Return the ``Imperfections`` fields of ``--stiction F_S`` (none without it).

    Stick-slip friction as ``Imperfections.mit_arm(stiction=True)`` has it, scaled to the
    break-away torque ``F_S``: Coulomb level ``F_S / 1.5``, Stribeck velocity
    ``MIT_ARM_STRIBECK_VELOCITY`` (0.01 rad/s).
    """
    if args.stiction is None:
        return {}
    return {
        "static_friction": args.stiction,
        "coulomb": args.stiction / STICTION_RATIO,
        "stribeck_velocity": MIT_ARM_STRIBECK_VELOCITY,
    }


def _run_limits(args: argparse.Namespace) -> Any:
    """Return the ``RunLimits`` of ``--max-log-gib`` and ``--max-plant-steps``.

    The library's defaults where they are not given (2 GiB, 1e9 RK4 steps).
    """
    from .simulation.limits import RunLimits

    caps: dict[str, float] = {}
    if args.max_log_gib is not None:
        caps["max_log_bytes"] = args.max_log_gib * 1024.0**3
    if args.max_plant_steps is not None:
        caps["max_plant_steps"] = args.max_plant_steps
    return RunLimits(**caps)


def _cli_run_too_large(err: RunTooLargeError) -> RunTooLargeError:
    """``err`` with the command-line flag that raises its cap in place of the API's."""
    from .simulation.limits import RAISE_WITH

    if err.option == "max_log_bytes":  # the estimate in GiB, two digits rounded up
        gib = err.estimate / 1024.0**3
        scale = 10.0 ** (math.floor(math.log10(gib)) - 1)
        flag = f"--max-log-gib {math.ceil(gib / scale - 1e-9) * scale:.3g}"
    elif err.option == "max_plant_steps":
        flag = f"--max-plant-steps {err.estimate:.3g}"
    else:
        return err
    text = str(err).replace(RAISE_WITH.format(option=err.option), flag)
    text = text.replace("lower plant_rate", "lower --plant-rate")
    return RunTooLargeError(text, estimate=err.estimate, limit=err.limit, option=err.option)


_MUJOCO_OPTIONS = ("damping", "armature", "frictionloss", "floor", "mujoco_timestep")


def _refuse_mujoco_options(args: argparse.Namespace) -> None:
    given = [o for o in _MUJOCO_OPTIONS if getattr(args, o) is not None]
    if given:
        flags = ", ".join("--" + o.replace("_", "-") for o in given)
        raise InvalidInputError(f"{flags} set(s) the MuJoCo plant: add --plant mujoco")


def _unmodelled_text(args: argparse.Namespace) -> str:
    parts = [
        f"{label} {getattr(args, attr):g} {unit}"
        for attr, label, unit in (
            ("damping", "damping", "N.m.s/rad"),
            ("armature", "armature", "kg.m^2"),
            ("frictionloss", "friction loss", "N.m"),
            ("floor", "floor at z =", "m"),
        )
        if getattr(args, attr) is not None
    ]
    if args.payload_link:
        parts.append(f"payload welded to {args.payload_link!r}")
    return ", ".join(parts) or "none (matched physics)"


def _mujoco_plant(args: argparse.Namespace, nominal: Any) -> Any:
    """Return the plant of ``simulate --plant mujoco`` (the payload a welded body)."""
    from .dynamics import Payload
    from .simulation import MujocoPlant, Unmodelled
    from .simulation.mujoco_plant import DEFAULT_TIMESTEP

    if args.plant_rate is not None:
        raise InvalidInputError(
            "--plant-rate sets the built-in plant's rate; MuJoCo steps at --mujoco-timestep"
        )
    if args.stiction is not None:
        raise InvalidInputError(
            "--stiction is the built-in plant's stick-slip friction; MuJoCo has its own "
            "dry friction: use --frictionloss N.M with --plant mujoco (or drop --plant "
            "mujoco)"
        )
    if args.max_plant_steps is not None:
        raise InvalidInputError(
            "--max-plant-steps caps the built-in plant's RK4 steps; MuJoCo's are not "
            "counted: drop it (or --plant mujoco)"
        )
    payload = Payload(args.payload_mass, args.payload_com) if args.payload_link else None
    unmodelled = Unmodelled(
        damping=args.damping, armature=args.armature, frictionloss=args.frictionloss,
        payload_link=args.payload_link or None, payload=payload, floor=args.floor,
    )  # fmt: skip
    return MujocoPlant.from_model(
        nominal, unmodelled=unmodelled, timestep=args.mujoco_timestep or DEFAULT_TIMESTEP
    )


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


def _robot_label(args: argparse.Namespace, model: Any) -> str:
    """Return ``"NAME (N DoF)"``, and the URDF's own robot name when it is another."""
    name = getattr(model, "name", args.robot)
    label = f"{name} ({model.nv} DoF)"
    pm = getattr(model, "pinocchio_model", None)
    own = str(getattr(pm, "name", "") or name)
    path = getattr(model, "urdf_path", None)
    looks_like_path = args.robot.endswith((".urdf", ".xml")) or os.path.exists(args.robot)
    if own == name or path is None or looks_like_path:
        return label
    return f"{label}, loaded: URDF robot {own!r} from {os.path.basename(path)}"


def _has_inertia(model: Any, q: np.ndarray) -> bool:
    from .exceptions import SingularMassMatrixError

    try:
        from .dynamics.inertial import check_mass_matrix

        check_mass_matrix(model, model.mass_matrix(q))
    except SingularMassMatrixError:
        return False
    return True


def _check_plant(args: argparse.Namespace, plant: Any, q0: np.ndarray) -> None:
    """Refuse a plant that cannot be simulated, before any gain is designed from it."""
    from .dynamics.inertial import check_mass_matrix

    source = args.plant_urdf or args.robot
    fix = (
        "give those links <inertial> data in the URDF"
        if args.plant_urdf
        else "give those links <inertial> data, or simulate the true robot with "
        "--plant-urdf FILE (this URDF then only gives the controller its structure; "
        "--adapt all learns every body's parameters from 0)"
    )
    if callable(getattr(plant, "mass_matrix", None)):
        check_mass_matrix(
            plant, plant.mass_matrix(q0), what=f"cannot simulate {source}", fix=fix
        )


def _load_plant(args: argparse.Namespace, nominal: Any) -> Any:
    """Load the ``--plant-urdf`` model and check it has the nominal robot's joints."""
    from .dynamics import RobotModel

    plant = _warn_once(
        lambda: RobotModel.from_urdf(
            args.plant_urdf,
            locked_joints=args.locked_joints or (),
            check_physics=not args.no_physics_check,
        )
    )
    if list(plant.dof_names) != list(nominal.dof_names) or plant.n_params != nominal.n_params:
        raise InvalidInputError(
            f"--plant-urdf {args.plant_urdf} has the joints {plant.dof_names}, "
            f"{args.robot} has {nominal.dof_names}: the plant must have the same joints "
            "(and links) as ROBOT"
        )
    return plant


def _warn_once(load: Callable[[], Any]) -> Any:
    """Run ``load()``; print each warning of the library as one line on stderr."""
    import warnings

    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        result = load()
    for w in caught:
        if w.category.__module__.startswith("regressor_ctrl"):
            print(f"{PROG}: warning: {' '.join(str(w.message).split())}", file=sys.stderr)
        else:
            warnings.showwarning(w.message, w.category, w.filename, w.lineno)
    return result


def _divergence_hint(
    args: argparse.Namespace,
    err: SimulationDivergedError | None = None,
    *,
    controller: Any = None,
    plant: Any = None,
    min_control_rate: float | None = None,
) -> str:
    """Say what to change when a run diverges, from the controller and what happened.

    The first suggestion is the one that works:

    - an option the user raised, back to its designed default (``--gamma-max-rate``,
      ``--gamma0``, ``--kd``/``--kp``: the defaults of
      :func:`regressor_ctrl.control.design_gains` keep the sampled loop's margin);
    - PD or computed torque that had lost the motion before the loop went unstable (a
      tracking error above ``--amplitude`` in ``err.log``): PD does not compensate
      gravity (computed torque does not know the payload), the arm sags far from ``q0``,
      where PD's gains ``lambda^2 H(q0)``, ``2 lambda H(q0)`` were designed, and its
      fastest mode ``eig(H(q)^-1 K_D)`` there can exceed the ``2 / dt`` a sampled loop
      holds. A higher control rate then completes the run with the arm still fallen;
      what helps is a stiffer loop (a larger ``--lambda``: the sag falls as
      ``1/lambda^2``, up to what the control rate takes with the design's margin,
      ``min_control_rate``) or a controller that models the load (adaptive);
    - else the sampled loop is too fast for its rate: a control rate four times higher
      (every sampled-loop bound of the design scales with the control period).
    """
    default_rate = 2.0 * args.Lambda
    first = []
    if args.kd is not None or args.kp is not None:
        first.append(
            "without --kd/--kp (the default K_D = 2 lambda H(q0) keeps every joint's mode at "
            "lambda, light wrists included)"
        )
    if args.controller == "adaptive":
        if args.gamma_max_rate is not None and args.gamma_max_rate > default_rate:
            first.append(
                f"--gamma-max-rate {default_rate:g} (the default 2 lambda; now "
                f"{args.gamma_max_rate:g}/s)"
            )
        if args.gamma0 > 1.0:
            first.append(f"--gamma0 1 (the default; now {args.gamma0:g})")
    elif not first:
        lost = _lost_motion_hint(args, err, controller, plant, min_control_rate)
        if lost is not None:
            return lost
    higher = f"--control-rate {4 * args.control_rate:g} (now {args.control_rate:g} Hz)"
    if not first:
        first.append(higher)
        higher = ""
    rest = [x for x in (higher, f"a smaller --amplitude (now {args.amplitude:g})") if x]
    return f"the sampled loop is unstable: try {first[0]}; else {', '.join(first[1:] + rest)}"


def _lost_motion_hint(
    args: argparse.Namespace,
    err: SimulationDivergedError | None,
    controller: Any,
    plant: Any,
    min_control_rate: float | None,
) -> str | None:
    """Return the hint of a PD / computed-torque run that lost the motion, or ``None``.

    ``None`` when the log before the divergence tracked within ``--amplitude`` (see
    :func:`_divergence_hint`).
    """
    log = getattr(err, "log", None)
    if log is None:
        return None
    worst = float(np.max(log.max_error()))  # deg (mm on prismatic joints)
    if not worst > args.amplitude:
        return None
    lam, rate = args.Lambda, args.control_rate
    unit = "deg/mm" if "mm" in log.error_units else "deg"
    if args.controller == "pd":
        what = (
            "PD does not compensate gravity or the payload: the arm was "
            f"{worst:.3g} {unit} off the desired motion before the loop went unstable, far "
            "from q0 where its gains were designed"
        )
        what += _mode_text(controller, plant, log, rate)
    else:
        what = (
            "computed torque's nominal model does not know the payload: the arm was "
            f"{worst:.3g} {unit} off the desired motion before the loop went unstable"
        )
    suggestions = []
    stiffer = 4.0 * lam
    if min_control_rate is not None and min_control_rate > 0:  # what the rate takes
        stiffer = min(stiffer, lam * rate / min_control_rate)
    stiffer = float(f"{stiffer:.2g}") if stiffer < 10 else float(math.floor(stiffer))
    if stiffer >= 1.5 * lam:
        suggestions.append(
            f"--lambda {stiffer:g} (a stiffer loop: the sag under a load the controller "
            f"does not model falls as 1/lambda^2; now {lam:g})"
        )
    learns = "learns the payload" if args.payload_link else "learns the robot's parameters"
    other = " or computed-torque (it models gravity)" if args.controller == "pd" else ""
    suggestions.append(f"--controller adaptive (it {learns}){other}")
    if len(suggestions) == 1:  # the control rate does not take a stiffer loop
        suggestions.append(f"--control-rate {4 * rate:g} with a larger --lambda")
    return f"{what}: try {suggestions[0]}; else {', '.join(suggestions[1:])}"


def _mode_text(controller: Any, plant: Any, log: Any, rate: float) -> str:
    """``" (there the fastest mode of H(q)^-1 K_D is ...)"``, or "" if not computable."""
    mass_matrix = getattr(plant, "mass_matrix", None)
    Kd = getattr(controller, "Kd", None)
    if Kd is None or not callable(mass_matrix):
        return ""
    Kd = np.asarray(Kd, dtype=float)
    Kd = np.diag(Kd) if Kd.ndim == 1 else Kd

    def fastest(q: np.ndarray) -> float:
        H = np.asarray(mass_matrix(q), dtype=float)
        return float(np.max(np.real(np.linalg.eigvals(np.linalg.solve(H, Kd)))))

    try:
        there, start = fastest(log.q[-1]), fastest(log.q[0])
    except (np.linalg.LinAlgError, RegressorCtrlError):
        return ""
    return (
        f" (there the fastest mode of H(q)^-1 K_D is {there:.3g}/s, {start:.3g}/s at the "
        f"start; a {rate:g} Hz loop holds up to {2 * rate:g}/s)"
    )


def _print_summary(summary: dict[str, Any]) -> None:
    mm = [i + 1 for i, unit in enumerate(summary["error_units"]) if unit == "mm"]
    note = f"; joint(s) {', '.join(map(str, mm))}: mm and N" if mm else ""
    if note:
        print(f"units: deg and N.m{note} (prismatic)")
    u = "deg/mm" if mm else "deg"
    print(f"{f'max |e| ({u})':<26}{_fmt(summary['max_error'])}")
    print(f"{f'max |e| 2nd half ({u})':<26}{_fmt(summary['max_error_second_half'])}")
    print(f"{f'rms e ({u})':<26}{_fmt(summary['rms_error'])}")
    print(f"{f'final |e| ({u})':<26}{_fmt(summary['final_error'])}")
    print(f"{'peak |tau| (N.m)':<26}{_fmt(summary['peak_torque'], 2)}")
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
    shown = warnings.showwarning
    warnings.showwarning = _one_line_warning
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
    finally:
        warnings.showwarning = shown


def _one_line_warning(message: Any, category: Any, *args: Any, **kwargs: Any) -> None:
    """Print a warning as one line, ``regressor-ctrl: warning: ...`` (no source line)."""
    print(f"{PROG}: warning: {_one_line(message)}", file=sys.stderr)


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
