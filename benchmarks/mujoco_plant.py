"""The MuJoCo plant: simulated seconds per wall-clock second, and its step-halving accuracy.

Speed (each a full :func:`regressor_ctrl.simulate` run with logging, best of 3 since other
processes' load only adds time), MuJoCo's plant against the built-in RK4 plant in the same
process, at the same integration rate unless said otherwise:

- Panda (fingers locked), Slotine-Li adaptation of all 70 parameters, 1 kHz control,
  both plants at 10 kHz (MuJoCo RK4, timestep 1e-4 s);
- the MIT arm, adaptive controller of the case study with the paper's imperfections,
  200 Hz control: MuJoCo (the URDF's spanning tree + a connect equality, 10 kHz) against
  the built-in closed-form plant and the URDF's reduced plant (both at the case study's
  2 kHz and at 10 kHz).

Accuracy (``--accuracy``): the matched-physics runs of
``tests/test_simulation_mujoco_plant.py`` (2 s of adaptive control on the Panda, UR5 and
Kinova) with MuJoCo at 1e-3, 5e-4, 1e-4 and 5e-5 s: the change of ``q`` under step halving,
and the gap to the built-in plant at 1e-4 s.

Run: ``.venv/bin/python benchmarks/mujoco_plant.py [--accuracy]``
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

import regressor_ctrl as rc
from regressor_ctrl.simulation import Friction, MujocoPlant, simulate

PANDA_Q0 = np.array([0.0, -0.4, 0.0, -2.0, 0.0, 1.6, 0.8])


def best_wall(fn, repeat: int = 3) -> float:
    fn()  # warm-up
    walls = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        walls.append(time.perf_counter() - t0)
    return float(np.min(walls))


def panda_speed(duration: float = 1.0) -> None:
    model = rc.RobotModel.from_example_robot_data("panda")
    param = rc.all_parameters(model)
    H0 = model.mass_matrix(PANDA_Q0)
    traj = rc.SinusoidTrajectory(
        amplitudes=np.full((7, 1), 0.25), frequencies=np.full((7, 1), 0.4), offset=PANDA_Q0
    )
    mj = MujocoPlant.from_model(model)

    def run(plant):
        ctrl = rc.AdaptiveController(param, Lambda=10.0, Kd=20.0 * H0, Gamma=0.5)
        return lambda: simulate(plant, ctrl, traj, duration, control_rate=1000.0)

    walls = {
        "MuJoCo RK4 1e-4 s": best_wall(run(mj)),
        "built-in RK4 10 kHz": best_wall(run(model)),
    }
    print("Panda, adaptive (70 parameters), 1 kHz control:")
    for label, wall in walls.items():
        print(f"  {label:>24}: {duration / wall:6.2f} simulated s per wall s")
    ratio = walls["built-in RK4 10 kHz"] / walls["MuJoCo RK4 1e-4 s"]
    print(f"  MuJoCo / built-in speed: {ratio:.2f}x")


def mit_arm_speed() -> None:
    from regressor_ctrl.models.mit_arm import MIT_ARM_URDF, PaperArmModel, paper_parameters_of

    arm = rc.ClosedChainModel.from_urdf(MIT_ARM_URDF)
    closed_form = PaperArmModel(paper_parameters_of(arm))
    imp = rc.Imperfections.mit_arm()
    no_friction = imp.replace(viscous=None, coulomb=None)
    q_s, q_e = np.deg2rad([20.0, 100.0]), np.deg2rad([70.0, 160.0])
    traj = rc.QuinticTrajectory(q_s, q_e, 0.5)
    mj = MujocoPlant.from_model(arm, friction=Friction.from_imperfections(imp, 2))

    def run(plant, rate=None):
        ctrl = rc.AdaptiveController(PaperArmModel(), Lambda=[20.0, 15.0], Kd=2.0, Gamma=0.2)
        if rate is None:  # MuJoCo: friction is the plant's
            return lambda: simulate(plant, ctrl, traj, 1.0, imperfections=no_friction, q0=q_s)
        return lambda: simulate(
            plant, ctrl, traj, 1.0, plant_rate=rate, imperfections=imp, q0=q_s
        )

    cases = {
        "MuJoCo (tree + equality), 10 kHz": run(mj),
        "closed form, 2 kHz": run(closed_form, 2000.0),
        "closed form, 10 kHz": run(closed_form, 10000.0),
        "URDF reduced, 2 kHz": run(arm, 2000.0),
    }
    print("MIT arm, adaptive, paper's imperfections, 200 Hz control, 1 s:")
    walls = {}
    for label, fn in cases.items():
        walls[label] = best_wall(fn, repeat=1 if "reduced" in label else 3)
        print(f"  {label:>34}: {1.0 / walls[label]:6.2f} simulated s per wall s")
    mj_wall = walls["MuJoCo (tree + equality), 10 kHz"]
    for label in list(cases)[1:]:
        print(f"  MuJoCo / {label}: {walls[label] / mj_wall:.2f}x")


def accuracy() -> None:
    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
    from test_simulation_mujoco_plant import MATCHED_ROBOTS, adaptive_run

    for name, q0 in MATCHED_ROBOTS.items():
        model = rc.RobotModel.from_example_robot_data(name)
        q = {
            h: adaptive_run(model, MujocoPlant.from_model(model, timestep=h), q0).q
            for h in (1e-3, 5e-4, 1e-4, 5e-5)
        }
        builtin = adaptive_run(model, model, q0).q
        print(
            f"{name:>7}: halving 1e-3 -> 5e-4 s {np.abs(q[1e-3] - q[5e-4]).max():.1e} rad, "
            f"1e-4 -> 5e-5 s {np.abs(q[1e-4] - q[5e-5]).max():.1e} rad; "
            f"MuJoCo vs built-in at 1e-4 s {np.abs(q[1e-4] - builtin).max():.1e} rad"
        )


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--accuracy", action="store_true", help="also the step halving")
    args = parser.parse_args()
    panda_speed()
    mit_arm_speed()
    if args.accuracy:
        accuracy()
    return 0


if __name__ == "__main__":
    sys.exit(main())
