"""The ``regressor-ctrl simulate`` workflow as library calls (the CLI only wires them).

- :func:`load_robot`: a URDF path or an example-robot-data name -> ``(model, urdf_path)``;
- :func:`start_configuration`: the middle of the joint limits (or the neutral pose);
- :func:`demo_trajectory`: the command line's quintic or two-harmonic sinusoid, with the
  amplitude in degrees (millimetres for prismatic joints);
- :func:`run_summary`: the errors, peak torques and estimates of a run, with their units
  per joint (:attr:`regressor_ctrl.simulation.SimulationLog.error_units`);
- :func:`write_run`: ``log.npz``, ``summary.json`` and the figures of a run;
- :func:`prepare_output_folder`, :class:`ProgressBar`, :func:`viewer_session` and
  :func:`chain_callbacks`: the output folder, the progress bar and the live viewer.
"""

from __future__ import annotations

import contextlib
import json
import os
import sys
import tempfile
import time
from collections.abc import Callable, Iterator, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any, TextIO, TypeVar

import numpy as np

from ._validation import bounded_limits, reason_of
from .exceptions import InvalidInputError
from .simulation.units import linear_coordinates

if TYPE_CHECKING:  # annotations only
    from .protocol import DynamicsModel
    from .simulation import SimulationLog

_T = TypeVar("_T")

__all__ = [
    "ProgressBar",
    "chain_callbacks",
    "demo_trajectory",
    "folder_option",
    "load_robot",
    "option_type",
    "prepare_output_folder",
    "run_summary",
    "start_configuration",
    "viewer_session",
    "write_run",
]


# --- command-line options ---------------------------------------------------------------
def option_type(
    check: Callable[[str, Any], _T],
    parse: Callable[[str], Any] = float,
    what: str = "a number",
) -> Callable[[str], _T]:
    """Return an argparse ``type``: ``parse(text)``, then the shared rule ``check``.

    ``check(name, value)`` is a validator of :mod:`regressor_ctrl._validation` (e.g.
    ``functools.partial(as_scalar, positive=True)``), so an option obeys the same rule as
    the library argument it sets. argparse wants :class:`argparse.ArgumentTypeError`
    (it then prints ``argument --x: <message>``): the rule's
    :class:`~regressor_ctrl.exceptions.InvalidInputError` is converted, its message
    without the argument name (``"must be a positive finite number, got -1.0"``).
    ``text`` that ``parse`` refuses gives ``"'<text>' is not <what>"``.
    """
    import argparse

    def convert(text: str) -> _T:
        try:
            value = parse(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{text!r} is not {what}") from None
        try:
            return check("value", value)
        except InvalidInputError as err:
            raise argparse.ArgumentTypeError(reason_of(err, "value")) from err

    return convert


# --- output folder, progress, viewer ---------------------------------------------------
def folder_option(text: str) -> str:
    """Argparse ``type`` of an ``--out`` folder: a non-empty name ('.' for the current one).

    Raises
    ------
    argparse.ArgumentTypeError
        An empty (or blank) name, which would write into the current folder.
    """
    import argparse

    if not text.strip():
        raise argparse.ArgumentTypeError(
            "empty folder name (it would write into the current folder: say '.' for that)"
        )
    return text


def prepare_output_folder(folder: str | os.PathLike | None) -> Path | None:
    """Create ``folder`` and check it can be written; ``None`` passes through.

    Raises
    ------
    InvalidInputError
        An empty name (which would write into the current folder: say ``.`` for that).
    OSError
        One line saying which folder and why (a file of that name, no permission, ...).
    """
    if folder is None:
        return None
    if not str(folder).strip():
        raise InvalidInputError(
            "the output folder name is empty: give a folder (or '.' for the current one)"
        )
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


class ProgressBar:
    """A one-line progress bar, drawn only once a run has taken ``delay`` s of wall time.

    Parameters
    ----------
    duration : float
        Simulated time of the run (s); ``update(t)`` shows ``t / duration``.
    delay : float
        Wall-clock seconds before the first draw (short runs print nothing).
    enabled : bool
        ``False`` never draws.
    stream : file, optional
        Where to draw (default ``sys.stderr`` at the time of each draw).
    clock : callable, optional
        Wall clock in seconds (default :func:`time.perf_counter`); injectable for tests.
    """

    #: Seconds between redraws.
    REDRAW = 0.2
    WIDTH = 30

    def __init__(
        self,
        duration: float,
        *,
        delay: float = 2.0,
        enabled: bool = True,
        stream: TextIO | None = None,
        clock: Callable[[], float] = time.perf_counter,
    ) -> None:
        self.duration, self.delay, self.enabled = duration, delay, enabled
        self._stream, self._clock = stream, clock
        self.start = clock()
        self.last_draw = -1.0
        self.drawn = False

    def _write(self, text: str) -> None:
        stream = sys.stderr if self._stream is None else self._stream
        stream.write(text)
        stream.flush()

    def update(self, t: float) -> None:
        """Draw the bar at simulated time ``t`` (s) if the delay has passed."""
        if not self.enabled:
            return
        now = self._clock() - self.start
        if now < self.delay or now - self.last_draw < self.REDRAW:
            return
        self.last_draw = now
        frac = min(max(t / self.duration, 0.0), 1.0)
        bar = "#" * round(frac * self.WIDTH)
        self._write(
            f"\r[{bar:<{self.WIDTH}}] {100 * frac:5.1f}%  t = {t:.2f} / {self.duration:.2f} s"
        )
        self.drawn = True

    def finish(self) -> None:
        """Complete the bar (and end its line) if it was drawn."""
        if not self.drawn:
            return
        self._write(
            f"\r[{'#' * self.WIDTH}] 100.0%  t = {self.duration:.2f} / {self.duration:.2f} s\n"
        )


def chain_callbacks(*callbacks: Callable[..., Any] | None) -> Callable[..., Any] | None:
    """One ``simulate`` callback calling each non-None ``callbacks`` in turn (or None)."""
    active = [c for c in callbacks if c is not None]
    if not active:
        return None

    def callback(t: float, q: Any, *args: Any, **kwargs: Any) -> None:
        for c in active:
            c(t, q, *args, **kwargs)

    return callback


def _open_viewer(model: Any, urdf: str | None, host: str = "127.0.0.1") -> Any:
    from .viz import MeshcatViewer
    from .viz._meshcat_server import is_loopback

    viewer = MeshcatViewer(model, urdf=urdf, host=host)
    print(f"Meshcat viewer: {viewer.url}  (open it in a browser)", file=sys.stderr)
    if not is_loopback(host):
        print(
            f"warning: the viewer listens on {host}: anyone who can reach this machine's "
            "port can watch the scene and send it drawing commands",
            file=sys.stderr,
        )
    return viewer


def _wait_for_user(viewer: Any) -> None:
    if sys.stdin is not None and sys.stdin.isatty():
        with contextlib.suppress(EOFError, KeyboardInterrupt):
            input("Viewer still open; press Enter to close it. ")


@contextlib.contextmanager
def viewer_session(
    enabled: bool,
    model_and_urdf: Callable[[], tuple[Any, str | None]],
    host: str = "127.0.0.1",
) -> Iterator[Any]:
    """Yield a Meshcat viewer (or None if not ``enabled``), closed however the block ends.

    ``model_and_urdf()`` is called only when enabled. The viewer's web server listens on
    ``host`` (loopback by default; ``MeshcatViewer(host=...)``). Its address is printed on
    stderr, with a warning when it is reachable from other machines; after a block that
    succeeds, an interactive user is asked to press Enter.
    """
    if not enabled:
        yield None
        return
    viewer = _open_viewer(*model_and_urdf(), host=host)
    try:
        yield viewer
        _wait_for_user(viewer)
    finally:
        viewer.close()


# --- robot, start, trajectory ------------------------------------------------------------
def load_robot(
    name: str,
    locked_joints: Sequence[str] | None = None,
    *,
    fixed_base: bool = False,
    check_physics: bool = True,
) -> tuple[Any, str | None]:
    """Return ``(model, urdf_path)`` for a URDF or MJCF path or an example-robot-data name.

    A name ending in ``.urdf``/``.xml``, containing a path separator or naming an existing
    file is loaded with :func:`regressor_ctrl.load_model` (a tree, or a closed chain when
    it declares ``<loop_closure>``; always with a fixed base), or with
    :meth:`RobotModel.from_mjcf` when its root element is ``<mujoco>`` (``urdf_path`` is
    then None); anything
    else is an example-robot-data robot (``urdf_path`` is then its file if it can be
    found, for the viewer's meshes, else None). ``fixed_base`` drops the free-flyer root
    example-robot-data declares for some arms. ``check_physics=False`` skips the
    physical-consistency check (:mod:`regressor_ctrl.dynamics.consistency`).

    Raises
    ------
    InvalidInputError
        ``name`` is a folder.
    UnknownNameError, FileNotFoundError, ModelError
        From the loaders (unknown robot, missing file, unusable model).
    """
    from .dynamics import RobotModel

    if os.path.isdir(name):
        raise InvalidInputError(f"{name!r} is a folder; pass a .urdf file or a robot name")
    looks_like_path = (
        name.endswith((".urdf", ".xml")) or os.sep in name or os.path.exists(name)
    )
    if looks_like_path:
        if _is_mjcf(name):  # a MuJoCo file: Pinocchio's MJCF parser (no meshes for viewers)
            mjcf = RobotModel.from_mjcf(
                name, locked_joints=locked_joints or (), check_physics=check_physics
            )
            return mjcf, None
        from .factory import load_model  # a tree or, with <loop_closure>, a closed chain

        model = load_model(
            name, locked_joints=locked_joints or (), check_physics=check_physics
        )
        return model, name
    model = RobotModel.from_example_robot_data(
        name,
        locked_joints=locked_joints,
        floating_base=False if fixed_base else None,
        check_physics=check_physics,
    )
    urdf = None
    with contextlib.suppress(Exception):
        import example_robot_data as erd
        from example_robot_data.utils import getModelPath

        loader = erd.ROBOTS[name]
        rel = os.path.join(loader.path, loader.urdf_subpath, loader.urdf_filename)
        urdf = os.path.join(loader.model_path or getModelPath(rel), rel)
    return model, urdf


def _is_mjcf(path: str) -> bool:
    """Whether the file's first element is ``<mujoco>`` (False if it cannot be read)."""
    try:
        with open(path, encoding="utf-8") as fh:
            head = fh.read(4096)
    except (OSError, UnicodeDecodeError):
        return False
    import re

    first = re.search(r"<\s*([A-Za-z_][\w.-]*)", re.sub(r"<[?!][^>]*>", "", head))
    return first is not None and first.group(1) == "mujoco"


def start_configuration(model: Any) -> np.ndarray:
    """Middle of the joint limits (tree models) or the model's neutral configuration, (nq,)."""
    q0 = np.asarray(model.neutral_configuration(), dtype=float)
    limits = getattr(model, "position_limits", None)  # RobotModel (closed chains: none)
    if limits is not None and model.nq == model.nv:
        lo, hi = (np.asarray(x, dtype=float) for x in limits)
        bounded = bounded_limits(lo, hi)
        mid = 0.5 * (np.where(bounded, lo, 0.0) + np.where(bounded, hi, 0.0))  # no inf - inf
        q0 = np.where(bounded, mid, q0)
    return q0


def demo_trajectory(
    model: DynamicsModel, kind: str, amplitude: float, duration: float, q0: np.ndarray
) -> Any:
    """Return the command line's desired motion from ``q0``.

    Parameters
    ----------
    model : DynamicsModel
        Gives ``nv`` and which coordinates are lengths (:func:`linear_coordinates`).
    kind : {"quintic", "sinusoid"}
        ``"quintic"``: to ``q0 +- amplitude`` (alternating signs per joint) in
        ``duration / 2``, then hold; ``"sinusoid"``: two harmonics per joint at
        incommensurate frequencies ``1 / max(duration, 1)`` and 2.7 times that
        (amplitudes 0.7 and 0.3 of ``amplitude``), around ``q0`` (persistently exciting).
    amplitude : float
        Per joint, deg (mm for prismatic joints).
    duration : float
        Length of the run (s).
    q0 : numpy.ndarray, shape (nv,)
        Start configuration (rad, m).
    """
    from .trajectories import QuinticTrajectory, SinusoidTrajectory

    if kind not in ("quintic", "sinusoid"):
        raise InvalidInputError(f"kind must be 'quintic' or 'sinusoid', got {kind!r}")
    n = model.nv
    scale = np.where(linear_coordinates(model), 1e-3, np.pi / 180.0)  # mm or deg -> SI
    amp = amplitude * scale * np.where(np.arange(n) % 2 == 0, 1.0, -1.0)
    if kind == "quintic":
        return QuinticTrajectory(q0, q0 + amp, 0.5 * duration)
    # Two harmonics per joint at incommensurate frequencies; the phases make v_d(0) = 0
    # impossible in general, so the start is on the trajectory (q0 = q_d(0)).
    base = 1.0 / max(duration, 1.0)
    freqs = np.array([base, 2.7 * base])
    amps = np.column_stack([0.7 * np.abs(amp), 0.3 * np.abs(amp)])
    phases = np.column_stack([np.zeros(n), 0.5 + np.arange(n)])
    return SinusoidTrajectory(amps, freqs, phases=phases, offset=q0)


# --- summary and files -------------------------------------------------------------------
def run_summary(log: SimulationLog) -> dict[str, Any]:
    """Errors, peak torques and estimates of a run, as JSON values.

    The errors are per joint in the log's display units (``error_units``: deg, mm for
    prismatic joints; :meth:`regressor_ctrl.simulation.SimulationLog.error_display`):
    ``max_error``, ``max_error_second_half`` (from the middle row on), ``rms_error``,
    ``final_error``; ``peak_torque`` (N.m, N for prismatic joints); for an adaptive run
    ``a_hat_final``, ``parameter_names`` and ``a_true``.
    """
    half = len(log.t) // 2
    out: dict[str, Any] = {
        "max_error": log.max_error().tolist(),
        "max_error_second_half": log.max_error(float(log.t[half])).tolist(),
        "rms_error": log.rms_error().tolist(),
        "final_error": log.final_error().tolist(),
        "peak_torque": log.peak_torque().tolist(),
        "error_units": log.error_units,
    }
    if log.a_hat is not None:
        out["a_hat_final"] = _clean(np.asarray(log.a_hat)[-1])
        out["parameter_names"] = list(log.parameter_names or [])
        out["a_true"] = None if log.a_true is None else _clean(log.a_true)
    return out


def _clean(x: Any) -> list[float]:
    """Round-off (below 1e-12 of the largest entry, or 1e-15) shown as exact zeros."""
    x = np.asarray(x, dtype=float)
    tiny = max(1e-15, 1e-12 * float(np.abs(x).max(initial=0.0)))
    return np.where(np.abs(x) < tiny, 0.0, x).tolist()


def write_run(
    out: Path,
    log: SimulationLog,
    summary: dict[str, Any],
    *,
    command: dict[str, Any],
    label: str,
    mark_times: Sequence[float] = (),
    torque_limit: Any = None,
) -> list[str]:
    """Write ``log.npz``, ``summary.json`` and the figures of one run into ``out``.

    ``summary.json`` is ``{"command": command, **summary}``; ``label`` names the run in the
    figures' legends. Returns the names of the files written.
    """
    from .plotting import plot_parameter_estimates, plot_torques, plot_tracking_errors

    log.save(out / "log.npz")
    (out / "summary.json").write_text(
        json.dumps({"command": command, **summary}, indent=2) + "\n", encoding="utf-8"
    )
    logs = {label: log}
    marks = list(mark_times)
    plot_tracking_errors(logs, out / "tracking_errors.png", mark_times=marks)
    plot_torques(logs, out / "torques.png", torque_limit=torque_limit, mark_times=marks)
    written = ["log.npz", "summary.json", "tracking_errors.png", "torques.png"]
    if getattr(log, "a_hat", None) is not None:
        plot_parameter_estimates(log, out / "parameter_estimates.png", mark_times=marks)
        written.append("parameter_estimates.png")
    return written
