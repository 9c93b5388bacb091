"""Accept a Parameterization or a bare model as "what the controller adapts" (private)."""

from __future__ import annotations

from typing import Any

import numpy as np

from ..exceptions import InvalidInputError, ModelError
from ..protocol import DynamicsModel


class _AllParameters:
    """Minimal stand-in for ``all_parameters(model)``: ``a = pi``, ``S = I``."""

    kind = "all"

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
    ModelError
        The model's configuration is not a vector space (``nq != nv``).
    """
    if all(hasattr(obj, k) for k in ("model", "project", "full_parameters", "names")):
        param = obj
    elif isinstance(obj, DynamicsModel):
        param = _AllParameters(obj)
    else:
        raise InvalidInputError(
            f"expected a Parameterization or a DynamicsModel, got {type(obj).__name__}; "
            "see regressor_ctrl.protocol.DynamicsModel for the methods a model needs"
        )
    model = param.model
    if int(model.nq) != int(model.nv):
        raise ModelError(
            f"controllers need nq == nv (joint coordinates in a vector space); this model "
            f"has nq={model.nq}, nv={model.nv}: lock or reduce the non-Euclidean joints"
        )
    return param
