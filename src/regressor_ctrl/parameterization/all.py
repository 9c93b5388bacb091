"""Adapt every parameter of the model: ``a = pi`` (``S = 1``, ``pi_known = 0``)."""

from __future__ import annotations

from typing import Any

import numpy as np

from .._validation import MODEL_ATTRS, MODEL_KIND, check_model
from .parameterization import Parameterization

__all__ = ["all_parameters"]


def all_parameters(model: Any) -> Parameterization:
    """Parameterisation that adapts the full parameter vector.

    ``pi = a``; the regressor is the model's own (no copy), the names are
    ``model.parameter_names``. Simple, but the non-identifiable directions of ``pi`` then
    drift freely under adaptation; :func:`base_parameters` removes them.

    Parameters
    ----------
    model : DynamicsModel
        Any model (``n_params``, ``parameter_names``, ``regressor``).

    Returns
    -------
    Parameterization
        ``kind == "all"``, ``n_coordinates == model.n_params``.
    """
    check_model("model", model, MODEL_ATTRS, MODEL_KIND)
    p = int(model.n_params)
    return Parameterization(
        model=model,
        selection=np.eye(p),
        offset=np.zeros(p),
        names=list(model.parameter_names),
        coordinate_map=np.eye(p),
        kind="all",
    )
