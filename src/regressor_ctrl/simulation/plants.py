"""Plant adapters for the simulator.

:class:`ConstraintPlant` makes a closed-chain model integrate on Pinocchio's constraint
dynamics of the closed tree instead of its reduced (independent-coordinate) dynamics: a
second, independent computation of the same motion, used to check the reduction in
closed loop. It forwards everything else (parameters, kinematics) to the wrapped model.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..exceptions import ModelError

__all__ = ["ConstraintPlant"]

#: Method a closed-chain model provides for its constraint-dynamics path:
#: ``constraint_forward_dynamics(q, v, tau) -> a`` with ``q, v, tau, a`` in independent
#: coordinates (shape ``(nv,)``).
CONSTRAINT_METHOD = "constraint_forward_dynamics"


class ConstraintPlant:
    """A closed-chain plant whose forward dynamics is the closed tree's constraint dynamics.

    Parameters
    ----------
    model : ClosedChainModel
        A model with ``constraint_forward_dynamics(q, v, tau) -> a`` (independent
        coordinates; see :class:`regressor_ctrl.closed_chain.ClosedChainModel`).

    Raises
    ------
    ModelError
        If ``model`` has no constraint-dynamics path (e.g. the closed-form
        :class:`regressor_ctrl.models.PaperArmModel`, which has no tree).
    """

    def __init__(self, model: Any) -> None:
        method = getattr(model, CONSTRAINT_METHOD, None)
        if method is None:
            raise ModelError(
                f"{type(model).__name__} has no constraint-dynamics path "
                f"({CONSTRAINT_METHOD}); dynamics='constraint' needs a closed-chain model "
                "loaded from a URDF with <loop_closure> (e.g. RobotModel.from_urdf("
                "MIT_ARM_URDF)), or use dynamics='reduced'"
            )
        self.model = model
        self._fd = method

    def __getattr__(self, name: str) -> Any:
        if name == "model":  # not yet set (e.g. during unpickling)
            raise AttributeError(name)
        return getattr(self.model, name)

    def __repr__(self) -> str:
        return f"ConstraintPlant({self.model!r})"

    def forward_dynamics(self, q: np.ndarray, v: np.ndarray, tau: np.ndarray) -> np.ndarray:
        """Independent-coordinate acceleration from the closed tree's constraint dynamics."""
        return self._fd(q, v, tau)
