"""The example scripts run as scripts (short durations) and print what they promise."""

from __future__ import annotations

import json
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def run_example(name: str, *args: str, timeout: float = 180) -> str:
    result = subprocess.run(
        [sys.executable, str(EXAMPLES / name), *args],
        capture_output=True,
        text=True,
        timeout=timeout,
    )
    assert result.returncode == 0, result.stdout + result.stderr
    return result.stdout


def numbers_after(label: str, text: str) -> list[float]:
    line = next(ln for ln in text.splitlines() if label in ln)
    return [
        float(x) for x in re.findall(r"-?\d+\.?\d*(?:e[-+]?\d+)?", line.split(label, 1)[1])
    ]


def test_every_example_has_a_test():
    scripts = {p.name for p in EXAMPLES.glob("*.py")}
    assert scripts == {
        "mit_arm_case_study.py",
        "panda_payload_adaptation.py",
        "cartesian_tracking.py",
        "realtime_loop.py",
        "against_mujoco.py",
    }


def test_mit_arm_case_study_example_reproduces_the_findings(tmp_path):
    # exit status 0 means every finding of the paper holds (see the script)
    out = run_example("mit_arm_case_study.py", "--fast", "--out", str(tmp_path))
    assert "paper findings" in out
    data = json.loads((tmp_path / "results.json").read_text())
    assert all(data["paper_findings"].values())


def test_panda_payload_example_adapts_the_payload(tmp_path):
    out = run_example("panda_payload_adaptation.py", "--duration", "2", "--out", str(tmp_path))
    # measured with 2 s: 21.9x smaller RMS error in the second second, mass 2.033 kg
    (ratio,) = numbers_after("the adaptive error is", out)
    assert ratio > 5.0  # the requirement
    mass = numbers_after("estimated mass", out)[0]
    assert mass == pytest.approx(2.0, rel=0.1)
    assert (tmp_path / "panda_payload_estimates.png").is_file()


def test_cartesian_example_tracks_a_circle_on_the_mit_arm():
    out = run_example("cartesian_tracking.py", "--duration", "1")
    # measured: max error [4.17, 4.71] mm on a 6 cm circle drawn in 1 s from a_hat = 0
    max_mm = numbers_after("max |x - x_d| per axis (mm):", out)
    assert max(max_mm) < 8.0
    final_mm = numbers_after("final |x - x_d| per axis (mm):", out)
    assert max(final_mm) < 0.5


def test_cartesian_example_tracks_a_circle_with_the_panda():
    out = run_example("cartesian_tracking.py", "--robot", "panda", "--duration", "1.5")
    # measured: max [1.45, 2.79, 15.1] mm (the unknown 2 kg payload sags the hand at
    # first), final [0.04, 0.001, 0.27] mm
    max_mm = numbers_after("max |x - x_d| per axis (mm):", out)
    assert max(max_mm) < 25.0
    final_mm = numbers_after("final |x - x_d| per axis (mm):", out)
    assert max(final_mm) < 1.0


def test_realtime_loop_example_stops_a_faulted_run():
    # The robot process sends NaN encoder readings from t = 0.5 s on; the watchdog must trip
    # on them (a generous max-age keeps a loaded machine's scheduling delays from tripping
    # it first) and brake the arm: damping H_ii / 0.05 s, so 1.5 s later it is at rest
    # (measured: 1.1-1.5 rad/s at the fault, < 1e-5 rad/s at the end).
    args = ("--duration", "2", "--fault", "nan", "--fault-at", "0.5", "--max-age", "1.0")
    out = run_example("realtime_loop.py", *args, "--json", timeout=120)
    data = json.loads(out.strip().splitlines()[-1])
    assert data["fault"] == "non_finite_measurement" and data["fault_time"] >= 0.5
    assert data["speed_at_fault"] > 0.1  # the arm was moving
    assert data["final_speed"] < 0.01 * data["speed_at_fault"]
    timing = data["timing"]
    assert timing["count"] == data["steps"] > 0
    assert 0 < timing["p50_us"] <= timing["p99_us"] <= timing["max_us"]
    # the robot process ended by itself (status 0) and is gone
    assert data["child_returncode"] == 0
    with pytest.raises(ProcessLookupError):
        os.kill(data["child_pid"], 0)


def test_against_mujoco_example_compares_the_controllers():
    pytest.importorskip("mujoco", reason="the MuJoCo plant needs the `mujoco` extra")
    out = run_example("against_mujoco.py", "--duration", "1")
    # measured with 1 s (max |e| over the run, deg): PD 25.2, computed torque 23.2,
    # adaptive (payload) 5.2, adaptive (payload + rotors) 2.3; masses 2.43 / 1.97 kg
    errors = {
        name: numbers_after(f"{name}:", out)[0]
        for name in ("PD", "computed torque", "adaptive (payload)")
    }
    rotors = numbers_after("adaptive (payload + rotors):", out)[0]
    assert rotors < errors["adaptive (payload)"] < 0.5 * errors["computed torque"]
    assert errors["computed torque"] < errors["PD"]
    prefix = "adaptive (payload + rotors): payload"
    line = next(ln for ln in out.splitlines() if ln.startswith(prefix))
    assert numbers_after("payload mass", line)[0] == pytest.approx(2.0, rel=0.05)
    assert "armature" in out and "damping" in out
