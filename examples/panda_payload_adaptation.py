"""A Franka Panda carrying an unknown payload: adapt its 10 inertial parameters.

The plant is the Panda of example-robot-data (fingers locked, 7 DoF) with a 2 kg payload
on ``panda_hand``, its centre of mass 0.1 m along the hand's z axis. Both controllers use
the same Slotine-Li law on the payload parameterisation (the nominal robot known, the
payload's ``[m, m c, I]`` unknown, ``a_hat(0) = 0``):

- "payload ignored": adaptation frozen at zero, i.e. the nominal model's feedforward;
- "adaptive": the estimates are adapted (``a_hat_dot = -Gamma Y^T s``).

The desired motion is a sum of sinusoids around a ready pose (persistently exciting), so
the estimates converge and the tracking error shrinks well below the frozen one.

    python examples/panda_payload_adaptation.py --duration 6 --out panda_results
"""

from __future__ import annotations

import argparse
import sys

import numpy as np

from regressor_ctrl.control import AdaptationOptions, AdaptiveController
from regressor_ctrl.dynamics import RobotModel, add_payload
from regressor_ctrl.parameterization import payload_parameters
from regressor_ctrl.simulation import simulate
from regressor_ctrl.trajectories import SinusoidTrajectory

READY = np.array([0.0, -0.4, 0.0, -2.0, 0.0, 1.6, 0.8])  # rad, away from singularities
LINK = "panda_hand"
MASS, COM = 2.0, (0.0, 0.0, 0.1)


def build(duration: float):
    nominal = RobotModel.from_example_robot_data("panda")
    plant = add_payload(nominal, LINK, MASS, COM)
    n = nominal.nv
    # two harmonics per joint, incommensurate frequencies, 0.25 + 0.1 rad amplitudes
    amplitudes = np.column_stack([np.full(n, 0.25), np.full(n, 0.1)])
    frequencies = np.column_stack([0.3 + 0.05 * np.arange(n), 0.71 + 0.09 * np.arange(n)])
    phases = np.column_stack([np.arange(n) * 0.9, np.arange(n) * 1.7])
    trajectory = SinusoidTrajectory(amplitudes, frequencies, phases=phases, offset=READY)
    return nominal, plant, trajectory


def run(duration: float, *, viewer=None):
    nominal, plant, trajectory = build(duration)
    param = payload_parameters(nominal, LINK)
    H0 = nominal.mass_matrix(READY)
    lam = 10.0
    gains = {"Lambda": lam, "Kd": 2 * lam * (H0 + H0.T) / 2, "Gamma": 2.0}
    logs = {}
    for label, frozen in (("payload ignored", True), ("adaptive", False)):
        controller = AdaptiveController(
            param, a_hat0=np.zeros(10), options=AdaptationOptions(frozen=frozen), **gains
        )
        callback = None if viewer is None else viewer.live_callback(realtime=True)
        logs[label] = simulate(
            plant, controller, trajectory, duration, control_rate=500.0, plant_rate=2000.0,
            callback=callback,
        )  # fmt: skip
    return nominal, logs


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--duration", type=float, default=6.0, help="simulated time (s)")
    parser.add_argument("--out", help="folder for the figures")
    parser.add_argument("--viz", action="store_true", help="show the runs live in Meshcat")
    args = parser.parse_args(argv)
    if not args.duration > 0:
        parser.error("--duration must be positive")

    viewer = None
    if args.viz:
        from regressor_ctrl.viz import MeshcatViewer

        viewer = MeshcatViewer(RobotModel.from_example_robot_data("panda"))
        print(f"open {viewer.url} to watch", file=sys.stderr)
    try:
        _, logs = run(args.duration, viewer=viewer)
    finally:
        if viewer is not None:
            viewer.close()

    half = args.duration / 2
    rms = {k: log.rms_error_deg(t_start=half) for k, log in logs.items()}
    for label, value in rms.items():
        print(f"{label:>16}: RMS error over the second half (deg) {np.round(value, 3)}")
    ratio = np.linalg.norm(rms["payload ignored"]) / np.linalg.norm(rms["adaptive"])
    print(f"the adaptive error is {ratio:.1f}x smaller than with the payload ignored")
    a_hat = logs["adaptive"].a_hat[-1]
    com = np.round(a_hat[1:4] / a_hat[0], 3)
    print(f"estimated mass {a_hat[0]:.3f} kg (true {MASS} kg), centre of mass {com} m")
    print(f"(true centre of mass {list(COM)} m)")
    if args.out:
        from regressor_ctrl.plotting import plot_parameter_estimates, plot_tracking_errors

        plot_tracking_errors(logs, f"{args.out}/panda_tracking_errors.png")
        plot_parameter_estimates(logs["adaptive"], f"{args.out}/panda_payload_estimates.png")
        print(f"figures written to {args.out}/")
    return 0


if __name__ == "__main__":
    sys.exit(main())
