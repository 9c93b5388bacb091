"""How the costs grow with the number of joints: serial chains of 2 to 32 revolute joints.

For each chain (links of 0.3 m alternating between z and y axes, 1 kg each, written as a
URDF here): ``RobotModel.regressor`` (us), one raw ``computeJointTorqueRegressor`` call
(us), the adaptive controller's step adapting all ``10 N`` parameters (us), and the
simulated seconds per wall-clock second of a 0.5 s adaptive run (1 kHz control, the
default plant rate, a small sinusoid around a bent posture). Times are the best of 30
interleaved rounds of about 1 ms of calls each (the machine is shared: the minimum is the
least disturbed, and the ratios between columns are what carries over).

Run: ``PYTHONPATH=src python benchmarks/scaling.py``
"""

from __future__ import annotations

import time
import timeit

import numpy as np
import pinocchio as pin

import regressor_ctrl as rc


def chain_urdf(n: int) -> str:
    """A serial chain of ``n`` revolute joints, alternately about z and y."""
    links = ['<link name="base"/>']
    joints = []
    parent = "base"
    for i in range(n):
        axis = "0 0 1" if i % 2 == 0 else "0 1 0"
        links.append(
            f'<link name="l{i}"><inertial><origin xyz="0.15 0 0"/><mass value="1.0"/>'
            '<inertia ixx="0.002" ixy="0" ixz="0" iyy="0.008" iyz="0" izz="0.008"/>'
            "</inertial></link>"
        )
        origin = "0 0 0" if i == 0 else "0.3 0 0"
        joints.append(
            f'<joint name="j{i}" type="revolute"><parent link="{parent}"/>'
            f'<child link="l{i}"/><origin xyz="{origin}"/><axis xyz="{axis}"/>'
            '<limit lower="-3" upper="3" effort="100" velocity="10"/></joint>'
        )
        parent = f"l{i}"
    return f'<robot name="chain{n}">{"".join(links)}{"".join(joints)}</robot>'


def interleaved(fns: dict, rounds: int = 30) -> dict:
    """Best per-call time (us) of each function over rounds that time them all in turn.

    Each timing covers about 1 ms of calls, short enough to run within one time slice of
    a shared machine; the minimum over the rounds is the least disturbed. The ratios are
    those of the minima.
    """
    number = {}
    for k, fn in fns.items():
        fn()
        once = timeit.timeit(fn, number=3) / 3
        number[k] = max(3, int(1e-3 / max(once, 1e-7)))
    times: dict = {k: [] for k in fns}
    for _ in range(rounds):
        for k, fn in fns.items():
            times[k].append(timeit.timeit(fn, number=number[k]) / number[k] * 1e6)
    out = {k: float(np.min(t)) for k, t in times.items()}
    out["regressor/raw"] = out["regressor"] / out["raw"]
    out["step/regressor"] = out["step"] / out["regressor"]
    return out


def main() -> None:
    print(f"{'joints':>6}{'regressor us':>14}{'raw us':>9}{'ratio':>7}{'step us':>10}"
          f"{'step/reg':>10}{'sim s/s':>9}{'plant Hz':>10}")  # fmt: skip
    for n in (2, 4, 8, 16, 32):
        model = rc.RobotModel.from_urdf(chain_urdf(n))
        rng = np.random.default_rng(0)
        q0 = np.where(np.arange(n) % 2 == 1, 0.3, 0.0)
        v, vr, ar = rng.normal(scale=0.3, size=(3, n))
        pm, pd = model.pinocchio_model, model.pinocchio_model.createData()
        ctrl = rc.AdaptiveController(model, Lambda=10.0, Kd=5.0, Gamma=0.01)
        clock = [0.0]

        def step(ctrl=ctrl, clock=clock, q0=q0, v=v):
            clock[0] += 1e-3
            ctrl(clock[0], q0, v, q0 + 0.01, v * 0, v * 0)

        jtr = pin.computeJointTorqueRegressor
        t = interleaved(
            {
                "regressor": lambda: model.regressor(q0, v, vr, ar),  # noqa: B023
                "raw": lambda: jtr(pm, pd, q0, v, ar),  # noqa: B023
                "step": step,
            },
        )
        traj = rc.SinusoidTrajectory(np.full((n, 1), 0.1), np.full((n, 1), 0.5), offset=q0)
        sim = rc.AdaptiveController(model, Lambda=10.0, Kd=5.0, Gamma=0.01)
        rc.simulate(model, sim, traj, 0.01, control_rate=1000.0)
        walls = []
        for _ in range(3):
            t0 = time.perf_counter()
            log = rc.simulate(model, sim, traj, 0.5, control_rate=1000.0)
            walls.append(time.perf_counter() - t0)
        print(f"{n:>6}{t['regressor']:>14.1f}{t['raw']:>9.1f}{t['regressor/raw']:>7.2f}"
              f"{t['step']:>10.1f}{t['step/regressor']:>10.2f}{0.5 / np.median(walls):>9.2f}"
              f"{log.plant_rate:>10.0f}")  # fmt: skip


if __name__ == "__main__":
    main()
