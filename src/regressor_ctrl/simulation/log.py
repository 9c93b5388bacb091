"""The record of one simulation run, with error metrics and ``.npz`` save/load.

Rows are the control instants ``t_k = k / control_rate``, ``k = 0..N-1`` (the last one at
the end of the run). Each row holds the plant's TRUE state at ``t_k`` (``q``, ``v``), what the
controller measured (``q_meas``, ``v_meas``), the desired values it was given (``q_d``,
``v_d``, ``a_d``), the torque it commanded at ``t_k`` (``tau_cmd``) and the torque the
actuators applied over ``[t_k, t_{k+1})`` (``tau_applied``: after delay, gain error and
saturation). Errors are ``e = q - q_d`` (the paper's ``q~``), or for a Cartesian
trajectory ``e = x - x_d`` with ``x`` the frame's true position.
"""

from __future__ import annotations

import json
import os
import zipfile
from dataclasses import dataclass, field, fields
from typing import Any

import numpy as np

from .._validation import as_path, check_time
from ..exceptions import InvalidInputError, LogFileError
from .units import display_scale, display_units

__all__ = ["SimulationLog"]

#: Slack (s) of the metric windows: a sample time within it of a window's end counts as
#: inside (sample times are ``k / control_rate``, rounded).
WINDOW_SLACK = 1e-9

_ARRAY_FIELDS = (
    "t", "q", "v", "q_d", "v_d", "a_d", "tau_cmd", "tau_applied",
    "a_hat", "s", "a_true", "q_meas", "v_meas", "x",
)  # fmt: skip
_ROW_FIELDS = (
    "q", "v", "q_d", "v_d", "a_d", "tau_cmd", "tau_applied", "a_hat", "s", "q_meas",
    "v_meas", "x",
)  # fmt: skip


@dataclass
class SimulationLog:
    """Time histories of a run (see the module docstring); shapes below, ``N`` rows.

    Attributes
    ----------
    t : numpy.ndarray, shape (N,)
        Control instants (s).
    q, v : numpy.ndarray, shape (N, nv)
        True plant position (rad) and velocity (rad/s).
    q_d, v_d, a_d : numpy.ndarray, shape (N, dim)
        Desired position, velocity, acceleration (joint space: ``dim == nv``; Cartesian:
        ``dim == 3``, in m, m/s, m/s^2).
    tau_cmd, tau_applied : numpy.ndarray, shape (N, nv)
        Commanded and applied torque (N.m).
    a_hat : numpy.ndarray, shape (N, m), optional
        The controller's parameter estimate after each step (adaptive controllers).
    s : numpy.ndarray, shape (N, nv), optional
        The controller's sliding variable ``s = e_dot + Lambda e`` at each step.
    parameter_names : list of str, optional
        Names of the entries of ``a_hat``.
    a_true : numpy.ndarray, shape (m,), optional
        The plant's true value of the estimated vector (for parameter errors).
    q_meas, v_meas : numpy.ndarray, shape (N, nv), optional
        Measurements given to the controller.
    x : numpy.ndarray, shape (N, 3), optional
        True position of ``frame`` (Cartesian trajectories).
    frame : str, optional
        Frame a Cartesian trajectory was tracking; ``None`` in joint space.
    joint_names : list of str, optional
        Names of the plant's joints.
    linear_joints : numpy.ndarray of bool, shape (nv,), optional
        True where the joint coordinate is a length (prismatic joint: m, errors shown in
        mm); ``None`` means every coordinate is an angle (rad, errors shown in deg).
    control_rate, plant_rate : float
        Rates of the controller and of the integrator (Hz).
    extras : dict of str to numpy.ndarray
        Further histories with N rows (e.g. ``"time_scale_rate"``).
    metadata : dict of str to str
        Descriptions (plant, controller, trajectory, imperfections).
    """

    t: np.ndarray
    q: np.ndarray
    v: np.ndarray
    q_d: np.ndarray
    v_d: np.ndarray
    a_d: np.ndarray
    tau_cmd: np.ndarray
    tau_applied: np.ndarray
    a_hat: np.ndarray | None = None
    s: np.ndarray | None = None
    parameter_names: list[str] | None = None
    a_true: np.ndarray | None = None
    q_meas: np.ndarray | None = None
    v_meas: np.ndarray | None = None
    x: np.ndarray | None = None
    frame: str | None = None
    joint_names: list[str] | None = None
    linear_joints: np.ndarray | None = None
    control_rate: float = float("nan")
    plant_rate: float = float("nan")
    extras: dict[str, np.ndarray] = field(default_factory=dict)
    metadata: dict[str, str] = field(default_factory=dict)

    # --- basic properties ---------------------------------------------------------------
    @property
    def n_samples(self) -> int:
        """Number of rows ``N``."""
        return int(self.t.shape[0])

    @property
    def nv(self) -> int:
        """Number of joints."""
        return int(self.q.shape[1])

    @property
    def space(self) -> str:
        """``"joint"`` or ``"cartesian"`` (what the trajectory specified)."""
        return "joint" if self.frame is None else "cartesian"

    @property
    def duration(self) -> float:
        """Simulated time covered (s)."""
        return float(self.t[-1] - self.t[0])

    def error(self) -> np.ndarray:
        """Tracking error ``q - q_d`` (rad) or ``x - x_d`` (m), shape ``(N, dim)``."""
        if self.frame is None:
            return self.q - self.q_d
        if self.x is None:
            raise InvalidInputError("Cartesian log without the frame positions x")
        return self.x - self.q_d

    def parameter_error(self) -> np.ndarray:
        """``a_hat - a_true`` at each row, shape ``(N, m)``."""
        if self.a_hat is None or self.a_true is None:
            raise InvalidInputError(
                "parameter_error needs both a_hat (an adaptive controller) and a_true "
                "(pass a_true= to simulate)"
            )
        return self.a_hat - self.a_true

    # --- metrics in display units (deg for angles, mm for lengths) -------------------------
    @property
    def error_units(self) -> list[str]:
        """Unit of each column of :meth:`error_display`: ``"deg"`` or ``"mm"``.

        Joint space: ``"mm"`` for the :attr:`linear_joints` (prismatic), ``"deg"`` for the
        others; Cartesian: ``"mm"`` for the three axes.
        """
        if self.frame is not None:
            return ["mm"] * int(np.shape(self.q_d)[1])
        return display_units(self._linear())

    def _linear(self) -> np.ndarray:
        if self.linear_joints is None:
            return np.zeros(self.nv, dtype=bool)
        return np.asarray(self.linear_joints, dtype=bool)

    def error_display(self) -> np.ndarray:
        """Tracking error in display units, shape ``(N, dim)`` (see :attr:`error_units`).

        Joint space: ``q - q_d`` in deg (mm for prismatic joints); Cartesian: ``x - x_d``
        in mm.
        """
        if self.frame is not None:
            return 1e3 * self.error()
        return display_scale(self.q - self.q_d, self._linear())

    def max_error(self, t_start: float = 0.0, t_end: float = np.inf) -> np.ndarray:
        """``max |e|`` per column over ``t_start <= t <= t_end``, in :attr:`error_units`."""
        return np.abs(self.error_display()[self._window(t_start, t_end)]).max(axis=0)

    def rms_error(self, t_start: float = 0.0, t_end: float = np.inf) -> np.ndarray:
        """RMS of the error per column over the window, in :attr:`error_units`."""
        e = self.error_display()[self._window(t_start, t_end)]
        return np.sqrt(np.mean(e**2, axis=0))

    def final_error(self) -> np.ndarray:
        """``|e|`` at the last row, in :attr:`error_units`."""
        return np.abs(self.error_display()[-1])

    def error_at(self, t: float) -> np.ndarray:
        """``|e|`` at the row nearest to time ``t`` (s), in :attr:`error_units`."""
        return np.abs(self.error_display()[int(np.argmin(np.abs(self.t - t)))])

    def settling_time(self, tolerance: float = 1.0) -> np.ndarray:
        """Per column, the first row time after which ``|e| < tolerance`` to the end (s).

        ``tolerance`` is in :attr:`error_units` (default 1 deg or 1 mm). 0 if the error is
        always below it; ``t[-1]`` if it is above it at the last row.
        """
        err = self.error_display()
        out = np.zeros(err.shape[1])
        for j in range(err.shape[1]):
            above = np.flatnonzero(np.abs(err[:, j]) >= tolerance)
            if above.size:
                out[j] = self.t[min(above[-1] + 1, self.t.size - 1)]
        return out

    def peak_torque(
        self, t_start: float = 0.0, t_end: float = np.inf, *, applied: bool = True
    ) -> np.ndarray:
        """``max |tau|`` per joint over the window (N.m; N for prismatic joints).

        ``applied``: the torque the actuators applied (else the controller's command).
        """
        tau = self.tau_applied if applied else self.tau_cmd
        return np.abs(tau[self._window(t_start, t_end)]).max(axis=0)

    # --- windowed metrics in named units ---------------------------------------------------
    def _window(self, t_start: float, t_end: float) -> np.ndarray:
        t_start = check_time(t_start, "t_start", unbounded=True)
        t_end = check_time(t_end, "t_end", unbounded=True)
        mask = (self.t >= t_start - WINDOW_SLACK) & (self.t <= t_end + WINDOW_SLACK)
        if not mask.any():
            raise InvalidInputError(
                f"no sample in the window [{t_start:g}, {t_end:g}] s; the log covers "
                f"[{self.t[0]:g}, {self.t[-1]:g}] s"
            )
        return mask

    def _angular_only(self, kind: str) -> None:
        if self.frame is not None:
            raise InvalidInputError(
                f"this log tracked the Cartesian frame {self.frame!r}; use {kind}_mm() for "
                "the position error in millimetres"
            )
        if self._linear().any():
            joints = np.flatnonzero(self._linear()).tolist()
            raise InvalidInputError(
                f"joint(s) {joints} of this log are prismatic (errors in mm): use {kind}(), "
                "whose units per joint are error_units"
            )

    def _cart_error(self, kind: str) -> np.ndarray:
        if self.frame is None:
            raise InvalidInputError(f"this log is in joint space; use {kind}_deg()")
        return self.error()

    def max_error_deg(self, t_start: float = 0.0, t_end: float = np.inf) -> np.ndarray:
        """``max |q - q_d|`` per joint over ``t_start <= t <= t_end`` (deg), ``(nv,)``.

        Joint-space logs of revolute joints only (else :meth:`max_error`).
        """
        self._angular_only("max_error")
        return self.max_error(t_start, t_end)

    def rms_error_deg(self, t_start: float = 0.0, t_end: float = np.inf) -> np.ndarray:
        """RMS of ``q - q_d`` per joint over the window (deg), shape ``(nv,)``."""
        self._angular_only("rms_error")
        return self.rms_error(t_start, t_end)

    def final_error_deg(self) -> np.ndarray:
        """``|q - q_d|`` at the last row (deg), shape ``(nv,)``."""
        self._angular_only("final_error")
        return self.final_error()

    def max_error_mm(self, t_start: float = 0.0, t_end: float = np.inf) -> np.ndarray:
        """``max |x - x_d|`` per axis over the window (mm), shape ``(3,)``."""
        self._cart_error("max_error")
        return self.max_error(t_start, t_end)

    def rms_error_mm(self, t_start: float = 0.0, t_end: float = np.inf) -> np.ndarray:
        """RMS of ``x - x_d`` per axis over the window (mm), shape ``(3,)``."""
        self._cart_error("rms_error")
        return self.rms_error(t_start, t_end)

    def final_error_mm(self) -> np.ndarray:
        """``|x - x_d|`` at the last row (mm), shape ``(3,)``."""
        self._cart_error("final_error")
        return self.final_error()

    # --- self-check and summary -----------------------------------------------------------
    def check(self) -> SimulationLog:
        """Verify shapes, finiteness and increasing time; return ``self``.

        Raises
        ------
        InvalidInputError
            Naming the first inconsistent field.
        """
        t = np.asarray(self.t)
        if t.ndim != 1 or t.size == 0:
            raise InvalidInputError(
                f"SimulationLog.t must be a non-empty 1-D array, got {t.shape}"
            )
        if t.size > 1 and not np.all(np.diff(t) > 0):
            raise InvalidInputError("SimulationLog.t must be strictly increasing")
        n = t.size
        for name in _ROW_FIELDS:
            val = getattr(self, name)
            if val is None:
                continue
            if val.ndim != 2 or val.shape[0] != n:
                raise InvalidInputError(
                    f"SimulationLog.{name} must have shape ({n}, ...), got {val.shape}"
                )
        nv = self.q.shape[1]
        for name in ("v", "tau_cmd", "tau_applied", "s", "q_meas", "v_meas"):
            val = getattr(self, name)
            if val is not None and val.shape[1] != nv:
                raise InvalidInputError(
                    f"SimulationLog.{name} has {val.shape[1]} columns, q has {nv}"
                )
        if not (self.q_d.shape == self.v_d.shape == self.a_d.shape):
            raise InvalidInputError("SimulationLog.q_d, v_d, a_d must have the same shape")
        if self.frame is None and self.q_d.shape[1] != nv:
            raise InvalidInputError(
                f"joint-space log: q_d has {self.q_d.shape[1]} columns, q has {nv}"
            )
        if self.frame is not None and (self.x is None or self.x.shape[1] != 3):
            raise InvalidInputError("Cartesian log: x must have shape (N, 3)")
        if self.linear_joints is not None and np.shape(self.linear_joints) != (nv,):
            raise InvalidInputError(
                f"SimulationLog.linear_joints must have shape ({nv},), got "
                f"{np.shape(self.linear_joints)}"
            )
        if self.a_hat is not None:
            m = self.a_hat.shape[1]
            if self.parameter_names is not None and len(self.parameter_names) != m:
                raise InvalidInputError(
                    f"SimulationLog: {len(self.parameter_names)} parameter_names for {m} "
                    "columns of a_hat"
                )
            if self.a_true is not None and np.shape(self.a_true) != (m,):
                raise InvalidInputError(f"SimulationLog.a_true must have shape ({m},)")
        for name in _ARRAY_FIELDS:
            val = getattr(self, name)
            if val is not None and not np.all(np.isfinite(val)):
                raise InvalidInputError(f"SimulationLog.{name} holds NaN or inf")
        for key, val in self.extras.items():
            if np.shape(val)[:1] != (n,):
                raise InvalidInputError(f"SimulationLog.extras[{key!r}] must have {n} rows")
        return self

    def summary(self, t_start: float = 0.0, t_end: float = np.inf) -> str:
        """Return a readable multi-line summary of errors, torques and estimates."""
        lines = [
            f"SimulationLog: {self.n_samples} samples over {self.duration:.3f} s "
            f"(control {self.control_rate:g} Hz, plant {self.plant_rate:g} Hz)"
        ]
        for key, val in self.metadata.items():
            lines.append(f"  {key}: {val}")
        names = self.joint_names or [f"joint {i}" for i in range(self.nv)]
        if self.frame is None:
            mx, rms = self.max_error(t_start, t_end), self.rms_error(t_start, t_end)
            fin = self.final_error()
            unit = "deg; mm for prismatic joints" if self._linear().any() else "deg"
            lines.append(f"  tracking error ({unit}) over [{t_start:g}, {t_end:g}] s:")
            for i, nm in enumerate(names):
                lines.append(
                    f"    {nm:>16s}: max {mx[i]:8.4f}  rms {rms[i]:8.4f}  final {fin[i]:8.4f}"
                )
        else:
            mx, rms = self.max_error(t_start, t_end), self.rms_error(t_start, t_end)
            fin = self.final_error()
            lines.append(
                f"  {self.frame} position error (mm) over [{t_start:g}, {t_end:g}] s:"
            )
            for i, ax in enumerate("xyz"):
                lines.append(
                    f"    {ax:>16s}: max {mx[i]:8.3f}  rms {rms[i]:8.3f}  final {fin[i]:8.3f}"
                )
        peak_cmd = np.abs(self.tau_cmd).max(axis=0)
        peak_app = np.abs(self.tau_applied).max(axis=0)
        lines.append(
            "  peak |tau_cmd| (N.m): " + ", ".join(f"{x:.3f}" for x in peak_cmd)
            + "; peak |tau_applied|: " + ", ".join(f"{x:.3f}" for x in peak_app)
        )  # fmt: skip
        if self.a_hat is not None:
            pn = self.parameter_names or [f"a{i}" for i in range(self.a_hat.shape[1])]
            final = self.a_hat[-1]
            if self.a_true is not None:
                lines.append("  final estimates (true):")
                lines.extend(
                    f"    {n:>16s}: {f: .6g} ({a: .6g})"
                    for n, f, a in zip(pn, final, self.a_true, strict=True)
                )
            else:
                lines.append("  final estimates:")
                lines.extend(f"    {n:>16s}: {f: .6g}" for n, f in zip(pn, final, strict=True))
        return "\n".join(lines)

    # --- save / load ------------------------------------------------------------------
    def save(self, path: str | os.PathLike) -> None:
        """Write the log to a compressed ``.npz`` file (readable by :meth:`load`).

        NumPy appends ``.npz`` to a path without it (``save("run")`` writes ``run.npz``;
        ``load("run")`` finds it).

        Raises
        ------
        InvalidInputError
            ``path`` is not a path.
        LogFileError
            An array (a field or an ``extras`` entry) holds Python objects (dtype object:
            a file read without pickle, as :meth:`load` does, cannot hold them; convert
            it to numbers or strings), the metadata is not JSON, or the file cannot be
            written (the operating system's reason).
        """
        target = as_path("path", path)
        data: dict[str, Any] = {}
        for name in _ARRAY_FIELDS:
            val = getattr(self, name)
            if val is not None:
                data[name] = _savable(target, name, val)
        for key, val in self.extras.items():
            data[f"extra__{key}"] = _savable(target, f"extras[{key!r}]", val)
        header = {
            "format": "regressor_ctrl.SimulationLog/1",
            "parameter_names": self.parameter_names,
            "joint_names": self.joint_names,
            "linear_joints": None
            if self.linear_joints is None
            else np.asarray(self.linear_joints, dtype=bool).tolist(),
            "frame": self.frame,
            "control_rate": self.control_rate,
            "plant_rate": self.plant_rate,
            "metadata": self.metadata,
        }
        try:
            data["header"] = np.array(json.dumps(header))
        except (TypeError, ValueError) as exc:
            raise LogFileError(
                target, f"the header (names, metadata) is not JSON ({exc}); give strings"
            ) from None
        try:
            np.savez_compressed(target, **data)
        except OSError as exc:
            raise LogFileError(target, f"cannot be written ({exc})") from exc

    @classmethod
    def load(cls, path: str | os.PathLike) -> SimulationLog:
        """Read a log written by :meth:`save` (``path`` with or without ``.npz``).

        Raises
        ------
        InvalidInputError
            ``path`` is not a path.
        LogFileError
            The file is missing, or is not a saved :class:`SimulationLog` (another kind
            of file, another ``.npz``, a damaged header or array), with the reason.
        """
        name = as_path("path", path)
        if not os.path.isfile(name) and os.path.isfile(name + ".npz"):
            name += ".npz"  # save("run") wrote run.npz
        if not os.path.isfile(name):
            tried = "" if name.endswith(".npz") else f" (nor {name + '.npz'!r})"
            raise LogFileError(name, f"no such file{tried}")
        try:
            with np.load(name, allow_pickle=False) as z:
                files = z.files  # (a .npy file gives an array, without .files)
                if "header" not in files:
                    raise LogFileError(name, "not a saved SimulationLog (no header)")
                header = json.loads(str(z["header"]))
                if not isinstance(header, dict):
                    raise LogFileError(name, "not a saved SimulationLog (bad header)")
                if header.get("format") != "regressor_ctrl.SimulationLog/1":
                    raise LogFileError(name, f"unknown log format {header.get('format')!r}")
                kwargs: dict[str, Any] = {n: z[n] for n in _ARRAY_FIELDS if n in files}
                extras = {k[7:]: z[k] for k in files if k.startswith("extra__")}
        except LogFileError:
            raise
        except (
            OSError, ValueError, EOFError, KeyError, TypeError, AttributeError,
            zipfile.BadZipFile,
        ) as exc:  # fmt: skip
            # a text file, another zip, a pickled array, a truncated file, a bad header
            raise LogFileError(
                name, f"not a saved SimulationLog ({type(exc).__name__}: {exc})"
            ) from None
        known = {f.name for f in fields(cls)}
        for key in ("parameter_names", "joint_names", "frame", "control_rate", "plant_rate",
                    "metadata"):  # fmt: skip
            if key in known and header.get(key) is not None:
                kwargs[key] = header[key]
        if header.get("linear_joints") is not None:
            kwargs["linear_joints"] = np.asarray(header["linear_joints"], dtype=bool)
        return cls(**kwargs, extras=extras)


def _savable(path: str, name: str, value: Any) -> np.ndarray:
    """``value`` as an array :meth:`SimulationLog.load` can read back (no pickle)."""
    arr = np.asarray(value)
    if arr.dtype.kind == "O":
        raise LogFileError(
            path,
            f"{name} holds Python objects (dtype object), which a log file read without "
            "pickle cannot hold: convert it to numbers or strings (e.g. "
            "np.asarray(x, dtype=float)) before saving",
        )
    return arr
