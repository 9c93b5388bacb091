"""The optional compiled kernel (regressor_ctrl.accel): same numbers as the Python paths.

The kernel is built by the install step (``make`` runs ``python -m regressor_ctrl.accel
build --if-possible``). Tests that need it skip, with the reason, where it could not be
built (no compiler); the rest check the policy and the build's error messages.

Tolerances: the regressor is the same arithmetic with the same Pinocchio instantiation,
so it is compared bit for bit. The step's elementwise operations are bit for bit too,
but its products (``Y^T s``, ``Y a_hat``, a matrix ``Lambda`` or ``K_D``) sum in Eigen's
order instead of OpenBLAS's: a few ulps of the largest term, so the step is compared at
1e-13 of each vector's largest entry, and a closed loop, where those ulps are the only
difference and the loop is contracting, at 1e-11 rad.
"""

from __future__ import annotations

import os
import subprocess
import sys

import numpy as np
import pinocchio as pin
import pytest

from conftest import random_tree_model
from regressor_ctrl import AdaptiveController, RobotModel, accel, payload_parameters
from regressor_ctrl.accel import AccelStatus
from regressor_ctrl.accel.build import find_toolchain, kernel_path
from regressor_ctrl.control import AdaptationOptions
from regressor_ctrl.dynamics import add_payload
from regressor_ctrl.exceptions import (
    AccelBuildError,
    InvalidInputError,
    NonFiniteError,
    ShapeError,
)
from regressor_ctrl.simulation import simulate
from regressor_ctrl.trajectories import QuinticTrajectory

STATUS = accel.status()
needs_kernel = pytest.mark.skipif(
    not STATUS.available, reason=f"compiled kernel not available: {STATUS.reason}"
)


def _branching_tree() -> pin.Model:
    """Bounded 1-DoF joints in two branches (the kernel's ground: nq == nv)."""
    axis = np.array([0.3, -0.5, 0.8]) / np.linalg.norm([0.3, -0.5, 0.8])
    types = [
        pin.JointModelRX(),
        pin.JointModelRevoluteUnaligned(axis),
        pin.JointModelPZ(),
        pin.JointModelRZ(),
        pin.JointModelHY(0.05),
        pin.JointModelRY(),
    ]
    return random_tree_model(types, [0, 1, 2, 1, 4, 0], seed=11)


@pytest.fixture(scope="module")
def tree_pair() -> tuple[RobotModel, RobotModel]:
    """The same branching tree with the compiled kernel and without."""
    model = RobotModel.from_pinocchio(_branching_tree(), name="tree", check_physics=False)
    with accel.disabled():
        pure = RobotModel.from_pinocchio(_branching_tree(), name="tree", check_physics=False)
    return model, pure


@pytest.fixture(scope="module")
def panda_pair(panda: RobotModel) -> tuple[RobotModel, RobotModel]:
    with accel.disabled():
        pure = RobotModel.from_example_robot_data("panda")
    return panda, pure


def _samples(model: RobotModel, rng: np.random.Generator, k: int = 30):
    for _ in range(k):
        q = model.random_configuration(rng)
        v, vr, ar = 3.0 * rng.normal(size=(3, model.nv))
        yield q, v, vr, ar


# --- policy, status and build errors (no kernel needed) ----------------------------------
def test_status_is_a_checked_record():
    assert STATUS.policy in ("auto", "off", "require")
    assert STATUS.available == (STATUS.reason == "")
    with pytest.raises(ValueError, match="no reason"):
        AccelStatus("auto", False, None, "")
    with pytest.raises(ValueError, match="policy"):
        AccelStatus("sometimes", True, None, "")


def test_disabled_block_gives_models_without_kernel(planar_arm_urdf):
    with accel.disabled():
        model = RobotModel.from_urdf(planar_arm_urdf)
        assert accel.status().policy == "off"
        assert "REGRESSOR_CTRL_ACCEL=off" in accel.status().reason
    assert model.compiled_kernel is None


def test_unknown_policy_is_refused_with_the_choices(monkeypatch):
    monkeypatch.setenv(accel.ENV_VAR, "sometimes")
    with pytest.raises(InvalidInputError, match=r"auto, off, require.*'sometimes'"):
        accel.policy()


def test_off_policy_from_the_environment(monkeypatch, planar_arm_urdf):
    monkeypatch.setenv(accel.ENV_VAR, "OFF")
    assert RobotModel.from_urdf(planar_arm_urdf).compiled_kernel is None


def test_require_policy_without_a_built_kernel_raises(tmp_path):
    # a fresh process with an empty cache: nothing is built there
    env = {**os.environ, "REGRESSOR_CTRL_CACHE_DIR": str(tmp_path), accel.ENV_VAR: "require"}
    code = (
        "from regressor_ctrl.exceptions import AccelUnavailableError\n"
        "from regressor_ctrl import RobotModel\n"
        "try:\n"
        "    RobotModel.from_example_robot_data('double_pendulum')\n"
        "except AccelUnavailableError as err:\n"
        "    print('refused:', err)\n"
    )
    out = subprocess.run(
        [sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True
    ).stdout
    assert "refused:" in out and "not built" in out
    assert "python -m regressor_ctrl.accel build" in out


def test_kernel_path_is_keyed_in_the_cache_directory(monkeypatch, tmp_path):
    monkeypatch.setenv("REGRESSOR_CTRL_CACHE_DIR", str(tmp_path))
    path = kernel_path()
    assert path.parent.parent == tmp_path
    assert len(path.parent.name) == 16 and path.name.startswith("_slotine_li_kernel")
    monkeypatch.setenv("REGRESSOR_CTRL_CACHE_DIR", str(tmp_path / "other"))
    assert kernel_path().parent.name == path.parent.name  # the key, not the place


def test_missing_compiler_is_named(monkeypatch):
    monkeypatch.delenv("CXX", raising=False)
    monkeypatch.setenv("PATH", "")
    with pytest.raises(AccelBuildError, match=r"no C\+\+ compiler found") as info:
        find_toolchain()
    assert info.value.step == "compiler"


def test_build_command_line_without_compiler_exits_cleanly(tmp_path):
    env = {**os.environ, "PATH": "", "REGRESSOR_CTRL_CACHE_DIR": str(tmp_path)}
    env.pop("CXX", None)
    cmd = [sys.executable, "-m", "regressor_ctrl.accel", "build"]
    strict = subprocess.run(cmd, env=env, capture_output=True, text=True, check=False)
    assert strict.returncode == 1
    assert "no C++ compiler found" in strict.stderr and "Traceback" not in strict.stderr
    lenient = subprocess.run(
        [*cmd, "--if-possible"], env=env, capture_output=True, text=True, check=False
    )
    assert lenient.returncode == 0 and "pure-Python path" in lenient.stderr


# --- the regressor ------------------------------------------------------------------------
@needs_kernel
def test_compiled_regressor_is_the_python_one_bit_for_bit(tree_pair, panda_pair, ur5, rng):
    with accel.disabled():
        ur5_pure = RobotModel.from_example_robot_data("ur5")
    for model, pure in (tree_pair, panda_pair, (ur5, ur5_pure)):
        assert model.compiled_kernel is not None and pure.compiled_kernel is None
        for q, v, vr, ar in _samples(model, rng):
            Y = model.regressor(q, v, vr, ar)
            assert Y.flags.c_contiguous and Y.shape == (model.nv, model.n_params)
            assert np.array_equal(Y, pure.regressor(q, v, vr, ar))
            assert np.array_equal(model.regressor_unchecked(q, v, vr, ar), Y)


#: example-robot-data robots whose (fixed-base) trees the kernel serves, one per kind:
#: a 32-joint humanoid, four branching legs, a hand of four fingers, continuous joints
#: in angle coordinates, two arms (benchmarks/accel_robots.py runs all 151 robots: 68
#: served, every one bit for bit).
EXAMPLE_ROBOTS = ("talos", "solo12", "allegro_right_hand", "double_pendulum_continuous",
                  "kinova", "xarm7")  # fmt: skip


@needs_kernel
@pytest.mark.parametrize("name", EXAMPLE_ROBOTS)
# allegro's welded fingertip links break the triangle inequality in consistent bodies:
# warned at load (tests/test_dynamics_consistency.py), not what this test is about
@pytest.mark.filterwarnings("ignore::regressor_ctrl.exceptions.PhysicalConsistencyWarning")
def test_compiled_regressor_and_step_on_example_robots(name, rng):
    def load() -> RobotModel:
        return RobotModel.from_example_robot_data(name, floating_base=False)

    model = load()
    with accel.disabled():
        pure = load()
    assert model.compiled_kernel is not None and pure.compiled_kernel is None
    for q, v, vr, ar in _samples(model, rng, k=10):
        assert np.array_equal(model.regressor(q, v, vr, ar), pure.regressor(q, v, vr, ar))
    fast = AdaptiveController(model, Lambda=5.0, Kd=2.0, Gamma=0.3)
    with accel.disabled():
        slow = AdaptiveController(pure, Lambda=5.0, Kd=2.0, Gamma=0.3)
    assert fast.compiled_step and not slow.compiled_step
    for k, (q, v, _, _) in enumerate(_samples(model, rng, k=10)):
        desired = (q + 0.01, np.zeros(model.nv), np.ones(model.nv))
        _assert_normwise_close(fast(1e-3 * k, q, v, *desired), slow(1e-3 * k, q, v, *desired))
        _assert_normwise_close(fast.a_hat_dot, slow.a_hat_dot)
        _assert_normwise_close(fast.a_hat, slow.a_hat)


@needs_kernel
def test_compiled_regressor_satisfies_the_rnea_identity(tree_pair, rng):
    model, _ = tree_pair
    pm = model.pinocchio_model
    for q, v, _, a in _samples(model, rng, 10):
        tau = pin.rnea(pm, pm.createData(), q, v, a)
        Y = model.regressor(q, v, v, a)
        np.testing.assert_allclose(Y @ model.parameters, tau, rtol=1e-12, atol=1e-12)


@needs_kernel
def test_compiled_regressor_refuses_bad_inputs_like_the_python_one(tree_pair, rng):
    model, pure = tree_pair
    q, v, vr, ar = next(_samples(model, rng, 1))
    bad = v.copy()
    bad[2] = np.nan
    for m in tree_pair:
        with pytest.raises(NonFiniteError, match=r"v contains NaN or inf at index \[2\]"):
            m.regressor(q, bad, vr, ar)
        with pytest.raises(ShapeError, match=r"vr must have shape \(6,\), got \(5,\)"):
            m.regressor(q, v, vr[:-1], ar)
        with pytest.raises(ShapeError):
            m.regressor(q, v, np.float64(0.5), ar)  # no silent broadcast of a scalar
    expected = pure.regressor(q, v, vr, ar)
    strided = np.zeros(2 * model.nv)
    strided[::2] = v
    assert np.array_equal(model.regressor(list(q), v.tolist(), vr, ar), expected)
    assert np.array_equal(model.regressor(q, strided[::2], vr, ar), expected)


def test_models_off_the_kernels_ground_have_none(mimic_arm, multi_dof_tree):
    # mimic joints (Y is reduced by G^T) and multi-DoF joints keep the Python path
    for model in (mimic_arm, multi_dof_tree):
        assert model.compiled_kernel is None


@needs_kernel
def test_continuous_joints_in_angle_coordinates_take_the_kernel(continuous_arm, rng):
    # the loader turns continuous joints into revolute ones in angle coordinates
    # (nq == nv), the kernel's ground
    with accel.disabled():
        pure = RobotModel.from_pinocchio(continuous_arm.pinocchio_model.copy(), name="c")
    assert continuous_arm.compiled_kernel is not None
    for q, v, vr, ar in _samples(continuous_arm, rng, 10):
        expected = pure.regressor(q, v, vr, ar)
        assert np.array_equal(continuous_arm.regressor(q, v, vr, ar), expected)


# --- the adaptive step --------------------------------------------------------------------
def _controllers(model: RobotModel, pure: RobotModel):
    n, p = model.nv, model.n_params
    link = model.link_names[-1]
    vec = np.linspace(5.0, 10.0, n)
    full = np.diag(vec) + 0.1
    return {
        "scalar gains": lambda m: AdaptiveController(m, Lambda=10.0, Kd=5.0, Gamma=0.1),
        "vector gains": lambda m: AdaptiveController(
            m, Lambda=vec, Kd=vec / 2, Gamma=np.linspace(0.1, 0.3, p)
        ),
        "matrix gains": lambda m: AdaptiveController(m, Lambda=full, Kd=full / 2, Gamma=0.1),
        "remark 3": lambda m: AdaptiveController.remark3(m, Lambda=8.0, lam=6.0, Gamma=0.2),
        "dead zone, trapezoid": lambda m: AdaptiveController(
            m, Lambda=10.0, Kd=5.0, Gamma=0.1, options=AdaptationOptions(0.4, discrete=False)
        ),
        "payload": lambda m: AdaptiveController(
            payload_parameters(m, link), Lambda=10.0, Kd=5.0, Gamma=0.5
        ),
        "payload, full Gamma": lambda m: AdaptiveController(
            payload_parameters(m, link), Lambda=10.0, Kd=5.0, Gamma=np.eye(10) + 0.05
        ),
    }


def _assert_normwise_close(got: np.ndarray, want: np.ndarray) -> None:
    # a sum's rounding is relative to its terms, not to its value: an entry that cancels
    # to 1e-4 among entries of 10 differs by ulps of 10 (measured: <= 2.3e-16 of the max)
    scale = max(float(np.abs(want).max()), 1e-300)
    assert float(np.abs(got - want).max()) <= 1e-13 * scale


@needs_kernel
def test_compiled_step_matches_the_python_step(panda_pair, rng):
    model, pure = panda_pair
    for name, make in _controllers(model, pure).items():
        c, cp = make(model), make(pure)
        assert c.compiled_step and not cp.compiled_step, name
        if name == "scalar gains":
            c.freeze([True] * 3 + [False] * (c.n_coordinates - 3))
            cp.freeze([True] * 3 + [False] * (cp.n_coordinates - 3))
        for k in range(60):
            q, v, qd, vd, ad = rng.normal(size=(5, model.nv))
            tau, tau_p = c(0.005 * k, q, v, qd, vd, ad), cp(0.005 * k, q, v, qd, vd, ad)
            for got, want in (
                (tau, tau_p),
                (c.a_hat, cp.a_hat),
                (c.s, cp.s),
                (c.a_hat_dot, cp.a_hat_dot),
            ):
                _assert_normwise_close(got, want)
            assert c.law.adapting(c.s) == cp.law.adapting(cp.s)
        assert not np.array_equal(c.a_hat, c.law.a_hat0), name  # the law did adapt


@needs_kernel
def test_compiled_step_leaves_other_laws_to_python(panda):
    for options in (
        AdaptationOptions(bounds=(-10.0, 10.0)),
        AdaptationOptions(sigma=0.1),
        AdaptationOptions(physical_consistency=True),
    ):
        assert not AdaptiveController(panda, 10.0, 5.0, 0.1, options=options).compiled_step


@needs_kernel
def test_compiled_step_raises_the_python_errors(panda):
    c = AdaptiveController(panda, Lambda=10.0, Kd=5.0, Gamma=0.1)
    x = np.zeros(panda.nv)
    c(1.0, x, x, x, x, x)
    with pytest.raises(InvalidInputError, match="went backwards"):
        c(0.5, x, x, x, x, x)
    bad = x.copy()
    bad[0] = np.inf
    with pytest.raises(NonFiniteError):
        c(2.0, bad, x, x, x, x)
    with pytest.raises(ShapeError):
        c(2.0, x[:-1], x, x, x, x)


@needs_kernel
def test_compiled_closed_loop_is_the_python_one(panda_pair):
    # the Panda carrying 2 kg on its last link, payload adaptation at 1 kHz for 1 s: the
    # two paths differ by ulps per step, which the contracting loop does not grow
    # (measured: 1.1e-16 rad, estimates 2.2e-15 of their size)
    results = []
    for model in panda_pair:
        plant = add_payload(model, "panda_link7", 2.0, com=(0.02, 0.0, 0.12))
        traj = QuinticTrajectory(
            model.neutral_configuration(), model.neutral_configuration() + 0.3, 1.0
        )
        ctrl = AdaptiveController(
            payload_parameters(model, "panda_link7"), Lambda=10.0, Kd=5.0, Gamma=0.5
        )
        results.append(simulate(plant, ctrl, traj, duration=1.0, control_rate=1000.0))
    fast, slow = results
    assert slow.a_hat[-1, 0] > 0.1  # the law adapts: the mass estimate is 0.19 kg at 1 s
    assert np.abs(fast.q - slow.q).max() <= 1e-11
    assert np.abs(fast.a_hat - slow.a_hat).max() <= 1e-11 * np.abs(slow.a_hat).max()


@needs_kernel
def test_compiled_step_follows_the_saturation_rule_like_the_python_step(panda_pair):
    # A ControlLoop clipping to per-joint limits below the Panda's gravity torques (joints
    # 2, 4 and the wrist clip in 178 of 200 steps, 14 % of the joint-samples: measured)
    # tells each controller the clipped torque; every 7th step a later, unclipped report
    # replaces it (the full update is restored). The compiled step holds the same masked
    # rates as the Python step: torques and estimates within 1e-13 normwise (measured
    # 8.8e-16), and the rule acts (the estimates end apart from an unclipped run's).
    from regressor_ctrl.loop import ControlLoop, SafetyLimits

    model, pure = panda_pair
    limit = np.array([87.0, 20.0, 87.0, 20.0, 12.0, 12.0, 12.0])
    q0 = np.array([0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785])
    traj = QuinticTrajectory(q0, q0 + 0.3, 1.0)

    def loop_for(m: RobotModel, declare: bool) -> tuple[AdaptiveController, ControlLoop]:
        ctrl = AdaptiveController(payload_parameters(m, "panda_link7"), 10.0, 20.0, 1.0)
        if declare:
            ctrl.declare_imperfections(torque_limit=limit)
        loop = ControlLoop(ctrl, traj, safety=SafetyLimits(nv=7, torque_limit=limit))
        loop.reset()
        return ctrl, loop

    fast, fast_loop = loop_for(model, True)
    with accel.disabled():
        slow, slow_loop = loop_for(pure, True)
        free, free_loop = loop_for(pure, False)  # no limit declared: no masking
    assert fast.compiled_step and not slow.compiled_step
    rng = np.random.default_rng(0)
    for k in range(200):
        q, v = q0 + 0.01 * rng.normal(size=7), 0.1 * rng.normal(size=7)
        taus = [lp.step(1e-3 * k, q, v) for lp in (fast_loop, slow_loop, free_loop)]
        if k % 7 == 3:
            for ctrl in (fast, slow, free):
                ctrl.observe_applied_torque(np.zeros(7))
        _assert_normwise_close(taus[0], taus[1])
        _assert_normwise_close(fast.a_hat, slow.a_hat)
        _assert_normwise_close(fast.a_hat_dot, slow.a_hat_dot)
    assert fast_loop.saturated_steps == slow_loop.saturated_steps > 100
    assert np.abs(slow.a_hat - free.a_hat).max() > 0.1 * np.abs(free.a_hat).max()
