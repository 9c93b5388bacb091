"""Adaptation laws on the same runs: convergence, tracking, consistency, cost per step.

Runs :func:`regressor_ctrl.adaptation_study.run_law` for every case, trajectory, law,
velocity-noise level ``sigma`` (rad/s) and actuator bias (0 or +2 %: the motors deliver
1.02 tau), same seed, and prints one Markdown table per case. The cost per control step
is the controller's own time (the mean over the run's calls) and its ratio to the paper's
law in the same process (the ratio is what transfers between machines).

Run: ``.venv/bin/python benchmarks/adaptation_laws.py [--quick] [--json out.json]``;
``--cost-only`` prints only the step-cost tables (best of 7 x 200 calls per law, the
reliable cost figure on a shared machine; the in-run ``us/step`` column is a mean).
(``--quick``: sigma = 0 without bias only, and no ``tracking_projected`` on the grid,
whose ADMM projection costs ~11 ms per step; about 3 minutes on a quiet 2-core machine,
the full grid about 25).
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
import timeit

from regressor_ctrl.adaptation_study import (
    CASES,
    LAWS,
    TRAJECTORIES,
    build_case,
    make_controller,
    run_law,
)
from regressor_ctrl.exceptions import InvalidInputError

SIGMAS = (0.0, 1e-3, 1e-2)
BIASES = (0.0, 0.02)


def _fmt_t(x: float | None) -> str:
    return "never" if x is None or not math.isfinite(x) else f"{x:.2f}"


def step_costs(name: str, laws: list[str], number: int = 200, repeat: int = 7) -> None:
    """Print each law's controller step time (best of ``repeat`` x ``number`` calls).

    The controller is stepped along its case's periodic trajectory from the true state
    (so every filter and gain update runs); the minimum over repeats is the least
    disturbed by other processes. Ratios are against the tracking law, same process.
    """
    case = build_case(name)
    traj = case.trajectories["periodic"]
    dt = 1.0 / case.control_rate
    print(f"\n### {name}: cost per control step (best of {repeat} x {number} calls)\n")
    print("| law | us/step | cost vs tracking |")
    print("|---|---|---|")
    base = None
    for law in laws:
        try:
            ctrl = make_controller(case, law)
        except InvalidInputError:
            continue
        k = [0]
        samples = [traj(i * dt) for i in range(number * (repeat + 1))]
        applied = getattr(ctrl, "torque_source", "") == "applied"

        def step(ctrl=ctrl, k=k, samples=samples, applied=applied):
            q_d, v_d, a_d = samples[k[0]]
            tau = ctrl(k[0] * dt, q_d, v_d, q_d, v_d, a_d)
            if applied:
                ctrl.observe_torque(tau)
            k[0] += 1

        ctrl.reset()
        step()
        best = min(timeit.repeat(step, number=number, repeat=repeat)) / number * 1e6
        base = best if law == "tracking" else base
        print(f"| {law} | {best:.0f} | {best / base:.1f} |", flush=True)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="sigma = 0, no bias only")
    ap.add_argument("--cases", nargs="*", default=list(CASES), choices=CASES)
    ap.add_argument("--laws", nargs="*", default=list(LAWS), choices=LAWS)
    ap.add_argument("--json", help="write every run's metrics to this file")
    ap.add_argument("--cost-only", action="store_true", help="only the step-cost tables")
    args = ap.parse_args(argv)
    if args.cost_only:
        for name in args.cases:
            step_costs(name, list(args.laws))
        return 0
    sigmas, biases = ((0.0,), (0.0,)) if args.quick else (SIGMAS, BIASES)
    laws = [law for law in args.laws if not (args.quick and law == "tracking_projected")]
    rows = []
    t_start = time.perf_counter()
    for name in args.cases:
        case = build_case(name)
        print(f"\n### {name}: {case.duration:g} s at {case.control_rate:g} Hz\n")
        print(
            "| trajectory | sigma (rad/s) | bias | law | time to 5 % (s) | RMS s, 2nd half "
            "(rad/s) | max error (deg) | inconsistent samples | final error | us/step | "
            "cost vs tracking |"
        )
        print("|---|---|---|---|---|---|---|---|---|---|---|")
        for traj in TRAJECTORIES:
            for sigma in sigmas:
                for bias in biases:
                    base_us = None
                    for law in laws:
                        try:
                            r = run_law(case, law, traj, sigma=sigma, bias=bias)
                        except InvalidInputError:
                            continue  # not defined for this case (e.g. projection, a1..a4)
                        if law == "tracking":
                            base_us = r.us_per_step
                        ratio = r.us_per_step / base_us if base_us else float("nan")
                        rows.append(r.row() | {"cost_ratio": ratio})
                        div = " (diverged)" if r.diverged else ""
                        print(
                            f"| {traj} | {sigma:g} | {bias:+.0%} | {law}{div} | "
                            f"{_fmt_t(r.time_to_5pct)} | {r.rms_s_second_half:.2e} | "
                            f"{r.max_error_deg:.3f} | {r.n_inconsistent} | "
                            f"{r.final_error:.4f} | {r.us_per_step:.0f} | {ratio:.1f} |",
                            flush=True,
                        )
    print(f"\n{len(rows)} runs in {time.perf_counter() - t_start:.0f} s", file=sys.stderr)
    if args.json:
        with open(args.json, "w") as fh:
            json.dump(rows, fh, indent=1)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
