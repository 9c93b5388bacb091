"""Reference results of the simulator, to check that a refactoring changes no number.

``record DIR`` runs a fixed set of simulations and saves every logged array of each to
``DIR/<case>.npz``; ``compare DIR`` runs them again and prints, per case, the largest
difference of the joint positions (rad) and of every other logged array, failing (exit
status 1) if a joint position differs by more than ``--tol`` (default 1e-9 rad) or an
array changes shape. The data is generated: keep it out of git (e.g. under /tmp).

Cases (each exercising a different part of the loop):

- the case study's nine runs on each of its three plants (reduced URDF four-bar, closed
  form, constraintDynamics), with the MIT arm's imperfections;
- Panda with an unknown 2 kg payload, payload adaptation, 1 kHz control, plant at an
  explicit 10 kHz (``panda_adaptive``) and at the simulator's default plant rate
  (``panda_default_rate``: expected to change when that default does);
- UR5, computed torque from a mis-estimated model, sensor noise, quantization, friction,
  gain errors, saturation and a one-period delay;
- Panda Cartesian adaptive tracking of a circle with a null-space term (``x`` logged);
- the MIT arm with a time-scaled trajectory (the ``observe``/``rate`` hooks).

Run: ``PYTHONPATH=src python benchmarks/_baseline.py record /tmp/loop_baseline`` before a
change, then ``... compare /tmp/loop_baseline`` after it.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

import regressor_ctrl as rc
from regressor_ctrl.case_study import CaseStudyConfig, run_case_study
from regressor_ctrl.models.mit_arm import PaperArmModel

PANDA_Q0 = np.array([0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785])
_FIELDS = ("t", "q", "v", "q_meas", "v_meas", "q_d", "v_d", "a_d", "tau_cmd",
           "tau_applied", "a_hat", "s", "x")  # fmt: skip


def _arrays(log) -> dict[str, np.ndarray]:
    out = {}
    for name in _FIELDS:
        value = getattr(log, name, None)
        if value is not None:
            out[name] = np.asarray(value)
    for name, value in getattr(log, "extras", {}).items():
        out[f"extras.{name}"] = np.asarray(value)
    return out


def case_study(plant: str) -> dict[str, dict[str, np.ndarray]]:
    # the 0.1.0 default plant rate, explicit: like with like across the default-rate change
    results = run_case_study(CaseStudyConfig(plant=plant, plant_rate=2000.0))
    return {
        f"case_study_{plant}_{scenario}_{name}": _arrays(run.log)
        for scenario, runs in results.runs.items()
        for name, run in runs.items()
    }


def panda_adaptive(plant_rate: float | None) -> dict[str, np.ndarray]:
    nominal = rc.RobotModel.from_example_robot_data("panda")
    plant = rc.add_payload(nominal, "panda_link7", 2.0, com=(0.02, 0.0, 0.12),
                           inertia=np.diag([0.01, 0.01, 0.005]))  # fmt: skip
    param = rc.payload_parameters(nominal, "panda_link7")
    rng = np.random.default_rng(0)
    traj = rc.SinusoidTrajectory(
        np.column_stack([np.full(7, 0.4), np.full(7, 0.2)]),
        np.column_stack([rng.uniform(1.0, 2.0, 7), rng.uniform(2.5, 4.0, 7)]) / (2 * np.pi),
        offset=PANDA_Q0,
    )
    gamma = [20, 2, 2, 2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2]
    ctrl = rc.AdaptiveController(param, Lambda=10.0, Kd=20.0, Gamma=gamma)
    log = rc.simulate(plant, ctrl, traj, 1.0, control_rate=1000.0, plant_rate=plant_rate)
    return _arrays(log)


def ur5_computed_torque() -> dict[str, np.ndarray]:
    plant = rc.RobotModel.from_example_robot_data("ur5")
    model = plant.with_parameters(plant.parameters * 1.1)
    q0 = np.array([0.0, -1.2, 1.4, -1.5, -1.5, 0.0])
    traj = rc.SinusoidTrajectory(np.full((6, 1), 0.3), np.full((6, 1), 0.5), offset=q0)
    ctrl = rc.ComputedTorqueController(model, 20.0, 100.0)
    imp = rc.Imperfections(
        torque_limit=40.0, gain_error=0.03, viscous=0.5, coulomb=0.2,
        encoder_resolution=1e-4, velocity_noise_std=0.005, delay_steps=1, seed=4,
    )  # fmt: skip
    log = rc.simulate(plant, ctrl, traj, 1.0, control_rate=500.0, plant_rate=5000.0,
                      imperfections=imp)  # fmt: skip
    return _arrays(log)


def panda_cartesian() -> dict[str, np.ndarray]:
    nominal = rc.RobotModel.from_example_robot_data("panda")
    plant = rc.add_payload(nominal, "panda_hand", 2.0, (0.0, 0.0, 0.1))
    q0 = np.array([0.0, -0.4, 0.0, -2.0, 0.0, 1.6, 0.8])
    x0 = plant.frame_position(q0, "panda_hand")
    circle = rc.CartesianCircle(x0 - [0.0, 0.1, 0.0], 0.1, 2.0, "panda_hand",
                                normal=(1.0, 0.0, 0.0))  # fmt: skip
    H0 = nominal.mass_matrix(q0)
    ctrl = rc.CartesianAdaptiveController(
        rc.payload_parameters(nominal, "panda_hand"), "panda_hand", Lambda_x=10.0,
        Kd=20.0 * (H0 + H0.T) / 2, Gamma=2.0, null_space_gain=5.0, q_null=q0,
    )  # fmt: skip
    log = rc.simulate(plant, ctrl, circle, 1.0, control_rate=500.0, plant_rate=5000.0,
                      q0=q0)  # fmt: skip
    return _arrays(log)


def time_scaled() -> dict[str, np.ndarray]:
    model = PaperArmModel()
    base = rc.QuinticTrajectory(np.deg2rad([20.0, 100.0]), np.deg2rad([70.0, 160.0]), 0.2)
    traj = rc.TimeScaledTrajectory(base, 9.0)
    ctrl = rc.ComputedTorqueController(model, 40.0, 400.0)
    log = rc.simulate(model, ctrl, traj, 1.0, plant_rate=2000.0,
                      imperfections=rc.Imperfections(torque_limit=9.0))  # fmt: skip
    return _arrays(log)


def all_cases() -> dict[str, dict[str, np.ndarray]]:
    cases: dict[str, dict[str, np.ndarray]] = {}
    for plant in ("reduced", "closed_form", "constraint"):
        cases.update(case_study(plant))
    cases["panda_adaptive"] = panda_adaptive(10000.0)
    cases["panda_default_rate"] = panda_adaptive(None)
    cases["ur5_computed_torque"] = ur5_computed_torque()
    cases["panda_cartesian"] = panda_cartesian()
    cases["time_scaled"] = time_scaled()
    return cases


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("mode", choices=("record", "compare"))
    parser.add_argument("folder", type=Path)
    parser.add_argument("--tol", type=float, default=1e-9, help="on q (rad)")
    parser.add_argument("--skip", nargs="*", default=[], help="cases not compared")
    args = parser.parse_args(argv)
    t0 = time.perf_counter()
    cases = all_cases()
    print(f"{len(cases)} cases in {time.perf_counter() - t0:.1f} s")
    if args.mode == "record":
        args.folder.mkdir(parents=True, exist_ok=True)
        for name, arrays in cases.items():
            np.savez(args.folder / f"{name}.npz", **arrays)
        print(f"recorded to {args.folder}")
        return 0
    failed = []
    for name, arrays in cases.items():
        if name in args.skip:
            continue
        ref = dict(np.load(args.folder / f"{name}.npz"))
        worst = {}
        for key in sorted(set(ref) | set(arrays)):
            if key not in ref or key not in arrays or ref[key].shape != arrays[key].shape:
                worst[key] = np.inf
                continue
            a, b = ref[key].astype(np.float64), arrays[key].astype(np.float64)  # bool logs
            worst[key] = float(np.max(np.abs(a - b), initial=0.0))
        bad = worst.get("q", np.inf) > args.tol or any(np.isinf(list(worst.values())))
        others = max((v for k, v in worst.items() if k != "q"), default=0.0)
        print(f"{'FAIL' if bad else 'ok  '} {name:<52} |dq| {worst.get('q', np.inf):.2e} rad"
              f"   others {others:.2e}")  # fmt: skip
        if bad:
            failed.append(name)
            print("     ", {k: f"{v:.1e}" for k, v in worst.items() if v > 0})
    print("all equal to tolerance" if not failed else f"{len(failed)} case(s) differ")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
