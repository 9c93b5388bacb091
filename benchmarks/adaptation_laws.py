"""Adaptation laws on the same runs: convergence, tracking, consistency, cost per step.

Runs :func:`regressor_ctrl.adaptation_study.run_law` for every case, trajectory, law,
velocity-noise level ``sigma`` (rad/s) and actuator bias (0 or +2 %: the motors deliver
1.02 tau), same seed, and prints one Markdown table per case. The cost per control step
is the controller's own time (the mean over the run's calls) and its ratio to the paper's
law in the same process (the ratio is what transfers between machines).

Run: ``.venv/bin/python benchmarks/adaptation_laws.py [--quick] [--json out.json]``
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

from regressor_ctrl.adaptation_study import CASES, LAWS, TRAJECTORIES, build_case, run_law
from regressor_ctrl.exceptions import InvalidInputError

SIGMAS = (0.0, 1e-3, 1e-2)
BIASES = (0.0, 0.02)


def _fmt_t(x: float | None) -> str:
    return "never" if x is None or not math.isfinite(x) else f"{x:.2f}"


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="sigma = 0, no bias only")
    ap.add_argument("--cases", nargs="*", default=list(CASES), choices=CASES)
    ap.add_argument("--laws", nargs="*", default=list(LAWS), choices=LAWS)
    ap.add_argument("--json", help="write every run's metrics to this file")
    args = ap.parse_args(argv)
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
