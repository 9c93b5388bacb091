"""Figures: content of the lines, files written, lazy import, errors."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

pytest.importorskip("matplotlib")

from regressor_ctrl.exceptions import InvalidInputError
from regressor_ctrl.plotting import (
    plot_parameter_estimates,
    plot_torques,
    plot_tracking_errors,
)
from regressor_ctrl.simulation import SimulationLog


def fake_log(scale: float, with_estimates: bool = True) -> SimulationLog:
    t = np.linspace(0.0, 1.0, 201)
    q_d = np.column_stack([np.sin(t), np.cos(t)])
    q = q_d + scale * np.column_stack([np.exp(-t), -np.exp(-2 * t)])
    tau = np.column_stack([3 * np.sin(5 * t), -2 * np.cos(5 * t)])
    a_hat = np.outer(1 - np.exp(-5 * t), [0.1, 0.03, 0.03, 0.0]) if with_estimates else None
    zeros = np.zeros_like(q)
    return SimulationLog(
        t=t,
        q=q,
        v=zeros,
        q_d=q_d,
        v_d=zeros,
        a_d=zeros,
        tau_applied=tau,
        tau_cmd=1.1 * tau,
        a_hat=a_hat,
        a_true=np.array([0.1, 0.03, 0.03, 0.0]) if with_estimates else None,
        parameter_names=["a1", "a2", "a3", "a4"] if with_estimates else None,
    )


def test_tracking_error_figure_plots_q_minus_qd_in_degrees_per_joint(tmp_path):
    logs = {"PD": fake_log(0.02, False), "adaptive": fake_log(0.005)}
    path = tmp_path / "sub" / "errors.png"
    fig = plot_tracking_errors(logs, path, title="t", mark_times=[0.5])
    assert path.is_file() and path.stat().st_size > 5000
    axes = fig.get_axes()
    assert len(axes) == 2
    # first data line of joint 2: the PD log's error, in degrees
    line = axes[1].get_lines()[0]
    expected = np.rad2deg(logs["PD"].q[:, 1] - logs["PD"].q_d[:, 1])
    np.testing.assert_allclose(line.get_ydata(), expected, rtol=1e-12)
    labels = [ln.get_label() for ln in axes[0].get_lines()]
    assert labels[:2] == ["PD", "adaptive"]


def test_parameter_figure_shows_estimates_and_true_values(tmp_path):
    log = fake_log(0.01)
    path = tmp_path / "params.pdf"
    fig = plot_parameter_estimates(log, path)
    assert path.is_file() and path.stat().st_size > 1000
    (ax,) = fig.get_axes()
    lines = ax.get_lines()
    estimates = [ln for ln in lines if ln.get_label().endswith("estimate")]
    assert len(estimates) == 4
    np.testing.assert_allclose(estimates[2].get_ydata(), log.a_hat[:, 2])
    # the dashed true-value lines sit at a_true
    dashed = [ln for ln in lines if ln.get_linestyle() == "--" and len(ln.get_ydata()) == 2]
    assert sorted(float(ln.get_ydata()[0]) for ln in dashed) == sorted(log.a_true.tolist())


def test_parameter_figure_needs_an_adaptive_log():
    with pytest.raises(InvalidInputError, match="no parameter estimates"):
        plot_parameter_estimates(fake_log(0.01, with_estimates=False))


def test_torque_figure_draws_limits_and_applied_or_commanded_torque(tmp_path):
    log = fake_log(0.01)
    fig = plot_torques({"adaptive": log}, tmp_path / "tau.svg", torque_limit=9.0)
    assert (tmp_path / "tau.svg").is_file()
    ax = fig.get_axes()[0]
    np.testing.assert_allclose(ax.get_lines()[0].get_ydata(), log.tau_applied[:, 0])
    limit_levels = sorted(float(ln.get_ydata()[0]) for ln in ax.get_lines()[1:3])
    assert limit_levels == [-9.0, 9.0]
    fig_cmd = plot_torques({"adaptive": log}, applied=False)
    np.testing.assert_allclose(
        fig_cmd.get_axes()[1].get_lines()[0].get_ydata(), log.tau_cmd[:, 1]
    )


def test_empty_logs_are_rejected():
    with pytest.raises(InvalidInputError):
        plot_tracking_errors({})


def test_unwritable_path_raises_oserror(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("x")
    with pytest.raises(OSError):
        plot_tracking_errors({"PD": fake_log(0.01)}, blocker / "errors.png")


def test_importing_plotting_and_viz_does_not_import_matplotlib_or_meshcat():
    code = (
        "import sys, regressor_ctrl.plotting, regressor_ctrl.viz; "
        "assert 'matplotlib' not in sys.modules, 'matplotlib imported'; "
        "assert 'meshcat' not in sys.modules, 'meshcat imported'"
    )
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert result.returncode == 0, result.stderr


def test_cartesian_log_errors_are_plotted_in_millimetres():
    log = fake_log(0.01)
    log.frame = "tool"
    log.q_d = np.column_stack([np.sin(log.t), np.cos(log.t), np.zeros_like(log.t)])
    log.x = log.q_d + 0.002  # 2 mm off on every axis
    fig = plot_tracking_errors({"adaptive": log})
    axes = fig.get_axes()
    assert len(axes) == 3
    np.testing.assert_allclose(axes[2].get_lines()[0].get_ydata(), 2.0)
    assert "(mm)" in axes[0].get_ylabel()


def test_many_parameters_show_the_error_norm_instead_of_a_legend():
    log = fake_log(0.01)
    rng = np.random.default_rng(0)
    log.a_true = rng.normal(size=40)
    log.a_hat = np.outer(1 - np.exp(-5 * log.t), log.a_true)  # converges to a_true
    log.parameter_names = [f"p{i}" for i in range(40)]
    (ax,) = plot_parameter_estimates(log).get_axes()
    norm_line = next(ln for ln in ax.get_lines() if ln.get_label() == "|a_hat - a_true|")
    expected = np.exp(-5 * log.t) * np.linalg.norm(log.a_true)
    np.testing.assert_allclose(norm_line.get_ydata(), expected, rtol=1e-12, atol=1e-12)
    assert len(ax.get_legend().get_texts()) == 1


def test_prismatic_joints_are_shown_in_mm_and_newtons():
    logs = {"PD": fake_log(0.02, False)}
    logs["PD"].linear_joints = np.array([False, True])  # as simulate() records it
    fig = plot_tracking_errors(logs)
    axes = fig.get_axes()
    assert [ax.get_ylabel() for ax in axes] == ["joint 1 error (deg)", "joint 2 error (mm)"]
    log = logs["PD"]
    np.testing.assert_allclose(
        axes[0].get_lines()[0].get_ydata(), np.rad2deg(log.q[:, 0] - log.q_d[:, 0]), rtol=1e-12
    )
    np.testing.assert_allclose(
        axes[1].get_lines()[0].get_ydata(), 1e3 * (log.q[:, 1] - log.q_d[:, 1]), rtol=1e-12
    )
    fig = plot_torques(logs)
    assert [ax.get_ylabel() for ax in fig.get_axes()] == [
        "joint 1 torque (N.m)",
        "joint 2 force (N)",
    ]


def test_unknown_figure_format_and_mismatched_logs_are_clear_errors(tmp_path):
    logs = {"PD": fake_log(0.02, False)}
    with pytest.raises(InvalidInputError, match=r"\.png, .*\.svg"):
        plot_tracking_errors(logs, tmp_path / "errors.pgn")
    assert not (tmp_path / "errors.pgn").exists()
    other = fake_log(0.01, False)
    other.q, other.q_d = other.q[:, :1], other.q_d[:, :1]  # a 1-joint robot
    with pytest.raises(InvalidInputError, match="log 'one joint' has data of shape"):
        plot_tracking_errors({**logs, "one joint": other})
    other.tau_applied = other.tau_applied[:-1]  # one row short
    with pytest.raises(InvalidInputError, match=r"\(200, 2\)"):
        plot_torques({**logs, "short": other})
