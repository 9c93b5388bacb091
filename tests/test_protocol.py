"""regressor_ctrl.protocol: the structural model interface and its version-proof check."""

from __future__ import annotations

from regressor_ctrl.protocol import DynamicsModel, KinematicModel, implements


class _Delegating:
    """A wrapper that provides the model's members through __getattr__ only."""

    def __init__(self, model):
        self.model = model

    def __getattr__(self, name):
        if name == "model":
            raise AttributeError(name)
        return getattr(self.model, name)


class _WithoutGravity(_Delegating):
    def __getattr__(self, name):
        if name == "gravity":
            raise AttributeError(name)
        return super().__getattr__(name)


def test_a_wrapper_delegating_through_getattr_implements_the_protocols(panda):
    # isinstance misses __getattr__ members from Python 3.12 on; implements() does not
    wrapped = _Delegating(panda)
    assert implements(wrapped, DynamicsModel)
    assert implements(wrapped, KinematicModel)
    assert implements(panda, DynamicsModel) and isinstance(panda, DynamicsModel)


def test_a_missing_member_fails_the_check(panda):
    assert not implements(_WithoutGravity(panda), DynamicsModel)
    assert implements(_WithoutGravity(panda), KinematicModel)  # gravity is not kinematic
    assert not implements(object(), DynamicsModel)
