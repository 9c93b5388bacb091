"""Tests of base_parameters: the identifiable parameters, computed numerically."""

from __future__ import annotations

import math
from pathlib import Path
from typing import ClassVar

import numpy as np
import pytest

from parameterization_support import (
    L1,
    PLANAR_2R_URDF,
    example_robot,
    floating_arm,
    mit_arm,
    planar_arm,
    random_states,
    rel_err,
)
from regressor_ctrl.dynamics import RobotModel
from regressor_ctrl.exceptions import InvalidInputError, ModelError
from regressor_ctrl.parameterization import base_parameters

# Base-parameter counts. The planar arms are derived by hand below; Panda's 43 matches
# the count identified by Gaz et al. (RA-L 2019) for the 7 links without friction; UR5
# and the double pendulum are what the method finds, pinned so that a change shows.
#
# Hand count for the 2R arm (joint axes y, links along x, joint 2 at (L1, 0, 0) in link 1,
# gravity -z, i.e. a vertical plane). Pinocchio's 10 parameters per body are
# [m, mcx, mcy, mcz, Ixx, Ixy, Iyy, Ixz, Iyz, Izz] about the joint origin, joint axes.
# - Torques about parallel y axes of a motion in the x-z plane: a body's angular momentum
#   about y is Iyy w, and the products Ixy, Iyz only give moments about x and z (taken by
#   the bearings); Ixx, Izz, Ixz never enter. First moments along y (mcy) give forces
#   along y, no torque about y. So only m, mcx, mcz, Iyy of each body can act.
# - Body 1 rotates about a fixed axis through its origin: its mass m1 never moves and
#   has no effect; it acts through Iyy1 and, with gravity, through mcx1 and mcz1.
# - Body 2: Iyy2, mcx2, mcz2 act, and m2, which behaves as a point mass at joint 2's
#   origin, i.e. at (L1, 0, 0) on body 1: it regroups exactly into
#   Iyy1 + L1^2 m2 and mcx1 + L1 m2 (the classic regrouping).
# With gravity: {Iyy1 + L1^2 m2, mcx1 + L1 m2, mcz1, Iyy2, mcx2, mcz2}: 6.
# Without gravity mcx1 and mcz1 drop out (body 1's first moment only meets the fixed
# axis' reaction) and m2 regroups into Iyy1 alone: {Iyy1 + L1^2 m2, Iyy2, mcx2, mcz2}: 4.
# (The textbook model with centres of mass on the link axes writes 5 with gravity: the
# three inertia terms plus m1 lc1 + m2 l1 and m2 lc2, where m2 l1 lc2 = l1 * (m2 lc2) is
# not independent of the fourth; the off-axis first moments mcz1, mcz2 add the rest. The
# regressor's columns do not depend on the parameter values, so the count does not
# either.)
DATA = Path(__file__).parent / "data"

EXPECTED_COUNTS = {
    "2r": 6,
    "2r_no_gravity": 4,
    "panda": 43,
    "ur5": 36,
    "double_pendulum": 6,
    "floating": 24,  # the 2R arm on a free-flying base (general regressor path)
}


def _model(name: str):
    if name == "2r":
        return planar_arm()
    if name == "2r_no_gravity":
        return planar_arm(gravity=False)
    if name == "floating":
        return floating_arm()
    return example_robot(name)


@pytest.mark.parametrize("name", list(EXPECTED_COUNTS))
def test_base_regressor_reproduces_the_full_torque_at_fresh_states(name) -> None:
    model = _model(name)
    base = base_parameters(model, seed=0)
    assert base.kind == "base"
    assert base.n_coordinates == EXPECTED_COUNTS[name]
    beta = base.coordinates_of(model.parameters)
    # Fresh states: another generator than the sampler's (seed 0).
    rng = np.random.default_rng(12345)
    for q, v, vr, ar in random_states(model, rng, 5):
        Y = model.regressor(q, v, vr, ar)
        tau = Y @ model.parameters
        # The relation Y_D = Y_B K is exact for the robot; K is found by least squares on
        # sampled data, and the only errors are round-off: 1e-10 relative.
        assert rel_err(base.regressor(q, v, vr, ar) @ beta, tau) < 1e-10
        assert rel_err(Y @ base.full_parameters(beta), tau) < 1e-10
    # The base regressor is a column selection of the full one.
    assert base.is_selection
    assert np.array_equal(base.project(Y), Y[:, list(base.independent)])


@pytest.mark.parametrize("name", ["2r", "panda", "ur5", "floating"])
def test_count_and_choice_are_stable_across_seeds(name) -> None:
    model = _model(name)
    ref = base_parameters(model, seed=0)
    for seed in (1, 2, 3):
        other = base_parameters(model, seed=seed)
        assert other.independent == ref.independent
        assert (
            np.abs(other.regrouping - ref.regrouping).max()
            < 1e-8 * np.abs(ref.regrouping).max()
        )


def test_deterministic_for_a_given_seed() -> None:
    model = _model("ur5")
    a, b = base_parameters(model, seed=7), base_parameters(model, seed=7)
    assert np.array_equal(a.regrouping, b.regrouping) and a.names == b.names


def test_clear_rank_gap() -> None:
    base = base_parameters(_model("panda"))
    r = base.n_coordinates
    # Kept directions are excited (> 1e-3) and the others are round-off (< 1e-12).
    assert base.singular_values[r - 1] > 1e-3
    assert base.singular_values[r] < 1e-12


def test_planar_arm_regrouping_matches_the_hand_derivation() -> None:
    model = planar_arm()
    base = base_parameters(model)
    names = model.parameter_names
    kept = [names[i] for i in base.independent]
    assert kept == [
        "link1.mcx",
        "link1.mcz",
        "link1.Iyy",
        "link2.mcx",
        "link2.mcz",
        "link2.Iyy",
    ]
    P = base.regrouping
    m2 = names.index("link2.m")
    expected = np.zeros_like(P)
    expected[np.arange(6), list(base.independent)] = 1.0
    expected[0, m2] = L1  # mcx1 + L1 m2
    expected[2, m2] = L1**2  # Iyy1 + L1^2 m2
    assert np.abs(P - expected).max() < 1e-12
    assert base.names[0] == "link1.mcx + 0.37*link2.m"
    assert base.names[2] == "link1.Iyy + 0.1369*link2.m"
    base0 = base_parameters(planar_arm(gravity=False))
    assert [names[i] for i in base0.independent] == [
        "link1.Iyy",
        "link2.mcx",
        "link2.mcz",
        "link2.Iyy",
    ]


def test_base_with_extra_columns_regroups_armature() -> None:
    model = RobotModel.from_urdf(PLANAR_2R_URDF, extra_columns=("armature", "viscous"))
    base = base_parameters(model)
    # Rotor 1 spins with link 1 about the same axis: its armature regroups into Iyy1
    # (same column ar1). Rotor 2's armature is H22-only (ar2) and Iyy2 also appears in
    # H11, H12: independent. The two viscous columns v1, v2 are independent: 6 + 1 + 2.
    assert base.n_coordinates == 9
    assert base.names[2] == "link1.Iyy + 0.1369*link2.m + shoulder.armature"
    assert "elbow.armature" in base.names
    rng = np.random.default_rng(99)
    beta = base.coordinates_of(model.parameters)
    for q, v, vr, ar in random_states(model, rng, 3):
        tau = model.regressor(q, v, vr, ar) @ model.parameters
        assert rel_err(base.regressor(q, v, vr, ar) @ beta, tau) < 1e-10


class _NearlyDependent:
    """A fake 1-DoF model whose second column is the first plus 1.5e-4 of noise."""

    nq = nv = 1
    n_params = 2
    parameter_names: ClassVar[list[str]] = ["a", "b"]
    parameters = np.ones(2)

    def __init__(self) -> None:
        self._rng = np.random.default_rng(0)

    def regressor(self, q, v, vr, ar):
        x = float(np.cos(q[0]) + 2.0)
        return np.array([[x, x * (1.0 + 1.5e-4 * self._rng.standard_normal())]])


def test_default_tolerance_moves_away_from_a_singular_value_near_it() -> None:
    # the second scaled singular value is 6.7e-5 (measured, noise at 1.5e-4): a fixed
    # rtol = 1e-4 would count it or not with the sampling; the default is placed in the
    # band [1e-4, 1e-3] farthest from every singular value, its top here (factor 15)
    base = base_parameters(_NearlyDependent(), n_samples=50)
    assert base.rtol == 1e-3 and base.n_coordinates == 1
    assert 5e-5 < base.singular_values[1] < 1e-4
    # an explicit tolerance is used as given
    assert base_parameters(_NearlyDependent(), n_samples=50, rtol=1e-5).n_coordinates == 2


def _linkage_gripper_arm(half_pi: str = repr(math.pi / 2)) -> RobotModel:
    text = (DATA / "linkage_gripper_arm.urdf").read_text()
    return RobotModel.from_urdf(text.replace("1.5707963267948966", half_pi))


@pytest.mark.parametrize("half_pi", [repr(math.pi / 2), "1.570796325", "1.5708"])
def test_mimic_linkage_count_is_the_same_rounded_or_exact_and_for_every_seed(half_pi):
    # tests/data/linkage_gripper_arm.urdf: 3 DoF after the mimic reduction, 26 scaled
    # singular values above 1e-4, two of them (1.6e-4, 1.2e-4, measured) from the nearly
    # parallel knuckles. The fixed rtol 1e-4 raised "ambiguous numerical rank" (column
    # scan 27, singular values 26) and counted 25 at seed 1; the placed tolerance is
    # 5.1e-4 .. 5.6e-4 (measured), a factor >= 3 from both neighbours, and counts 24 for
    # exact pi/2, 1.8e-9 (1.570796325) and 3.7e-6 (1.5708) off it, at every seed.
    model = _linkage_gripper_arm(half_pi)
    assert model.nv == 3
    for seed in range(3):
        base = base_parameters(model, seed=seed)
        assert base.n_coordinates == 24
        assert 4e-4 < base.rtol < 7e-4


def test_tolerance_inside_a_weak_cluster_keeps_the_singular_values_count():
    # rtol = 1e-4 given explicitly: the residual scan keeps 27 columns, the singular
    # values count 26; the dependent columns then come from the singular vectors, 26 are
    # kept, and Y_B beta reproduces Y pi to the regrouped directions' size (measured
    # 1.8e-6 relative at the default tolerance; 1e-10 .. 1e-6 here)
    model = _linkage_gripper_arm()
    base = base_parameters(model, rtol=1e-4)
    assert base.n_coordinates == int(np.count_nonzero(base.singular_values > 1e-4)) == 26
    assert list(base.independent) == sorted(base.independent)
    rng = np.random.default_rng(3)
    beta = base.coordinate_map @ model.parameters
    for state in random_states(model, rng, 5):
        tau = model.regressor(*state) @ model.parameters
        assert rel_err(base.regressor(*state) @ beta, tau) < 1e-5


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"n_samples": 0}, "n_samples must be a positive integer, got 0"),
        ({"n_samples": 2.5}, "n_samples must be a positive integer, got 2.5"),
        ({"rtol": 0.0}, r"rtol must be a number in \(0, 1\), got 0.0"),
        ({"rtol": 1.5}, r"rtol must be a number in \(0, 1\), got 1.5"),
        ({"rtol": "1e-8"}, r"rtol must be a number in \(0, 1\)"),
    ],
)
def test_bad_arguments(kwargs, message) -> None:
    with pytest.raises(InvalidInputError, match=message):
        base_parameters(planar_arm(), **kwargs)


def test_model_without_acting_parameters() -> None:
    class Dead(_NearlyDependent):
        def regressor(self, q, v, vr, ar):
            return np.zeros((1, 2))

    with pytest.raises(ModelError, match="no parameter of the model affects its torques"):
        base_parameters(Dead())


def test_paper_closed_form_model_has_four_base_parameters() -> None:
    # The paper's closed-form parameters a1..a4 are already minimal: nothing regroups.
    from regressor_ctrl.models.mit_arm import PaperArmModel

    base = base_parameters(PaperArmModel())
    assert base.n_coordinates == 4
    assert base.names == ["a1", "a2", "a3", "a4"]
    assert np.array_equal(base.regrouping, np.eye(4))


def test_closed_chain_mit_arm_has_the_papers_four_parameters() -> None:
    """Second derivation: the URDF four-bar reduced numerically vs the paper's closed form.

    Its 40 tree parameters reduce to 4 base parameters, and their regressor spans exactly
    the paper's: Y_base = Y_paper M with M invertible (a relabelling of a1..a4).
    """
    from regressor_ctrl.models.mit_arm import PaperArmModel

    model, paper = mit_arm(), PaperArmModel()
    base = base_parameters(model)
    assert base.n_coordinates == 4
    rng = np.random.default_rng(2024)
    states = list(random_states(model, rng, 20))
    Yb = np.vstack([base.regressor(*s) for s in states])
    Yp = np.vstack([paper.regressor(*s) for s in states])
    M = np.linalg.lstsq(Yp, Yb, rcond=None)[0]
    # Measured: residual 3e-15 relative, cond(M) = 20 (M = a permutation with 0.05 scales).
    assert rel_err(Yp @ M, Yb) < 1e-10
    assert np.linalg.cond(M) < 1e3


def test_geometry_rounded_to_1e9_gives_the_count_of_exact_geometry():
    # tests/data/rounded_arm.urdf writes pi/2 as 1.570796325 (1.8e-9 rad off): its yaw
    # axis is tilted, so the first link's mcx/mcy feel gravity at 1e-9 and a structural
    # dependency breaks at 1.8e-8 (scaled singular value, measured). The defaults
    # (rtol 1e-4, column_rtol 1e-7) count 22 for both files; the former rtol 1e-8 counted
    # 23 for the rounded one.
    import math
    from pathlib import Path

    from regressor_ctrl.dynamics import RobotModel

    rounded = (Path(__file__).parent / "data" / "rounded_arm.urdf").read_text()
    exact = rounded.replace("1.570796325", repr(math.pi / 2))
    counts = [len(base_parameters(RobotModel.from_urdf(t)).names) for t in (rounded, exact)]
    assert counts == [22, 22]
    tight = base_parameters(RobotModel.from_urdf(rounded), rtol=1e-8)
    assert len(tight.names) == 23 and tight.singular_values[22] < 1e-7
    assert (tight.rtol, tight.column_rtol) == (1e-8, 1e-8)  # column_rtol <= rtol


@pytest.mark.parametrize("bad", [0.0, 1.0, -1e-3, True, "1e-4"])
def test_column_tolerance_is_validated(bad, planar_arm):
    with pytest.raises(InvalidInputError, match="column_rtol must be a number in"):
        base_parameters(planar_arm, column_rtol=bad)


def test_coordinate_map_from_base_refuses_coordinates_no_torque_determines():
    from regressor_ctrl.exceptions import ShapeError
    from regressor_ctrl.parameterization import coordinate_map_from_base

    arm = planar_arm()
    p = arm.n_params
    S = np.zeros((p, 2))
    names = arm.parameter_names
    S[names.index("link1.m"), 0] = 1.0  # at the base joint's origin: moves no torque
    S[names.index("link2.mcx"), 1] = 1.0  # a base parameter of its own
    with pytest.raises(InvalidInputError, match="has rank 1 < 2"):
        coordinate_map_from_base(arm, S)
    with pytest.raises(ShapeError):
        coordinate_map_from_base(arm, S[:-1])
