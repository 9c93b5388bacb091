from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from regressor_ctrl.sweep import SweepSpec, expand, load_spec, run_task, scenarios
from sweep_support import SMALL_SWEEP_SATURATES, small_sweep, turn_slide_sweep

pytestmark = pytest.mark.filterwarnings(SMALL_SWEEP_SATURATES)

CASE_STUDY_TOML = Path(__file__).parents[1] / "examples" / "sweeps" / "case_study.toml"

# sweep row (payload mass, controller) -> case-study run (scenario, controller)
CASE_STUDY_RUNS = {
    (0.0, "pd"): ("no_load", "pd"),
    (0.0, "computed_torque"): ("no_load", "computed_torque"),
    (0.0, "adaptive"): ("no_load", "adaptive"),
    (0.6, "pd"): ("large_load", "pd"),
    (0.6, "computed_torque"): ("large_load", "computed_torque"),
    (0.6, "adaptive"): ("large_load", "adaptive"),
    (0.6, "computed_torque_warm"): ("large_load_warm", "computed_torque"),
    (0.6, "adaptive_warm"): ("large_load_warm", "adaptive"),
}
METRICS = {  # sweep column -> RunResult attribute (both per joint)
    "max_error_motion_deg": "max_error_deg",
    "max_error_after_deg": "max_error_deg_after",
    "final_error_deg": "final_error_deg",
    "rms_error_deg": "rms_error_deg",
    "peak_torque": "peak_torque",
    "saturation": "saturated_fraction",
    "settling_time": "settling_time",
}


def test_case_study_nine_runs_through_the_sweep(case_study_closed_form):
    """The case-study file reproduces the nine runs (closed form) to 1e-12.

    Measured: every metric and every final estimate is bit-identical (difference 0): the
    sweep builds the same plant, controllers, gains and noise seed as the case study. The
    case study's large_load_warm PD run is its large_load one (PD has nothing to warm).
    """
    reference = case_study_closed_form
    spec = load_spec(CASE_STUDY_TOML)
    rows = {(r["payload_mass"], r["controller"]): r for r in map(run_task, expand(spec))}
    assert len(rows) == 10  # 2 payloads x 5 controllers (2 warm no-load runs extra)
    pairs = dict(CASE_STUDY_RUNS)
    pairs[(0.6, "pd", "warm")] = ("large_load_warm", "pd")
    worst = 0.0
    for key, (scenario, controller) in pairs.items():
        row = rows[key[:2]]
        run = reference.runs[scenario][controller]
        assert row["status"] == "ok"
        for column, attr in METRICS.items():
            got = np.array([row[f"{column}_1"], row[f"{column}_2"]])
            worst = max(worst, float(np.max(np.abs(got - getattr(run, attr)))))
        if row["controller_kind"] == "adaptive":
            a_hat = np.array([row[f"a_hat.a{i}"] for i in range(1, 5)])
            a_true = np.array([row[f"a_true.a{i}"] for i in range(1, 5)])
            worst = max(worst, float(np.max(np.abs(a_hat - run.a_hat_final))))
            worst = max(worst, float(np.max(np.abs(a_true - run.a_true))))
    assert worst <= 1e-12
    # the findings read off the sweep rows: adaptive has the smallest max error under load
    load = {c: rows[(0.6, c)]["max_error_deg"] for c in ("pd", "computed_torque", "adaptive")}
    assert min(load, key=load.get) == "adaptive"


def test_controllers_of_a_scenario_share_payload_and_noise():
    spec = SweepSpec.from_dict(small_sweep())
    tasks = expand(spec)
    assert len(tasks) == 12 and [t.run_id for t in tasks] == list(range(12))
    for sc in scenarios(spec):
        mine = [t for t in tasks if t.scenario.scenario_id == sc.scenario_id]
        assert [t.controller.name for t in mine] == ["pd", "ct", "adaptive"]
        assert {t.scenario for t in mine} == {sc}
    seeds = [sc.noise_seed for sc in scenarios(spec)]
    assert seeds[0] == seeds[2] and seeds[1] == seeds[3] and seeds[0] != seeds[1]
    masses = [sc.mass for sc in scenarios(spec)]
    assert masses[0] == masses[1] != masses[2] == masses[3]


def test_same_noise_for_every_controller_of_a_scenario():
    """With the same seed, the tachometer noise sequence is the same whatever the controller.

    Checked through the simulator: a PD and an adaptive run of scenario 0 see velocity
    measurements v_meas - v whose first sample (before any torque acts) is identical.
    """
    from regressor_ctrl.sweep import runs

    spec = SweepSpec.from_dict(small_sweep())
    t_pd, _, t_ad = expand(spec)[:3]
    logs = []
    for task in (t_pd, t_ad):
        traj = spec.trajectories[0].build()
        imp = spec.imperfections[0].build()
        plant, _ = runs._plant(spec, task.scenario)
        q0 = traj(0.0)[0]
        ctrl = runs._build_controller(spec, task.controller, q0)
        logs.append(runs._simulate(spec, task.scenario, plant, ctrl, traj, imp))
    noise = [log.v_meas[0] - log.v[0] for log in logs]
    assert np.array_equal(noise[0], noise[1])
    assert np.all(noise[0] != 0.0)


def test_rows_are_deterministic_and_complete():
    spec = SweepSpec.from_dict(small_sweep())
    task = expand(spec)[2]  # adaptive, scenario 0
    a, b = run_task(task), run_task(task)
    assert a == b or all(
        (x == y) or (isinstance(x, float) and math.isnan(x) and math.isnan(y))
        for x, y in zip(a.values(), b.values(), strict=True)
    )
    assert a["status"] == "ok" and a["diverged"] is False
    for col in (
        "max_error_deg_1",
        "rms_error_deg_2",
        "final_error_deg_1",
        "peak_torque_2",
        "saturation_1",
        "max_error_motion_deg_1",
        "max_error_after_deg_2",
        "a_hat.a1",
        "a_true.a4",
        "estimate_error",
        "payload_com_y",
        "noise_seed",
    ):
        assert col in a
    # a_hat(0) = 0 has error 1 exactly; 11 control steps (0.05 s) take it to 1.012
    # (measured with the sweep's default robust adaptation: one sample clips joint 2 at
    # 9 N.m and skips its row; 0.979 with adaptation = "plain"): the estimates have
    # moved, a short run is far from converged
    assert 0.95 < a["estimate_error"] < 1.05 and a["estimate_error"] != 1.0
    pd = run_task(expand(spec)[0])
    assert math.isnan(pd["estimate_error"]) and "a_hat.a1" not in pd


def test_a_diverged_run_is_a_row():
    """A PD gain of 1e7 N.m/rad makes the plant's RK4 (1 ms) unstable: omega h ~ 10 > 2.8."""
    ctrls = [
        {"name": "stiff", "kind": "pd", "Kp": 1e7, "Kd": 2.0},
        {"name": "wild", "kind": "adaptive", "Lambda": 20.0, "Kd": 2.0, "Gamma": 1e9},
        {
            "name": "warm",
            "kind": "adaptive",
            "Lambda": 20.0,
            "Kd": 2.0,
            "Gamma": 0.2,
            "warm_from": "wild",
        },
    ]
    spec = SweepSpec.from_dict(
        small_sweep(
            controllers=ctrls, seeds={"values": [0]}, imperfections={"preset": "ideal"}
        )
    )
    stiff, wild, warm = (run_task(t) for t in expand(spec)[:3])
    assert stiff["status"] == "diverged" and stiff["diverged"] is True
    assert 0.0 < stiff["diverged_time"] <= 0.05
    assert "diverged" in stiff["message"]
    assert math.isnan(stiff["max_error_deg"]) and math.isnan(stiff["peak_torque_1"])
    assert wild["status"] == "diverged"
    assert warm["status"] == "failed" and "warm-start source 'wild'" in warm["message"]
    assert math.isnan(warm["estimate_error"])


def test_urdf_robot_with_payload_parameters(tmp_path, planar_arm_urdf):
    """A URDF robot: the adaptive controller estimates the payload's 10 parameters."""
    (tmp_path / "arm.urdf").write_text(planar_arm_urdf, encoding="utf-8")
    data = {
        "duration": 0.05,
        "robot": {"urdf": str(tmp_path / "arm.urdf")},
        "payload": {
            "link": "tip",
            "mass": 0.5,
            "com": [0.02, 0.0, 0.01],
            "inertia": [1e-4, 2e-4, 3e-4],
        },
        "trajectory": {
            "kind": "sinusoid",
            "amplitude_deg": [10.0, 10.0],
            "frequency_hz": 0.5,
            "offset_deg": [0.0, 30.0],
        },
        "controllers": [
            {"kind": "computed_torque", "Lambda": 10.0, "Kd": 5.0},
            {"kind": "adaptive", "Lambda": 10.0, "Kd": 5.0, "Gamma": 1.0},
        ],
    }
    spec = SweepSpec.from_dict(data)
    ct, ad = (run_task(t) for t in expand(spec))
    assert ct["status"] == ad["status"] == "ok"
    # a_true of the payload parameterisation: [m, m c, inertia about the tip frame]
    assert ad["a_true.payload@tip.m"] == pytest.approx(0.5, abs=1e-12)
    mc = [ad[f"a_true.payload@tip.mc{x}"] for x in "xyz"]
    assert mc == pytest.approx([0.01, 0.0, 0.005], abs=1e-12)
    assert ad["payload_ixx"] == 1e-4 and ad["payload_izz"] == 3e-4


def test_a_prismatic_joint_is_reported_in_mm():
    """Revolute + prismatic robot: joint 1's columns in deg, joint 2's in mm, from the log.

    Checked independently of the sweep's code: the same run simulated directly, its error
    q - q_d converted by hand (rad2deg for the turn, x 1e3 for the slide). The quintic's
    ``q_end_deg = [10, 20]`` is 10 deg and 20 mm (0.020 m) at the plant.
    """
    from regressor_ctrl.sweep import runs

    spec = SweepSpec.from_dict(turn_slide_sweep())
    runs.check_spec(spec)  # no longer refused
    linear = runs._linear(spec.robot)
    assert linear.tolist() == [False, True]
    traj = spec.trajectories[0].build(linear)
    np.testing.assert_allclose(traj(0.04)[0], [np.deg2rad(10.0), 0.020], atol=1e-15)
    task = expand(spec)[1]  # adaptive, scenario 0
    row = run_task(task)
    assert row["status"] == "ok"
    assert "max_error_deg_2" not in row and "max_error_mm_1" not in row
    plant, _ = runs._plant(spec, task.scenario)
    ctrl = runs._build_controller(spec, task.controller, traj(0.0)[0])
    log = runs._simulate(spec, task.scenario, plant, ctrl, traj, spec.imperfections[0].build())
    assert log.error_units == ["deg", "mm"]
    e = np.asarray(log.q) - np.asarray(log.q_d)
    e_disp = np.column_stack([np.rad2deg(e[:, 0]), 1e3 * e[:, 1]])
    expected = {
        "max_error_deg_1": np.abs(e_disp[:, 0]).max(),
        "max_error_mm_2": np.abs(e_disp[:, 1]).max(),
        "rms_error_deg_1": np.sqrt(np.mean(e_disp[:, 0] ** 2)),
        "rms_error_mm_2": np.sqrt(np.mean(e_disp[:, 1] ** 2)),
        "final_error_deg_1": abs(e_disp[-1, 0]),
        "final_error_mm_2": abs(e_disp[-1, 1]),
    }
    for col, value in expected.items():
        assert row[col] == pytest.approx(value, rel=1e-12, abs=1e-12), col
    # worst joint per unit: one joint of each here, never a max over deg and mm together
    assert row["max_error_deg"] == row["max_error_deg_1"]
    assert row["max_error_mm"] == row["max_error_mm_2"]
    assert row["rms_error_mm"] == row["rms_error_mm_2"]
    # measured: 3.65 deg and 4.08 mm (adaptive, Gamma 0.01, 200 Hz, tachometer noise)
    assert 1.0 < row["max_error_deg"] < 10.0 and 1.0 < row["max_error_mm"] < 10.0


def test_a_diverged_prismatic_row_has_the_same_columns():
    spec = SweepSpec.from_dict(turn_slide_sweep())
    ok = run_task(expand(spec)[0])
    data = turn_slide_sweep()
    data["controllers"][0]["Kp"] = [1e9, 1e9]  # PD far beyond the 200 Hz loop's reach
    bad = run_task(expand(SweepSpec.from_dict(data))[0])
    assert bad["status"] == "diverged"
    assert list(bad) == list(ok)  # same columns in the same order
    assert math.isnan(bad["max_error_mm_2"]) and math.isnan(bad["max_error_mm"])
