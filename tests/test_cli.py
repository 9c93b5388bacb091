"""The regressor-ctrl command line: help, runs, outputs, one-line errors."""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from regressor_ctrl.cli import build_parser, main
from regressor_ctrl.models.mit_arm import MIT_ARM_URDF

SCRIPT = Path(sys.executable).with_name("regressor-ctrl")


def _subparsers(parser: argparse.ArgumentParser) -> dict[str, argparse.ArgumentParser]:
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            return dict(action.choices)
    return {}


def test_every_option_of_every_command_is_documented():
    parser = build_parser()
    subs = _subparsers(parser)
    assert set(subs) == {"case-study", "simulate"}
    for name, sub in subs.items():
        assert sub.description, name
        for action in sub._actions:
            assert action.help and action.help.strip(), f"{name}: {action.dest} has no help"
    help_text = subs["simulate"].format_help()
    for option in (
        "--payload-link",
        "--payload-mass",
        "--payload-com",
        "--controller",
        "--trajectory",
        "--duration",
        "--out",
        "--viz",
    ):
        assert option in help_text
    assert "--seed" in subs["case-study"].format_help()


def test_console_script_is_installed_and_prints_help():
    assert SCRIPT.is_file(), "the package (with its console script) is not installed"
    result = subprocess.run(
        [str(SCRIPT), "--help"], capture_output=True, text=True, timeout=60
    )
    assert result.returncode == 0
    assert "case-study" in result.stdout and "simulate" in result.stdout


def _one_line_error(capsys, argv, code) -> str:
    if code == 2:  # argparse usage errors exit through SystemExit
        with pytest.raises(SystemExit) as info:
            main(argv)
        assert info.value.code == 2
    else:
        assert main(argv) == code
    err = capsys.readouterr().err
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert len(lines) == 1, err
    assert lines[0].startswith("regressor-ctrl: error: ")
    assert "Traceback" not in err
    return lines[0]


def test_unknown_robot_is_a_one_line_error(capsys):
    line = _one_line_error(capsys, ["simulate", "no_such_robot_xyz"], 1)
    assert "no_such_robot_xyz" in line and "available robots" in line


def test_missing_urdf_file_is_a_one_line_error(capsys, tmp_path):
    line = _one_line_error(capsys, ["simulate", str(tmp_path / "missing.urdf")], 1)
    assert "missing.urdf" in line


def test_unknown_payload_link_is_a_one_line_error(capsys):
    argv = ["simulate", str(MIT_ARM_URDF), "--payload-link", "no_such_link"]
    line = _one_line_error(capsys, argv, 1)
    assert "no_such_link" in line and "end_effector" in line


@pytest.mark.parametrize("value", ["-1", "0", "nan", "abc"])
def test_non_positive_duration_is_a_one_line_usage_error(capsys, value):
    line = _one_line_error(capsys, ["simulate", "panda", "--duration", value], 2)
    assert "--duration" in line


def test_unwritable_output_folder_is_a_one_line_error(capsys, tmp_path):
    blocker = tmp_path / "a_file"
    blocker.write_text("not a folder")
    line = _one_line_error(capsys, ["case-study", "--out", str(blocker / "results")], 1)
    assert "cannot write to output folder" in line
    line = _one_line_error(capsys, ["simulate", "panda", "--out", str(blocker)], 1)
    assert "cannot write to output folder" in line


def test_unknown_subcommand_and_option_are_usage_errors(capsys):
    _one_line_error(capsys, ["fly"], 2)
    _one_line_error(capsys, ["case-study", "--no-such-option"], 2)


def test_simulate_mit_arm_urdf_with_payload_writes_log_summary_and_figures(capsys, tmp_path):
    out = tmp_path / "run"
    argv = [
        "simulate", str(MIT_ARM_URDF), "--payload-link", "end_effector",
        "--payload-mass", "0.3", "--controller", "adaptive", "--duration", "0.6",
        "--control-rate", "200", "--lambda", "15", "--out", str(out), "--no-progress",
    ]  # fmt: skip
    assert main(argv) == 0
    stdout = capsys.readouterr().out
    assert "10 payload parameters of 'end_effector'" in stdout
    for name in (
        "log.npz",
        "summary.json",
        "tracking_errors.png",
        "torques.png",
        "parameter_estimates.png",
    ):
        assert (out / name).is_file(), name
    summary = json.loads((out / "summary.json").read_text())
    assert summary["command"]["payload_link"] == "end_effector"
    # The payload's mass estimate moves from 0 towards the true 0.3 kg, and the closed-loop
    # error stays small (measured: max error 0.61 deg, peak estimate 0.1 kg after 0.6 s on
    # this short quintic; 2 deg leaves margin for the noise-free run's variations).
    assert summary["a_true"][0] == pytest.approx(0.3)
    assert 0.0 < summary["a_hat_final"][0] < 0.6
    assert max(summary["max_error_deg"]) < 2.0
    with np.load(out / "log.npz") as data:
        assert data["q"].shape[1] == 2


def test_case_study_command_prints_table_and_writes_results_json(capsys, tmp_path):
    # The closed-form plant has the reduced model's exact dynamics (see
    # test_case_study.py) and runs 5x faster; the reduced plant is exercised there.
    assert (
        main(["case-study", "--plant", "closed-form", "--out", str(tmp_path), "--quiet"]) == 0
    )
    stdout = capsys.readouterr().out
    assert "large_load_warm" in stdout and "paper findings" in stdout
    data = json.loads((tmp_path / "results.json").read_text())
    assert set(data["scenarios"]) == {"no_load", "large_load", "large_load_warm"}
    for scenario in data["scenarios"].values():
        assert set(scenario) == {"pd", "computed_torque", "adaptive"}
        for run in scenario.values():
            for key in ("max_error_deg", "max_error_deg_after_0.5s", "final_error_deg"):
                assert len(run[key]) == 2
            assert len(run["a_true"]) == 4
    assert len(data["scenarios"]["no_load"]["adaptive"]["a_hat_final"]) == 4
    assert all(data["paper_findings"].values())
    assert len(list(tmp_path.glob("*.png"))) == 9


def _meshcat_children() -> list[int]:
    """Pids of live meshcat servers started by this process."""
    import os

    pids = []
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            cmd = (entry / "cmdline").read_bytes().replace(b"\0", b" ")
            stat = (entry / "stat").read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        mine = int(stat[1]) == os.getpid() and stat[0] != "Z"
        if mine and b"meshcat.servers.zmqserver" in cmd:
            pids.append(int(entry.name))
    return pids


@pytest.mark.skipif(not Path("/proc").is_dir(), reason="needs /proc to list processes")
def test_simulate_viz_shows_the_run_and_stops_the_viewer(capsys):
    pytest.importorskip("meshcat")
    argv = ["simulate", str(MIT_ARM_URDF), "--controller", "pd", "--kp", "40", "--kd", "2",
            "--duration", "0.3", "--control-rate", "200", "--viz"]  # fmt: skip
    assert main(argv) == 0
    err = capsys.readouterr().err
    assert "Meshcat viewer: http://" in err
    assert _meshcat_children() == []  # the server was stopped (stdin is not a tty)
    # and the check above does see a running server:
    from regressor_ctrl.viz import MeshcatViewer

    with MeshcatViewer(mit_arm_model()) as viewer:
        assert _meshcat_children() == [viewer._server_proc.pid]
    assert _meshcat_children() == []


def mit_arm_model():
    from regressor_ctrl.dynamics import RobotModel

    return RobotModel.from_urdf(MIT_ARM_URDF)


def test_progress_bar_appears_only_for_runs_longer_than_its_delay(capsys):
    from regressor_ctrl.cli import _ProgressBar

    quick = _ProgressBar(2.0, delay=60.0)
    quick.update(1.0)
    quick.finish()
    assert capsys.readouterr().err == ""
    slow = _ProgressBar(2.0, delay=0.0)
    slow.update(1.0)
    slow.finish()
    err = capsys.readouterr().err
    assert "50.0%" in err and "100.0%" in err and err.endswith("\n")
