"""Adaptive controller step time against the model's regressor time, same process.

The Slotine-Li step is one regressor call plus O(nv m) algebra and input validation, so
the ratio (step / regressor) says how much the control layer adds on top of the model.
``kernel`` is ``controller._step`` on inputs validated once (what the validation costs is
step - kernel); ``one ufunc`` is one ``np.subtract`` on two ``(nv,)`` vectors, the unit
of the kernel's remaining cost: the Panda payload step makes about 26 such NumPy calls
around its regressor (7 for the reference algebra, 2 for the projection and ``Y^T s``,
12 in the trapezoidal ``AdaptationLaw.step``, 5 for the torque), so the ratio's floor
without fusing those calls into compiled code is about ``1 + 26 * (one ufunc)``.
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


def best_us(fns: dict, rounds: int = 10, number: int = 20, repeat: int = 30) -> dict:
    """Best per-call time (us) of each function over many short interleaved windows.

    Each window is ``number`` calls; on a loaded machine the shortest window is the least
    disturbed, and interleaving the functions round by round exposes all alike. Returns
    the best time of each and, under ``"<k>/reg"``, its ratio to ``fns["reg"]``'s.
    """
    best = {k: np.inf for k in fns}
    for fn in fns.values():
        fn()
    for _ in range(rounds):
        for k, fn in fns.items():
            w = min(timeit.repeat(fn, number=number, repeat=repeat)) / number * 1e6
            best[k] = min(best[k], w)
    out = dict(best)
    for k in fns:
        out[f"{k}/reg"] = best[k] / best["reg"]
    return out


def bench(label: str, model, controller, q, v, desired) -> None:
    rng = np.random.default_rng(0)
    vr, ar = rng.normal(size=model.nv), rng.normal(size=model.nv)
    t = [0.0]
    x = controller._check(q, v, *desired)  # validated once, as the kernel's inputs

    def step():
        t[0] += 1e-3
        controller(t[0], q, v, *desired)

    def kernel():
        t[0] += 1e-3
        controller._step(t[0], x)

    r = best_us(
        {
            "reg": lambda: model.regressor(q, v, vr, ar),
            "step": step,
            "kernel": kernel,
            "ufunc": lambda: np.subtract(q, v),
        }
    )
    print(
        f"{label:<40s} regressor {r['reg']:7.1f} us  step {r['step']:7.1f} us "
        f"({r['step/reg']:4.2f}x)  kernel {r['kernel/reg']:4.2f}x  "
        f"one ufunc {r['ufunc/reg']:5.3f}x"
    )


def main() -> None:
    print(
        "adaptive controller step vs regressor (best of 300 interleaved windows of 20 calls; "
        "kernel: _step on inputs validated once; one ufunc: np.subtract on (nv,))"
    )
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
