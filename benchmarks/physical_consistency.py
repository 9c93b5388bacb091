"""The physical-consistency check over every robot a user is likely to load first.

Loads every URDF robot of example-robot-data twice (with the base it declares and with
the other one: a link welded to the world is not judged on its inertia, one welded to a
free-flying base is) and every URDF of the practice robots (``--robots`` folder, default
``../shared/robots`` from the project root) with the default ``check_physics=True``, and counts
the outcomes: ``pass`` (silent), ``warn`` (a ``PhysicalConsistencyWarning``: borderline
bodies or impossible welded links), ``refused`` (``PhysicalConsistencyError``). Prints one
row per robot that is not silent, with the message, then the counts. The rules and their
tolerances: ``docs/physical_consistency.md``.

Run: ``.venv/bin/python benchmarks/physical_consistency.py [--robots DIR]`` (about 20 s).
"""

from __future__ import annotations

import argparse
import collections
import glob
import os
import warnings
from collections.abc import Callable
from pathlib import Path
from typing import Any

from regressor_ctrl.dynamics.loading import (
    example_robot_names,
    load_example_robot_data,
    load_urdf,
)
from regressor_ctrl.exceptions import PhysicalConsistencyError, PhysicalConsistencyWarning


def outcome(load: Callable[[], Any]) -> tuple[str, str]:
    """``(status, message)`` of one load: pass, warn, refused or error."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        try:
            load()
        except PhysicalConsistencyError as err:
            return "refused", str(err)
        except Exception as err:
            return "error", f"{type(err).__name__}: {err}"
    found = [w for w in caught if issubclass(w.category, PhysicalConsistencyWarning)]
    return ("warn", str(found[0].message)) if found else ("pass", "")


def main() -> None:
    """Print the non-silent robots and the counts."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    default = Path(__file__).resolve().parents[2] / "shared" / "robots"
    parser.add_argument("--robots", default=str(default), help="folder of practice URDFs")
    args = parser.parse_args()
    cases: list[tuple[str, Callable[[], Any]]] = []
    import example_robot_data as erd

    for name in example_robot_names():
        cases.append((name, lambda n=name: load_example_robot_data(n)))
        other = not bool(erd.ROBOTS[name].free_flyer)  # the other base, same file
        label = f"{name} ({'floating' if other else 'fixed'} base)"
        cases.append(
            (label, lambda n=name, o=other: load_example_robot_data(n, floating_base=o))
        )
    for path in sorted(glob.glob(os.path.join(args.robots, "*.urdf"))):
        cases.append((os.path.basename(path), lambda p=path: load_urdf(p)))
    counts: collections.Counter[str] = collections.Counter()
    for label, load in cases:
        status, message = outcome(load)
        counts[status] += 1
        if status != "pass":
            short = message.split(": ", 1)[-1]  # without the file's path
            print(f"{status:8s} {label}: {short[:400]}{'...' if len(short) > 400 else ''}")
    print(
        f"\n{len(cases)} loads: "
        + ", ".join(f"{counts[k]} {k}" for k in ("pass", "warn", "refused", "error"))
    )


if __name__ == "__main__":
    main()
