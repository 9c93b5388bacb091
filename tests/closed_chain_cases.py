"""Closed-chain test cases shared by the tests/test_closed_chain_*.py modules."""

from __future__ import annotations

from functools import cache
from pathlib import Path

import numpy as np

from regressor_ctrl.closed_chain import ClosedChainModel
from regressor_ctrl.dynamics import RobotModel
from regressor_ctrl.models.mit_arm import MIT_ARM_URDF

DATA = Path(__file__).parent / "data"

#: name -> URDF path. mit_arm: the paper's parallelogram (G constant); crank_rocker: a
#: 1-DoF Grashof four-bar; skewed_arm: the MIT topology with a non-parallelogram loop;
#: both non-parallelogram ones in a vertical plane (gravity acts).
CASES = {
    "mit_arm": Path(MIT_ARM_URDF),
    "crank_rocker": DATA / "crank_rocker.urdf",
    "skewed_arm": DATA / "skewed_arm.urdf",
}
NON_PARALLELOGRAM = ("crank_rocker", "skewed_arm")


@cache
def load(name: str) -> ClosedChainModel:
    model = RobotModel.from_urdf(CASES[name])
    assert isinstance(model, ClosedChainModel)
    return model


def fresh(name: str) -> ClosedChainModel:
    """A new model (own cache) for tests that must not share state."""
    return RobotModel.from_urdf(CASES[name])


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
