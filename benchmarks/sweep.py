"""Parallel efficiency and per-run overhead of the sweep backends, against a plain loop.

Workload: the MIT arm on the closed-form plant with the paper's imperfections (the
example sweep's runs, shortened to ``--duration`` s, default 2: runs of real length; at
0.5 s the fixed per-task cost is a visible share), ``--runs`` runs (default 48: 16 random
payloads x 3 controllers x 1 seed).

Measured in the same process:

- ``loop``: ``[run_task(t) for t in tasks]`` (after one warm-up run that loads the model);
- ``startup`` of each backend: the wall time of mapping one trivial task
  (:func:`~regressor_ctrl.sweep.backends.thread_settings`): pool / cluster start and stop;
- each backend with 1 worker and with 2 workers on the same tasks.

Reported: ``overhead per run`` = (T_1 worker - startup - T_loop) / runs, what a backend adds
to each run (pickling the task and the row, scheduling, the worker's own model load); and
the parallel efficiency ``E = T_loop / (2 (T_2 workers - startup))`` (1 = perfect use of
2 cores; ``E_total`` includes the startup). The cores are shared with whatever else runs:
the load average is printed with the numbers, and efficiency can only be as good as the
cores are free.

Run: ``.venv/bin/python benchmarks/sweep.py [--runs 48] [--duration 2]
[--backends local dask ray]``
"""

from __future__ import annotations

import argparse
import json
import os
import time

from regressor_ctrl.sweep import SweepSpec, expand, map_tasks, run_task
from regressor_ctrl.sweep.backends import thread_settings


def workload(n_payloads: int, duration: float) -> SweepSpec:
    return SweepSpec.from_dict(
        {
            "name": "bench",
            "seed": 1,
            "duration": duration,
            "control_rate": 200.0,
            "plant_rate": 2000.0,
            "robot": {"name": "mit_arm", "plant": "closed_form"},
            "payload": {
                "link": "link2",
                "mass": {"uniform": [0.0, 1.0]},
                "com": {"uniform": [[-0.05, -0.0125, 0.0], [0.34, 0.0125, 0.0]]},
                "samples": n_payloads,
            },
            "trajectory": {
                "kind": "quintic",
                "q_start_deg": [20.0, 100.0],
                "q_end_deg": [70.0, 160.0],
                "motion_time": min(0.5, 0.8 * duration),
            },
            "imperfections": {"preset": "mit_arm"},
            "seeds": {"values": [0]},
            "controllers": [
                {"name": "pd", "kind": "pd", "Kp": [40.0, 30.0], "Kd": 2.0},
                {"name": "ct", "kind": "computed_torque", "Lambda": [20.0, 15.0], "Kd": 2.0},
                {
                    "name": "adaptive",
                    "kind": "adaptive",
                    "Lambda": [20.0, 15.0],
                    "Kd": 2.0,
                    "Gamma": 0.2,
                },
            ],
        }
    )


def timed(fn, tasks, backend: str, workers: int) -> tuple[float, list[dict]]:
    """Wall time of mapping ``fn`` over ``tasks`` on a backend, and the rows."""
    t0 = time.perf_counter()
    rows = list(map_tasks(fn, tasks, backend=backend, workers=workers))
    return time.perf_counter() - t0, rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=48)
    parser.add_argument("--duration", type=float, default=2.0)
    parser.add_argument("--backends", nargs="+", default=["local", "dask", "ray"])
    args = parser.parse_args()
    spec = workload(max(1, args.runs // 3), args.duration)
    tasks = expand(spec)
    n = len(tasks)
    run_task(tasks[0])  # load the model once
    reference = [run_task(t) for t in tasks[:2]]
    t_loop, _ = timed(run_task, tasks, "serial", 1)
    print(
        f"{n} runs of {args.duration:g} s (MIT arm, closed form); load average "
        f"{os.getloadavg()[0]:.1f} on {os.cpu_count()} CPUs"
    )
    print(f"loop: {t_loop:.2f} s = {1e3 * t_loop / n:.1f} ms per run")
    print(
        f"{'backend':<8} {'startup':>8} {'T_1':>7} {'overhead/run':>13} {'T_2':>7} "
        f"{'E':>5} {'E_total':>8}"
    )
    probe = tasks[:1]
    for backend in args.backends:
        startup, _ = timed(thread_settings, probe, backend, 1)
        t1, rows = timed(run_task, tasks, backend, 1)
        by_id = {r["run_id"]: r for r in rows}
        # the same rows as the loop (NaN-aware comparison through JSON)
        assert json.dumps([by_id[0], by_id[1]]) == json.dumps(reference)
        t2, _ = timed(run_task, tasks, backend, 2)
        startup2, _ = timed(thread_settings, probe, backend, 2)
        per_run = (t1 - startup - t_loop) / n
        eff = t_loop / (2 * max(t2 - startup2, 1e-9))
        print(
            f"{backend:<8} {startup:7.2f}s {t1:6.2f}s {1e3 * per_run:10.1f} ms "
            f"{t2:6.2f}s {eff:5.2f} {t_loop / (2 * t2):8.2f}"
        )


if __name__ == "__main__":
    main()
