"""``python -m regressor_ctrl.accel {build,status}``: build or inspect the compiled kernel.

``build`` compiles it for the installed Pinocchio (about a minute) and exits 1 with the
reason when it cannot; ``build --if-possible`` exits 0 then (the project's ``make``
install step uses it: a machine without a compiler runs the pure-Python path).
``status`` prints whether new models use it.
"""

from __future__ import annotations

import argparse
import sys

from ..exceptions import AccelBuildError
from . import build, status


def build_parser() -> argparse.ArgumentParser:
    """Build the parser: ``build [--force] [--if-possible] [--quiet]``, ``status``."""
    parser = argparse.ArgumentParser(
        prog="python -m regressor_ctrl.accel",
        description="Build or inspect regressor_ctrl's optional compiled regressor kernel.",
    )
    sub = parser.add_subparsers(dest="command", required=True)
    b = sub.add_parser("build", help="compile the kernel for the installed Pinocchio")
    b.add_argument("--force", action="store_true", help="rebuild even if it is built")
    b.add_argument(
        "--if-possible",
        action="store_true",
        help="exit 0 when it cannot be built (say why, and use the pure-Python path)",
    )
    b.add_argument("--quiet", action="store_true", help="print nothing on success")
    sub.add_parser("status", help="say whether new models use the kernel, and why not")
    return parser


def main(argv: list[str] | None = None) -> int:
    """Run the command line; return the exit code."""
    args = build_parser().parse_args(argv)
    if args.command == "build":
        try:
            path = build(force=args.force, verbose=not args.quiet)
        except AccelBuildError as err:
            print(f"regressor_ctrl.accel: {err}", file=sys.stderr)
            if args.if_possible:
                print(
                    "regressor_ctrl.accel: the pure-Python path will be used", file=sys.stderr
                )
                return 0
            return 1
        if not args.quiet:
            print(f"kernel: {path}")
        return 0
    st = status()
    print(f"policy: {st.policy}")
    print(f"kernel: {st.path}")
    print(f"in use: {'yes' if st.available else 'no (' + st.reason + ')'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
