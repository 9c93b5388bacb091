"""Cost of the Slotine-Li regressor against one raw Pinocchio regressor call.

For the vertical 2-DoF planar arm, UR5 and Panda (fingers locked) this prints the median
time of ``model.regressor`` (validated inputs, automatic path), of one raw
``pinocchio.computeJointTorqueRegressor`` call, their ratio, and the general path's time,
all measured in this process. Target: fast path <= 3x one raw call on UR5 and Panda (the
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


def median_us(fn, number: int = 2000, repeat: int = 15) -> float:
    """Median over ``repeat`` runs of the mean time of ``number`` calls, in microseconds."""
    times = timeit.repeat(fn, number=number, repeat=repeat)
    return float(np.median(times)) / number * 1e6


def main() -> None:
    rng = np.random.default_rng(0)
    models = {
        "planar 2-DoF": RobotModel.from_urdf(PLANAR_ARM_URDF),
        "ur5": RobotModel.from_example_robot_data("ur5"),
        "panda": RobotModel.from_example_robot_data("panda"),
    }
    header = (
        f"{'model':<14}{'regressor us':>14}{'raw call us':>13}{'ratio':>8}{'general us':>12}"
    )
    print(header)
    print("-" * len(header))
    for name, model in models.items():
        q = model.random_configuration(rng)
        v, vr, ar = rng.normal(size=(3, model.nv))
        pm, pd = model.pinocchio_model, model.pinocchio_model.createData()
        t_model = median_us(lambda: model.regressor(q, v, vr, ar))  # noqa: B023
        t_raw = median_us(lambda: pin.computeJointTorqueRegressor(pm, pd, q, v, ar))  # noqa: B023
        t_gen = median_us(
            lambda: model.regressor(q, v, vr, ar, path="general"),  # noqa: B023
            number=200,
        )
        print(f"{name:<14}{t_model:>14.2f}{t_raw:>13.2f}{t_model / t_raw:>8.2f}{t_gen:>12.1f}")
    print(f"\n(path: {', '.join(f'{n}={m.regressor_path}' for n, m in models.items())})")


if __name__ == "__main__":
    main()
