"""Sizing of gain arguments (private helper)."""

from __future__ import annotations

from typing import Any

import numpy as np

from .._validation import MAX_JOINTS, as_int, ndim_of
from ..exceptions import InvalidInputError


def infer_size(nv: int | None, **gains: Any) -> int:
    """Size implied by the gains (a vector's length or a matrix's order), or ``nv``.

    Raises
    ------
    InvalidInputError
        If every gain is a scalar and ``nv`` is not given, or the gains disagree.
    """
    if nv is not None:
        return as_int("nv", nv, minimum=1, maximum=MAX_JOINTS)
    sizes = {name: int(np.shape(g)[0]) for name, g in gains.items() if ndim_of(g) in (1, 2)}
    if not sizes:
        names = ", ".join(gains)
        raise InvalidInputError(
            f"all gains ({names}) are scalars: pass nv= to say how many joints there are"
        )
    if len(set(sizes.values())) > 1:
        raise InvalidInputError(f"gains disagree on the number of joints: {sizes}")
    return next(iter(sizes.values()))
