"""``regressor-ctrl sweep SPEC --out DIR``: the command line of a sweep.

:func:`add_parser` adds the subcommand to the ``regressor-ctrl`` parser; :func:`run` runs
it. The backend is chosen by the options: ``--scheduler ADDR`` means Dask on that
scheduler, ``--ray-address ADDR`` Ray on that cluster, ``--backend dask`` without a
scheduler a Dask ``LocalCluster``, ``--backend ray`` without an address a local Ray
instance; the default is local processes. Errors (bad spec key, output folder, backend)
are :class:`~regressor_ctrl.exceptions.RegressorCtrlError` and reach the user as one line.
"""

from __future__ import annotations

import argparse
import functools
import sys
from typing import Any

from ..exceptions import SweepError
from .backends import BACKENDS

__all__ = ["add_parser", "run"]


def add_parser(sub: Any, formatter_class: Any = argparse.HelpFormatter) -> Any:
    """Add the ``sweep`` subcommand to the subparsers ``sub``; return its parser."""
    p = sub.add_parser(
        "sweep",
        help="run a Monte-Carlo sweep (payloads x controllers x seeds) from a TOML spec",
        description=(
            "Run every run of the sweep described by SPEC (a TOML file: robot, payload "
            "distributions, trajectories, imperfections, noise seeds, controllers; see "
            "examples/sweeps/ and the regressor_ctrl.sweep.spec docstring) and write "
            "DIR/results.parquet and results.csv (one row per run), paired.csv and "
            "summary.json (adaptive minus each reference, with 95% intervals over the "
            "seeds), and the figures. Rows are journaled in DIR/rows.jsonl as they "
            "arrive; --resume continues an interrupted sweep."
        ),
        formatter_class=formatter_class,
    )
    p.add_argument("spec", metavar="SPEC", help="the sweep's TOML file")
    from .._validation import as_int
    from ..workflow import folder_option, option_type

    p.add_argument(
        "--out", metavar="DIR", required=True, type=folder_option,
        help="output folder (created)",
    )  # fmt: skip
    p.add_argument(
        "--backend",
        choices=BACKENDS,
        default=None,
        help="where the runs execute: a loop in this process, local processes (the "
        "default), Dask (a LocalCluster unless --scheduler) or Ray (a local instance "
        "unless --ray-address)",
    )
    p.add_argument(
        "--workers",
        type=option_type(functools.partial(as_int, minimum=1), int, "an integer"),
        default=None,
        metavar="N",
        help="local processes, LocalCluster workers or local Ray CPUs (default: the "
        "CPUs available)",
    )
    p.add_argument(
        "--scheduler", metavar="ADDR", help="Dask scheduler address, e.g. tcp://host:8786"
    )
    p.add_argument("--ray-address", metavar="ADDR", help="Ray cluster address, or 'auto'")
    p.add_argument(
        "--resume",
        action="store_true",
        help="continue the sweep journaled in DIR, running only the missing runs",
    )
    p.add_argument(
        "--max-retries",
        type=int,
        default=3,
        metavar="N",
        help="local: replace a broken process pool up to N times; Ray: retries of a task "
        "whose worker died",
    )
    p.add_argument(
        "--no-physics-check",
        action="store_true",
        help="load the robot even if its inertial data are physically impossible "
        "(negative mass, inertia violating the triangle inequality, ...); same as "
        "robot.check_physics = false in SPEC",
    )
    p.add_argument("--no-figures", action="store_true", help="do not write the figures")
    p.add_argument("--quiet", action="store_true", help="no progress bar, no summary")
    p.set_defaults(func=run)
    return p


def _backend(args: argparse.Namespace) -> str:
    chosen = args.backend
    if args.scheduler is not None:
        if chosen not in (None, "dask"):
            raise SweepError(
                f"--scheduler is a Dask option; it cannot go with --backend {chosen}"
            )
        chosen = "dask"
    if args.ray_address is not None:
        if chosen not in (None, "ray"):
            raise SweepError(
                f"--ray-address is a Ray option; it cannot go with --backend {chosen}"
            )
        chosen = "ray"
    return chosen or "local"


def _print_summary(results: Any) -> None:
    s = results.summary
    print(f"sweep {s['name']}: {s['n_runs']} runs, {s['n_scenarios']} scenarios")
    print(f"{'controller':<28} {'runs':>5} {'diverged':>8} {'median max|e|':>14} "
          f"{'p90 max|e|':>11} {'median est. err':>16}")  # fmt: skip
    for name, c in s["controllers"].items():

        def num(x: Any, fmt: str = "{:.3f}") -> str:
            return "-" if x is None else fmt.format(x)

        u = "deg" if "max_error_deg_median" in c else "mm"  # mm: prismatic joints only
        print(
            f"{name:<28} {c['runs']:>5} {c['diverged']:>8} "
            f"{num(c[f'max_error_{u}_median']):>14} {num(c[f'max_error_{u}_p90']):>11} "
            f"{num(c['estimate_error_median']):>16}"
        )
    for p in s["paired"]:
        if p["metric"] not in ("max_error_deg", "max_error_mm") or p["mean_diff"] is None:
            continue
        unit = p["metric"].rsplit("_", 1)[1]
        ci = (
            ""
            if p["ci_low"] is None
            else f", 95% interval [{p['ci_low']:+.3f}, {p['ci_high']:+.3f}]"
        )
        print(
            f"paired max error {p['adaptive']} - {p['reference']}: mean "
            f"{p['mean_diff']:+.3f} {unit}{ci} over {p['interval_over']}; adaptive better in "
            f"{100 * p['share_pairs_adaptive_better']:.0f}% of {p['n_pairs']} pairs"
        )


def run(args: argparse.Namespace) -> int:
    """Run ``regressor-ctrl sweep``; return the exit status (0)."""
    from .engine import run_sweep
    from .spec import load_spec

    spec = load_spec(args.spec, check_physics=False if args.no_physics_check else None)
    backend = _backend(args)
    results = run_sweep(
        spec,
        args.out,
        backend=backend,
        workers=args.workers,
        scheduler=args.scheduler,
        ray_address=args.ray_address,
        resume=args.resume,
        progress=False if args.quiet else sys.stderr,
        figures=not args.no_figures,
        max_retries=args.max_retries,
    )
    if not args.quiet:
        _print_summary(results)
        print(f"wrote {len(results.files)} files to {args.out}")
    return 0
