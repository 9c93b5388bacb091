"""Computed-torque control with fixed parameters (paper section 4.2).

``tau = H_hat(q) (a_d - k1 e_dot - k2 e) + C_hat(q, v) v + g_hat(q)``

with ``e = q - q_d``, ``e_dot = v - v_d`` and ``H_hat, C_hat, g_hat`` the model evaluated
at a fixed parameter vector ``pi_hat``. With the model's regressor this is one call,
``tau = Y(q, v, v, a_ref) @ pi_hat`` with ``a_ref = a_d - k1 e_dot - k2 e``, because
``Y(q, v, vr, ar) pi = H(q) ar + C(q, v) vr + g(q)``. With exact parameters the error
obeys ``e_ddot + k1 e_dot + k2 e = 0``.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import ArrayLike

from .._validation import as_gain_matrix, as_vector
from ._parameters import as_parameterization
from .base import ControllerBase, StepInputs
from .reference import tracking_error

if TYPE_CHECKING:  # annotations only
    from ..parameterization import Parameterization
    from ..protocol import DynamicsModel

__all__ = ["ComputedTorqueController"]


class ComputedTorqueController(ControllerBase):
    """Computed torque ``tau = H_hat (a_d - k1 e_dot - k2 e) + C_hat v + g_hat``.

    Parameters
    ----------
    model : DynamicsModel or Parameterization
        The model (any object satisfying :class:`regressor_ctrl.protocol.DynamicsModel`),
        or a parameterisation of one (then ``parameters`` are its coordinates ``a`` and
        ``pi_hat = pi_known + S a``).
    k1 : float or array_like, shape (nv,) or (nv, nv)
        Velocity gain (1/s), symmetric positive definite.
    k2 : float or array_like, shape (nv,) or (nv, nv)
        Position gain (1/s^2), symmetric positive definite.
    parameters : array_like, optional
        The fixed parameter estimate: shape ``(p,)`` for a model (default
        ``model.parameters``), shape ``(m,)`` for a parameterisation (default the
        coordinates of the model's nominal parameters).

    Raises
    ------
    GainError, ShapeError, NonFiniteError, InvalidInputError, ModelError
        Bad gains, a parameter vector of the wrong size, or an unusable model.

    Examples
    --------
    The paper's comparison uses the drawing parameters:
    ``ComputedTorqueController(PaperArmModel(), k1=[40, 30], k2=[400, 225],
    parameters=DRAWING_PARAMETERS)``.
    """

    def __init__(
        self,
        model: DynamicsModel | Parameterization,
        k1: ArrayLike,
        k2: ArrayLike,
        parameters: ArrayLike | None = None,
    ) -> None:
        param = as_parameterization(model)
        self.model = param.model
        self.nv = int(self.model.nv)
        dofs = getattr(self.model, "dof_names", None)
        self.k1 = as_gain_matrix("k1", k1, self.nv, labels=dofs)
        self.k2 = as_gain_matrix("k2", k2, self.nv, labels=dofs)
        if parameters is None:
            a = param.coordinates_of(self.model.parameters)
        else:
            a = as_vector("parameters", parameters, int(param.n_coordinates))
        #: Fixed full parameter vector ``pi_hat``, shape ``(p,)``.
        self.parameters = np.array(param.full_parameters(a), dtype=np.float64)
        self.parameters.setflags(write=False)

    def _step(self, t: float, x: StepInputs) -> np.ndarray:
        """Return the computed torque ``Y(q, v, v, a_ref) pi_hat``, shape ``(nv,)`` (N.m)."""
        e, e_dot = tracking_error(x.q, x.v, x.q_d, x.v_d)
        a_ref = x.a_d - self.k1 @ e_dot - self.k2 @ e
        return self.model.regressor(x.q, x.v, x.v, a_ref) @ self.parameters
