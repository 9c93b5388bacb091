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


def test_simulate_panda_with_an_unknown_payload_estimates_its_mass(capsys, tmp_path):
    # The command of the README: 1 kg on the hand, adaptive on its 10 parameters, 3 s.
    # Measured: mass estimate 1.0028 kg at the end, max error 1.46 deg (joint 4), 1.07 deg
    # over the second half, final error below 0.02 deg.
    argv = ["simulate", "panda", "--payload-link", "panda_hand", "--duration", "3",
            "--no-progress", "--out", str(tmp_path)]  # fmt: skip
    assert main(argv) == 0
    stdout = capsys.readouterr().out
    assert "10 payload parameters of 'panda_hand'" in stdout
    assert "parameter estimates at the end:" in stdout
    # estimate, true value, name (names last: base-parameter names can be long)
    assert any(ln.split()[1:] == ["1", "payload@panda_hand.m"] for ln in stdout.splitlines())
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["parameter_names"][0] == "payload@panda_hand.m"
    assert summary["a_true"][0] == 1.0
    assert summary["a_hat_final"][0] == pytest.approx(1.0, abs=0.05)
    assert max(summary["max_error_deg"]) < 3.0
    assert max(summary["max_error_deg_second_half"]) < 2.0
    assert max(summary["final_error_deg"]) < 0.1
    assert summary["error_units"] == ["deg"] * 7


def test_unknown_names_suggest_the_closest_ones(capsys):
    line = _one_line_error(capsys, ["simulate", "pandaa"], 1)
    assert line.startswith(
        "regressor-ctrl: error: unknown robot 'pandaa' (did you mean 'panda'"
    )
    argv = ["simulate", "panda", "--payload-link", "panda_hnd"]
    line = _one_line_error(capsys, argv, 1)
    assert "(did you mean 'panda_hand'" in line and "available links" in line
    line = _one_line_error(capsys, ["simulate", "panda", "--locked-joints", "no_such"], 1)
    assert "unknown joint 'no_such'; available joints" in line  # nothing close: no guess


def test_folder_given_as_robot_and_file_given_as_out_are_one_line_errors(capsys, tmp_path):
    line = _one_line_error(capsys, ["simulate", str(tmp_path)], 1)
    assert "is a folder; pass a .urdf file" in line
    blocker = tmp_path / "a_file"
    blocker.write_text("")
    line = _one_line_error(capsys, ["simulate", "panda", "--out", str(blocker)], 1)
    assert "it is a file, not a folder" in line


def test_a_diverging_run_is_a_one_line_error_that_says_what_to_change(capsys):
    # 20 deg in 0.1 s on the Panda: the sampled adaptation (Gamma = 1) blows up within
    # 10 ms (measured t = 0.0135 s); a smaller Gamma is the first thing to try.
    line = _one_line_error(capsys, ["simulate", "panda", "--duration", "0.2"], 1)
    assert "simulation diverged" in line and "try a smaller --gamma (now 1)" in line
    argv = ["simulate", "panda", "--duration", "0.2", "--controller", "pd", "--kp", "1e6"]
    line = _one_line_error(capsys, argv, 1)
    assert "simulation diverged" in line and "--gamma" not in line
    assert "a higher --control-rate (now 500 Hz)" in line


SLIDER_URDF = """<?xml version="1.0"?>
<robot name="slider">
  <link name="base"/>
  <link name="arm"><inertial><origin xyz="0.2 0 0"/><mass value="2.0"/>
    <inertia ixx="0.01" ixy="0" ixz="0" iyy="0.03" iyz="0" izz="0.03"/></inertial></link>
  <link name="carriage"><inertial><origin xyz="0 0 0"/><mass value="1.0"/>
    <inertia ixx="0.002" ixy="0" ixz="0" iyy="0.002" iyz="0" izz="0.002"/></inertial></link>
  <joint name="turn" type="revolute"><parent link="base"/><child link="arm"/>
    <axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="50" velocity="5"/></joint>
  <joint name="slide" type="prismatic"><parent link="arm"/><child link="carriage"/>
    <origin xyz="0.3 0 0"/><axis xyz="1 0 0"/>
    <limit lower="-0.2" upper="0.2" effort="100" velocity="1"/></joint>
</robot>
"""


def test_prismatic_joints_move_and_are_reported_in_mm(capsys, tmp_path):
    urdf = tmp_path / "slider.urdf"
    urdf.write_text(SLIDER_URDF)
    out = tmp_path / "run"
    argv = ["simulate", str(urdf), "--controller", "computed-torque", "--duration", "1",
            "--amplitude", "30", "--no-progress", "--out", str(out)]  # fmt: skip
    assert main(argv) == 0
    stdout = capsys.readouterr().out
    assert "joint(s) 2: mm and N (prismatic)" in stdout
    assert "amplitude 30 deg (mm on prismatic joints)" in stdout
    summary = json.loads((out / "summary.json").read_text())
    assert summary["error_units"] == ["deg", "mm"]
    with np.load(out / "log.npz") as data:
        q_d, q = data["q_d"], data["q"]
    # --amplitude 30: +30 deg on the revolute joint, -30 mm on the prismatic one
    np.testing.assert_allclose(q_d[-1] - q_d[0], [np.deg2rad(30.0), -0.030], atol=1e-12)
    err = q - q_d
    np.testing.assert_allclose(
        summary["max_error_deg"],
        [np.rad2deg(np.abs(err[:, 0]).max()), 1e3 * np.abs(err[:, 1]).max()],
        rtol=1e-12,
    )


def test_help_shows_only_defaults_that_say_something():
    subs = _subparsers(build_parser())
    for sub in subs.values():
        text = " ".join(sub.format_help().split())
        assert "(default: None)" not in text and "(default: False)" not in text
    case_study = " ".join(subs["case-study"].format_help().split())
    assert "(default: 0.6)" in case_study  # LARGE_LOAD_MASS
    assert "(default: 2.0)" in " ".join(subs["simulate"].format_help().split())


def test_a_closed_output_pipe_ends_the_command_quietly():
    # `regressor-ctrl simulate ... | head -1`: no traceback, no error line, status 141
    argv = [str(SCRIPT), "simulate", str(MIT_ARM_URDF), "--controller", "pd", "--kp", "40",
            "--kd", "2", "--duration", "0.1", "--control-rate", "200"]  # fmt: skip
    proc = subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    proc.stdout.close()  # the reader is gone before anything is written
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 141, err
    assert b"Traceback" not in err and b"Broken pipe" not in err and b"error" not in err
