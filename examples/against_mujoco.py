"""PD, computed torque and Slotine-Li adaptive control of a Panda simulated by MuJoCo.

The controllers know the Panda of example-robot-data (fingers locked, 7 DoF) and nothing
else. The plant is MuJoCo (:class:`regressor_ctrl.simulation.MujocoPlant`) compiling the
same URDF with what the controllers do not know:

- a 2 kg payload welded to ``panda_hand`` as a MuJoCo body, centre of mass 0.1 m along the
  hand's z axis, inertia of a 0.1 m cube about it;
- joint damping 1.0 N.m.s/rad and rotor inertia (armature) 0.1 kg.m^2 on every joint
  (values of the order that published MuJoCo Panda models use; the URDF has neither).

Controllers (500 Hz, the same feedback gains ``Lambda = 10 /s``, ``K_D = 20 H(q_ready)``):

- PD: ``tau = -K_D (e_dot + Lambda e)``, the adaptive law's feedback part, no model;
- computed torque with the nominal model (no payload, no damping, no armature), gains
  ``k1 = Lambda + 20``, ``k2 = 20 Lambda`` (the poles of the adaptive loop with exact
  estimates, since ``H^-1 K_D = 20``);
- adaptive (payload): Slotine-Li on the payload's 10 parameters (``payload_parameters``,
  ``a_hat(0) = 0``); damping and armature are not in its model: it can only absorb them
  into wrong payload estimates;
- adaptive (payload + rotors): the same law on the model with the regressor's rotor
  inertia and viscous columns (``extra_columns=("armature", "viscous")``), adapting the
  payload's 10 parameters AND the 7 armatures and 7 damping coefficients (24 unknowns,
  all starting at 0).

Both adaptive controllers use the rate-limited gain ``Gamma = (M / 60 + I / 10)^-1``
(:func:`regressor_ctrl.control.rate_limited_gamma`, ``M`` the regressor's excitation along
the desired motion): no direction adapts faster than 60 /s.

The desired motion is the sum of sinusoids of ``panda_payload_adaptation.py``. The script
prints, per controller, the max tracking error over the whole run and over its second
half (deg, worst joint), and the adaptive controller's final payload estimate.

    python examples/against_mujoco.py --duration 10
"""

from __future__ import annotations

import argparse
import sys

import numpy as np

from regressor_ctrl.control import (
    AdaptiveController,
    ComputedTorqueController,
    PDController,
    rate_limited_gamma,
)
from regressor_ctrl.dynamics import Payload, RobotModel
from regressor_ctrl.parameterization import Parameterization, payload_parameters
from regressor_ctrl.simulation import MujocoPlant, Unmodelled, simulate
from regressor_ctrl.trajectories import SinusoidTrajectory

READY = np.array([0.0, -0.4, 0.0, -2.0, 0.0, 1.6, 0.8])  # rad, away from singularities
LINK = "panda_hand"
PAYLOAD = Payload(2.0, (0.0, 0.0, 0.1), np.eye(3) * 2.0 * 0.1**2 / 6)  # 0.1 m cube
DAMPING, ARMATURE = 1.0, 0.1  # N.m.s/rad, kg.m^2 per joint, unknown to the controllers
LAMBDA, KD_SCALE = 10.0, 20.0
GAMMA0, MAX_RATE = 10.0, 60.0  # rate-limited adaptation gain (control.rate_limited_gamma)
CONTROL_RATE = 500.0


def trajectory(n: int) -> SinusoidTrajectory:
    """Two harmonics per joint, incommensurate frequencies, 0.25 + 0.1 rad amplitudes."""
    amplitudes = np.column_stack([np.full(n, 0.25), np.full(n, 0.1)])
    frequencies = np.column_stack([0.3 + 0.05 * np.arange(n), 0.71 + 0.09 * np.arange(n)])
    phases = np.column_stack([np.arange(n) * 0.9, np.arange(n) * 1.7])
    return SinusoidTrajectory(amplitudes, frequencies, phases=phases, offset=READY)


def payload_and_rotors(model: RobotModel) -> Parameterization:
    """The payload's 10 parameters plus every armature and viscous column of ``model``."""
    payload = payload_parameters(model, LINK)
    p, n = model.n_params, model.nv
    extra = np.arange(p - 2 * n, p)  # the armature then viscous columns (dynamics docs)
    S = np.zeros((p, 10 + 2 * n))
    S[:, :10] = payload.S
    S[extra, 10 + np.arange(2 * n)] = 1.0
    P = np.zeros((10 + 2 * n, p))
    P[:10] = payload.coordinate_map
    P[10 + np.arange(2 * n), extra] = 1.0
    names = payload.names + [model.parameter_names[i] for i in extra]
    return Parameterization(model, S, model.parameters, names, P)


def run(duration: float) -> dict:
    nominal = RobotModel.from_example_robot_data("panda")
    with_rotors = RobotModel.from_example_robot_data(
        "panda", extra_columns=("armature", "viscous")
    )  # the same robot, its regressor with rotor-inertia and viscous columns (all 0)
    plant = MujocoPlant.from_model(
        nominal,
        unmodelled=Unmodelled(
            damping=DAMPING, armature=ARMATURE, payload_link=LINK, payload=PAYLOAD
        ),
    )
    Kd = KD_SCALE * nominal.mass_matrix(READY)
    traj = trajectory(nominal.nv)
    payload, extended = payload_parameters(nominal, LINK), payload_and_rotors(with_rotors)

    def gain(param: Parameterization) -> np.ndarray:
        times = np.linspace(0.0, 10.0, 201)  # excitation along 10 s of the trajectory
        return rate_limited_gamma(param, traj, Kd, times, gamma0=GAMMA0, max_rate=MAX_RATE)

    controllers = {
        "PD": PDController(Kp=LAMBDA * Kd, Kd=Kd),
        "computed torque": ComputedTorqueController(
            nominal, k1=LAMBDA + KD_SCALE, k2=LAMBDA * KD_SCALE
        ),
        "adaptive (payload)": AdaptiveController(
            payload, Lambda=LAMBDA, Kd=Kd, Gamma=gain(payload)
        ),
        "adaptive (payload + rotors)": AdaptiveController(
            extended, Lambda=LAMBDA, Kd=Kd, Gamma=gain(extended)
        ),
    }  # fmt: skip
    return {
        name: simulate(plant, c, traj, duration, control_rate=CONTROL_RATE)
        for name, c in controllers.items()
    }


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--duration", type=float, default=10.0, help="simulated time (s)")
    args = parser.parse_args(argv)
    if not args.duration > 0:
        parser.error("--duration must be positive")
    logs = run(args.duration)
    half = args.duration / 2
    print(f"{'controller':>28}  max |e| (deg)  second half (deg)   (worst joint)")
    for name, log in logs.items():
        err = np.rad2deg(np.abs(log.q - log.q_d))
        late = err[log.t >= half]
        print(f"{name:>28}: {err.max():12.3f}  {late.max():12.3f}")
    for name in ("adaptive (payload)", "adaptive (payload + rotors)"):
        a_hat = logs[name].a_hat[-1]
        com = np.round(a_hat[1:4] / a_hat[0], 3)
        print(f"{name}: payload mass {a_hat[0]:.3f} kg (true {PAYLOAD.mass} kg), centre "
              f"of mass {com.tolist()} m (true {PAYLOAD.com.tolist()} m)")  # fmt: skip
    rotors = logs["adaptive (payload + rotors)"].a_hat[-1][10:]
    n = rotors.size // 2
    print(f"adaptive (payload + rotors): armature {np.round(rotors[:n], 3).tolist()} kg.m^2 "
          f"(true {ARMATURE}), damping {np.round(rotors[n:], 2).tolist()} N.m.s/rad "
          f"(true {DAMPING})")  # fmt: skip
    return 0


if __name__ == "__main__":
    sys.exit(main())
