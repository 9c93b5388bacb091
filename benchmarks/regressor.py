"""Cost of the Slotine-Li regressor against one raw Pinocchio regressor call.

For the vertical 2-DoF planar arm, UR5 and Panda (fingers locked) this prints the median
time of ``model.regressor`` (validated inputs, automatic path), of one raw
``pinocchio.computeJointTorqueRegressor`` call, their ratio, the ratio of two raw calls
(the floor of the exact fast path), and the general path's time, all measured in this
process in interleaved rounds. Target: fast path <= 3x one raw call on UR5 and Panda (the
exact polarisation needs 2 raw calls; the rest is Python overhead).

Run: ``.venv/bin/python benchmarks/regressor.py``
"""

from __future__ import annotations

import sys
import timeit
from pathlib import Path

import numpy as np
import pinocchio as pin

from regressor_ctrl.dynamics import RobotModel

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from conftest import PLANAR_ARM_URDF


def _per_call_us(fn, number: int) -> float:
    return timeit.timeit(fn, number=number) / number * 1e6


def interleaved(fns: dict, number: int = 2000, rounds: int = 15) -> dict:
    """Median per-call time (us) of each function, timed in interleaved rounds.

    Each round times every function once, so a load change on the shared machine hits
    all of them alike; ratios are medians of the per-round ratios to ``fns["raw"]``.
    """
    times = {k: [] for k in fns}
    for _ in range(rounds):
        for k, fn in fns.items():
            times[k].append(_per_call_us(fn, number))
    out = {k: float(np.median(t)) for k, t in times.items()}
    raw = np.asarray(times["raw"])
    for k in fns:
        out[f"{k}/raw"] = float(np.median(np.asarray(times[k]) / raw))
    return out


def main() -> None:
    rng = np.random.default_rng(0)
    models = {
        "planar 2-DoF": RobotModel.from_urdf(PLANAR_ARM_URDF),
        "ur5": RobotModel.from_example_robot_data("ur5"),
        "panda": RobotModel.from_example_robot_data("panda"),
    }
    header = (
        f"{'model':<14}{'regressor us':>14}{'raw call us':>13}{'ratio':>8}"
        f"{'2 raw calls':>13}{'general us':>12}{'general/raw':>13}"
    )
    print(header)
    print("-" * len(header))
    for name, model in models.items():
        q = model.random_configuration(rng)
        v, vr, ar = rng.normal(size=(3, model.nv))
        pm, pd = model.pinocchio_model, model.pinocchio_model.createData()
        jtr = pin.computeJointTorqueRegressor
        fast = interleaved(
            {
                "model": lambda: model.regressor(q, v, vr, ar),  # noqa: B023
                "raw": lambda: jtr(pm, pd, q, v, ar),  # noqa: B023
                "two": lambda: (jtr(pm, pd, q, v, ar), jtr(pm, pd, q, vr, ar)),  # noqa: B023
            }
        )
        general = interleaved(
            {
                "general": lambda: model.regressor(q, v, vr, ar, path="general"),  # noqa: B023
                "raw": lambda: jtr(pm, pd, q, v, ar),  # noqa: B023
            },
            number=200,
            rounds=7,
        )
        print(
            f"{name:<14}{fast['model']:>14.2f}{fast['raw']:>13.2f}{fast['model/raw']:>8.2f}"
            f"{fast['two/raw']:>12.2f}x{general['general']:>12.1f}"
            f"{general['general/raw']:>12.1f}x"
        )
    print(f"\n(path: {', '.join(f'{n}={m.regressor_path}' for n, m in models.items())})")
    print(
        "ratio = model.regressor / one raw pinocchio.computeJointTorqueRegressor call "
        "(median of interleaved rounds).\nThe exact fast path needs 2 raw calls (floor 2x) "
        "plus 3 vector ops, 1 matrix op and input validation."
    )


if __name__ == "__main__":
    main()
