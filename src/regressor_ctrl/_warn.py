"""Warnings attributed to the user's line (private helper).

``warnings.warn(..., stacklevel=k)`` needs ``k`` to match the depth of the call chain
inside the package, which differs between entry points (``RobotModel.from_urdf`` and
``load_model`` reach the same check through different depths), so a fixed ``k`` points
some warnings at a line of the library. :func:`warn_user` walks the stack instead: the
warning is reported at the first frame outside this package -- the user's call, or
a test's -- as ``skip_file_prefixes`` does on Python 3.12+ (this also runs on 3.11).
"""

from __future__ import annotations

import os
import sys
import warnings

__all__ = ["warn_user"]

_PACKAGE = os.path.dirname(os.path.abspath(__file__)) + os.sep


def warn_user(warning: Warning) -> None:
    """Issue ``warning`` (an instance) at the first caller outside ``regressor_ctrl``."""
    frame = sys._getframe(1)  # the package function that warns (stacklevel 2)
    level = 2
    while frame.f_back is not None and os.path.abspath(frame.f_code.co_filename).startswith(
        _PACKAGE
    ):
        frame = frame.f_back
        level += 1
    warnings.warn(warning, stacklevel=level)
