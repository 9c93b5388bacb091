"""Every fixed-base arm of example-robot-data through the command line's default gains.

For each robot, as a new user would run it (``regressor_ctrl.cli.main``, default options,
2 s quintic of 20 deg per joint at 500 Hz):

1. ``loads``: ``RobotModel.from_example_robot_data(NAME)`` (with ``--fixed-base`` for the
   arms example-robot-data declares free-flying);
2. ``identity``: ``Y(q, v, vr, ar) pi == H ar + C(q, v) vr + g`` at 3 random states, 1e-10
   relative (``crba``, ``computeCoriolisMatrix``, ``computeGeneralizedGravity``);
3. ``simulates``: ``regressor-ctrl simulate NAME --controller adaptive`` completes;
4. ``payload run``: the payload on the arm's last link (its rated payload where the
   maker states one, else 20 % of the robot's mass), a point mass at the link's origin
   unknown to the controllers: PD, computed torque on the nominal model, and adaptive
   (the payload's 10 parameters from 0) complete, and adaptive's max error is below
   computed torque's.

Prints a Markdown table (robot, payload, max error over all joints and the whole run for
PD / computed torque / adaptive, final mass estimate), the four counts and the reason for
each robot still refused. Hands (allegro) are not arms and are left out.

Run: ``.venv/bin/python benchmarks/arm_table.py [NAME ...] [--duration S]`` (about ten
minutes for all of them on 2 cores).
"""

from __future__ import annotations

import argparse
import contextlib
import io
import json
import sys
import tempfile
import time
import warnings
from pathlib import Path

import numpy as np
import pinocchio as pin

#: Rated payloads (kg) from the makers' data sheets; other arms get 20 % of their mass.
#: ``ur3`` loads ur5_robot.urdf in example-robot-data 5.0.0 (a UR5): the UR5's rating.
RATED_PAYLOAD = {
    "panda": 3.0,
    "panda_collision": 3.0,
    "ur3": 5.0,
    "ur3_gripper": 3.0,
    "ur3_limited": 3.0,
    "ur5": 5.0,
    "ur5_gripper": 5.0,
    "ur5_limited": 5.0,
    "ur10": 10.0,
    "ur10_limited": 10.0,
    "xarm7": 3.5,
    "baxter": 2.2,
}

#: The arm's last link where the model's last joint is not the arm's (several chains).
TIP_LINK = {
    "tiago": "arm_7_link",
    "tiago_no_hand": "arm_7_link",
    "tiago_dual": "arm_left_7_link",
    "baxter": "left_wrist",
    "tiago_pro": "arm_right_7_link",
}

#: Robots example-robot-data declares free-flying that are fixed-base arms.
FIXED_BASE = ("so100", "so101")

#: Not arms: hands.
NOT_ARMS = ("allegro_left_hand", "allegro_right_hand")


def arm_names() -> list[str]:
    """The fixed-base robots of example-robot-data, plus :data:`FIXED_BASE`, less hands."""
    import example_robot_data as erd

    from regressor_ctrl.dynamics import example_robot_names

    names = []
    for name in example_robot_names():
        loader = erd.ROBOTS[name]
        if name in NOT_ARMS:
            continue
        if not loader.free_flyer or name in FIXED_BASE:
            names.append(name)
    return names


def _first_line(text: str) -> str:
    lines = [ln for ln in text.splitlines() if ln.startswith("regressor-ctrl: error: ")]
    line = lines[-1] if lines else (text.strip().splitlines() or ["?"])[-1]
    return line.removeprefix("regressor-ctrl: error: ")


def _cli(argv: list[str]) -> tuple[dict | None, str]:
    """Run ``regressor-ctrl`` in this process; return (summary.json or None, stderr)."""
    from regressor_ctrl.cli import main

    with tempfile.TemporaryDirectory() as out:
        err = io.StringIO()
        with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(err):
            status = main([*argv, "--no-progress", "--out", out])
        if status != 0:
            return None, _first_line(err.getvalue())
        return json.loads((Path(out) / "summary.json").read_text()), ""


def _identity(model) -> float:
    """Worst relative error of Y pi against crba / Coriolis / gravity at 3 states."""
    rng = np.random.default_rng(0)
    worst = 0.0
    for _ in range(3):
        q = model.random_configuration(rng)
        v, vr, ar = rng.standard_normal((3, model.nv))
        tau = model.mass_matrix(q) @ ar + model.coriolis_matrix(q, v) @ vr + model.gravity(q)
        Y = model.regressor(q, v, vr, ar)
        worst = max(
            worst, float(np.abs(Y @ model.parameters - tau).max()) / (1 + np.abs(tau).max())
        )
    return worst


def _tip(model, name: str) -> str:
    if name in TIP_LINK:
        return TIP_LINK[name]
    pm = model.pinocchio_model
    last = pm.njoints - 1
    for frame in pm.frames:
        if frame.parentJoint == last and frame.type == pin.FrameType.BODY:
            return frame.name
    return pm.names[last]


def survey(name: str, duration: float) -> dict:
    """One robot's row (see the module docstring)."""
    from regressor_ctrl.dynamics import RobotModel

    row: dict = {"robot": name}
    base = ["simulate", name, "--duration", f"{duration:g}"]
    if name in FIXED_BASE:
        base.append("--fixed-base")
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            model = RobotModel.from_example_robot_data(
                name, floating_base=False if name in FIXED_BASE else None
            )
    except Exception as exc:
        row["refused"] = f"load: {' '.join(str(exc).split())}"
        return row
    row["loads"] = True
    try:
        row["identity"] = bool(_identity(model) < 1e-10)
    except Exception as exc:
        row["identity"] = False
        row["refused"] = f"identity: {exc}"
        return row
    summary, err = _cli([*base, "--controller", "adaptive"])
    row["simulates"] = summary is not None
    if summary is None:
        row["refused"] = f"simulate: {err}"
        return row
    tip = _tip(model, name)
    mass = float(sum(i.mass for i in model.pinocchio_model.inertias))
    payload = RATED_PAYLOAD.get(name, round(0.2 * mass, 2))
    row.update(tip=tip, payload=payload, rated=name in RATED_PAYLOAD)
    for controller in ("pd", "computed-torque", "adaptive"):
        argv = [*base, "--controller", controller, "--payload-link", tip,
                "--payload-mass", f"{payload:g}"]  # fmt: skip
        summary, err = _cli(argv)
        if summary is None:
            row[controller] = None
            if controller != "pd":  # PD is the table's reference: shown, not a refusal
                row.setdefault("refused", f"payload run, {controller}: {err}")
            continue
        row[controller] = max(summary["max_error"])
        if controller == "adaptive":
            row["mass"] = summary["a_hat_final"][0]
    # the criterion: adaptive and computed torque complete, adaptive beats computed torque
    ok = all(row.get(c) is not None for c in ("computed-torque", "adaptive"))
    row["payload_run"] = bool(ok and row["adaptive"] < row["computed-torque"])
    if ok and not row["payload_run"]:
        row["refused"] = "payload run: adaptive not better than computed torque"
    return row


def _fmt(x: float | None) -> str:
    return "diverged" if x is None else f"{x:.3g}"


def report(rows: list[dict], duration: float) -> str:
    lines = [
        "| robot | payload (kg) on | max error (deg), PD / computed torque / adaptive | "
        "final mass estimate (kg) |",
        "|---|---|---|---|",
    ]
    for r in rows:
        if "payload" not in r:
            continue
        basis = "rated" if r["rated"] else "20 % of mass"
        errors = " / ".join(_fmt(r.get(c)) for c in ("pd", "computed-torque", "adaptive"))
        mass = "-" if r.get("mass") is None else f"{r['mass']:.3g}"
        lines.append(
            f"| {r['robot']} | {r['payload']:g} ({basis}) on {r['tip']} | {errors} | {mass} |"
        )
    n = len(rows)
    counts = {
        k: sum(bool(r.get(k)) for r in rows)
        for k in ("loads", "identity", "simulates", "payload_run")
    }
    lines += [
        "",
        f"{n} fixed-base arms ({duration:g} s runs): loads {counts['loads']}, regressor "
        f"identity {counts['identity']}, simulates {counts['simulates']}, payload run "
        f"{counts['payload_run']}.",
    ]
    refused = [r for r in rows if r.get("refused")]
    if refused:
        lines += ["", "Still refused:", ""]
        lines += [f"- {r['robot']}: {r['refused']}" for r in refused]
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("robots", nargs="*", help="default: every fixed-base arm")
    parser.add_argument("--duration", type=float, default=2.0, help="simulated time (s)")
    parser.add_argument(
        "--rows", metavar="FILE", help="also append each row to FILE as one JSON line"
    )
    parser.add_argument(
        "--from-rows", metavar="FILE", help="print the table of the JSON lines in FILE"
    )
    args = parser.parse_args(argv)
    if args.from_rows:
        rows = [json.loads(ln) for ln in Path(args.from_rows).read_text().splitlines() if ln]
        print(report(rows, args.duration))
        return 0
    rows = []
    for name in args.robots or arm_names():
        start = time.perf_counter()
        rows.append(survey(name, args.duration))
        print(f"{name}: {time.perf_counter() - start:.0f} s", file=sys.stderr, flush=True)
        if args.rows:
            with open(args.rows, "a", encoding="utf-8") as fh:
                fh.write(json.dumps(rows[-1]) + "\n")
    print(report(rows, args.duration))
    return 0


if __name__ == "__main__":
    sys.exit(main())
