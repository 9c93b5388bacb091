"""The controller-side step API driving a robot in another process at 1 kHz wall clock.

The "robot" is a separate process (this script started again with ``--serve-plant``):
the MIT arm of the paper with a 0.6 kg tip load (closed form, true ``a = [0.192, 0.098,
0.109, 0]`` kg.m^2), integrated by RK4 at twice the control rate with friction, its
encoders quantized to 0.045 deg, its motors saturating at 9 N.m. Every millisecond of
wall-clock time it sends a measurement ``(k, stamp, q, v)`` over a UDP socket on the
loopback interface (127.0.0.1), waits for the torque until 80 % of the period (holding the
last one if the answer is late: a missed deadline) and integrates one period. A tick that
starts more than a period late (an overloaded machine) is counted and the schedule
restarts from it.

This process is the controller: for each measurement it calls
``tau = loop.step(t, q, v, stamp=stamp)`` of a :class:`regressor_ctrl.loop.ControlLoop`
holding the paper's Slotine-Li adaptive controller (``a_hat(0) = 0``) and a sinusoidal
reference, with the safety layer of :class:`regressor_ctrl.loop.SafetyLimits` (limits
from the packaged ``mit_arm.urdf``, a measurement age watchdog (``--max-age``, default 20 ms:
on a quiet machine a 1 kHz loop keeps its measurements under 1 ms old, but a shared one
can deschedule either process for several ms),
braking damping from the
arm's inertia). With ``--fault nan`` the robot's encoders return NaN from ``--fault-at``
on; with ``--fault stale`` its driver keeps resending the last packet (stale stamps):
the watchdog trips and the loop brakes the arm to rest.

It prints the step latency percentiles (p50/p99/max), overruns of the 1 ms budget, the
robot's missed deadlines, the fault and the arm's speed before and after it.

    python examples/realtime_loop.py --duration 3
    python examples/realtime_loop.py --duration 3 --fault nan --fault-at 1.5
"""

from __future__ import annotations

import argparse
import contextlib
import json
import socket
import struct
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

from regressor_ctrl.closed_chain import ClosedChainModel

NV = 2
A_TRUE = [0.192, 0.098, 0.109, 0.0]  # kg.m^2, the MIT arm with a 0.6 kg tip load
MEAS = struct.Struct(f"<qd{2 * NV}d")  # k, stamp (s, monotonic clock), q, v
CMD = struct.Struct(f"<q{NV}d")  # k, tau
STOP = -1


def reference():
    from regressor_ctrl.trajectories import SinusoidTrajectory

    return SinusoidTrajectory(
        amplitudes=np.deg2rad([[15.0], [20.0]]), frequencies=[[0.5], [0.7]],
        offset=np.deg2rad([45.0, 135.0]),
    )  # fmt: skip


# --- the robot process --------------------------------------------------------------------
def serve_plant(port: int, duration: float, rate: float, fault: str, fault_at: float) -> None:
    """Play the robot: 1 kHz wall clock, measurement out, torque in, integrate."""
    from regressor_ctrl.models.mit_arm import PaperArmModel
    from regressor_ctrl.simulation import Friction, Imperfections, RK4Plant

    dt = 1.0 / rate
    imp = Imperfections.mit_arm(gain_error=None, velocity_noise_std=None)
    sensors = imp.resolve(NV)
    plant = RK4Plant(PaperArmModel(A_TRUE), 2.0 * rate,
                     friction=Friction.from_imperfections(imp, NV))  # fmt: skip
    q_d, v_d, _ = reference()(0.0)
    plant.reset(q_d, v_d)
    q, v = plant.q, plant.v
    sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    sock.bind(("127.0.0.1", 0))
    sock.connect(("127.0.0.1", port))
    sock.sendall(struct.pack("<q", sock.getsockname()[1]))  # hello: our port
    tau = np.zeros(NV)
    missed = late_ticks = 0
    speeds = []
    n = round(duration * rate)
    rng = np.random.default_rng(0)
    start = time.monotonic()
    packet = b""
    for k in range(n):
        tick = start + k * dt
        now = time.monotonic()
        if now > tick + dt:  # a whole period behind: count it, restart the schedule here
            late_ticks += 1
            start, tick = now - k * dt, now
        elif now < tick:
            time.sleep(tick - now)
        t = k * dt
        if fault == "stale" and t >= fault_at and packet:
            pass  # a frozen driver: resend the last packet (old stamp, old state)
        else:
            qm, vm = sensors.measure(q, v, rng)
            if fault == "nan" and t >= fault_at:
                qm = np.full(NV, np.nan)
            packet = MEAS.pack(k, time.monotonic(), *qm, *vm)
        sock.sendall(packet)
        deadline = tick + 0.8 * dt
        got = False
        while not got:
            remaining = deadline - time.monotonic()
            if remaining <= 0:
                break
            sock.settimeout(remaining)
            try:
                data = sock.recv(CMD.size)
            except TimeoutError:
                break
            kk, *values = CMD.unpack(data)
            if kk == k or (fault == "stale" and t >= fault_at):
                tau, got = np.array(values), True
        if not got:
            missed += 1  # hold the last torque for this period
        q, v = plant.step(sensors.actuate(tau), dt)
        speeds.append(float(np.abs(v).max()))
    sock.settimeout(1.0)
    report = {"missed": missed, "late_ticks": late_ticks, "speeds": speeds,
              "final_speed": speeds[-1]}  # fmt: skip
    sock.sendall(MEAS.pack(STOP, 0.0, *np.zeros(2 * NV)))
    sock.sendall(json.dumps(report).encode())
    sock.close()


def _receive(sock: socket.socket, size: int) -> bytes:
    """Next datagram, skipping the errors of commands sent after the robot closed its socket.

    On a connected UDP socket a datagram that reached no socket (the robot stopped while
    a late command was in flight) comes back as ``ConnectionRefusedError`` on a later
    call; the datagrams the robot sent before closing (its STOP and its report) are still
    queued, so reading goes on.
    """
    while True:
        try:
            return sock.recv(size)
        except ConnectionRefusedError:
            continue


# --- the controller process ----------------------------------------------------------------
def run(duration: float, rate: float, fault: str, fault_at: float, max_age: float) -> dict:
    """Start the robot process, serve its measurements, return the statistics."""
    from regressor_ctrl import AdaptiveController
    from regressor_ctrl.loop import ControlLoop, SafetyLimits
    from regressor_ctrl.models.mit_arm import MIT_ARM_URDF, PaperArmModel

    urdf_arm = ClosedChainModel.from_urdf(MIT_ARM_URDF)
    model = PaperArmModel()
    safety = SafetyLimits.from_model(urdf_arm, max_age=max_age, stop_model=model)
    controller = AdaptiveController(model, Lambda=[20.0, 15.0], Kd=2.0, Gamma=0.2)
    loop = ControlLoop(controller, reference(), safety=safety, period=1.0 / rate)
    loop.reset()

    sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    sock.bind(("127.0.0.1", 0))
    sock.settimeout(30.0)
    port = sock.getsockname()[1]
    child = subprocess.Popen(
        [sys.executable, str(Path(__file__).resolve()), "--serve-plant", str(port),
         "--duration", str(duration), "--rate", str(rate), "--fault", fault,
         "--fault-at", str(fault_at)],
    )  # fmt: skip
    report: dict = {}
    fault_speed = None
    try:
        _hello, addr = sock.recvfrom(8)
        sock.connect(addr)
        epoch = None
        while True:
            data = _receive(sock, 65536)
            if len(data) != MEAS.size:
                continue
            k, stamp, *x = MEAS.unpack(data)
            if k == STOP:
                report = json.loads(_receive(sock, 1 << 20).decode())
                break
            if epoch is None:
                epoch = stamp
            t = time.monotonic() - epoch  # the loop's clock: wall time since the start
            was_running = not loop.stopped
            tau = loop.step(t, np.array(x[:NV]), np.array(x[NV:]), stamp=stamp - epoch)
            if was_running and loop.stopped:
                fault_speed = k
            with contextlib.suppress(ConnectionRefusedError):  # the robot has stopped
                sock.send(CMD.pack(k, *tau))
        child.wait(timeout=30.0)
    finally:
        if child.poll() is None:
            child.kill()
            child.wait()
        sock.close()
    timing = loop.timing.summary()
    speeds = np.asarray(report.get("speeds", [np.nan]))
    out = {
        "timing": timing,
        "missed_deadlines": report.get("missed"),
        "late_ticks": report.get("late_ticks"),
        "fault": None if loop.fault is None else loop.fault.kind,
        "fault_time": None if loop.fault is None else loop.fault.time,
        "speed_at_fault": None if fault_speed is None else float(speeds[fault_speed]),
        "final_speed": float(speeds[-1]),
        "a_hat": controller.a_hat.tolist(),
        "child_pid": child.pid,
        "child_returncode": child.returncode,
        "steps": int(timing["count"]),
    }
    return out


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--duration", type=float, default=3.0, help="wall-clock run (s)")
    parser.add_argument("--rate", type=float, default=1000.0, help="control rate (Hz)")
    parser.add_argument("--fault", choices=("none", "nan", "stale"), default="none")
    parser.add_argument("--fault-at", type=float, default=1.5, help="fault time (s)")
    parser.add_argument("--max-age", type=float, default=0.02,
                        help="watchdog: oldest usable measurement (s)")  # fmt: skip
    parser.add_argument("--json", action="store_true", help="print the statistics as JSON")
    parser.add_argument("--serve-plant", type=int, metavar="PORT", help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if not (args.duration > 0 and args.rate > 0):
        parser.error("--duration and --rate must be positive")
    if args.serve_plant is not None:
        serve_plant(args.serve_plant, args.duration, args.rate, args.fault, args.fault_at)
        return 0
    out = run(args.duration, args.rate, args.fault, args.fault_at, args.max_age)
    if args.json:
        print(json.dumps(out))
        return 0
    tm = out["timing"]
    print(f"{out['steps']} steps at {args.rate:g} Hz over {args.duration:g} s of wall clock")
    print(f"step latency: p50 {tm['p50_us']:.1f} us, p99 {tm['p99_us']:.1f} us, "
          f"max {tm['max_us']:.1f} us; overruns of the {1e3 / args.rate:g} ms budget: "
          f"{tm['overruns']}")  # fmt: skip
    print(f"robot: missed deadlines {out['missed_deadlines']}, late ticks {out['late_ticks']}")
    if out["fault"] is None:
        print(f"no fault; final speed {out['final_speed']:.3f} rad/s")
    else:
        print(f"fault: {out['fault']} at t = {out['fault_time']:.3f} s; speed "
              f"{out['speed_at_fault']:.3f} rad/s then, {out['final_speed']:.5f} rad/s at the "
              "end (safe stop)")  # fmt: skip
    print(f"a_hat = {np.round(out['a_hat'], 4).tolist()} (true {A_TRUE})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
