"""Sliding-mode robust term for the adaptive law (paper: adaptation with robust control).

``tau_robust_i = -eta_i sgn(s_i)``, or with a boundary layer of thickness ``phi_i > 0``
``tau_robust_i = -eta_i sat(s_i / phi_i)`` (``sat`` clips to ``[-1, 1]``), which trades
chattering for a residual ``|s_i| <= phi_i``. Added to ``tau = Y a_hat - K_D s`` it gives
``Vdot <= -s^T K_D s - sum_i eta_i |s_i|`` outside the layer, so bounded disturbances
``|d_i| <= eta_i`` (torque ripple, friction) are rejected.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from .._validation import as_broadcast
from ..exceptions import ShapeError

__all__ = ["SlidingModeTerm"]


class SlidingModeTerm:
    """Robust torque ``-eta_i sgn(s_i)`` or ``-eta_i sat(s_i / phi_i)``.

    Parameters
    ----------
    eta : float or array_like, shape (nv,)
        Gains ``eta_i >= 0`` (N.m): an upper bound on the unmodelled torque per joint.
    boundary_layer : float or array_like, shape (nv,)
        Thickness ``phi_i >= 0`` of the boundary layer (rad/s); 0 gives the
        discontinuous ``sgn`` (with ``sgn(0) = 0``).

    Raises
    ------
    InvalidInputError, ShapeError
        Negative or non-finite values, or an array that is not 1-D.
    """

    def __init__(self, eta: Any, boundary_layer: Any = 0.0) -> None:
        self.eta = as_broadcast("eta", eta, None, non_negative=True)
        self.boundary_layer = as_broadcast(
            "boundary_layer", boundary_layer, None, non_negative=True
        )
        sizes = {self.eta.size, self.boundary_layer.size} - {1}
        if len(sizes) > 1:
            raise ShapeError(
                "boundary_layer",
                (self.eta.size,),
                self.boundary_layer.shape,
                hint="eta and boundary_layer disagree on the number of joints",
            )
        self._smooth = bool(np.any(self.boundary_layer > 0))

    def check_size(self, nv: int) -> None:
        """Raise :class:`ShapeError` unless the gains fit ``nv`` joints."""
        for name, arr in (("eta", self.eta), ("boundary_layer", self.boundary_layer)):
            if arr.size not in (1, nv):
                raise ShapeError(name, (nv,), arr.shape, hint="one value per joint")

    def __call__(self, s: np.ndarray) -> np.ndarray:
        """Return the robust torque for the sliding variable ``s``, shape ``(nv,)`` (N.m)."""
        if not self._smooth:
            return -self.eta * np.sign(s)
        phi = self.boundary_layer
        with np.errstate(divide="ignore", invalid="ignore"):
            ratio = np.where(phi > 0, s / np.where(phi > 0, phi, 1.0), np.sign(s))
        return -self.eta * np.clip(ratio, -1.0, 1.0)

    def __repr__(self) -> str:
        eta, phi = self.eta.tolist(), self.boundary_layer.tolist()
        return f"SlidingModeTerm(eta={eta}, boundary_layer={phi})"
