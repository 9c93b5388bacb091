"""Ready-made models: the paper's MIT arm in closed form, and its URDF's parameter map.

The public names are those of :mod:`regressor_ctrl.models.mit_arm` (its ``__all__``),
re-exported here: ``from regressor_ctrl.models import PaperArmModel, MIT_ARM_URDF``.
"""

from __future__ import annotations

from .mit_arm import *  # noqa: F403  (exactly mit_arm.__all__)
from .mit_arm import __all__ as __all__
