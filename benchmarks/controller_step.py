"""Adaptive controller step time against the model's regressor time, same process.

The Slotine-Li step is one regressor call plus O(nv m) algebra and input validation, so
the ratio (step / regressor) says how much the control layer adds on top of the model.
Columns (many short interleaved windows: ratios of the best windows, and in brackets the
median of the per-window ratios):

- ``step``: ``controller(t, q, v, q_d, v_d, a_d)`` with float64 arrays: for
  :class:`AdaptiveController` the one-function step (validation, reference signals, the
  model's unchecked regressor kernel, the law, the torque);
- ``/reg``: over ``model.regressor`` (validated), ``/param``: over the adapted
  coordinates' regressor ``parameterization.regressor`` (what ``speedup.py`` divides by);
- ``layered``: ``controller._step`` on inputs validated once (the layered step that list
  inputs and the subclasses take; its validation comes on top);
- for the Panda joint-space cases, ``floor``: a prototype of the least a NumPy step can
  do (not the library's code, and not bit-equal to it): the reference algebra as one
  concatenation and one matrix product whose last row probes NaN/inf, the two raw
  Pinocchio calls and the matrix subtraction, ``Y^T s`` and ``Y pi`` as two dot
  products, the Euler update as two vector operations, the rate as one and the damping
  as one (9 NumPy calls and the 2 raw calls, the payload kept inside the full parameter
  vector); ``2 raw`` is the two raw calls and the subtraction alone.

With the compiled kernel of :mod:`regressor_ctrl.accel` built, the Panda joint-space
controllers run the compiled step (``AdaptiveController.compiled_step``) over the compiled
regressor; the rows marked "pure Python" are the same controllers on a model created
without the kernel (the Python step over the Python regressor). Target (issue 10): step <=
1.3x its regressor on the Panda.

Run: ``.venv/bin/python benchmarks/controller_step.py``.
"""

from __future__ import annotations

import math
import time

import numpy as np
import pinocchio as pin

from regressor_ctrl import (
    AdaptiveController,
    CartesianAdaptiveController,
    RobotModel,
    accel,
    payload_parameters,
)
from regressor_ctrl.models.mit_arm import PaperArmModel

PANDA_Q0 = np.array([0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785])


def best_us(fns: dict, rounds: int = 200, number: int = 20) -> dict:
    """Per-call time (us) of each function over many short interleaved windows.

    Each window is ``number`` calls; on a loaded machine the shortest window is the least
    disturbed, and interleaving the functions round by round exposes all alike. Returns
    the best window of each (``out[k]``) and the median over rounds of the per-round
    ratio to ``fns["reg"]`` (``out[k + "~"]``).
    """
    clock = time.perf_counter_ns
    times: dict[str, list[float]] = {k: [] for k in fns}
    for fn in fns.values():
        fn()
    for _ in range(rounds):
        for k, fn in fns.items():
            t0 = clock()
            for _ in range(number):
                fn()
            times[k].append((clock() - t0) / number / 1000.0)
    reg = np.asarray(times["reg"])
    out = {k: float(np.min(t)) for k, t in times.items()}
    for k in fns:
        out[k + "~"] = float(np.median(np.asarray(times[k]) / reg))
    return out


def floor_step(model: RobotModel, payload_link: str | None, lam: float, kd: float, gamma):
    """The prototype step of the module docstring, for scalar Lambda, Kd and Gamma.

    Returns ``step(t, q, v, q_d, v_d, a_d) -> tau``; it agrees with the library's step
    to rounding (~1e-15 relative, checked in ``main``).
    """
    n = model.nv
    pm = model.pinocchio_model
    pd = pm.createData()
    pm0 = pm.copy()
    pm0.gravity = pin.Motion.Zero()
    jtr = pin.computeJointTorqueRegressor
    eye, Z = np.eye(n), np.zeros((n, n))
    E = np.hstack([eye, Z, -eye, Z, Z])  # z = [q, v, q_d, v_d, a_d]: e = E z
    Ed = np.hstack([Z, eye, Z, -eye, Z])
    V, Vd, Ad = (np.hstack([Z] * k + [eye] + [Z] * (4 - k)) for k in (1, 3, 4))
    S = Ed + lam * E
    qr_dot, qr_ddot = Vd - lam * E, Ad - lam * Ed
    M = np.vstack([V + 0.25 * qr_dot, V - 0.25 * qr_dot, qr_ddot, S, -kd * S, np.ones(5 * n)])
    z, out = np.empty(5 * n), np.empty(5 * n + 1)
    w1, w2, ar, s, minus_kd_s = (out[k * n : (k + 1) * n] for k in range(5))
    zero = np.zeros(n)
    p = model.n_params
    if payload_link is None:
        pi = np.zeros(p)
        neg_gamma = np.full(p, -gamma)
    else:
        param = payload_parameters(model, payload_link)
        pi = np.array(param.offset)
        rows = param.column_map[0]
        neg_gamma = np.zeros(p)
        neg_gamma[rows] = -gamma
    r, inc = np.zeros(p), np.empty(p)
    t_prev = [None]
    mul, add, cat, isfinite = np.multiply, np.add, np.concatenate, math.isfinite

    def step(t, q, v, q_d, v_d, a_d):
        if not (
            type(q) is type(v) is type(q_d) is type(v_d) is type(a_d) is np.ndarray
            and q.shape == v.shape == q_d.shape == v_d.shape == a_d.shape == (n,)
        ):
            raise TypeError("float64 arrays of shape (nv,)")
        cat((q, v, q_d, v_d, a_d), out=z)
        M.dot(z, out=out)
        if not isfinite(out[-1]):
            raise ValueError("NaN or inf")
        Y = jtr(pm, pd, q, w1, ar)
        Y -= jtr(pm0, pd, q, w2, zero)
        if t_prev[0] is not None and t > t_prev[0]:
            add(pi, mul(r, t - t_prev[0], inc), pi)
        t_prev[0] = t
        mul(neg_gamma, s.dot(Y), r)
        tau = Y.dot(pi)
        tau += minus_kd_s
        return tau

    return step


def bench(label, model, controller, q, v, desired, param=None, floor=None) -> None:
    rng = np.random.default_rng(0)
    vr, ar = rng.normal(size=model.nv), rng.normal(size=model.nv)
    clock = [0.0]
    x = controller._check(q, v, *desired)  # validated once, as the layered step's inputs

    def step():
        clock[0] += 1e-3
        controller(clock[0], q, v, *desired)

    def layered():
        clock[0] += 1e-3
        controller._step(clock[0], x)

    fns = {
        "reg": lambda: model.regressor(q, v, vr, ar),
        "param": (lambda: param.regressor(q, v, vr, ar)) if param is not None else None,
        "step": step,
        "layered": layered,
    }
    if floor is not None:
        jtr = pin.computeJointTorqueRegressor
        pm = model.pinocchio_model
        pd = pm.createData()
        zero = np.zeros(model.nv)

        def two():
            Y = jtr(pm, pd, q, v, ar)
            Y -= jtr(pm, pd, q, vr, zero)

        def floor_call():
            clock[0] += 1e-3
            floor(clock[0], q, v, *desired)

        fns.update(floor=floor_call, two=two)
    r = best_us({k: f for k, f in fns.items() if f is not None})
    reg = r["reg"]

    def ratio(k: str, den: str = "reg") -> str:
        return f"{r[k] / r[den]:4.2f}x" + (f" ({r[k + '~']:4.2f})" if den == "reg" else "")

    line = f"{label:<40s} regressor {reg:6.1f} us  step {r['step']:6.1f} us {ratio('step')}"
    line += f" /param {ratio('step', 'param')}" if "param" in r else " " * 14
    line += f"  layered {ratio('layered')}"
    if "floor" in r:
        line += f"  floor {ratio('floor')}  2 raw {ratio('two')}"
    print(line)


def main() -> None:
    print(
        "adaptive controller step vs regressor: ratios of the best of 200 interleaved windows "
        "of 20 calls (in brackets: the median of the per-window ratios); see the module "
        "docstring for the columns"
    )
    st = accel.status()
    print(
        "compiled kernel: "
        + (f"in use ({st.path})" if st.available else f"not in use ({st.reason})")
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
    q, v = PANDA_Q0, np.linspace(-0.5, 0.5, 7)
    joint_des = (q + 0.01, np.zeros(7), np.ones(7))
    payload = payload_parameters(panda, "panda_link7")
    floors = {
        "all": floor_step(panda, None, 10.0, 20.0, 0.1),
        "payload": floor_step(panda, "panda_link7", 10.0, 20.0, 1.0),
    }
    cases = {
        "all": AdaptiveController(panda, 10.0, 20.0, 0.1),
        "payload": AdaptiveController(payload, 10.0, 20.0, 1.0),
    }
    rng = np.random.default_rng(1)
    for key, ctrl in cases.items():  # the prototype computes the same law
        worst = 0.0
        for k in range(20):
            qk = q + rng.normal(0, 0.2, 7)
            args = (qk, rng.normal(0, 1, 7), qk + 0.01, rng.normal(0, 1, 7), np.ones(7))
            a, b = ctrl(1e-3 * k, *args), floors[key](1e-3 * k, *args)
            worst = max(worst, float(np.abs(a - b).max() / np.abs(a).max()))
        assert worst < 1e-12, (key, worst)
        ctrl.reset()
    floors = {  # fresh prototypes (their estimate moved in the check)
        "all": floor_step(panda, None, 10.0, 20.0, 0.1),
        "payload": floor_step(panda, "panda_link7", 10.0, 20.0, 1.0),
    }
    bench("Panda, all parameters (m=70)", panda, cases["all"], q, v, joint_des,
          param=panda, floor=floors["all"])  # fmt: skip
    bench("Panda, payload parameters (m=10)", panda, cases["payload"], q, v, joint_des,
          param=payload, floor=floors["payload"])  # fmt: skip
    with accel.disabled():
        panda_py = RobotModel.from_example_robot_data("panda")
    payload_py = payload_parameters(panda_py, "panda_link7")
    all_py = AdaptiveController(panda_py, 10.0, 20.0, 0.1)
    payload_ctrl_py = AdaptiveController(payload_py, 10.0, 20.0, 1.0)
    bench("Panda, all parameters, pure Python", panda_py, all_py, q, v, joint_des,
          param=panda_py)  # fmt: skip
    bench("Panda, payload, pure Python", panda_py, payload_ctrl_py, q, v, joint_des,
          param=payload_py)  # fmt: skip
    declared = AdaptiveController(payload, 10.0, 20.0, 1.0)  # the robust default in force
    declared.declare_imperfections(
        velocity_noise_std=0.005, encoder_resolution=1e-4, torque_limit=87.0
    )
    assert declared.dead_zone > 0
    bench("Panda, payload, dead zone declared", panda, declared, q, v, joint_des,
          param=payload)  # fmt: skip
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
        param=payload,
    )


if __name__ == "__main__":
    main()
