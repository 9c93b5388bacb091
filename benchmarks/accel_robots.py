"""The compiled kernel against the pure-Python path on every robot at hand.

For every robot example-robot-data ships (with its own base and with the other one) and
every practice URDF
(``--robots`` folder, default ``../shared/robots`` from the project root): load it twice,
with the compiled kernel (:mod:`regressor_ctrl.accel`) and without; where the kernel
serves the model (``RobotModel.compiled_kernel``: trees of 1-DoF joints without mimic or
continuous joints), compare

- ``model.regressor`` at 20 random states: **bit for bit** (``np.array_equal``);
- 20 steps of an ``AdaptiveController`` adapting every parameter: torques, sliding
  variable and estimate rate within ``1e-13`` of their largest entry (the products sum in
  Eigen's order instead of OpenBLAS's: a few ulps).

Prints one line per robot the kernel does not serve (and why) or that disagrees, then the
counts (exit status 1 if one disagrees). Without the kernel built (``python -m
regressor_ctrl.accel build``) it says so and compares nothing.

Run: ``.venv/bin/python benchmarks/accel_robots.py [--robots DIR]`` (about a minute).
"""

from __future__ import annotations

import argparse
import glob
import os
import warnings
from collections import Counter
from collections.abc import Callable
from pathlib import Path

import numpy as np

from regressor_ctrl import accel
from regressor_ctrl.control import AdaptiveController
from regressor_ctrl.dynamics import RobotModel
from regressor_ctrl.dynamics.loading import example_robot_names
from regressor_ctrl.exceptions import RegressorCtrlError

STATES = 20
STEP_RTOL = 1e-13


def compare(load: Callable[[], RobotModel], rng: np.random.Generator) -> tuple[str, str]:
    """Return ``(status, detail)``: ``same``, ``python-only`` (with why), ``differs``."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        try:
            fast = load()
            with accel.disabled():
                slow = load()
        except RegressorCtrlError as err:
            return "not-loaded", type(err).__name__
    if fast.nv == 0:
        return "no-joints", "nothing moves with this base"
    if fast.compiled_kernel is None:
        return "python-only", f"path {fast.regressor_path}, nq {fast.nq}, nv {fast.nv}"
    n = fast.nv
    for _ in range(STATES):
        q = fast.random_configuration(rng)
        v, vr, ar = (rng.uniform(-2.0, 2.0, n) for _ in range(3))
        if not np.array_equal(fast.regressor(q, v, vr, ar), slow.regressor(q, v, vr, ar)):
            return "differs", "regressor not bit for bit"
    ctrls = {"fast": AdaptiveController(fast, 5.0, 2.0, 0.3)}
    with accel.disabled():
        ctrls["slow"] = AdaptiveController(slow, 5.0, 2.0, 0.3)
    if not ctrls["fast"].compiled_step or ctrls["slow"].compiled_step:
        return "differs", "compiled_step not where expected"
    worst = 0.0
    for k in range(STATES):
        q = fast.random_configuration(rng)
        v, q_d, v_d, a_d = rng.uniform(-1, 1, n), q + 0.01, np.zeros(n), np.ones(n)
        out = {key: c(1e-3 * k, q, v, q_d, v_d, a_d) for key, c in ctrls.items()}
        for a, b in (
            (out["fast"], out["slow"]),
            (ctrls["fast"].s, ctrls["slow"].s),
            (ctrls["fast"].a_hat_dot, ctrls["slow"].a_hat_dot),
        ):
            scale = max(float(np.abs(b).max()), 1e-300)
            worst = max(worst, float(np.abs(a - b).max()) / scale)
    if worst > STEP_RTOL:
        return "differs", f"step {worst:.2e} of the largest entry"
    return "same", f"step within {worst:.1e}"


def main() -> None:
    """Compare on every robot, print the exceptions and the counts."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    default = Path(__file__).resolve().parents[2] / "shared" / "robots"
    parser.add_argument("--robots", default=str(default), help="folder of practice URDFs")
    args = parser.parse_args()
    status = accel.status()
    if not status.available:  # nothing to compare (make bench goes on)
        print(f"the compiled kernel is not in use ({status.reason}): nothing to compare")
        return
    import example_robot_data as erd

    cases: list[tuple[str, Callable[[], RobotModel]]] = []
    for name in example_robot_names():
        cases.append((name, lambda n=name: RobotModel.from_example_robot_data(n)))
        other = not bool(erd.ROBOTS[name].free_flyer)  # the other base, same file
        label = f"{name} ({'floating' if other else 'fixed'} base)"
        cases.append(
            (
                label,
                lambda n=name, o=other: RobotModel.from_example_robot_data(n, floating_base=o),
            )
        )
    for path in sorted(glob.glob(os.path.join(args.robots, "*.urdf"))):
        cases.append((os.path.basename(path), lambda p=path: RobotModel.from_urdf(p)))
    rng = np.random.default_rng(0)
    counts: Counter[str] = Counter()
    worst = 0.0
    for label, load in cases:
        result, detail = compare(load, rng)
        counts[result] += 1
        if result == "same":
            worst = max(worst, float(detail.split()[-1]))
        else:
            print(f"{result:12s} {label}: {detail}")
    print(
        f"\n{len(cases)} robots: "
        + ", ".join(
            f"{counts[k]} {k}"
            for k in ("same", "python-only", "no-joints", "not-loaded", "differs")
        )
        + f"; compiled step within {worst:.1e} of the Python step's largest entry"
    )
    if counts["differs"]:
        raise SystemExit(1)


if __name__ == "__main__":
    main()
