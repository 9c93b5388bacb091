"""Joint-space PD control (paper section 4.1): ``tau = -K_D e_dot - K_P e``."""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from .._validation import as_gain_matrix
from ._gains import infer_size
from .base import ControllerBase, StepInputs
from .reference import tracking_error

__all__ = ["PDController"]


class PDController(ControllerBase):
    """Proportional-derivative joint control, ``tau = -K_D (v - v_d) - K_P (q - q_d)``.

    Parameters
    ----------
    Kp : float or array_like, shape (nv,) or (nv, nv)
        Stiffness ``K_P`` (N.m/rad), symmetric positive definite (a scalar means
        ``Kp * I``, a vector a diagonal).
    Kd : float or array_like, shape (nv,) or (nv, nv)
        Damping ``K_D`` (N.m.s/rad), symmetric positive definite.
    nv : int, optional
        Number of joints; needed only when both gains are scalars.

    Raises
    ------
    GainError
        A gain is not symmetric positive definite.
    ShapeError, InvalidInputError
        A gain has the wrong shape, or the size cannot be inferred.

    Examples
    --------
    The paper's gains: ``PDController(Kp=[40.0, 30.0], Kd=2.0)``.
    """

    def __init__(self, Kp: ArrayLike, Kd: ArrayLike, *, nv: int | None = None) -> None:
        self.nv = infer_size(nv, Kp=Kp, Kd=Kd)
        self.Kp = as_gain_matrix("Kp", Kp, self.nv)
        self.Kd = as_gain_matrix("Kd", Kd, self.nv)

    def _step(self, t: float, x: StepInputs) -> np.ndarray:
        """``tau = -K_D e_dot - K_P e``, shape ``(nv,)`` (N.m); ``a_d`` is unused."""
        e, e_dot = tracking_error(x.q, x.v, x.q_d, x.v_d)
        return -(self.Kd @ e_dot) - self.Kp @ e

    def __repr__(self) -> str:
        return f"PDController(Kp={np.diag(self.Kp).tolist()}, Kd={np.diag(self.Kd).tolist()})"
