"""A small, fast sweep shared by the sweep tests (the closed-form MIT arm, 0.05 s runs)."""

from __future__ import annotations

import copy
import os
import signal
from dataclasses import dataclass
from pathlib import Path
from typing import Any

#: 2 random payloads x 2 spawned noise seeds x 3 controllers = 12 runs of 11 control steps.
SMALL_SWEEP: dict[str, Any] = {
    "name": "small",
    "seed": 7,
    "duration": 0.05,
    "control_rate": 200.0,
    "plant_rate": 1000.0,
    "robot": {"name": "mit_arm", "plant": "closed_form"},
    "payload": {
        "link": "link2",
        "mass": {"uniform": [0.0, 1.0]},
        "com": {"uniform": [[0.0, -0.01, 0.0], [0.34, 0.01, 0.0]]},
        "samples": 2,
    },
    "trajectory": {
        "kind": "quintic",
        "q_start_deg": [20.0, 100.0],
        "q_end_deg": [21.0, 101.0],
        "motion_time": 0.04,
    },
    "imperfections": {"preset": "mit_arm"},
    "seeds": {"count": 2},
    "controllers": [
        {"name": "pd", "kind": "pd", "Kp": [40.0, 30.0], "Kd": 2.0},
        {"name": "ct", "kind": "computed_torque", "Lambda": [20.0, 15.0], "Kd": 2.0},
        {
            "name": "adaptive",
            "kind": "adaptive",
            "Lambda": [20.0, 15.0],
            "Kd": 2.0,
            "Gamma": 0.2,
            "options": {"discrete": True, "dead_zone": 0.0},
        },
    ],
}


#: ``pytest.mark.filterwarnings(SMALL_SWEEP_SATURATES)``: the MIT-arm preset's torque
#: limit clips the start of a small-sweep run (1 of its 11 samples, 9.1 %, above the 5 %
#: of the SaturationWarning), a warning in-process runs give and the sweep's
#: ``saturation_j`` columns record.
SMALL_SWEEP_SATURATES = (
    "ignore:the torque limit was active in 9.1 %:regressor_ctrl.exceptions.SaturationWarning"
)


def small_sweep(**changes: Any) -> dict[str, Any]:
    """A deep copy of :data:`SMALL_SWEEP` with top-level keys replaced."""
    out = copy.deepcopy(SMALL_SWEEP)
    out.update(copy.deepcopy(changes))
    return out


@dataclass(frozen=True)
class DiesOnce:
    """Run a task, but the first attempt of run ``run_id`` kills its own worker process.

    Deterministic worker loss: the attempt creates ``marker`` (shared by every worker on
    this machine) and sends SIGKILL to its process, so the worker dies while it holds the
    task; every later attempt, on whichever worker, runs :func:`run_task` normally.
    """

    marker: str
    run_id: int = 0

    def __call__(self, task: Any) -> dict[str, Any]:
        if task.run_id == self.run_id:
            try:
                fd = os.open(self.marker, os.O_CREAT | os.O_EXCL | os.O_WRONLY)
            except FileExistsError:
                pass
            else:
                os.write(fd, str(os.getpid()).encode())
                os.close(fd)
                os.kill(os.getpid(), signal.SIGKILL)
        from regressor_ctrl.sweep import run_task

        return run_task(task)


#: tests/data/turn_slide.urdf: a revolute joint (deg) carrying a prismatic one (mm).
TURN_SLIDE_URDF = str(Path(__file__).parent / "data" / "turn_slide.urdf")


def turn_slide_sweep() -> dict[str, Any]:
    """1 payload on the carriage x 2 seeds x (PD, adaptive) on the revolute+prismatic robot.

    The quintic moves the turn by 10 deg and the slide by 20 mm (the ``*_deg`` entries of
    a prismatic joint are in mm) in 0.04 s; 0.05 s runs.
    """
    return {
        "name": "turn_slide",
        "seed": 3,
        "duration": 0.05,
        "control_rate": 200.0,
        "plant_rate": 1000.0,
        "robot": {"urdf": TURN_SLIDE_URDF},
        "payload": {"link": "carriage", "mass": 0.3},
        "trajectory": {
            "kind": "quintic",
            "q_start_deg": [0.0, 0.0],
            "q_end_deg": [10.0, 20.0],
            "motion_time": 0.04,
        },
        "imperfections": {"preset": "ideal", "velocity_noise_std": 0.01},
        "seeds": {"count": 2},
        "controllers": [
            {"name": "pd", "kind": "pd", "Kp": [400.0, 800.0], "Kd": 20.0},
            {"name": "adaptive", "kind": "adaptive", "Lambda": 10.0, "Kd": 5.0, "Gamma": 0.01},
        ],
    }
