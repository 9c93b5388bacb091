"""The paper's experiment (Slotine & Li 1988, section 4) on the simulated MIT arm.

PD, computed torque and Slotine-Li adaptive control track a 0.5 s quintic from
q_s = [20, 100] deg to q_e = [70, 160] deg, then regulate for 0.5 s, with no load, a
0.6 kg load at the tip, and the load again with the adaptive controller warm-started.
The plant is the reduced closed-chain model of mit_arm.urdf with the real arm's
imperfections (friction, 0.045 deg encoders, tachometer noise, 9 N.m saturation, 200 Hz).

    python examples/mit_arm_case_study.py                 # about 12 s
    python examples/mit_arm_case_study.py --fast --out results
    python examples/mit_arm_case_study.py --viz           # watch it in Meshcat

This is what ``regressor-ctrl case-study`` runs; see regressor_ctrl.case_study.
"""

from __future__ import annotations

import argparse
import sys

from regressor_ctrl.case_study import CaseStudyConfig, run_case_study
from regressor_ctrl.closed_chain import ClosedChainModel


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument(
        "--fast",
        action="store_true",
        help="simulate the closed-form model with the URDF's parameters (same dynamics, 5x "
        "faster) instead of the reduced closed chain",
    )
    parser.add_argument("--out", help="folder for results.json and the figures")
    parser.add_argument("--seed", type=int, default=0, help="seed of the sensor noise")
    parser.add_argument("--viz", action="store_true", help="show the runs live in Meshcat")
    args = parser.parse_args(argv)

    config = CaseStudyConfig(plant="closed_form" if args.fast else "reduced", seed=args.seed)
    viewer = None
    callback_factory = None
    if args.viz:
        from regressor_ctrl.models.mit_arm import MIT_ARM_URDF
        from regressor_ctrl.viz import MeshcatViewer

        viewer = MeshcatViewer(ClosedChainModel.from_urdf(MIT_ARM_URDF), urdf=MIT_ARM_URDF)
        print(f"open {viewer.url} to watch the runs", file=sys.stderr)

        def callback_factory(scenario, controller, plant):
            return viewer.live_callback(realtime=True)

    try:
        results = run_case_study(config, callback_factory=callback_factory)
    finally:
        if viewer is not None:
            viewer.close()
    print(results.table())
    if args.out:
        results.save(args.out)
        print(f"results.json and figures written to {args.out}/")
    # exit status 1 if a finding of the paper is not reproduced
    return 0 if all(results.findings().values()) else 1


if __name__ == "__main__":
    sys.exit(main())
