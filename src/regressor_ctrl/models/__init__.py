"""Ready-made models: the paper's MIT arm in closed form."""

from __future__ import annotations

from .mit_arm import (
    DRAWING_PARAMETERS,
    MIT_ARM_URDF,
    PaperArmModel,
    mit_arm_urdf_path,
    paper_parameters,
)

__all__ = [
    "DRAWING_PARAMETERS",
    "MIT_ARM_URDF",
    "PaperArmModel",
    "mit_arm_urdf_path",
    "paper_parameters",
]
