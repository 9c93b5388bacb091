"""Figures of simulation logs: tracking errors, parameter estimates, torques.

matplotlib is an optional dependency (``pip install regressor_ctrl[plot]``), imported when
a figure is made. The functions build :class:`matplotlib.figure.Figure` objects directly
(no ``pyplot`` state, no GUI backend: files are written with the Agg renderer, and a
figure returned in a notebook is shown inline). Each takes
:class:`~regressor_ctrl.simulation.SimulationLog` objects (their error metrics and units
are the log's own: :meth:`~regressor_ctrl.simulation.SimulationLog.error_display`)
and, with ``path``, saves the figure (format from the suffix: .png, .pdf, .svg).

Units at this edge: errors and angles in degrees (mm for prismatic joints and Cartesian
errors), torques in N.m (forces in N), time in s.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Mapping, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import ArrayLike

from ._validation import as_broadcast
from .exceptions import InvalidInputError

if TYPE_CHECKING:  # annotations only
    from .simulation import SimulationLog


__all__ = [
    "plot_parameter_estimates",
    "plot_torques",
    "plot_tracking_errors",
    "save_figure",
]


def _new_figure(n_rows: int, *, width: float = 7.0, row_height: float = 2.2):
    try:
        from matplotlib.figure import Figure
    except ImportError as exc:  # pragma: no cover - depends on the installation
        raise ImportError(
            "plotting needs matplotlib: pip install 'regressor_ctrl[plot]'"
        ) from exc
    fig = Figure(figsize=(width, 0.8 + row_height * n_rows), layout="constrained")
    axes = fig.subplots(n_rows, 1, sharex=True, squeeze=False)[:, 0]
    return fig, axes


def save_figure(fig: Any, path: str | os.PathLike, *, dpi: int = 120) -> None:
    """Save ``fig`` to ``path`` (format from the suffix), creating the folder if needed.

    Raises
    ------
    InvalidInputError
        If the suffix is not a format matplotlib writes (the message lists them).
    OSError
        If the folder cannot be created or the file cannot be written.
    """
    suffix = os.path.splitext(os.fspath(path))[1].lstrip(".").lower()
    formats = sorted(fig.canvas.get_supported_filetypes())
    if suffix not in formats:
        raise InvalidInputError(
            f"cannot save a figure as {os.fspath(path)!r}: give the file one of the "
            f"suffixes {', '.join('.' + f for f in formats)}"
        )
    folder = os.path.dirname(os.fspath(path))
    if folder:
        os.makedirs(folder, exist_ok=True)
    fig.savefig(path, dpi=dpi)


def _check_logs(logs: Mapping[str, SimulationLog]) -> None:
    if not isinstance(logs, Mapping) or not logs:
        raise InvalidInputError("logs must be a non-empty mapping {label: SimulationLog}")


def _joint_labels(n: int, names: Sequence[str] | None) -> list[str]:
    if names is not None and len(names) == n:
        return [str(x) for x in names]
    return [f"joint {i + 1}" for i in range(n)]


def _mark_times(ax: Any, times: Sequence[float]) -> None:
    for t in times:
        ax.axvline(t, color="0.5", linestyle=":", linewidth=1)


def _errors(log: Any) -> tuple[np.ndarray, list[str], list[str] | None]:
    """``(error, unit per column, axis labels)`` from the log's own display units.

    :meth:`SimulationLog.error_display`: joint errors in deg (mm for prismatic joints),
    Cartesian errors in mm (axis labels then ``"<frame> x", "y", "z"``).
    """
    err = log.error_display()
    labels = None if log.frame is None else [f"{log.frame} x", "y", "z"]
    return err, list(log.error_units), labels


def _per_joint_figure(
    logs: Mapping[str, SimulationLog],
    series: Callable[[Any], np.ndarray],
    ylabels: Sequence[str],
    *,
    linewidth: float,
    mark_times: Sequence[float],
    decorate: Callable[[int, Any], None],
):
    """One panel per column of ``series(log)`` (N, n), one line per log, legend on top.

    ``decorate(j, ax)`` draws panel ``j``'s reference lines; ``ylabels`` has ``n`` entries.
    """
    fig, axes = _new_figure(len(ylabels))
    for name, log in logs.items():
        y = series(log)
        if y.ndim != 2 or y.shape[1] != len(ylabels) or y.shape[0] != np.size(log.t):
            raise InvalidInputError(
                f"log {name!r} has data of shape {y.shape}; expected ({np.size(log.t)}, "
                f"{len(ylabels)}) like the first log (same robot, one row per time)"
            )
        for j, ax in enumerate(axes):
            ax.plot(log.t, y[:, j], label=name, linewidth=linewidth)
    for j, ax in enumerate(axes):
        decorate(j, ax)
        _mark_times(ax, mark_times)
        ax.set_ylabel(ylabels[j])
        ax.grid(True, alpha=0.3)
    axes[0].legend(loc="upper right", fontsize="small")
    axes[-1].set_xlabel("time (s)")
    return fig


def _finish(fig: Any, title: str | None, path: str | os.PathLike | None):
    """Title ``fig``, save it to ``path`` if given, and return it."""
    if title:
        fig.suptitle(title)
    if path is not None:
        save_figure(fig, path)
    return fig


def plot_tracking_errors(
    logs: Mapping[str, SimulationLog],
    path: str | os.PathLike | None = None,
    *,
    title: str | None = None,
    joint_names: Sequence[str] | None = None,
    mark_times: Sequence[float] = (),
):
    """Tracking error ``q - q_d`` (deg) vs time, one panel per joint, one line per log.

    For a Cartesian log (``log.frame`` set) the error is ``x - x_d`` in mm, one panel per
    world axis. Prismatic joints (the log's ``linear_joints``) have their error in mm.

    Parameters
    ----------
    logs : mapping of str to SimulationLog
        ``{label: log}``, e.g. ``{"PD": log_pd, "adaptive": log_ad}``; each log needs
        ``t`` (N,), ``q`` and ``q_d`` (N, nq) in rad (Cartesian: ``x`` and ``q_d``,
        (N, 3) in m).
    path : str or os.PathLike, optional
        Save the figure there.
    title : str, optional
        Figure title.
    joint_names : sequence of str, optional
        Panel labels (default "joint 1", ...).
    mark_times : sequence of float
        Times (s) marked by dotted vertical lines (e.g. the end of the motion).

    Returns
    -------
    matplotlib.figure.Figure
    """
    _check_logs(logs)
    first_err, units, axis_labels = _errors(next(iter(logs.values())))
    n = first_err.shape[1]
    labels = axis_labels or _joint_labels(n, joint_names)
    fig = _per_joint_figure(
        logs,
        lambda log: _errors(log)[0],
        [f"{label} error ({unit})" for label, unit in zip(labels, units, strict=True)],
        linewidth=1.2,
        mark_times=mark_times,
        decorate=lambda j, ax: ax.axhline(0.0, color="k", linewidth=0.6),
    )
    return _finish(fig, title, path)


def plot_parameter_estimates(
    log: SimulationLog,
    path: str | os.PathLike | None = None,
    *,
    a_true: ArrayLike | None = None,
    parameter_names: Sequence[str] | None = None,
    title: str | None = None,
    mark_times: Sequence[float] = (),
    ylabel: str = "parameter value (SI units)",
    max_legend: int = 12,
):
    """Parameter estimates ``a_hat(t)`` vs time, with the true values as dashed lines.

    Parameters
    ----------
    log : SimulationLog
        Needs ``t`` (N,) and ``a_hat`` (N, m) (an adaptive run).
    path : str or os.PathLike, optional
        Save the figure there.
    a_true : sequence of float, optional
        True values (m,); default ``log.a_true`` when the log has them.
    parameter_names : sequence of str, optional
        Legend labels; default ``log.parameter_names``.
    title : str, optional
        Figure title.
    mark_times : sequence of float
        Times (s) marked by dotted vertical lines.
    ylabel : str
        Label of the vertical axis (say the unit).
    max_legend : int
        With more parameters than this, the lines are not named: the figure shows the
        estimation errors ``a_hat_i - a_true_i`` and their norm (when ``a_true`` is known),
        or the bare estimates.

    Returns
    -------
    matplotlib.figure.Figure

    Raises
    ------
    InvalidInputError
        If the log has no parameter estimates.
    """
    a_hat = getattr(log, "a_hat", None)
    if a_hat is None:
        raise InvalidInputError(
            "this log has no parameter estimates (a_hat is None): plot an adaptive run"
        )
    a_hat = np.asarray(a_hat)
    m = a_hat.shape[1]
    if a_true is None:
        a_true = getattr(log, "a_true", None)
    if a_true is not None:
        a_true = np.asarray(a_true, dtype=float)
    names = parameter_names or getattr(log, "parameter_names", None)
    names = (
        list(names)
        if names is not None and len(names) == m
        else [f"a{i + 1}" for i in range(m)]
    )
    fig, (ax,) = _new_figure(1, row_height=3.2)
    if m > max_legend:
        # Too many lines to name: draw the estimation errors a_hat_i - a_true_i (or the
        # estimates) unlabelled, and the error norm in bold.
        if a_true is not None:
            err = a_hat - np.asarray(a_true, dtype=float)
            ax.plot(log.t, err, linewidth=0.7, alpha=0.6)
            ax.plot(log.t, np.linalg.norm(err, axis=1), color="k", linewidth=2.0,
                    label="|a_hat - a_true|")  # fmt: skip
            ax.set_ylabel(f"estimate - true ({m} parameters)")
            ax.legend(loc="best", fontsize="small")
        else:
            ax.plot(log.t, a_hat, linewidth=0.7)
            ax.set_ylabel(f"{ylabel} ({m} parameters)")
    else:
        colors = [f"C{i % 10}" for i in range(m)]
        for i in range(m):
            ax.plot(log.t, a_hat[:, i], color=colors[i], label=f"{names[i]} estimate")
            if a_true is not None:
                ax.axhline(float(a_true[i]), color=colors[i], linestyle="--", linewidth=1)
        if a_true is not None:
            ax.plot([], [], color="k", linestyle="--", linewidth=1, label="true values")
        ax.set_ylabel(ylabel)
        ax.legend(loc="best", fontsize="small", ncol=2)
    _mark_times(ax, mark_times)
    ax.set_xlabel("time (s)")
    ax.grid(True, alpha=0.3)
    return _finish(fig, title, path)


def plot_torques(
    logs: Mapping[str, SimulationLog],
    path: str | os.PathLike | None = None,
    *,
    torque_limit: ArrayLike | None = None,
    applied: bool = True,
    title: str | None = None,
    joint_names: Sequence[str] | None = None,
    mark_times: Sequence[float] = (),
):
    """Joint torques (N.m) vs time, one panel per joint, one line per log.

    Prismatic joints (the first log's ``linear_joints``) are labelled as forces (N).

    Parameters
    ----------
    logs : mapping of str to SimulationLog
        Each needs ``t`` and ``tau_applied`` (or ``tau_cmd``), shape (N, nv).
    path : str or os.PathLike, optional
        Save the figure there.
    torque_limit : float or sequence of float, optional
        Saturation level(s) drawn as dashed lines at +-limit.
    applied : bool
        Plot the torque applied to the plant (after saturation and gain error); if
        False the controller's command.
    title : str, optional
        Figure title.
    joint_names : sequence of str, optional
        Panel labels.
    mark_times : sequence of float
        Times (s) marked by dotted vertical lines.

    Returns
    -------
    matplotlib.figure.Figure
    """
    _check_logs(logs)
    attr = "tau_applied" if applied else "tau_cmd"
    first = next(iter(logs.values()))
    n = np.asarray(getattr(first, attr)).shape[1]
    linear = getattr(first, "linear_joints", None)
    mask = np.zeros(n, dtype=bool) if linear is None else np.asarray(linear, dtype=bool)
    limits = None
    if torque_limit is not None:
        limits = as_broadcast("torque_limit", torque_limit, n, positive=True)  # N.m

    def limit_lines(j: int, ax: Any) -> None:
        if limits is not None:
            for sign in (-1, 1):
                ax.axhline(sign * limits[j], color="r", linestyle="--", linewidth=0.8)

    fig = _per_joint_figure(
        logs,
        lambda log: np.asarray(getattr(log, attr)),
        [
            f"{label} force (N)" if m else f"{label} torque (N.m)"
            for label, m in zip(_joint_labels(n, joint_names), mask, strict=True)
        ],
        linewidth=1.0,
        mark_times=mark_times,
        decorate=limit_lines,
    )
    return _finish(fig, title, path)
