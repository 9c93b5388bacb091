"""Adaptive controller step time against the model's regressor time, same process.

The Slotine-Li step is one regressor call plus O(nv m) algebra and input validation, so
the ratio (step / regressor) says how much the control layer adds on top of the model.
Run: ``.venv/bin/python benchmarks/controller_step.py``.
"""

from __future__ import annotations

import timeit

import numpy as np

from regressor_ctrl import (
    AdaptiveController,
    CartesianAdaptiveController,
    RobotModel,
    payload_parameters,
)
from regressor_ctrl.models.mit_arm import PaperArmModel


def best_us(fn, number: int = 2000, repeat: int = 7) -> float:
    """Best over ``repeat`` runs of the mean time of ``fn()`` in microseconds.

    The minimum is the least disturbed by other processes on a shared machine.
    """
    fn()
    times = timeit.repeat(fn, number=number, repeat=repeat)
    return float(np.min(times)) / number * 1e6


def bench(label: str, model, controller, q, v, desired) -> None:
    rng = np.random.default_rng(0)
    vr, ar = rng.normal(size=model.nv), rng.normal(size=model.nv)
    t = [0.0]

    def step():
        t[0] += 1e-3
        controller(t[0], q, v, *desired)

    t_reg = best_us(lambda: model.regressor(q, v, vr, ar))
    t_step = best_us(step)
    print(
        f"{label:<44s} regressor {t_reg:8.1f} us   step {t_step:8.1f} us   "
        f"ratio {t_step / t_reg:5.2f}"
    )


def main() -> None:
    print("adaptive controller step vs regressor (best of 7 x 2000 calls)")
    mit = PaperArmModel()
    q, v = np.deg2rad([45.0, 134.0]), np.array([0.5, -0.3])
    joint_des = (q + 0.01, np.zeros(2), np.ones(2))
    bench(
        "MIT arm closed form, joint (m=4)",
        mit,
        AdaptiveController(mit, [20.0, 15.0], 2.0, 0.2),
        q,
        v,
        joint_des,
    )
    bench(
        "MIT arm closed form, Remark 3 (m=4)",
        mit,
        AdaptiveController.remark3(mit, 15.0, 15.0, 0.2),
        q,
        v,
        joint_des,
    )
    cart = CartesianAdaptiveController(mit, "end_effector", 20.0, 2.0, 0.2, axes=(0, 1))
    bench(
        "MIT arm closed form, Cartesian (m=4)",
        mit,
        cart,
        q,
        v,
        (cart.task_position(q) + 0.001, np.zeros(2), np.zeros(2)),
    )

    panda = RobotModel.from_example_robot_data("panda")
    q = np.array([0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785])
    v = np.linspace(-0.5, 0.5, 7)
    joint_des = (q + 0.01, np.zeros(7), np.ones(7))
    bench(
        "Panda, all parameters (m=70)",
        panda,
        AdaptiveController(panda, 10.0, 20.0, 0.1),
        q,
        v,
        joint_des,
    )
    payload = payload_parameters(panda, "panda_link7")
    bench(
        "Panda, payload parameters (m=10)",
        panda,
        AdaptiveController(payload, 10.0, 20.0, 1.0),
        q,
        v,
        joint_des,
    )
    cart = CartesianAdaptiveController(
        payload, "panda_hand", 10.0, 20.0, 1.0, null_space_gain=2.0, q_null=q
    )
    bench(
        "Panda, payload, Cartesian + null space",
        panda,
        cart,
        q,
        v,
        (cart.task_position(q) + 0.001, np.zeros(3), np.zeros(3)),
    )


if __name__ == "__main__":
    main()
