"""Before/after: this tree's code against a baseline revision, side by side in one run.

The baseline (default: the last commit of release 0.1.0's code before the loop work,
``ceb3f24``; any git revision with ``--baseline``) is extracted with ``git archive`` into
a temporary folder. Each round runs one worker process on the baseline's ``src`` and one
on this tree's ``src``, alternately (so that a change of load on the shared machine hits
both alike); each worker times every case once after a warm-up. Reported: the median
over rounds of each time and of the per-round ratio baseline / new.

Cases (the issue's targets):

- ``case_study_<plant>``: the nine case-study runs (``run_case_study``) on the reduced
  URDF plant, the closed form and the constraintDynamics plant; sim s/s counts the eight
  distinct 1 s runs;
- ``panda_payload``: Panda with an unknown 2 kg payload, payload adaptation, 1 kHz
  control, 1 s, default plant rate (baseline: 10 kHz; new: the accuracy rule) and
  ``panda_payload_10k`` at 10 kHz in both;
- micro-timings (in the worker): ``RobotModel.regressor`` / one raw
  ``computeJointTorqueRegressor`` on Panda and UR5, the adaptive controller's step / its
  regressor (the parameterisation's) on Panda, as ratios of the best of 100 interleaved
  windows of 50 calls; the reduced MIT-arm forward dynamics along a path (microseconds,
  best of 7).

Run: ``PYTHONPATH=src python benchmarks/speedup.py --rounds 3`` (``--micro``: the
micro-timings only).
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tarfile
import tempfile
import time
import timeit
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
PANDA_Q0 = np.array([0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785])


def _best_us(fn, number: int = 2000, repeat: int = 7) -> float:
    fn()
    return float(np.min(timeit.repeat(fn, number=number, repeat=repeat))) / number * 1e6


def _ratio(fn, ref, rounds: int = 100, number: int = 50) -> float:
    """Best time of ``fn`` over the best time of ``ref``, many short interleaved windows.

    On a loaded machine the shortest window of each is the least disturbed (a window of
    thousands of calls is preempted more often than not).
    """
    clock = time.perf_counter_ns
    best = [float("inf"), float("inf")]
    fn(), ref()
    for _ in range(rounds):
        for i, f in enumerate((fn, ref)):
            t0 = clock()
            for _ in range(number):
                f()
            best[i] = min(best[i], clock() - t0)
    return best[0] / best[1]


def _panda_case(plant_rate):
    import regressor_ctrl as rc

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

    def run(duration):
        ctrl = rc.AdaptiveController(param, Lambda=10.0, Kd=20.0, Gamma=gamma)
        return rc.simulate(plant, ctrl, traj, duration, control_rate=1000.0,
                           plant_rate=plant_rate)  # fmt: skip

    return run


def worker(micro: bool = False) -> dict:
    """Time every case with the regressor_ctrl found on the path; return the numbers.

    ``micro``: only the micro-timings (regressor and controller-step ratios).
    """
    import pinocchio as pin

    import regressor_ctrl as rc
    from regressor_ctrl.case_study import CaseStudyConfig, run_case_study

    out: dict[str, float] = {}
    for plant in () if micro else ("reduced", "closed_form", "constraint"):
        config = CaseStudyConfig(plant=plant)
        run_case_study(config, scenarios=["no_load"])  # warm-up
        t0 = time.perf_counter()
        run_case_study(config)
        out[f"case_study_{plant}"] = time.perf_counter() - t0
    panda_runs = () if micro else (("panda_payload", None), ("panda_payload_10k", 10000.0))
    for name, rate in panda_runs:
        run = _panda_case(rate)
        run(0.02)
        t0 = time.perf_counter()
        log = run(1.0)
        out[name] = time.perf_counter() - t0
        out[f"{name}.plant_rate"] = float(log.plant_rate)
    rng = np.random.default_rng(0)
    for robot in ("panda", "ur5"):
        model = rc.RobotModel.from_example_robot_data(robot)
        q = model.random_configuration(rng)
        v, vr, ar = rng.normal(size=(3, model.nv))
        pm, pd = model.pinocchio_model, model.pinocchio_model.createData()
        jtr = pin.computeJointTorqueRegressor
        out[f"regressor_over_raw.{robot}"] = _ratio(
            lambda: model.regressor(q, v, vr, ar),  # noqa: B023
            lambda: jtr(pm, pd, q, v, ar),  # noqa: B023
        )
    panda = rc.RobotModel.from_example_robot_data("panda")
    q, v = PANDA_Q0, np.linspace(-0.5, 0.5, 7)
    des = (q + 0.01, np.zeros(7), np.ones(7))
    for label, param, gamma in (
        ("payload", rc.payload_parameters(panda, "panda_link7"), 1.0),
        ("all", panda, 0.1),
    ):
        ctrl = rc.AdaptiveController(param, Lambda=10.0, Kd=20.0, Gamma=gamma)
        reg = getattr(param, "regressor", panda.regressor)
        clock = [0.0]

        def step(ctrl=ctrl, clock=clock):
            clock[0] += 1e-3
            ctrl(clock[0], q, v, *des)

        out[f"adaptive_step_over_regressor.{label}"] = _ratio(
            step, lambda reg=reg: reg(q, v, v, v)
        )
    # the reduced closed chain (0.1.0's from_urdf closed the loops itself)
    arm = getattr(rc, "load_model", rc.RobotModel.from_urdf)(rc.MIT_ARM_URDF)
    t = np.arange(0.0, 2.0, 1e-3)
    path = np.column_stack([0.6 + 0.8 * np.sin(2 * t), 2.17 + 0.8 * np.sin(2 * t)])
    state = {"i": 0}
    vv = np.array([0.3, -0.2])

    def fd():
        state["i"] = (state["i"] + 1) % len(path)
        arm.forward_dynamics(path[state["i"]], vv, vv)

    out["reduced_forward_dynamics_us"] = _best_us(fd, number=1000)
    return out


def _extract(revision: str, folder: Path) -> Path:
    archive = folder / "baseline.tar"
    with archive.open("wb") as fh:
        subprocess.run(["git", "-C", str(ROOT), "archive", revision, "src"], stdout=fh,
                       check=True)  # fmt: skip
    with tarfile.open(archive) as tar:
        tar.extractall(folder / "baseline", filter="data")
    return folder / "baseline" / "src"


def _run_worker(src: Path, micro: bool) -> dict:
    env = dict(os.environ, PYTHONPATH=str(src))
    cmd = [sys.executable, __file__, "--worker"] + (["--micro"] if micro else [])
    res = subprocess.run(cmd, env=env, capture_output=True, text=True, check=True)
    return json.loads(res.stdout.strip().splitlines()[-1])


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--baseline", default="ceb3f24", help="git revision of the baseline")
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--worker", action="store_true", help=argparse.SUPPRESS)
    parser.add_argument(
        "--micro", action="store_true", help="only the regressor and controller-step ratios"
    )
    parser.add_argument("--json", type=Path, help="also write the raw rounds here")
    args = parser.parse_args(argv)
    if args.worker:
        print(json.dumps(worker(args.micro)))
        return 0
    rounds: list[tuple[dict, dict]] = []
    with tempfile.TemporaryDirectory() as tmp:
        old_src = _extract(args.baseline, Path(tmp))
        for i in range(args.rounds):
            old, new = _run_worker(old_src, args.micro), _run_worker(ROOT / "src", args.micro)
            rounds.append((old, new))
            print(f"round {i + 1}/{args.rounds} done", file=sys.stderr)
    if args.json:
        args.json.write_text(json.dumps(rounds, indent=1))
    keys = list(rounds[0][1])
    print(f"baseline {args.baseline} vs this tree, median of {args.rounds} interleaved rounds")
    print(f"{'case':<44}{'baseline':>12}{'new':>12}{'ratio old/new':>15}")
    for key in keys:
        old = np.median([r[0][key] for r in rounds])
        new = np.median([r[1][key] for r in rounds])
        ratio = np.median([r[0][key] / r[1][key] for r in rounds])
        extra = ""
        if key.startswith("case_study_"):
            extra = f"   sim s/s {8.0 / old:.2f} -> {8.0 / new:.2f}"
        elif key.startswith("panda_payload") and "." not in key:
            extra = f"   sim s/s {1.0 / old:.2f} -> {1.0 / new:.2f}"
        print(f"{key:<44}{old:>12.4g}{new:>12.4g}{ratio:>15.2f}{extra}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
