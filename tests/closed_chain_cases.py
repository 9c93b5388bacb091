"""Closed-chain test cases shared by the tests/test_closed_chain_*.py modules."""

from __future__ import annotations

import warnings
from collections.abc import Iterator
from contextlib import contextmanager
from functools import cache
from pathlib import Path

import numpy as np

from regressor_ctrl.closed_chain import ClosedChainModel
from regressor_ctrl.exceptions import PhysicalConsistencyWarning
from regressor_ctrl.models.mit_arm import MIT_ARM_URDF

DATA = Path(__file__).parent / "data"

#: name -> URDF path. mit_arm: the paper's parallelogram (G constant); crank_rocker: a
#: 1-DoF Grashof four-bar; skewed_arm: the MIT topology with a non-parallelogram loop;
#: both non-parallelogram ones in a vertical plane (gravity acts); two_loop_arm: TWO
#: closures (skewed_arm plus a crank-rocker wrist on link 2, 3 independent joints) and a
#: loop-free roll joint appended to q (4 DoF, vertical plane, the roll leaves it);
#: mimic_loop: the crank-rocker carrying three mimic followers (of the crank, of the
#: dependent rocker, and of a free prismatic jaw: independent [crank_joint, jaw]).
CASES = {
    "mit_arm": Path(MIT_ARM_URDF),
    "crank_rocker": DATA / "crank_rocker.urdf",
    "skewed_arm": DATA / "skewed_arm.urdf",
    "two_loop_arm": DATA / "two_loop_arm.urdf",
    "mimic_loop": DATA / "mimic_loop.urdf",
}
NON_PARALLELOGRAM = ("crank_rocker", "skewed_arm", "two_loop_arm")

#: The rods of these URDFs (``coupler``/``coupler_link``, ``rocker``) were given
#: ``iyy`` and ``izz`` rounded apart, so ``I1 + I2 >= I3`` fails by 5e-5 / 8e-6 / 2e-5
#: kg.m^2, inside the consistency check's tolerance: every load warns
#: (PhysicalConsistencyWarning), a warning these tests do not test
#: (test_dynamics_consistency.py does). This matches exactly those moments, so any
#: other violation still shows; no colon, so that it fits a ``filterwarnings`` mark.
ROUNDED_RODS_MESSAGE = (
    r"[^;]*link 'coupler(_link)?'. principal moments "
    r"\((5e-05, 0\.003, 0\.0031|2e-06, 0\.00074, 0\.00075)\) kg\.m\^2 violate "
    r"the triangle inequality I1 \+ I2 >= I3 by [^;]* digits"
    r"(; link 'rocker'. principal moments \(8e-05, 0\.0017, 0\.0018\) kg\.m\^2 violate "
    r"the triangle inequality I1 \+ I2 >= I3 by [^;]* digits)?\Z"
)
#: ``pytest.mark.filterwarnings(ROUNDED_RODS)`` for a module loading these files.
ROUNDED_RODS = (
    f"ignore:{ROUNDED_RODS_MESSAGE}:regressor_ctrl.exceptions.PhysicalConsistencyWarning"
)


@contextmanager
def rounded_rods_ignored() -> Iterator[None]:
    """Load these files without their expected PhysicalConsistencyWarning."""
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", ROUNDED_RODS_MESSAGE, PhysicalConsistencyWarning)
        yield


@cache
def load(name: str) -> ClosedChainModel:
    with rounded_rods_ignored():
        model = ClosedChainModel.from_urdf(CASES[name])
    assert isinstance(model, ClosedChainModel)
    return model


def fresh(name: str) -> ClosedChainModel:
    """A new model (own cache) for tests that must not share state."""
    with rounded_rods_ignored():
        return ClosedChainModel.from_urdf(CASES[name])


def unlimited(name: str) -> ClosedChainModel:
    """A new model that does not check the dependent joints' limits.

    For finite differences: an admissible state within a step (<= 1e-3 rad) of a joint
    limit stays evaluable; the loop still closes there on the same branch.
    """
    model = fresh(name)
    return ClosedChainModel.from_tree(
        model.tree, model.closures, check_limits=False, mimic=model.reduction.mimic
    )


#: Finite-difference step (rad, along a direction of unit max-norm) for
#: :func:`richardson_derivative`, and the relative tolerance it supports (see there).
FD_STEP = 3e-4
FD_RTOL = 1e-10


def richardson_derivative(f, h: float = FD_STEP, levels: int = 3):
    """``f'(0)`` from central differences at steps ``h, 2h, 4h`` and Richardson extrapolation.

    ``D(s) = (f(s) - f(-s)) / 2s = f' + c1 s^2 + c2 s^4 + ...``; eliminating the first
    ``levels - 1`` error terms leaves truncation ``O((2^(levels-1) h)^(2 levels))``. With
    ``levels = 3`` the weights on ``D(h), D(2h), D(4h)`` are ``64/45, -20/45, 1/45``, so
    rounding noise ``delta`` in ``f`` (relative) becomes ``~1.5 delta / h`` in ``f'``.

    Error budget for the closed-chain models (``f`` = ``H_r`` or ``J_t G`` along a path
    of speed max-norm 1): ``delta ~ 3e-15`` (measured: the scatter of ``H_r`` and of the
    closure solution ``qt`` about a degree-6 fit over ``|t| <= 1e-3``; up to ~1e-14 where
    ``J_d`` is poorly conditioned), so rounding ``1.5e-11..5e-11`` at ``h = 3e-4``.
    Truncation grows with the ``(2 levels)``-th derivative, large near a dead centre
    (skewed_arm, ``|G|`` up to 4 in the tests' states: two-level Richardson errs 1e-6 at
    ``h = 1e-3``); three levels at ``h = 3e-4`` keep it below 1e-11 (h = 5e-4: 1e-10).
    Measured worst over 60 states per case and check: 5.0e-11 (h = 1.5e-4: 7.2e-11,
    rounding; h = 2e-4: 6.0e-11). Hence :data:`FD_RTOL` = 1e-10 relative to the
    compared terms.
    """
    d = [(f(s) - f(-s)) / (2 * s) for s in (h * 2**i for i in range(levels))]
    for j in range(1, levels):
        d = [(4**j * d[i] - d[i + 1]) / (4**j - 1) for i in range(len(d) - 1)]
    return d[0]


def random_states(model, n: int, seed: int = 0, scale: float = 2.0):
    """``n`` tuples ``(q, v, vr, ar)`` at admissible configurations."""
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(n):
        q = model.random_configuration(rng)
        v, vr, ar = (rng.normal(scale=scale, size=model.nv) for _ in range(3))
        out.append((q, v, vr, ar))
    return out


def rk4_step(f, x: np.ndarray, h: float) -> np.ndarray:
    k1 = f(x)
    k2 = f(x + 0.5 * h * k1)
    k3 = f(x + 0.5 * h * k2)
    k4 = f(x + h * k3)
    return x + (h / 6.0) * (k1 + 2 * k2 + 2 * k3 + k4)
