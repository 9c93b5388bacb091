"""Cost of the Slotine-Li regressor against one raw Pinocchio regressor call.

For the vertical 2-DoF planar arm, UR5 and Panda (fingers locked) this prints, measured
in this process in interleaved rounds (each round times every function over a short
window; ratios of the best windows, and the median of the per-round ratios):

- ``regressor``: ``model.regressor`` (validated inputs, automatic path; the compiled
  kernel of :mod:`regressor_ctrl.accel` when it is built, see the last line);
- ``raw``: one ``pinocchio.computeJointTorqueRegressor`` call;
- ``python``: ``model.regressor`` of the same model created without the compiled kernel
  (the pure-Python hot path: two raw calls, four NumPy operations and the checks);
- ``unchecked``: its ``regressor_unchecked`` (the Python kernel without validation);
- ``2 raw + sub``: the two raw calls and the matrix subtraction alone, the floor of the
  exact polarisation ``Y = Y_P(q, v + vr/4, ar) - Y_P^0(q, v - vr/4, 0)``;
- the general (Newton-Euler) path's time.

Target (issue 10): regressor <= 2.6x one raw call on UR5 and Panda. In pure Python the
two calls and the validated result are separated by three vector operations (``vr/4``,
``v +- vr/4``), the matrix subtraction, the type/shape checks and the NaN/inf probe, about
0.8x of a raw call (``python``), so the Python path cannot reach it; the compiled kernel
does the same arithmetic (bit for bit) in one call, checks included.

Run: ``.venv/bin/python benchmarks/regressor.py``
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np
import pinocchio as pin

from regressor_ctrl import accel
from regressor_ctrl.dynamics import RobotModel

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from conftest import PLANAR_ARM_URDF


def _window_us(fn, number: int) -> float:
    clock = time.perf_counter_ns
    t0 = clock()
    for _ in range(number):
        fn()
    return (clock() - t0) / number / 1000.0


def interleaved(fns: dict, number: int = 20, rounds: int = 300) -> dict:
    """Per-call time (us) of each function over many short interleaved windows.

    Each round times every function over ``number`` calls, one after the other, so a load
    change on the shared machine hits all of them alike. Returns the best window of each
    (``out[k]``, the least disturbed) and two ratios to the raw call: of the best windows
    (``out[k + "/raw"]``) and the median over rounds of the per-round ratio
    (``out[k + "/raw~"]``); on a quiet machine they agree, and where they do not, the
    load moved faster than a round.
    """
    for fn in fns.values():
        fn()
    times: dict[str, list[float]] = {k: [] for k in fns}
    for _ in range(rounds):
        for k, fn in fns.items():
            times[k].append(_window_us(fn, number))
    raw = np.asarray(times["raw"])
    out = {k: float(np.min(t)) for k, t in times.items()}
    for k in fns:
        out[f"{k}/raw"] = out[k] / out["raw"]
        out[f"{k}/raw~"] = float(np.median(np.asarray(times[k]) / raw))
    return out


def main() -> None:
    rng = np.random.default_rng(0)
    models = {
        "planar 2-DoF": RobotModel.from_urdf(PLANAR_ARM_URDF),
        "ur5": RobotModel.from_example_robot_data("ur5"),
        "panda": RobotModel.from_example_robot_data("panda"),
    }
    with accel.disabled():
        pure_models = {name: RobotModel.from_pinocchio(m.pinocchio_model.copy(), name=name,
                                                       check_physics=False)
                       for name, m in models.items()}  # fmt: skip
    header = (
        f"{'model':<14}{'regressor us':>13}{'raw us':>8}{'ratio':>14}{'python':>14}"
        f"{'unchecked':>14}{'2 raw + sub':>14}{'general/raw':>13}"
    )
    print(header)
    print("-" * len(header))
    jtr = pin.computeJointTorqueRegressor
    for name, model in models.items():
        q = model.random_configuration(rng)
        v, vr, ar = rng.normal(size=(3, model.nv))
        pm = model.pinocchio_model
        pd = pm.createData()
        pm0 = pm.copy()
        pm0.gravity = pin.Motion.Zero()
        zero = np.zeros(model.nv)

        def two(pm=pm, pd=pd, pm0=pm0, q=q, v=v, vr=vr, ar=ar, zero=zero):
            Y = jtr(pm, pd, q, v, ar)
            Y -= jtr(pm0, pd, q, vr, zero)
            return Y

        pure = pure_models[name]
        fast = interleaved(
            {
                "model": lambda: model.regressor(q, v, vr, ar),  # noqa: B023
                "raw": lambda: jtr(pm, pd, q, v, ar),  # noqa: B023
                "python": lambda: pure.regressor(q, v, vr, ar),  # noqa: B023
                "unchecked": lambda: pure.regressor_unchecked(q, v, vr, ar),  # noqa: B023
                "two": two,
            }
        )
        general = interleaved(
            {
                "general": lambda: model.regressor(q, v, vr, ar, path="general"),  # noqa: B023
                "raw": lambda: jtr(pm, pd, q, v, ar),  # noqa: B023
            },
            number=5,
            rounds=40,
        )

        def both(k: str, fast: dict = fast) -> str:
            return f"{fast[k + '/raw']:.2f}x ({fast[k + '/raw~']:.2f})"

        print(
            f"{name:<14}{fast['model']:>13.2f}{fast['raw']:>8.2f}{both('model'):>14}"
            f"{both('python'):>14}{both('unchecked'):>14}{both('two'):>14}{general['general/raw']:>12.1f}x"
        )
    print(f"\n(path: {', '.join(f'{n}={m.regressor_path}' for n, m in models.items())})")
    st = accel.status()
    print(
        "compiled kernel: "
        + (f"in use ({st.path})" if st.available else f"not in use ({st.reason})")
    )
    print(
        "ratio = model.regressor / one raw pinocchio.computeJointTorqueRegressor call; "
        "python = the same without the compiled kernel, unchecked = its "
        "regressor_unchecked;\n2 raw + sub = the two raw calls and the "
        "matrix subtraction (the exact polarisation's floor). Ratios of the best of 300 "
        "interleaved windows of 20 calls\n(in brackets: median of the 300 per-window "
        "ratios). Target <= 2.6x on UR5 and Panda."
    )


if __name__ == "__main__":
    main()
