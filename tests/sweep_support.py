"""A small, fast sweep shared by the sweep tests (the closed-form MIT arm, 0.05 s runs)."""

from __future__ import annotations

import copy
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


def small_sweep(**changes: Any) -> dict[str, Any]:
    """A deep copy of :data:`SMALL_SWEEP` with top-level keys replaced."""
    out = copy.deepcopy(SMALL_SWEEP)
    out.update(copy.deepcopy(changes))
    return out
