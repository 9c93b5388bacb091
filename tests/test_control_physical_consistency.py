"""Projection of adapted inertial parameters onto the physically consistent set.

``project_physically_consistent`` (dynamics.inertial) and
``AdaptationOptions(physical_consistency=True)`` (control.adaptation): each 10-vector
block of the estimate is kept in ``{phi : J(phi) >= eps 1}`` (J the pseudo-inertia).
"""

from __future__ import annotations

import json

import numpy as np
import pytest

from regressor_ctrl import cli
from regressor_ctrl.control import AdaptationLaw, AdaptationOptions, AdaptiveController
from regressor_ctrl.dynamics import RobotModel, add_payload
from regressor_ctrl.dynamics.inertial import (
    ConsistencyProjector,
    inertial_parameters_of_pseudo_inertia,
    project_physically_consistent,
    pseudo_inertia,
)
from regressor_ctrl.exceptions import GainError, InvalidInputError
from regressor_ctrl.models.mit_arm import PaperArmModel
from regressor_ctrl.parameterization import (
    all_parameters,
    base_parameters,
    payload_parameters,
)
from regressor_ctrl.simulation import simulate
from regressor_ctrl.trajectories import QuinticTrajectory

EPS = 1e-6


def _min_eig(phi: np.ndarray) -> float:
    return float(np.linalg.eigvalsh(pseudo_inertia(phi)).min())


def _body(rng: np.random.Generator) -> np.ndarray:
    """10-vector of a random cloud of point masses (strictly consistent)."""
    pts = rng.normal(scale=0.2, size=(6, 3)) + rng.normal(scale=0.3, size=3)
    masses = rng.uniform(0.1, 2.0, size=6)
    m = masses.sum()
    h = masses @ pts
    inertia = sum(
        mk * (p @ p * np.eye(3) - np.outer(p, p)) for mk, p in zip(masses, pts, strict=True)
    )
    return np.array([m, *h, *inertia[[0, 0, 1, 0, 1, 2], [0, 1, 1, 2, 2, 2]]])


def _inconsistent(rng: np.random.Generator) -> np.ndarray:
    while True:
        phi = rng.normal(size=10) * rng.choice([0.01, 1.0, 100.0])
        if _min_eig(phi) < EPS:
            return phi


def _metric(rng: np.random.Generator) -> np.ndarray:
    """Random SPD metric with condition number up to ~1e3 (like inv of a designed Gamma)."""
    Q, _ = np.linalg.qr(rng.normal(size=(10, 10)))
    return (Q * np.logspace(0, rng.uniform(1, 3), 10)) @ Q.T


# --- the projection ----------------------------------------------------------------------
def test_pseudo_inertia_inverse_round_trips(rng):
    for _ in range(10):
        phi = rng.normal(size=10)
        back = inertial_parameters_of_pseudo_inertia(pseudo_inertia(phi))
        np.testing.assert_allclose(back, phi, rtol=0, atol=1e-15 * np.abs(phi).max() * 4)


@pytest.mark.parametrize("with_metric", [False, True])
def test_projection_leaves_consistent_vectors_exactly_unchanged(rng, with_metric):
    for _ in range(20):
        phi = _body(rng)
        M = _metric(rng) if with_metric else None
        out = project_physically_consistent(phi, EPS, metric=M)
        assert np.array_equal(out, phi)
        assert out is not phi


@pytest.mark.parametrize("with_metric", [False, True])
def test_projection_is_consistent_and_exactly_idempotent(rng, with_metric):
    for _ in range(30):
        phi = _inconsistent(rng)
        M = _metric(rng) if with_metric else None
        once = project_physically_consistent(phi, EPS, metric=M)
        assert _min_eig(once) >= EPS
        assert np.array_equal(project_physically_consistent(once, EPS, metric=M), once)


def test_iterative_projection_in_the_frobenius_metric_matches_eigenvalue_clipping(rng):
    # Second derivation: with M = W (the Frobenius metric of J written on phi), the
    # iterative solver must land on the closed-form clipping. Measured: <= 3e-15 relative.
    DJ = np.column_stack([pseudo_inertia(e).ravel() for e in np.eye(10)])
    W = DJ.T @ DJ
    for _ in range(20):
        phi = _inconsistent(rng)
        a = project_physically_consistent(phi, EPS)
        b = project_physically_consistent(phi, EPS, metric=3.0 * W)
        np.testing.assert_allclose(b, a, rtol=0, atol=1e-8 * (1 + np.abs(phi).max()))


@pytest.mark.parametrize("with_metric", [False, True])
def test_projection_is_the_nearest_point_of_the_set(rng, with_metric):
    # Optimality of a projection onto a convex set C in the metric M:
    # (phi - p)^T M (y - p) <= 0 for every y in C, hence |p - y|_M <= |phi - y|_M
    # (non-expansive toward C: this is what keeps the Lyapunov function from increasing).
    # The margin 1e-7 |phi - p|_M |y - p|_M covers the solver tolerance 1e-10 relative
    # (measured: the ratio is at most -3.6e-4 over 400 samples, i.e. never near 0+).
    DJ = np.column_stack([pseudo_inertia(e).ravel() for e in np.eye(10)])
    for _ in range(15):
        phi = _inconsistent(rng)
        M = _metric(rng) if with_metric else DJ.T @ DJ
        p = project_physically_consistent(phi, EPS, metric=M if with_metric else None)
        for _ in range(10):
            y = _body(rng)
            inner = (phi - p) @ M @ (y - p)
            scale = np.sqrt((phi - p) @ M @ (phi - p)) * np.sqrt((y - p) @ M @ (y - p))
            assert inner <= 1e-7 * scale
            assert (p - y) @ M @ (p - y) <= (phi - y) @ M @ (phi - y)


def test_projection_rejects_bad_margin_and_metric():
    with pytest.raises(InvalidInputError, match="eps"):
        project_physically_consistent(np.zeros(10), 0.0)
    with pytest.raises(GainError):
        project_physically_consistent(np.zeros(10), metric=-np.eye(10))


def _unit_scaled_metric(r: float) -> np.ndarray:
    """``Gamma_0^-1`` of the default gain design: ``diag(1, r^2, r^4)`` inverted."""
    return np.diag(1.0 / np.array([1.0] + [r**2] * 3 + [r**4] * 6))


def _plain_admm(phi: np.ndarray, M: np.ndarray, iterations: int) -> np.ndarray:
    """Reference solver written independently: ADMM on J(x) = Z, Z >= eps' 1, unscaled,
    a fixed number of iterations (no stopping rule)."""
    DJ = np.column_stack([pseudo_inertia(e).ravel() for e in np.eye(10)])
    lam = np.linalg.eigvalsh(pseudo_inertia(phi))
    floor = EPS + 64.0 * np.finfo(float).eps * max(np.abs(lam).max(), EPS)

    def clip(Y):
        w, V = np.linalg.eigh(Y)
        return (V * np.maximum(w, floor)) @ V.T

    rho = np.linalg.eigvalsh(M)[-1] / np.linalg.eigvalsh(DJ.T @ DJ)[-1]
    K = np.linalg.inv(2.0 * M + rho * DJ.T @ DJ)
    Z, U = clip(pseudo_inertia(phi)), np.zeros((4, 4))
    for _ in range(iterations):
        x = K @ (2.0 * M @ phi + rho * DJ.T @ (Z - U).ravel())
        Jx = (DJ @ x).reshape(4, 4)
        Z = clip(Jx + U)
        U += Jx - Z
    return inertial_parameters_of_pseudo_inertia(0.5 * (Z + Z.T))


def test_scaled_projector_matches_a_long_unscaled_admm_on_the_default_gain_metric(rng):
    # Second derivation: the length-scaled solver at its default tolerance against a plain
    # ADMM run for 15000 iterations, in the metric Gamma_0^-1 of the default gains
    # (r = 0.15 m, condition 5200 for the unscaled splitting; measured: the unscaled
    # iteration is within 1e-10 of the solution after 10000 iterations, 1e-3 after 2000,
    # the former cap). Measured agreement <= 5e-11 relative, the scaled solver in 50-200
    # iterations.
    M = _unit_scaled_metric(0.15)
    projector = ConsistencyProjector(M, EPS)
    assert 0.1 < projector.length_scale < 0.25
    assert projector.condition < 20.0
    checked = 0
    while checked < 2:
        phi = _body(rng)
        phi[4:] *= rng.uniform(-0.5, 0.2)  # break the inertia: out of the set
        if _min_eig(phi) >= EPS:
            continue
        got = projector(phi)
        assert 0 < projector.iterations <= 300
        ref = _plain_admm(phi, M, 15000)
        np.testing.assert_allclose(got, ref, rtol=0, atol=1e-9 * np.abs(ref).max())
        assert _min_eig(got) >= EPS
        checked += 1


def test_projector_rejects_bad_stopping_rule():
    with pytest.raises(InvalidInputError, match="max_iter"):
        ConsistencyProjector(np.eye(10), EPS, max_iter=0)
    with pytest.raises(InvalidInputError, match="tol"):
        ConsistencyProjector(np.eye(10), EPS, tol=float("nan"))


# --- the option ----------------------------------------------------------------------
def test_option_validation():
    with pytest.raises(InvalidInputError, match="bounds"):
        AdaptationOptions(physical_consistency=True, bounds=(-1.0, 1.0))
    with pytest.raises(InvalidInputError, match="consistency_margin"):
        AdaptationOptions(physical_consistency=True, consistency_margin=0.0)
    with pytest.raises(InvalidInputError, match="10-vector"):
        AdaptationLaw(1.0, np.zeros(10), AdaptationOptions(physical_consistency=True))


def test_option_needs_ten_vector_blocks(planar_arm_urdf, planar_arm):
    opts = AdaptationOptions(physical_consistency=True)
    with pytest.raises(InvalidInputError, match="10-vector inertial blocks"):
        AdaptiveController(PaperArmModel(), Lambda=20.0, Kd=2.0, Gamma=1.0, options=opts)
    with pytest.raises(InvalidInputError, match="'base'"):
        AdaptiveController(
            base_parameters(planar_arm), Lambda=5.0, Kd=1.0, Gamma=1.0, options=opts
        )
    viscous = RobotModel.from_urdf(planar_arm_urdf, extra_columns=("viscous",))
    with pytest.raises(InvalidInputError, match="extra"):
        AdaptiveController(viscous, Lambda=5.0, Kd=1.0, Gamma=1.0, options=opts)
    # the two bodies of the arm are accepted, a Gamma coupling them is not
    ctrl = AdaptiveController(planar_arm, Lambda=5.0, Kd=1.0, Gamma=1.0, options=opts)
    assert ctrl.law.inertial_blocks == 2
    G = np.eye(20)
    G[0, 10] = G[10, 0] = 0.1
    with pytest.raises(GainError, match="block-diagonal"):
        AdaptiveController(planar_arm, Lambda=5.0, Kd=1.0, Gamma=G, options=opts)


def test_initial_estimate_is_projected_and_consistent_ones_kept(planar_arm):
    opts = AdaptationOptions(physical_consistency=True)
    param = payload_parameters(planar_arm, "link2")
    ctrl = AdaptiveController(param, Lambda=5.0, Kd=1.0, Gamma=1.0, options=opts)
    # zeros (J = 0) become the nearest consistent body: J = eps' 1
    assert _min_eig(ctrl.a_hat) >= EPS
    assert np.abs(ctrl.a_hat).max() < 1e-5
    pi = np.asarray(planar_arm.parameters)
    ctrl = AdaptiveController(
        planar_arm, Lambda=5.0, Kd=1.0, Gamma=1.0, a_hat0=pi, options=opts
    )
    assert np.array_equal(ctrl.a_hat, pi)


def _closed_loop(plant, ctrl, duration=2.0):
    q0 = np.zeros(plant.nv)
    traj = QuinticTrajectory(q0, q0 + np.deg2rad([60.0, -45.0]), duration / 2)
    return simulate(plant, ctrl, traj, duration, control_rate=200.0, q0=q0)


def test_closed_loop_keeps_every_estimate_consistent(planar_arm):
    # Planar arm carrying an unknown 1.5 kg payload on link2; 200 Hz, 2 s. Without the
    # option the payload estimate is inconsistent at most samples (checked below, so the
    # option has something to do: measured 99.5 % of the samples); with it every sampled
    # estimate is consistent.
    plant = add_payload(planar_arm, "link2", 1.5, (0.3, 0.0, 0.02), 0.002 * np.eye(3))
    param = payload_parameters(planar_arm, "link2")
    logs = {}
    for phys in (False, True):
        opts = AdaptationOptions(physical_consistency=phys)
        ctrl = AdaptiveController(param, Lambda=8.0, Kd=2.0, Gamma=2.0, options=opts)
        logs[phys] = _closed_loop(plant, ctrl)
    eig = {k: np.array([_min_eig(a) for a in log.a_hat]) for k, log in logs.items()}
    assert (eig[False] < 0).mean() > 0.5
    assert eig[True].min() >= EPS
    # and it still tracks: measured final |e| = 0.013 deg on both joints with the option
    # (0.010 without), max |e| 4.8 / 3.7 deg (5.1 / 4.6 without).
    assert logs[True].final_error_deg().max() < 0.05
    assert logs[True].max_error_deg().max() < 6.0


def test_closed_loop_all_parameters_keeps_each_body_consistent(planar_arm):
    # All 20 parameters of the arm adapted from half the nominal values (consistent), a
    # payload unknown. Without the option both bodies' estimates leave the set at once
    # (measured: 99.5 % of the samples); with it both stay in. Measured final |e| with
    # the option 6.8e-5 / 4.8e-5 deg, max |e| 2.1 / 0.69 deg.
    plant = add_payload(planar_arm, "link2", 1.0, (0.25, 0.0, 0.0), 0.001 * np.eye(3))
    a0 = 0.5 * np.asarray(planar_arm.parameters)
    logs = {}
    for phys in (False, True):
        opts = AdaptationOptions(physical_consistency=phys)
        ctrl = AdaptiveController(
            all_parameters(planar_arm), Lambda=8.0, Kd=2.0, Gamma=2.0, a_hat0=a0, options=opts
        )
        logs[phys] = _closed_loop(plant, ctrl)
    worst = {
        k: np.array([min(_min_eig(a[:10]), _min_eig(a[10:])) for a in log.a_hat])
        for k, log in logs.items()
    }
    assert (worst[False] < 0).mean() > 0.5
    assert worst[True].min() >= EPS
    assert logs[True].final_error_deg().max() < 1e-3
    assert logs[True].max_error_deg().max() < 3.0


# --- the Panda with an unknown 5 kg payload (the command line's default gains) -----------
PANDA_5KG = [
    "simulate",
    "panda",
    "--payload-link",
    "panda_hand",
    "--payload-mass",
    "5",
    "--payload-com",
    "0.05",
    "0",
    "0.15",
    "--duration",
    "4",
    "--no-progress",
]


def test_cli_physical_keeps_panda_payload_consistent(tmp_path, capsys):
    out = tmp_path / "run"
    assert cli.main([*PANDA_5KG, "--physical", "--out", str(out)]) == 0
    assert "projected onto the physically consistent set" in capsys.readouterr().out
    summary = json.loads((out / "summary.json").read_text())
    log = np.load(out / "log.npz")
    a_hat = log["a_hat"]
    assert min(_min_eig(a) for a in a_hat) >= EPS
    # The property under test: every estimate along the run is consistent (above). The
    # projection is the scaled ADMM of ConsistencyProjector (22-170 iterations per call
    # here; the unscaled solver needed 360-3400 and this run took 83 s of the suite).
    # Measured (default gains, Gamma_0 = diag(1, r^2, r^4), r = 0.15 m, K_D = 2 lambda
    # H_hat(q)): final |e| = [0.084, 0.005, 0.030, 0.204, 0.528, 0.205, 0.231] deg,
    # joint 7 max in the second half 2.25 deg, mass estimate 4.673 kg (with the former
    # constant K_D = 2 lambda H(q0): final max 0.656 deg, joint 7 1.08 deg, 5.043 kg; the
    # stiffer feedback leaves less s to adapt from). Without --physical the estimate is
    # not consistent (min eig J = -0.044 at 4 s, former gains). Bounds: the measured
    # values with ~30 % margin.
    final = np.array(summary["final_error"])
    assert final.max() < 0.7
    assert summary["max_error_second_half"][6] < 2.9
    assert a_hat[-1][0] == pytest.approx(4.67, abs=0.15)


def test_cli_physical_needs_a_payload(capsys):
    assert cli.main(["simulate", "panda", "--physical", "--duration", "0.1"]) == 1
    assert "--payload-link" in capsys.readouterr().err


def test_a_block_with_a_frozen_estimate_is_not_projected():
    # Frozen values never change, so a block holding one is left as the law makes it.
    body = np.array([1.0, 0.05, 0.0, 0.0, 0.02, 0.0, 0.02, 0.0, 0.0, 0.02])
    push = np.zeros(10)
    push[4] = 1.0  # drives Ixx down, out of the set
    assert _min_eig(body) > EPS
    for frozen, projected in ((False, True), ([True] + [False] * 9, False)):
        opts = AdaptationOptions(physical_consistency=True, frozen=frozen)
        law = AdaptationLaw(1.0, body, opts, inertial_blocks=1)
        law.step(0.0, push, np.ones(2))
        a = law.step(1.0, push, np.ones(2))
        assert (_min_eig(a) >= EPS) is projected
        if not projected:  # the plain Euler update, frozen mass untouched
            assert a[0] == 1.0 and a[4] == body[4] - 1.0
