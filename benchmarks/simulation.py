"""Simulated seconds per wall-clock second of the closed-loop simulator, same process.

Cases (each a full :func:`regressor_ctrl.simulate` run with logging; best of 3 runs, and
best of 5 for the micro-timings, since other processes' load can only add time):

- the MIT-arm case study: Slotine-Li adaptive controller (paper gains, a_hat(0) = 0) on
  the closed-form plant with the paper's imperfections, 200 Hz control, plant at 2 kHz;
  the same on the URDF four-bar reduced to 2 coordinates, and on Pinocchio's
  constraintDynamics of the closed tree;
- Panda (fingers locked) with an unknown 2 kg payload, adapting the payload's 10
  parameters, 1 kHz control, plant at 10 kHz (the default 10x) and at 2 kHz.

Baseline, measured in the same run: the bare cost of the work the simulator must do, i.e.
``4 * substeps`` plant ``forward_dynamics`` calls plus one controller call per control
period, timed in a tight loop at a fixed state. ``overhead`` = wall time / bare cost: what
the loop adds (measurement, friction, logging, RK4 vector algebra, divergence checks). For
the closed-chain URDF plants the bare loop also profits from the model's per-configuration
cache (the loop-closure solve at a fixed q), so their overhead includes those solves.

Run: ``.venv/bin/python benchmarks/simulation.py``
"""

from __future__ import annotations

import time
import timeit

import numpy as np

from regressor_ctrl import (
    AdaptiveController,
    ClosedChainModel,
    Imperfections,
    QuinticTrajectory,
    RobotModel,
    SinusoidTrajectory,
    add_payload,
    payload_parameters,
    simulate,
)
from regressor_ctrl.models.mit_arm import MIT_ARM_URDF, PaperArmModel

Q_S, Q_E = np.deg2rad([20.0, 100.0]), np.deg2rad([70.0, 160.0])
PANDA_Q0 = np.array([0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785])


def best_us(fn, number: int = 300, repeat: int = 5) -> float:
    """Best over ``repeat`` runs of the mean time of ``fn()`` in microseconds."""
    fn()
    return float(np.min(timeit.repeat(fn, number=number, repeat=repeat))) / number * 1e6


def bench(label, plant, make_controller, traj, duration, control_rate, plant_rate, **kw):
    ctrl = make_controller()
    simulate(
        plant,
        ctrl,
        traj,
        min(duration, 0.05),
        control_rate=control_rate,
        plant_rate=plant_rate,
        **kw,
    )  # fmt: skip  (warm-up: caches, imports)
    walls = []
    for _ in range(3):  # best of 3 runs: the machine is shared, others' load only adds
        t0 = time.perf_counter()
        log = simulate(plant, ctrl, traj, duration, control_rate=control_rate,
                       plant_rate=plant_rate, **kw)  # fmt: skip
        walls.append(time.perf_counter() - t0)
    wall = float(np.min(walls))
    # bare cost at a mid-motion state
    k = log.n_samples // 3
    q, v, tau = log.q[k], log.v[k], log.tau_applied[k]
    fd = (
        plant.constraint_plant().forward_dynamics
        if kw.get("dynamics") == "constraint"
        else (plant.forward_dynamics)
    )
    t_fd = best_us(lambda: fd(q, v, tau))
    probe = make_controller()
    qd, vd, ad = log.q_d[k], log.v_d[k], log.a_d[k]
    t_ctrl = best_us(lambda: probe(0.1, q, v, qd, vd, ad))
    periods = log.n_samples - 1
    substeps = round(plant_rate / control_rate)
    bare = periods * (4 * substeps * t_fd + t_ctrl) * 1e-6
    print(
        f"{label:<46}{control_rate:>6.0f}{plant_rate:>7.0f}{duration / wall:>9.2f}"
        f"{wall / duration * 1e3:>10.1f}{t_fd:>8.1f}{t_ctrl:>8.1f}{wall / bare:>9.2f}"
    )
    return log


def main() -> None:
    header = (
        f"{'case':<46}{'ctl Hz':>6}{'pl Hz':>7}{'sim s/s':>9}{'ms/sim s':>10}"
        f"{'fd us':>8}{'ctl us':>8}{'overhead':>9}"
    )
    print(header)
    print("-" * len(header))

    # --- MIT arm case study -------------------------------------------------------------
    paper = PaperArmModel()
    traj = QuinticTrajectory(Q_S, Q_E, 0.5)

    def paper_adaptive():
        return AdaptiveController(PaperArmModel(), Lambda=[20.0, 15.0], Kd=2.0, Gamma=0.2)

    imp = Imperfections.mit_arm()
    log = bench("MIT arm, closed form, adaptive, imperfections", paper, paper_adaptive, traj,
                1.0, 200.0, 2000.0, imperfections=imp)  # fmt: skip
    bench("MIT arm, closed form, adaptive, ideal", paper, paper_adaptive, traj, 1.0, 200.0,
          2000.0)  # fmt: skip
    urdf_arm = ClosedChainModel.from_urdf(MIT_ARM_URDF)
    bench("MIT arm, URDF four-bar reduced, adaptive", urdf_arm, paper_adaptive, traj, 1.0,
          200.0, 2000.0, imperfections=imp)  # fmt: skip
    bench("MIT arm, URDF constraintDynamics, adaptive", urdf_arm, paper_adaptive, traj, 1.0,
          200.0, 2000.0, imperfections=imp, dynamics="constraint")  # fmt: skip
    err = log.max_error_deg(0.0, 0.5)

    # --- Panda with an unknown payload -------------------------------------------------
    nominal = RobotModel.from_example_robot_data("panda")
    plant = add_payload(nominal, "panda_link7", 2.0, com=(0.02, 0.0, 0.12),
                        inertia=np.diag([0.01, 0.01, 0.005]))  # fmt: skip
    param = payload_parameters(nominal, "panda_link7")
    rng = np.random.default_rng(0)
    ptraj = SinusoidTrajectory(
        np.column_stack([np.full(7, 0.4), np.full(7, 0.2)]),
        np.column_stack([rng.uniform(1.0, 2.0, 7), rng.uniform(2.5, 4.0, 7)]) / (2 * np.pi),
        offset=PANDA_Q0,
    )

    def panda_adaptive():
        gamma = [20, 2, 2, 2, 0.2, 0.2, 0.2, 0.2, 0.2, 0.2]
        return AdaptiveController(param, Lambda=10.0, Kd=20.0, Gamma=gamma)

    bench("Panda + 2 kg payload, adaptive (payload, 10)", plant, panda_adaptive, ptraj,
          0.5, 1000.0, 10000.0)  # fmt: skip
    bench("Panda + 2 kg payload, adaptive (payload, 10)", plant, panda_adaptive, ptraj,
          0.5, 1000.0, 2000.0)  # fmt: skip

    print(
        "\nsim s/s: simulated seconds per wall-clock second (> 1: faster than real time);"
        "\noverhead: wall time / (4 x substeps x fd + controller) per period."
        f"\n(MIT arm adaptive with imperfections: max error over the motion {err.round(3)} "
        "deg)"
    )


if __name__ == "__main__":
    main()
