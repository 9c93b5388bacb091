"""Accept a Parameterization or a bare model as "what the controller adapts" (private)."""

from __future__ import annotations

from typing import Any

import numpy as np

from ..dynamics.coordinates import require_vector_configuration
from ..exceptions import InvalidInputError
from ..protocol import DynamicsModel, implements


class _AllParameters:
    """Minimal stand-in for ``all_parameters(model)``: ``a = pi``, ``S = I``."""

    kind = "all"
    column_map = None  # S = 1 (see Parameterization.column_map)

    def __init__(self, model: Any) -> None:
        self.model = model
        self.n_coordinates = int(model.n_params)
        self.names = list(model.parameter_names)

    def project(self, Y_full: np.ndarray, **_: Any) -> np.ndarray:
        return Y_full

    def full_parameters(self, a: np.ndarray) -> np.ndarray:
        return np.asarray(a, dtype=np.float64)

    def coordinates_of(self, pi_full: np.ndarray) -> np.ndarray:
        return np.asarray(pi_full, dtype=np.float64)


def as_parameterization(obj: Any) -> Any:
    """Return ``obj`` if it is a parameterisation, else wrap a model as "all parameters".

    A parameterisation is anything with ``model``, ``n_coordinates``, ``names``,
    ``project(Y_full)`` and ``full_parameters(a)`` (see
    :class:`regressor_ctrl.parameterization.Parameterization`).

    Raises
    ------
    InvalidInputError
        ``obj`` is neither a parameterisation nor a :class:`DynamicsModel`.
    UnsupportedJointError
        The model keeps a free-flyer, spherical or planar joint (``nq != nv``); the
        message names it and its type.
    ModelError
        ``nq != nv`` on a model without a Pinocchio tree.
    """
    if all(hasattr(obj, k) for k in ("model", "project", "full_parameters", "names")):
        param = obj
    elif implements(obj, DynamicsModel):
        param = _AllParameters(obj)
    else:
        raise InvalidInputError(
            f"expected a Parameterization or a DynamicsModel, got {type(obj).__name__}; "
            "see regressor_ctrl.protocol.DynamicsModel for the methods a model needs"
        )
    require_vector_configuration(param.model, "the controllers")
    return param
