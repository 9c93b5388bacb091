from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from regressor_ctrl.exceptions import SweepSpecError
from regressor_ctrl.sweep import ADAPTATION_OPTION_DEFAULTS, SweepSpec, load_spec
from regressor_ctrl.sweep.spec import Distribution
from sweep_support import small_sweep

CASE_STUDY_TOML = Path(__file__).parents[1] / "examples" / "sweeps" / "case_study.toml"


def test_case_study_file_parses_with_every_default_written_out():
    spec = load_spec(CASE_STUDY_TOML)
    assert spec.name == "case_study"
    assert spec.controller_names == [
        "pd",
        "computed_torque",
        "adaptive",
        "computed_torque_warm",
        "adaptive_warm",
    ]
    adaptive = spec.controllers[2]
    # every AdaptationOptions field the sweep passes is explicit, whatever the file omits
    assert adaptive.options == ADAPTATION_OPTION_DEFAULTS
    assert adaptive.gains == {
        "Lambda": (20.0, 15.0),
        "Kd": 2.0,
        "Gamma": 0.2,
        "a_hat0": "zeros",
        "adapt": "paper",
    }
    assert spec.controllers[3].warm_from == "adaptive"
    assert spec.payload.mass == Distribution("grid", (0.0, 0.6))
    assert spec.noise_seeds() == [0]
    assert spec.effective_split_time() == 0.5  # the quintic's motion time


def test_seeds_are_spawned_from_the_root_seed_sequence():
    spec = SweepSpec.from_dict(small_sweep(seeds={"count": 3}))
    _, noise = np.random.SeedSequence(7).spawn(2)
    expected = [int(c.generate_state(1)[0]) for c in noise.spawn(3)]
    assert spec.noise_seeds() == expected
    assert len(set(expected)) == 3
    # the same spec gives the same seeds and payloads; another root seed other ones
    other = SweepSpec.from_dict(small_sweep(seed=8, seeds={"count": 3}))
    assert other.noise_seeds() != expected


def test_payload_points_grid_times_samples():
    spec = SweepSpec.from_dict(
        small_sweep(
            payload={
                "link": "link2",
                "mass": [0.2, 0.5],
                "com": {"uniform": [[0.0, 0.0, 0.0], [0.3, 0.0, 0.0]]},
                "samples": 3,
            }
        )
    )
    pts = spec.payload.points(np.random.default_rng(0))
    assert [p[0] for p in pts] == [0.2, 0.2, 0.2, 0.5, 0.5, 0.5]
    rng = np.random.default_rng(0)
    first = rng.uniform([0.0, 0.0, 0.0], [0.3, 0.0, 0.0])
    assert pts[0][1] == tuple(first)
    assert all(0.0 <= p[1][0] <= 0.3 and p[1][1] == 0.0 for p in pts)
    assert all(p[2] is None for p in pts)  # point masses


def test_controller_grid_expands_into_named_controllers():
    ctrls = small_sweep()["controllers"]
    ctrls[2] = {**ctrls[2], "grid": {"Gamma": [0.1, 0.5]}}
    del ctrls[2]["Gamma"]
    spec = SweepSpec.from_dict(small_sweep(controllers=ctrls))
    assert spec.controller_names == ["pd", "ct", "adaptive[Gamma=0.1]", "adaptive[Gamma=0.5]"]
    assert spec.controllers[3].gains["Gamma"] == 0.5
    assert spec.controllers[3].swept == {"Gamma": 0.5}


def test_stick_slip_imperfections_are_read():
    spec = SweepSpec.from_dict(
        small_sweep(imperfections={"preset": "mit_arm", "static_friction": 0.075})
    )
    imp = spec.imperfections[0].build()
    assert (imp.static_friction, imp.coulomb) == (0.075, 0.05)


def test_adaptation_key_picks_the_robust_or_plain_options_and_can_be_swept():
    ctrls = small_sweep()["controllers"]
    del ctrls[2]["options"]
    robust = SweepSpec.from_dict(small_sweep(controllers=ctrls)).controllers[2]
    assert robust.options == ADAPTATION_OPTION_DEFAULTS  # robust is the default
    assert (robust.options["dead_zone"], robust.options["saturation"]) == ("auto", "stop")
    ctrls[2] = {**ctrls[2], "adaptation": "plain", "options": {"sigma": 0.1}}
    plain = SweepSpec.from_dict(small_sweep(controllers=ctrls)).controllers[2]
    assert (plain.options["dead_zone"], plain.options["saturation"]) == (0.0, "ignore")
    assert plain.options["sigma"] == 0.1
    ctrls[2] = {**ctrls[2], "adaptation": "plain", "options": {"dead_zone": "auto"}}
    mixed = SweepSpec.from_dict(small_sweep(controllers=ctrls)).controllers[2]
    assert (mixed.options["dead_zone"], mixed.options["saturation"]) == ("auto", "ignore")
    del ctrls[2]["adaptation"], ctrls[2]["options"]
    ctrls[2]["grid"] = {"adaptation": ["plain", "robust"]}
    spec = SweepSpec.from_dict(small_sweep(controllers=ctrls))
    names = spec.controller_names[2:]
    assert names == ['adaptive[adaptation="plain"]', 'adaptive[adaptation="robust"]']
    assert [c.options["saturation"] for c in spec.controllers[2:]] == ["ignore", "stop"]


def test_digest_identifies_the_spec():
    a = SweepSpec.from_dict(small_sweep())
    assert a.digest() == SweepSpec.from_dict(small_sweep()).digest()
    assert a.digest() != SweepSpec.from_dict(small_sweep(duration=0.06)).digest()


def _bad(**changes):
    return small_sweep(**changes)


def _ctrl(i, **changes):
    ctrls = small_sweep()["controllers"]
    ctrls[i] = {**ctrls[i], **changes}
    return small_sweep(controllers=ctrls)


BAD_SPECS = {
    "unknown top key": (_bad(durations=1.0), "durations: unknown key"),
    "negative duration": (
        _bad(duration=-1.0),
        "duration: must be a positive finite number, got -1.0",
    ),
    "plant rate": (_bad(plant_rate=300.0), "plant_rate: must be an integer multiple"),
    "robot plant": (
        _bad(robot={"name": "mit_arm", "plant": "rigid"}),
        "robot.plant: must be one of",
    ),
    "unknown robot": (_bad(robot={"name": "no_such_robot"}), "robot: "),
    "payload link": (_bad(payload={"link": "wing", "mass": 1.0}), "payload.link: "),
    "mass uniform": (
        _bad(payload={"link": "link2", "mass": {"uniform": [1.0, 0.0]}, "samples": 2}),
        "payload.mass.uniform: needs low <= high",
    ),
    "samples missing": (
        _bad(payload={"link": "link2", "mass": {"uniform": [0.0, 1.0]}}),
        "payload.samples: missing",
    ),
    "com length": (
        _bad(payload={"link": "link2", "mass": 1.0, "com": [0.1, 0.0]}),
        "payload.com: must have 3 numbers",
    ),
    "trajectory joints": (
        _bad(
            trajectory={
                "kind": "quintic",
                "q_start_deg": [0.0, 90.0, 1.0],
                "q_end_deg": [1.0, 91.0, 2.0],
                "motion_time": 0.5,
            }
        ),
        "trajectory: has 3 joints",
    ),
    "trajectory key": (
        _bad(
            trajectory={
                "kind": "quintic",
                "q_start_deg": [20.0, 100.0],
                "q_end_deg": [70.0, 160.0],
                "duration": 0.5,
            }
        ),
        "trajectory.duration: unknown key",
    ),
    "seeds": (_bad(seeds={"count": 0}), "seeds.count: must be a positive integer, got 0"),
    "imperfection": (
        _bad(imperfections={"preset": "mit_arm", "torque_limit": -1.0}),
        "imperfections: ",
    ),
    "stick-slip": (
        _bad(imperfections={"preset": "mit_arm", "stribeck_velocity": 0.01}),
        "imperfections: Imperfections.stribeck_velocity shapes the fall",
    ),
    "controller kind": (_ctrl(0, kind="lqr"), "controllers[0].kind: must be one of"),
    "gain sign": (
        _ctrl(2, Gamma=-0.2),
        "controllers[2].Gamma: must be a positive finite number, got -0.2",
    ),
    "gain key": (_ctrl(1, lambda_=[1.0, 2.0]), "controllers[1].lambda_: unknown key"),
    "option": (_ctrl(2, options={"dead_zone": -1.0}), "controllers[2].options.dead_zone"),
    "option name": (
        _ctrl(2, options={"deadzone": 0.1}),
        "controllers[2].options.deadzone: unknown key",
    ),
    "warm source": (_ctrl(1, warm_from="nobody"), "controllers[1].warm_from: 'nobody'"),
    "adaptation": (_ctrl(2, adaptation="smart"), "controllers[2].adaptation: must be one of"),
    "saturation": (
        _ctrl(2, options={"saturation": "clip"}),
        "controllers[2].options.saturation: must be one of",
    ),
    "gain shape": (_ctrl(0, Kp=[1.0, 2.0, 3.0]), "controllers[0] (pd): "),
    "gain entry": (
        _ctrl(0, Kp=[40.0, float("nan")]),
        "controllers[0].Kp[1]: must be a positive finite number, got nan",
    ),
    "not a number": (
        _bad(
            trajectory={
                "kind": "quintic",
                "q_start_deg": [20.0, "up"],
                "q_end_deg": [70.0, 160.0],
                "motion_time": 0.5,
            }
        ),
        "trajectory.q_start_deg[1]: must be a finite number, got 'up'",
    ),
    "seed": (_bad(seed=-1), "seed: must be a non-negative integer (a random seed), got -1"),
    "seed value": (
        _bad(seeds={"values": [0, 1.0]}),
        "seeds.values[1]: must be a non-negative integer (a random seed), got 1.0",
    ),
    "frequency": (
        _bad(
            trajectory={
                "kind": "sinusoid",
                "amplitude_deg": [1.0, 2.0],
                "frequency_hz": [0.5, 0.0],
            }
        ),
        "trajectory.frequency_hz[1]: must be a positive finite number, got 0.0",
    ),
    "empty name": (_bad(name=""), "name: must be a non-empty string, got ''"),
    "option flag": (
        _ctrl(2, options={"discrete": 1}),  # TOML has booleans: 1 is not true here
        "controllers[2].options.discrete: must be True or False, got 1",
    ),
}


@pytest.mark.parametrize("case", list(BAD_SPECS))
def test_bad_specs_give_one_line_errors_naming_the_key(case):
    data, expected = BAD_SPECS[case]
    with pytest.raises(SweepSpecError) as info:
        SweepSpec.from_dict(data)
    text = str(info.value)
    assert text.startswith("sweep spec: ")
    assert expected in text, text
    assert "\n" not in text


def test_bad_toml_file_names_the_file_and_line(tmp_path):
    path = tmp_path / "broken.toml"
    path.write_text('name = "x"\nduration = \n', encoding="utf-8")
    with pytest.raises(SweepSpecError, match=r"broken.toml: not valid TOML.*line 2"):
        load_spec(path)
    with pytest.raises(SweepSpecError, match="no such spec file"):
        load_spec(tmp_path / "missing.toml")


def test_relative_urdf_is_resolved_against_the_spec_file(tmp_path, planar_arm_urdf):
    (tmp_path / "arm.urdf").write_text(planar_arm_urdf, encoding="utf-8")
    text = """
duration = 0.05
[robot]
urdf = "arm.urdf"
[payload]
link = "tip"
mass = 0.5
[trajectory]
kind = "sinusoid"
amplitude_deg = [10.0, 10.0]
frequency_hz = 0.5
offset_deg = [0.0, 30.0]
[[controllers]]
kind = "adaptive"
Lambda = 10.0
Kd = 5.0
Gamma = 1.0
adapt = "payload"
"""
    (tmp_path / "s.toml").write_text(text, encoding="utf-8")
    spec = load_spec(tmp_path / "s.toml")
    assert spec.robot.urdf == str((tmp_path / "arm.urdf").resolve())
    assert spec.name == "s"
    assert spec.controllers[0].gains["adapt"] == "payload"
