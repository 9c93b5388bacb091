"""Reduced MIT-arm regressor against the paper's closed form, and the reduction's cost.

All in this process, median of 7 runs:

- closed-form regressor (``PaperArmModel.regressor``, 4 parameters): the baseline;
- reduced regressor of ``mit_arm.urdf`` (40 tree parameters), (a) along a trajectory
  (new ``q`` every call, 1 ms steps at ~2 rad/s, as a 200 Hz..1 kHz controller sees it: the
  closure solve is warm-started) and (b) at a cached ``q`` (the solve is a look-up);
- the tree regressor alone (4 joints) for reference;
- the reduction steps: ``solve`` along the trajectory, ``solve`` at random ``q``
  (continuation from the previous solution), the velocity product ``Gdot(v) w``;
- reduced forward dynamics vs ``constraintDynamics``.

Run: ``.venv/bin/python benchmarks/closed_chain.py``
"""

from __future__ import annotations

import timeit

import numpy as np

from regressor_ctrl.closed_chain import ClosedChainModel
from regressor_ctrl.models.mit_arm import MIT_ARM_URDF, PaperArmModel


def median_us(fn, number: int, repeat: int = 7) -> float:
    """Median over ``repeat`` runs of the mean time of one ``fn()`` call, in microseconds."""
    fn()
    times = timeit.repeat(fn, number=number, repeat=repeat)
    return float(np.median(times)) / number * 1e6


def cycling(items):
    """A zero-argument function returning the next item of ``items`` (cyclically)."""
    state = {"i": 0}

    def nxt():
        state["i"] = (state["i"] + 1) % len(items)
        return items[state["i"]]

    return nxt


def main() -> None:
    reduced = ClosedChainModel.from_urdf(MIT_ARM_URDF)
    closed = PaperArmModel()
    tree = reduced.tree
    red = reduced.reduction
    rng = np.random.default_rng(0)
    v, vr, ar = rng.normal(size=(3, 2))

    # a smooth path inside the linkage's range (elbow 60..120 deg), 1 ms steps
    t = np.arange(0.0, 2.0, 1e-3)
    path = np.column_stack([0.6 + 0.8 * np.sin(2 * t), 0.6 + 0.8 * np.sin(2 * t) + 1.57])
    path += np.column_stack([np.zeros_like(t), 0.5 * np.sin(3 * t)])
    # a path of 2000 distinct points; every call below sees a new q
    n = 2000
    next_q = cycling(list(path))
    random_qs = [reduced.random_configuration(rng) for _ in range(200)]
    next_random = cycling(random_qs)
    q0 = path[0]
    qt0 = reduced.tree_configuration(q0)
    vt0 = reduced.tree_velocity(q0, v)

    rows = []
    t_cf = median_us(lambda: closed.regressor(next_q(), v, vr, ar), n)
    rows.append(("closed-form regressor (PaperArmModel)", t_cf))
    t_red = median_us(lambda: reduced.regressor(next_q(), v, vr, ar), n)
    rows.append(("reduced regressor, new q each call (trajectory)", t_red))
    red.solve(q0)
    t_red_cached = median_us(lambda: reduced.regressor(q0, v, vr, ar), n)
    rows.append(("reduced regressor, cached q", t_red_cached))
    t_tree = median_us(lambda: tree.regressor(qt0, vt0, vt0, vt0), n)
    rows.append(("tree regressor alone (4 joints)", t_tree))
    t_solve = median_us(lambda: red.solve(next_q()), n)
    rows.append(("reduction: solve qt, G (trajectory, warm start)", t_solve))
    t_solve_rand = median_us(lambda: red.solve(next_random()), 200)
    rows.append(("reduction: solve qt, G (random q, continuation)", t_solve_rand))
    kin = red.solve(q0)
    t_gdot = median_us(lambda: red.velocity_product(kin, v, vr), n)
    rows.append(("reduction: velocity product Gdot(v) w", t_gdot))
    t_fd = median_us(lambda: reduced.forward_dynamics(next_q(), v, vr), n)
    rows.append(("reduced forward dynamics (trajectory)", t_fd))
    t_cd = median_us(lambda: reduced.constraint_forward_dynamics(next_q(), v, vr), n)
    rows.append(("constraintDynamics path (trajectory)", t_cd))
    t_cf_fd = median_us(lambda: closed.forward_dynamics(next_q(), v, vr), n)
    rows.append(("closed-form forward dynamics", t_cf_fd))

    print("MIT arm: reduced closed chain (mit_arm.urdf) vs closed form, median us/call")
    for label, us in rows:
        print(f"  {label:<52s} {us:8.1f} us   {us / t_cf:6.1f} x closed form")
    print(
        f"ratio reduced / closed-form regressor: {t_red / t_cf:.1f} (trajectory), "
        f"{t_red_cached / t_cf:.1f} (cached q); reduction share of the trajectory call: "
        f"{(t_solve + t_gdot) / t_red:.0%}"
    )


if __name__ == "__main__":
    main()
