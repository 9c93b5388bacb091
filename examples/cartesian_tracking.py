"""Cartesian adaptive tracking: the MIT arm's tip draws a circle, parameters unknown.

The Cartesian variant of the Slotine-Li controller (paper, implementation aspects):
``qr_dot = J^-1 (x_d_dot + Lambda (x_d - x))`` with the matching ``qr_ddot``, and the same
law ``tau = Y a_hat - K_D s``, ``a_hat_dot = -Gamma Y^T s``. The plant is the reduced
closed-chain MIT arm of mit_arm.urdf; the controller adapts the paper's four
parameters from ``a_hat(0) = 0``. With ``--robot panda`` a 7-DoF Panda with an unknown
2 kg payload tracks a circle with its hand (redundant: a null-space term holds the
posture).

    python examples/cartesian_tracking.py --duration 2
    python examples/cartesian_tracking.py --robot panda --duration 2 --out cartesian
"""

from __future__ import annotations

import argparse
import sys

import numpy as np

from regressor_ctrl.case_study import true_paper_parameters
from regressor_ctrl.closed_chain import ClosedChainModel
from regressor_ctrl.control import CartesianAdaptiveController
from regressor_ctrl.dynamics import RobotModel, add_payload
from regressor_ctrl.models.mit_arm import MIT_ARM_URDF, PaperArmModel
from regressor_ctrl.parameterization import payload_parameters
from regressor_ctrl.simulation import simulate
from regressor_ctrl.trajectories import CartesianCircle

PANDA_READY = np.array([0.0, -0.4, 0.0, -2.0, 0.0, 1.6, 0.8])


def mit_arm(duration: float):
    """Plant, controller, trajectory, q0 for the MIT arm drawing a 6 cm radius circle."""
    plant = ClosedChainModel.from_urdf(MIT_ARM_URDF)
    q0 = np.deg2rad([30.0, 120.0])  # elbow at 90 deg, well inside 39..139 deg
    x0 = plant.frame_position(q0, "end_effector")
    radius = 0.06
    circle = CartesianCircle(x0 - [radius, 0.0, 0.0], radius, duration, "end_effector")
    controller = CartesianAdaptiveController(
        PaperArmModel(), "end_effector", Lambda_x=15.0, Kd=2.0, Gamma=0.2, axes=(0, 1),
        a_hat0=np.zeros(4),
    )  # fmt: skip
    # The simulator passes the circle's 3-D references; with axes=(0, 1) the controller
    # uses their x, y components. True value of the adapted a = [a1..a4], for the figure:
    controller.a_true = true_paper_parameters(plant)
    return plant, controller, circle, q0


def panda(duration: float):
    """Plant, controller, trajectory, q0 for the Panda's hand on a 10 cm circle."""
    nominal = RobotModel.from_example_robot_data("panda")
    plant = add_payload(nominal, "panda_hand", 2.0, (0.0, 0.0, 0.1))
    q0 = PANDA_READY
    x0 = plant.frame_position(q0, "panda_hand")
    radius = 0.1
    circle = CartesianCircle(
        x0 - [0.0, radius, 0.0], radius, duration, "panda_hand", normal=(1.0, 0.0, 0.0)
    )
    H0 = nominal.mass_matrix(q0)
    controller = CartesianAdaptiveController(
        payload_parameters(nominal, "panda_hand"), "panda_hand", Lambda_x=10.0,
        Kd=20.0 * (H0 + H0.T) / 2, Gamma=2.0, a_hat0=np.zeros(10), null_space_gain=5.0,
        q_null=q0,
    )  # fmt: skip
    return plant, controller, circle, q0


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--robot", choices=("mit_arm", "panda"), default="mit_arm")
    parser.add_argument("--duration", type=float, default=2.0, help="time for the circle (s)")
    parser.add_argument("--out", help="folder for the figures")
    parser.add_argument("--viz", action="store_true", help="show the run live in Meshcat")
    args = parser.parse_args(argv)
    if not args.duration > 0:
        parser.error("--duration must be positive")

    plant, controller, circle, q0 = (mit_arm if args.robot == "mit_arm" else panda)(
        args.duration
    )
    viewer = callback = None
    if args.viz:
        from regressor_ctrl.viz import MeshcatViewer

        viewer = MeshcatViewer(plant, ghost=False)  # shapes from the plant's own URDF
        callback = viewer.live_callback(realtime=True)
        print(f"open {viewer.url} to watch", file=sys.stderr)
    try:
        rate = 200.0 if args.robot == "mit_arm" else 500.0
        log = simulate(
            plant, controller, circle, args.duration + 0.5, control_rate=rate, q0=q0,
            plant_rate=10 * rate, callback=callback,
            a_true=getattr(controller, "a_true", "auto"),
        )  # fmt: skip
    finally:
        if viewer is not None:
            viewer.close()
    err_mm = 1e3 * np.abs(log.x - log.q_d)
    print(f"{args.robot}: circle of {circle.radius * 100:.0f} cm in {args.duration:g} s")
    print(f"max |x - x_d| per axis (mm): {np.round(err_mm.max(axis=0), 2)}")
    print(f"final |x - x_d| per axis (mm): {np.round(err_mm[-1], 3)}")
    if args.out:
        from regressor_ctrl.plotting import plot_parameter_estimates, plot_tracking_errors

        plot_tracking_errors({"Cartesian adaptive": log}, f"{args.out}/cartesian_errors.png")
        plot_parameter_estimates(log, f"{args.out}/cartesian_estimates.png")
        print(f"figures written to {args.out}/")
    return 0


if __name__ == "__main__":
    sys.exit(main())
