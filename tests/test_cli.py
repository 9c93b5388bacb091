"""The regressor-ctrl command line: help, runs, outputs, one-line errors."""

from __future__ import annotations

import argparse
import json
import os
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from regressor_ctrl.cli import build_parser, main
from regressor_ctrl.closed_chain import ClosedChainModel
from regressor_ctrl.models.mit_arm import MIT_ARM_URDF

DATA = Path(__file__).parent / "data"

SCRIPT = Path(sys.executable).with_name("regressor-ctrl")


def _subparsers(parser: argparse.ArgumentParser) -> dict[str, argparse.ArgumentParser]:
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            return dict(action.choices)
    return {}


def test_every_option_of_every_command_is_documented():
    parser = build_parser()
    subs = _subparsers(parser)
    assert set(subs) == {"case-study", "simulate", "sweep"}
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


def _error_after_warnings(capsys, argv) -> str:
    """The error line of a run that exits 1, after its one-line warnings (if any)."""
    assert main(argv) == 1
    lines = [ln for ln in capsys.readouterr().err.splitlines() if ln.strip()]
    assert all(ln.startswith("regressor-ctrl: warning: ") for ln in lines[:-1]), lines
    assert lines[-1].startswith("regressor-ctrl: error: ")
    return lines[-1]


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


@pytest.mark.parametrize(
    ("argv", "code", "expected"),
    [
        (["simulate", "panda", "--seed", "-1"], 2, "--seed: must be a non-negative integer"),
        (["case-study", "--seed", "1.5"], 2, "--seed: '1.5' is not an integer"),
        (["simulate", "panda", "--out", ""], 2, "--out: empty folder name"),
        (["case-study", "--out", " "], 2, "--out: empty folder name"),
        (["sweep", "spec.toml", "--out", ""], 2, "--out: empty folder name"),
        # the library's own rules (regressor_ctrl._validation), without the name "value"
        (
            ["simulate", "panda", "--duration", "-1"],
            2,
            "--duration: must be a positive finite number, got -1.0",
        ),
        (
            ["simulate", "panda", "--duration", "inf"],
            2,
            "--duration: must be a positive finite number, got inf",
        ),
        (["simulate", "panda", "--duration", "soon"], 2, "--duration: 'soon' is not a number"),
        (
            ["sweep", "s.toml", "--out", "o", "--workers", "0"],
            2,
            "--workers: must be a positive integer, got 0",
        ),
        (
            ["sweep", "s.toml", "--out", "o", "--workers", "2.5"],
            2,
            "--workers: '2.5' is not an integer",
        ),
        # refused before anything is allocated or integrated (was MemoryError / a hang)
        ([str(MIT_ARM_URDF), "--duration", "1e12"], 1, "the log of this run would take"),
        ([str(MIT_ARM_URDF), "--plant-rate", "5e9"], 1, "1e+07 RK4 steps per control period"),
    ],
    ids=[
        "seed-negative",
        "seed-float",
        "out-empty",
        "out-blank",
        "sweep-out-empty",
        "duration-negative",
        "duration-inf",
        "duration-word",
        "workers-zero",
        "workers-float",
        "duration-1e12",
        "plant-rate-5e9",
    ],
)
def test_absurd_options_are_one_line_errors_without_traceback(capsys, argv, code, expected):
    if argv[0] == str(MIT_ARM_URDF):  # a PD run on the MIT arm: the cheapest set-up
        argv = ["simulate", *argv, "--controller", "pd", "--kp", "40", "--kd", "2",
                "--no-progress"]  # fmt: skip
    line = _one_line_error(capsys, argv, code)
    assert expected in line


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
    # error stays small. Measured with the default gains (rate cap 2 lambda = 30/s,
    # Gamma_0 = diag(1, r^2, r^4), K_D = 2 lambda H_hat(q)): mass 0.129 kg after 0.6 s on
    # this short quintic, max error 0.84 deg, 0.18 deg over the second half (with the
    # former constant K_D = 2 lambda H(q0): 0.108 kg, 1.09 deg, 0.28 deg). (With a uniform
    # Gamma_0 = 1 and the former K_D: mass 0.057 kg, 0.56 / 0.41 deg, and an inertia
    # estimate Izz = -0.051 kg.m^2 that no body has: the weights keep the estimated
    # inertias near their scale, r^2 m ~ 0.01 kg.m^2.)
    assert summary["a_true"][0] == pytest.approx(0.3)
    # 0.129 kg is the measured figure (plant at 10x the control rate): +-0.01 kg catches
    # a change of the law, the gain design or the payload map (adapting nothing leaves 0).
    assert summary["a_hat_final"][0] == pytest.approx(0.129, abs=0.01)
    assert abs(summary["a_hat_final"][-1]) < 0.005
    assert max(summary["max_error"]) < 1.2
    assert max(summary["max_error_second_half"]) < 0.35
    with np.load(out / "log.npz") as data:
        assert data["q"].shape[1] == 2


def _replay_case_study(monkeypatch, results):
    """Make ``case-study`` return ``results`` (the session's run); return the configs seen.

    The command's job is wiring (options -> CaseStudyConfig, progress lines, table, files);
    the runs themselves are tested in test_case_study_runs.py.
    """
    import regressor_ctrl.case_study as cs

    seen = []

    def replay(config, *, callback_factory=None, on_run=None, scenarios=None):
        seen.append(config)
        for runs in results.runs.values():
            for run in runs.values():
                if on_run is not None:
                    on_run(run)
        return results

    monkeypatch.setattr(cs, "run_case_study", replay)
    return seen


def test_case_study_command_prints_table_and_writes_results_json(
    capsys, tmp_path, monkeypatch, case_study_closed_form
):
    seen = _replay_case_study(monkeypatch, case_study_closed_form)
    assert (
        main(["case-study", "--plant", "closed-form", "--out", str(tmp_path), "--quiet"]) == 0
    )
    (config,) = seen
    assert config.plant == "closed_form" and config.seed == 0
    assert config.imperfections is not None and config.imperfections.torque_limit == 9.0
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


def test_case_study_options_reach_the_config(capsys, monkeypatch, case_study_closed_form):
    seen = _replay_case_study(monkeypatch, case_study_closed_form)
    argv = ["case-study", "--ideal", "--seed", "3", "--load-mass", "0.4", "--quiet"]
    assert main(argv) == 0
    (config,) = seen
    assert config.imperfections is None  # None is the ideal plant, as in simulate
    assert (config.seed, config.load_mass, config.plant) == (3, 0.4, "reduced")
    assert "paper findings" in capsys.readouterr().out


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
        if mine and b"regressor_ctrl.viz._meshcat_server" in cmd:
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
        assert _meshcat_children() == [viewer.server_pid]
    assert _meshcat_children() == []


def test_viz_host_the_viewer_cannot_listen_on_is_a_one_line_error(capsys):
    pytest.importorskip("meshcat")
    argv = ["simulate", str(MIT_ARM_URDF), "--controller", "pd", "--kp", "40", "--kd", "2",
            "--duration", "0.1", "--viz", "--viz-host", "192.0.2.77"]  # fmt: skip
    assert main(argv) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert err[-1].startswith("regressor-ctrl: error: the viewer cannot listen on host")
    assert "Traceback" not in "".join(err)
    assert "--viz-host" in _subparsers(build_parser())["case-study"].format_help()


def mit_arm_model():

    return ClosedChainModel.from_urdf(MIT_ARM_URDF)


def test_simulate_panda_with_an_unknown_payload_estimates_its_mass(capsys, tmp_path):
    # The command of the README: 1 kg on the hand, adaptive on its 10 parameters, 3 s.
    # Measured with the default gains (rate-limited Gamma, K_D = 2 lambda H_hat(q)): mass
    # estimate 0.938 kg at the end, max error 1.86 deg (joint 7), 0.85 deg over the
    # second half, final error 0.24 deg (with the former constant K_D = 2 lambda H(q0):
    # 1.0015 kg, 1.47, 1.19, 0.043 deg: the stiffer feedback leaves a smaller s to adapt
    # from, so the mass converges more slowly on this short run).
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
    assert summary["a_hat_final"][0] == pytest.approx(0.938, abs=0.01)
    assert max(summary["max_error"]) < 2.0
    assert max(summary["max_error_second_half"]) < 1.0
    assert max(summary["final_error"]) < 0.3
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


def test_a_diverging_run_is_a_one_line_error_whose_first_suggestion_works(capsys):
    # 20 deg in 0.05 s on the UR5 with the adaptation-rate cap lifted (1e9/s): the
    # sampled adaptation blows up (measured t = 0.0126 s); the first suggestion, the
    # default cap, runs (it is SHORT_RUNS["ur5 0.1 s"]).
    argv = ["simulate", "ur5", "--duration", "0.1", "--no-progress"]
    line = _error_after_warnings(capsys, [*argv, "--gamma-max-rate", "1e9"])
    assert "simulation diverged at t = 0.012" in line  # 0.0125-0.0126 s (plant step)
    assert "try --gamma-max-rate 20 (the default 2 lambda; now 1e+09/s)" in line
    assert main([*argv, "--gamma-max-rate", "20"]) == 0
    # PD with a stiff K_P = 1e6 I on the Panda (diverges at t = 0.005 s on the wrist):
    # the first suggestion is the designed default, which runs.
    argv = ["simulate", "panda", "--duration", "0.2", "--controller", "pd", "--no-progress"]
    line = _one_line_error(capsys, [*argv, "--kp", "1e6"], 1)
    assert "simulation diverged" in line and "--gamma0" not in line
    assert "try without --kd/--kp" in line
    assert main(argv) == 0
    # Defaults that the control rate cannot take (lambda = 400 at 500 Hz on the light
    # wrist: T * 3 lambda = 2.4, measured divergence at t = 0.0382 s): a warning before
    # the run, then the suggestion of a 4x rate, which runs (max error < 1e-3 deg).
    light = ["simulate", str(DATA / "light_wrist_arm.urdf"), "--duration", "0.5",
             "--lambda", "400", "--no-progress"]  # fmt: skip
    assert main(light) == 1
    err = capsys.readouterr().err.splitlines()
    assert err[0].startswith("regressor-ctrl: warning: --control-rate 500 Hz is below")
    assert "try --control-rate 2000 (now 500 Hz)" in err[1] and len(err) == 2
    assert main([*light, "--control-rate", "2000"]) == 0


def test_a_run_above_the_size_caps_names_the_flag_that_raises_them_and_it_works(capsys):
    # 2 s at 500 Hz on the double pendulum (PD): 1001 rows of 152 bytes = 152 kB
    # (1.42e-4 GiB) against a cap of 1e-4 GiB; the message's flag (rounded up to two
    # digits) lets the same run through.
    argv = ["simulate", "double_pendulum", "--controller", "pd", "--no-progress"]
    line = _one_line_error(capsys, [*argv, "--max-log-gib", "1e-4"], 1)
    assert "the log of this run would take 152 kB" in line
    assert line.endswith("raise the limit with --max-log-gib 0.00015"), line
    assert "RunLimits" not in line
    assert main([*argv, "--max-log-gib", "0.00015"]) == 0
    # 0.5 s at an 8 kHz plant rate: 250 control periods of 16 RK4 steps = 4000 steps
    fast = [*argv, "--duration", "0.5", "--plant-rate", "8000"]
    line = _one_line_error(capsys, [*fast, "--max-plant-steps", "1000"], 1)
    assert "this run would take 4e+03 RK4 steps of the plant" in line
    assert "lower --plant-rate or shorten the run" in line
    assert line.endswith("raise the limit with --max-plant-steps 4e+03"), line
    assert main([*fast, "--max-plant-steps", "4e3"]) == 0


@pytest.mark.parametrize("flag", ["--max-log-gib", "--max-plant-steps"])
@pytest.mark.parametrize("bad", ["0", "-1", "nan", "inf", "2GB"])
def test_the_size_caps_must_be_positive_numbers(capsys, flag, bad):
    line = _one_line_error(capsys, ["simulate", "double_pendulum", flag, bad], 2)
    assert f"argument {flag}:" in line


def test_the_plant_step_cap_is_refused_with_the_mujoco_plant(capsys):
    argv = ["simulate", "double_pendulum", "--plant", "mujoco", "--max-plant-steps", "1e3"]
    line = _one_line_error(capsys, argv, 1)
    assert "--max-plant-steps caps the built-in plant's RK4 steps" in line


def test_simulate_stiction_holds_the_joints_still_within_the_break_away_torque(
    capsys, monkeypatch
):
    # PD on the MIT arm's URDF (no gravity in its plane), 2 s quintic: with the
    # case-study's break-away level the joints end stuck, exactly still, with the PD
    # torque inside +-0.075 N.m (measured final errors 0.386 / 0.749 deg, torques
    # -0.0748 / -0.0376 N.m); without it they settle to 0.001 / 0.002 deg.
    import regressor_ctrl.simulation as simulation

    logs, run = [], simulation.simulate

    def record(*args, **kwargs):  # the command's log, without writing figures
        logs.append(run(*args, **kwargs))
        return logs[-1]

    monkeypatch.setattr(simulation, "simulate", record)
    argv = ["simulate", str(MIT_ARM_URDF), "--controller", "pd", "--no-progress"]
    assert main([*argv, "--stiction", "0.075"]) == 0
    assert "plant friction: stick-slip, break-away 0.075 N.m, Coulomb 0.05 N.m" in (
        capsys.readouterr().out
    )
    v, tau, e = logs[0].v, logs[0].tau_applied, logs[0].q - logs[0].q_d
    assert np.all(v[-100:] == 0.0)  # the last 0.2 s: stuck, held bit for bit
    assert np.all(np.abs(tau[-100:]) <= 0.075)
    assert np.all(np.rad2deg(np.abs(e[-1])) > 0.3)  # stopped short
    # the same friction as case-study --stiction (Imperfections.mit_arm(stiction=True))
    from regressor_ctrl.cli import _stiction
    from regressor_ctrl.simulation import Imperfections

    preset = Imperfections.mit_arm(stiction=True)
    fields = _stiction(build_parser().parse_args([*argv, "--stiction", "0.075"]))
    for name in ("static_friction", "coulomb", "stribeck_velocity"):
        assert fields[name] == pytest.approx(getattr(preset, name), rel=1e-15), name


def test_simulate_stiction_is_refused_with_the_mujoco_plant(capsys):
    argv = ["simulate", "double_pendulum", "--plant", "mujoco", "--stiction", "0.1"]
    line = _one_line_error(capsys, argv, 1)
    assert "--stiction is the built-in plant's stick-slip friction" in line
    assert "--frictionloss" in line
    line = _one_line_error(capsys, ["simulate", "double_pendulum", "--stiction", "-1"], 2)
    assert "argument --stiction: must be a positive finite number, got -1.0" in line


def test_a_pd_run_that_lost_the_motion_is_told_to_stiffen_not_to_sample_faster(capsys):
    # talos_arm with the README table's payload (1.89 kg on the gripper), PD, 1.5 s:
    # PD holds no gravity, the arm sags ~190 deg from the motion, where its gains from
    # H(q0) put the fastest mode of H(q)^-1 K_D at 1.45e3/s (20/s at the start), above
    # the 1000/s a 500 Hz loop holds: measured divergence at t = 1.064 s. A 4x control
    # rate completes with ~175 deg errors (the old first suggestion); the new first
    # suggestion, lambda 40, completes with 17.9 deg at most (sag ~ 1/lambda^2).
    argv = ["simulate", "talos_arm", "--controller", "pd", "--payload-link",
            "gripper_left_motor_double_link", "--payload-mass", "1.89", "--duration",
            "1.5", "--no-progress"]  # fmt: skip
    line = _one_line_error(capsys, argv, 1)
    assert "simulation diverged at t = 1.06" in line
    assert "PD does not compensate gravity or the payload: the arm was 1" in line
    assert "deg off the desired motion" in line
    mode = r"there the fastest mode of H\(q\)\^-1 K_D is 1\.\d+e\+03/s, 20/s at the start"
    assert re.search(mode, line), line  # 1.45e+03/s measured
    assert "try --lambda 40 (a stiffer loop" in line
    assert "else --controller adaptive (it learns the payload) or computed-torque" in line
    assert "--control-rate" not in line
    assert main([*argv, "--lambda", "40"]) == 0
    assert "max |e| (deg)             [3.566, 4.040, 1.464, 17.904," in (
        capsys.readouterr().out
    )
    # an adaptive run whose sampled adaptation diverged (the UR5's 20 deg in 0.05 s with
    # the rate cap lifted, measured t = 0.0126 s) keeps the sampled-loop diagnosis
    argv = ["simulate", "ur5", "--duration", "0.1", "--no-progress", "--gamma-max-rate", "1e9"]
    line = _error_after_warnings(capsys, argv)
    assert "the sampled loop is unstable: try --gamma-max-rate 20" in line
    assert "PD does not" not in line and "--lambda" not in line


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
    assert not any(key.endswith("_deg") for key in summary)  # no "deg" key holds mm
    from regressor_ctrl.simulation import SimulationLog

    assert SimulationLog.load(out / "log.npz").error_units == ["deg", "mm"]
    with np.load(out / "log.npz") as data:
        q_d, q = data["q_d"], data["q"]
    # --amplitude 30: +30 deg on the revolute joint, -30 mm on the prismatic one
    np.testing.assert_allclose(q_d[-1] - q_d[0], [np.deg2rad(30.0), -0.030], atol=1e-12)
    err = q - q_d
    np.testing.assert_allclose(
        summary["max_error"],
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


# Short fast motions that diverged with a plain scalar Gamma = 1 on base parameters of
# very different scales (Euler update at 500 Hz) although the estimates start at the
# exact nominal values: measured t = 0.045, 0.0085, 0.0485, 0.0105 s. The gravity columns
# of the heavy links make M's largest eigenvalues ~100 (1/s with Gamma = 1); the rate cap
# (2 lambda = 20/s) and Gamma_0's weights (1, r^2, r^4 for masses, first moments,
# inertias) make them run. Measured max error (deg); the base parameters move from their
# exact start by 0.13, 1.6, 0.05, 2.0 % (relative norm; the sampling bias the law adapts
# to: the zero-order hold's lag, which computed torque with exact parameters leaves as
# tracking error).
SHORT_RUNS = {
    "panda 0.5 s": ["panda", "--duration", "0.5"],  # 0.31 deg
    "ur5 0.1 s": ["ur5", "--duration", "0.1"],  # 0.61 deg
    "double_pendulum 0.5 s": ["double_pendulum", "--duration", "0.5"],  # 0.18 deg
    "mit_arm.urdf 0.1 s": [str(MIT_ARM_URDF), "--duration", "0.1"],  # 0.53 deg
}


@pytest.mark.parametrize("name", list(SHORT_RUNS))
def test_short_fast_runs_with_the_default_gamma_do_not_diverge(capsys, tmp_path, name):
    argv = ["simulate", *SHORT_RUNS[name], "--no-progress", "--out", str(tmp_path)]
    assert main(argv) == 0
    assert "Gamma = (M / 20 + Gamma_0^-1)^-1, Gamma_0 = 1 diag(1, r^2, r^4)" in (
        capsys.readouterr().out
    )
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert max(summary["max_error"]) < 0.65  # a 20 deg move in 0.05..0.25 s
    a, a0 = np.array(summary["a_hat_final"]), np.array(summary["a_true"])
    assert np.abs(a - a0).max() > 0  # it adapts ...
    assert np.linalg.norm(a - a0) < 0.1 * np.linalg.norm(a0)  # ... without drifting off


def test_without_the_rate_cap_the_short_ur5_run_diverges(capsys):
    # The same command with the cap lifted: measured divergence at t = 0.0126 s on the
    # wrist (the Panda's 0.5 s run now survives it: 0.30 deg, Gamma_0's weights alone
    # slow its inertias enough). This is what the cap fixes.
    argv = ["simulate", "ur5", "--duration", "0.1", "--gamma-max-rate", "1e9"]
    line = _error_after_warnings(capsys, argv)
    assert "simulation diverged at t = 0.012" in line  # 0.0125-0.0126 s (plant step)


@pytest.mark.parametrize(
    ("robot", "link", "mass", "final"),
    [("panda", "panda_hand", 0.972, 0.15), ("ur5", "wrist_3_link", 0.986, 0.05)],
)
def test_four_second_payload_runs_estimate_the_mass(
    capsys, tmp_path, robot, link, mass, final
):
    # 1 kg unknown payload, a_hat(0) = 0, default gains. Measured: mass 0.9722 kg (panda)
    # and 0.9865 kg (ur5) at 4 s; max error 1.49 / 1.47 deg, second half 0.59 / 0.18
    # deg, final 0.106 / 0.026 deg (with the former constant K_D = 2 lambda H(q0):
    # 1.0007 / 0.9937 kg, 1.48 / 1.57, 0.70 / 0.22, 0.0019 / 0.017 deg).
    argv = ["simulate", robot, "--payload-link", link, "--duration", "4", "--no-progress",
            "--out", str(tmp_path)]  # fmt: skip
    assert main(argv) == 0
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["a_hat_final"][0] == pytest.approx(mass, abs=0.01)
    assert max(summary["max_error"]) < 2.0
    assert max(summary["max_error_second_half"]) < 1.0
    assert max(summary["final_error"]) < final


PD_QUICK = ["simulate", str(MIT_ARM_URDF), "--controller", "pd", "--kp", "40", "--kd",
            "2", "--duration", "0.1", "--control-rate", "200"]  # fmt: skip


def test_simulate_draws_the_progress_bar_on_stderr_with_progress_after_0(capsys):
    # With no delay the bar is drawn on stderr and completed; --no-progress draws none.
    # (The delay itself is tested with an injected clock in test_workflow.py: a test of
    # "a short run prints no bar" here would depend on the machine's speed.)
    assert main([*PD_QUICK, "--progress-after", "0"]) == 0
    captured = capsys.readouterr()
    assert "t = 0.00 / 0.10 s" in captured.err
    assert captured.err.rstrip("\n").endswith("100.0%  t = 0.10 / 0.10 s")
    assert "%" not in captured.out  # the bar stays off stdout
    assert main([*PD_QUICK, "--progress-after", "0", "--no-progress"]) == 0
    assert "%" not in capsys.readouterr().err


class _Timeout(BaseException):
    """Raised by SIGALRM in a test (a BaseException: main() does not catch it)."""


@pytest.mark.skipif(not Path("/proc").is_dir(), reason="needs /proc to list processes")
def test_case_study_viz_shows_every_run_and_stops_the_viewer(capsys, monkeypatch):
    # Through the real command: the viewer starts without a browser (its address on
    # stderr), every run is drawn (no real-time pacing), and the server is stopped at the
    # end (stdin is not a tty: no prompt). SIGALRM bounds the test at 120 s; the viewer is
    # stopped however main() ends. The runs are the library's (the full case study is
    # tested once per session): only the two large-load scenarios are simulated here,
    # which keeps the warm scenario's reuse of the large-load PD run in view.
    pytest.importorskip("meshcat")
    import functools
    import signal
    import webbrowser

    import regressor_ctrl.case_study as cs

    opened = []
    monkeypatch.setattr(webbrowser, "open", lambda *a, **k: opened.append(a) or True)
    monkeypatch.setattr(
        cs,
        "run_case_study",
        functools.partial(cs.run_case_study, scenarios=["large_load_warm"]),
    )

    def on_alarm(signum, frame):
        raise _Timeout

    previous = signal.signal(signal.SIGALRM, on_alarm)
    signal.alarm(120)
    try:
        argv = ["case-study", "--plant", "closed-form", "--viz", "--no-realtime"]
        assert main(argv) == 0
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, previous)
        leftover = _meshcat_children()
        for pid in leftover:  # never leave a server behind, even on failure
            os.kill(pid, signal.SIGKILL)
    captured = capsys.readouterr()
    assert leftover == []
    assert opened == []  # no browser: the address is printed instead
    assert captured.err.count("Meshcat viewer: http://") == 1
    lines = [ln.split() for ln in captured.err.splitlines()]
    shown = [(w[1], w[3]) for w in lines if w[:1] == ["showing"]]
    done = [(w[0], w[1]) for w in lines if w[2:3] == ["done"]]
    # every simulated run was drawn: 5 of the 6 (the warm scenario reuses the large-load
    # PD run, reported done but not simulated again)
    assert len(done) == 6 and len(shown) == 5
    assert shown == [run for run in done if run != ("large_load_warm", "pd")]
    assert {sc for sc, _ in shown} == {"large_load", "large_load_warm"}
    assert "large_load_warm" in captured.out and "paper findings" in captured.out


def test_a_free_flying_arm_is_refused_with_the_fixed_base_hint_and_runs_with_it(capsys):
    # example-robot-data declares so100 (a fixed-base 6-DoF hobby arm) free-flying
    line = _one_line_error(capsys, ["simulate", "so100", "--duration", "0.05"], 1)
    assert "'root_joint' (free-flyer)" in line and "--fixed-base" in line
    argv = ["simulate", "so100", "--fixed-base", "--controller", "computed-torque"]
    assert main([*argv, "--duration", "0.05", "--no-progress"]) == 0
    assert "robot: so100 (6 DoF)" in capsys.readouterr().out


def test_a_robot_with_continuous_joints_runs_in_angles(capsys):
    # kinova: 3 of its 6 joints are continuous; q is 6 angles, no (cos, sin) pairs
    argv = ["simulate", "kinova", "--controller", "computed-torque", "--duration", "0.05"]
    assert main([*argv, "--no-progress"]) == 0
    out = capsys.readouterr().out
    assert "robot: kinova (6 DoF)" in out
    assert len(out.split("max |e| (deg)")[1].split("\n")[0].split(",")) == 6


def test_mimic_errors_speak_command_line(capsys):
    # a follower locked alone: the fix names the leader in --locked-joints syntax
    argv = ["simulate", "panda", "--locked-joints", "panda_finger_joint2"]
    line = _one_line_error(capsys, argv, 1)
    assert "'panda_finger_joint2' mimics 'panda_finger_joint1'" in line
    assert line.endswith("--locked-joints panda_finger_joint1")
    assert "locked_joints=" not in line and "[" not in line
    # a <mimic> naming no joint of the file: every follower listed in one line
    line = _one_line_error(capsys, ["simulate", "alex_psyonic_hands"], 1)
    assert line.count("_q2") >= 16 and "--locked-joints Left_index_q2 " in line
    assert "locked_joints=" not in line


def test_case_study_mujoco_options_reach_the_config(
    capsys, monkeypatch, case_study_closed_form
):
    seen = _replay_case_study(monkeypatch, case_study_closed_form)
    argv = ["case-study", "--plant", "mujoco", "--frictionloss", "0.05", "--quiet"]
    assert main(argv) == 0
    (config,) = seen
    assert (config.plant, config.frictionloss) == ("mujoco", 0.05)
    capsys.readouterr()
    line = _one_line_error(capsys, ["case-study", "--frictionloss", "0.05"], 1)
    assert "needs plant='mujoco'" in line


def test_case_study_stiction_option_reaches_the_config(
    capsys, monkeypatch, case_study_closed_form
):
    seen = _replay_case_study(monkeypatch, case_study_closed_form)
    assert main(["case-study", "--plant", "closed-form", "--stiction", "--quiet"]) == 0
    (config,) = seen
    assert config.stiction and config.plant_imperfections.static_friction == 0.075
    capsys.readouterr()
    line = _one_line_error(capsys, ["case-study", "--stiction", "--plant", "mujoco"], 1)
    assert "use frictionloss" in line
    line = _one_line_error(capsys, ["case-study", "--stiction", "--ideal"], 1)
    assert "ideal" in line


def test_simulate_on_mujoco_with_matched_physics_gives_the_builtin_run(capsys):
    # the UR5 with a 1 kg payload (welded in MuJoCo; add_payload for the built-in plant),
    # adaptive on the payload, 0.3 s: the two plants differ by round-off (1e-14 rad,
    # tests/test_simulation_mujoco_plant.py), so the printed summaries are the same
    pytest.importorskip("mujoco", reason="the MuJoCo plant needs the `mujoco` extra")
    common = ["simulate", "ur5", "--payload-link", "wrist_3_link", "--duration", "0.3",
              "--no-progress"]  # fmt: skip
    outputs = []
    for extra in ([], ["--plant", "mujoco"]):
        assert main([*common, *extra]) == 0
        outputs.append(capsys.readouterr().out.splitlines())
    builtin, mujoco = outputs
    assert (
        "plant: MujocoPlant('ur5_robot.urdf', joints=6, RK4 at 0.0001 s); unmodelled: "
        "payload welded to 'wrist_3_link'"
    ) in mujoco
    assert not any(ln.startswith("plant:") for ln in builtin)
    # everything after the set-up lines: errors, torques, the estimates and true values
    results = builtin[builtin.index(next(ln for ln in builtin if "max |e|" in ln)) :]
    assert len(results) >= 15
    assert results == mujoco[-len(results) :]


def test_simulate_on_mujoco_with_unmodelled_dynamics(capsys):
    pytest.importorskip("mujoco", reason="the MuJoCo plant needs the `mujoco` extra")
    argv = ["simulate", "ur5", "--plant", "mujoco", "--damping", "0.5", "--armature",
            "0.05", "--frictionloss", "0.2", "--floor", "-1", "--duration", "0.2",
            "--no-progress"]  # fmt: skip
    assert main(argv) == 0
    out = capsys.readouterr().out
    assert (
        "unmodelled: damping 0.5 N.m.s/rad, armature 0.05 kg.m^2, friction loss 0.2 N.m, "
        "floor at z = -1 m"
    ) in out


def test_mujoco_options_without_the_mujoco_plant_and_a_missing_package_are_one_line_errors(
    capsys, monkeypatch
):
    line = _one_line_error(capsys, ["simulate", "ur5", "--damping", "1"], 1)
    assert "--damping" in line and "--plant mujoco" in line
    argv = ["simulate", "ur5", "--plant", "mujoco", "--plant-rate", "5000"]
    assert "--mujoco-timestep" in _one_line_error(capsys, argv, 1)
    monkeypatch.setitem(sys.modules, "mujoco", None)  # as if it were not installed
    line = _one_line_error(capsys, ["simulate", "ur5", "--plant", "mujoco"], 1)
    assert line.endswith("pip install 'regressor_ctrl[mujoco]'")


def test_an_mjcf_robot_runs_on_both_plants(capsys):
    # tests/data/three_link_arm.xml: RobotModel.from_mjcf for the controller, MuJoCo
    # compiling the same file as the plant; matched physics gives the same summary
    arm = str(Path(__file__).parent / "data" / "three_link_arm.xml")
    pytest.importorskip("mujoco", reason="the MuJoCo plant needs the `mujoco` extra")
    outputs = []
    for extra in ([], ["--plant", "mujoco"]):
        assert main(["simulate", arm, "--duration", "0.2", "--no-progress", *extra]) == 0
        outputs.append(capsys.readouterr().out.splitlines())
    builtin, mujoco = outputs
    assert builtin[0].startswith("robot: three_link_arm (3 DoF)")
    results = builtin[builtin.index(next(ln for ln in builtin if "max |e|" in ln)) :]
    assert results == mujoco[-len(results) :]


# --- --law (issue 12) --------------------------------------------------------------------
@pytest.mark.parametrize(
    ("law", "label"),
    [("composite", "composite adaptive (momentum prediction, BGF gain)"),
     ("natural", "natural (log-det) adaptive on all 20 parameters")],
)  # fmt: skip
def test_simulate_law_option_builds_the_law(capsys, law, label):
    argv = ["simulate", "double_pendulum", "--duration", "0.1", "--law", law]
    assert main([*argv, "--no-progress"]) == 0
    out = capsys.readouterr().out
    assert label in out and "max |e| (deg)" in out


def test_simulate_natural_on_a_payload_uses_the_carrying_body_as_prior(capsys):
    argv = ["simulate", "panda", "--payload-link", "panda_link7", "--duration", "0.05"]
    assert main([*argv, "--law", "natural", "--no-progress"]) == 0
    assert "prior: the carrying body's own 10-vector" in capsys.readouterr().out


@pytest.mark.parametrize(
    ("extra", "needle"),
    [(["--law", "natural", "--physical"], "--physical is the projection of the tracking law"),
     (["--law", "composite", "--controller", "pd"], "use it with --controller adaptive")],
)  # fmt: skip
def test_simulate_law_conflicts_are_one_line_errors(capsys, extra, needle):
    line = _one_line_error(capsys, ["simulate", "double_pendulum", *extra], 1)
    assert needle in line


def test_case_study_rejects_an_unknown_law(capsys):
    line = _one_line_error(capsys, ["case-study", "--law", "gradient"], 2)
    assert "invalid choice: 'gradient'" in line


def test_base_parameter_tolerance_is_an_option(capsys, tmp_path):
    # tests/data/rounded_arm.urdf (pi/2 written 1.570796325): 22 base parameters at the
    # default tolerance, as for exact geometry; --base-rtol 1e-8 counts the direction
    # the rounding opened (23)
    from pathlib import Path

    urdf = str(Path(__file__).parent / "data" / "rounded_arm.urdf")
    argv = ["simulate", urdf, "--controller", "adaptive", "--duration", "0.05"]
    assert main([*argv, "--no-progress"]) == 0
    assert "the 22 base parameters" in capsys.readouterr().out
    assert main([*argv, "--no-progress", "--base-rtol", "1e-8"]) == 0
    assert "the 23 base parameters" in capsys.readouterr().out
    _one_line_error(capsys, [*argv, "--base-rtol", "1.5"], 2)


def test_warnings_are_printed_as_one_line(capsys, monkeypatch):
    import warnings

    from regressor_ctrl import cli
    from regressor_ctrl.exceptions import MissingMeshWarning

    def command(args):
        warning = MissingMeshWarning("2 of 7 mesh files not found: 'a.stl' (l1)")
        warnings.warn(warning, stacklevel=2)
        return 0

    monkeypatch.setattr(cli, "_cmd_simulate", command)
    assert main(["simulate", "panda"]) == 0
    err = capsys.readouterr().err
    assert err == "regressor-ctrl: warning: 2 of 7 mesh files not found: 'a.stl' (l1)\n"


def test_a_urdf_without_masses_is_refused_in_one_line_and_runs_as_structure(capsys, tmp_path):
    massless = str(DATA / "massless_arm.urdf")
    assert main(["simulate", massless, "--duration", "0.1"]) == 1
    err = capsys.readouterr().err.splitlines()
    assert len(err) == 2
    assert err[0].startswith(
        f"regressor-ctrl: warning: {massless}: 3 moving bodies have no mass (no <inertial>)"
    )
    assert err[1].startswith(
        f"regressor-ctrl: error: cannot simulate {massless}: its mass matrix is singular "
        "(bodies without mass or inertial data: upper, forearm, wrist); give those links "
        "<inertial> data, or simulate the true robot with --plant-urdf FILE"
    )
    assert "sensor" not in err[1] and "gain" not in err[1]
    # the payload run of such a file: the same refusal, naming the bodies still without
    # mass (the payload gives the wrist one), not "body 1 would get mass 0.0" (the
    # Motoman GP7 and ABB CRB 15000 vendor files met that one)
    argv = ["simulate", massless, "--payload-link", "wrist", "--duration", "0.1"]
    assert main(argv) == 1
    err = capsys.readouterr().err.splitlines()
    assert err[1].startswith(
        f"regressor-ctrl: error: cannot simulate {massless}: its mass matrix is singular "
        "(bodies without mass or inertial data: upper, forearm)"
    )
    # As the controller's structure on the true arm: every body's 30 parameters from 0.
    # Measured max errors 0.63, 4.93, 2.84 deg, final 0.008, 0.070, 0.063 deg (the base
    # parameters from 0, the default: 1.88, 10.3, 3.26 deg, final 0.016, 6.3, 1.55 deg).
    light = str(DATA / "light_wrist_arm.urdf")
    argv = ["simulate", massless, "--plant-urdf", light, "--adapt", "all", "--duration",
            "1", "--no-progress", "--out", str(tmp_path)]  # fmt: skip
    assert main(argv) == 0
    out = capsys.readouterr().out
    assert "the 30 parameters of every body (from 0)" in out
    assert "K_D and K_P scaled by the plant's H(q0)" in out
    summary = json.loads((tmp_path / "summary.json").read_text())
    np.testing.assert_allclose(summary["max_error"], [0.632, 4.934, 2.835], rtol=0.01)
    assert max(summary["final_error"]) < 0.1
    line = _error_after_warnings(
        capsys, [*argv[:2], "--plant-urdf", str(DATA / "continuous_arm.urdf")]
    )
    assert "the plant must have the same joints" in line


def test_the_header_names_the_robot_its_file_holds(capsys, monkeypatch, tmp_path):
    # A loader of our own: the name "arm3" points at a file whose robot is "arm5".
    import example_robot_data as erd

    text = (DATA / "light_wrist_arm.urdf").read_text()
    (tmp_path / "arm5_robot.urdf").write_text(text.replace('"light_wrist_arm"', '"arm5"'))

    class WrongFileLoader:
        path, urdf_subpath, urdf_filename = "", "", "arm5_robot.urdf"
        model_path, free_flyer = str(tmp_path), False

    monkeypatch.setitem(erd.ROBOTS, "arm3", WrongFileLoader)
    argv = ["simulate", "arm3", "--controller", "pd", "--duration", "0.02", "--no-progress"]
    assert main(argv) == 0
    captured = capsys.readouterr()
    warning = captured.err.splitlines()
    assert len(warning) == 1 and warning[0].startswith(
        f"regressor-ctrl: warning: robot name 'arm3' loaded {tmp_path / 'arm5_robot.urdf'}"
    )
    assert captured.out.startswith(
        "robot: arm3 (3 DoF), loaded: URDF robot 'arm5' from arm5_robot.urdf, controller:"
    )


# --- robust adaptation and run diagnostics (issue 9) --------------------------------------
def test_simulate_prints_one_line_per_diagnostic_and_adaptation_is_an_option(capsys):
    # A 0.05 N.m limit on the double pendulum, 1 s: measured, the torque limit is active
    # in 82.0 % (plain) and 81.8 % (robust) of the samples; the plain law's estimates wind
    # up to 136x their true scale (first above 10x at 0.57 s), the robust default's do not.
    argv = ["simulate", "double_pendulum", "--torque-limit", "0.05", "--duration", "1"]
    for adaptation in ("plain", "robust"):
        assert main([*argv, "--adaptation", adaptation, "--no-progress"]) == 0
        err = capsys.readouterr().err.splitlines()
        warned = [ln for ln in err if ln.startswith("regressor-ctrl: warning: ")]
        assert warned == err  # nothing else on stderr, one line each, no traceback
        assert any("the torque limit was active in" in ln for ln in warned)
        grew = [ln for ln in warned if "the parameter estimates grew to" in ln]
        assert len(grew) == (adaptation == "plain")
    args = build_parser().parse_args(["case-study", "--adaptation", "plain"])
    assert args.adaptation == "plain"
    assert build_parser().parse_args(["case-study"]).adaptation == "robust"


def test_adaptation_chooses_the_composite_law_options_too(capsys):
    # The same 0.05 N.m limit with --law composite, 0.7 s: measured, the plain law's
    # estimates wind up past 10x their true scale at 0.548 s (13.9x at 0.68 s); the robust
    # default skips the updates of the clipped joints and stays at 3.7x at most.
    argv = ["simulate", "double_pendulum", "--torque-limit", "0.05", "--duration", "0.7",
            "--law", "composite", "--no-progress"]  # fmt: skip
    for adaptation in ("plain", "robust"):
        assert main([*argv, "--adaptation", adaptation]) == 0
        err = capsys.readouterr().err.splitlines()
        assert all(ln.startswith("regressor-ctrl: warning: ") for ln in err)
        grew = [ln for ln in err if "the parameter estimates grew to" in ln]
        assert len(grew) == (adaptation == "plain")
