"""The MuJoCo plant (simulation/mujoco_plant.py) against the built-in RK4 plant.

Each unmodelled term is checked against the Pinocchio model that has it: MuJoCo's welded
payload body against ``add_payload``, its armature against a Pinocchio model with
``armature``, its joint damping against a viscous friction torque, all integrated by the
library's RK4 at the same 1e-4 s step. MuJoCo's RK4 is the same classical scheme, so the
integration errors cancel: measured gaps over 0.2 s (UR5) are 1.1e-14 rad (payload),
1.2e-14 (damping), 5.3e-15 (armature); tolerance 1e-10 rad. Without the term the gap is
0.14 rad or more (payload), which the same tolerance would catch.

MuJoCo's friction loss is a soft constraint: with the plant's solref/solimp the joint
creeps 1.9e-7 rad in 0.2 s below the friction level (2 N.m against 1.5 N.m: asserted
< 1e-6 rad) and slides 0.59 rad above it (2.5 N.m). The MIT arm's four-bar is a soft
connect equality: its closure gap stays below 4e-11 m over 0.5 s (asserted < 1e-9 m) and
the arm stays within 6e-10 rad of the reduced plant (asserted < 1e-8).
"""

from __future__ import annotations

import sys

import numpy as np
import pytest

import regressor_ctrl as rc
from regressor_ctrl.exceptions import (
    InvalidInputError,
    JointMappingError,
    MissingDependencyError,
    MujocoCompileError,
    UnknownNameError,
    UnsupportedJointError,
)
from regressor_ctrl.models.mit_arm import MIT_ARM_URDF, PaperArmModel
from regressor_ctrl.simulation import Friction
from regressor_ctrl.simulation.integrator import rk4_step

pytest.importorskip("mujoco", reason="mujoco (extra `mujoco`) is needed for the MuJoCo plant")

from regressor_ctrl.simulation.mujoco_plant import (
    MujocoPlant,
    Table,
    Unmodelled,
    import_mujoco,
)

Q0 = np.array([0.0, -1.2, 1.0, -1.0, -1.5, 0.3])
V0 = np.array([0.3, -0.2, 0.1, 0.4, -0.3, 0.2])


def rk4_run(model, tau, n=200, dt=1e-3, h=1e-4, friction=None):
    q, v = Q0.copy(), V0.copy()
    for _ in range(round(n * dt / h)):
        if friction is None:
            q, v = rk4_step(lambda a, b: model.forward_dynamics(a, b, tau), q, v, h)
        else:
            q, v = rk4_step(
                lambda a, b: model.forward_dynamics(a, b, tau - friction(b)), q, v, h
            )
    return q, v


def mujoco_run(plant, tau, n=200, dt=1e-3):
    plant.reset(Q0, V0)
    for _ in range(n):
        q, v = plant.step(tau, dt)
    return q, v


def test_the_plant_maps_the_controllers_joints_and_matches_pinocchio(ur5):
    plant = MujocoPlant.from_model(ur5)
    assert plant.nv == plant.nq == 6 and plant.joint_names == ur5.joint_names
    assert (plant.integrator, plant.timestep) == ("RK4", 1e-4)
    assert plant.mj_model.opt.timestep == 1e-4
    # what MuJoCo would add by itself is off: limits, damping from the file, contacts
    assert not plant.mj_model.jnt_limited.any() and not plant.mj_model.dof_damping.any()
    tau = ur5.gravity(Q0) + 0.5
    q, v = mujoco_run(plant, tau)
    q_ref, v_ref = rk4_run(ur5, tau)
    assert np.abs(q - q_ref).max() < 1e-10 and np.abs(v - v_ref).max() < 1e-9
    assert plant.time == pytest.approx(0.2)
    assert isinstance(plant, rc.simulation.Plant)  # the loop's protocol


def test_the_pandas_locked_fingers_and_file_damping_are_removed(panda):
    plant = MujocoPlant.from_model(panda)
    assert plant.mj_model.nv == 7  # fingers welded, their mimic equality dropped
    assert plant.mj_model.neq == 0 and not plant.mj_model.dof_damping.any()


def test_welded_payload_armature_and_damping_match_the_models_that_have_them(ur5):
    tau = ur5.gravity(Q0) + 0.5
    payload = rc.Payload(1.5, (0.02, 0.01, 0.05), np.diag([0.002, 0.003, 0.0025]))
    loaded = rc.add_payload(ur5, "ee_link", 1.5, payload.com, payload.inertia)
    plant = MujocoPlant.from_model(
        ur5, unmodelled=Unmodelled(payload_link="ee_link", payload=payload)
    )
    q, _ = mujoco_run(plant, tau)
    assert np.abs(q - rk4_run(loaded, tau)[0]).max() < 1e-10
    assert np.abs(q - rk4_run(ur5, tau)[0]).max() > 0.1  # the payload matters

    armature = np.array([0.05, 0.04, 0.03, 0.02, 0.01, 0.01])
    pm = ur5.pinocchio_model.copy()
    pm.armature = armature
    with_rotors = rc.RobotModel.from_pinocchio(pm, extra_columns=("armature",))
    plant = MujocoPlant.from_model(ur5, unmodelled=Unmodelled(armature=armature))
    assert np.abs(mujoco_run(plant, tau)[0] - rk4_run(with_rotors, tau)[0]).max() < 1e-10

    damping = np.array([0.5, 0.4, 0.3, 0.2, 0.1, 0.05])
    plant = MujocoPlant.from_model(ur5, unmodelled=Unmodelled(damping=damping))
    q_ref, _ = rk4_run(ur5, tau, friction=lambda v: damping * v)
    assert np.abs(mujoco_run(plant, tau)[0] - q_ref).max() < 1e-10


def test_imperfections_friction_viscous_exact_coulomb_first_order(ur5):
    # viscous -> MuJoCo damping (every RK4 stage); Coulomb tanh held over each MuJoCo
    # step: first order, measured 7.1e-6 rad at 1e-4 s and 3.6e-6 at 5e-5 s
    imp = rc.Imperfections(viscous=0.2, coulomb=0.3)
    res = imp.resolve(6)
    tau = ur5.gravity(Q0) + 0.5
    q_ref, _ = rk4_run(ur5, tau, friction=res.friction)
    gaps = []
    for h in (1e-4, 5e-5):
        plant = MujocoPlant.from_model(ur5, friction=imp, timestep=h)
        gaps.append(np.abs(mujoco_run(plant, tau)[0] - q_ref).max())
    assert gaps[0] < 2e-5
    assert gaps[1] == pytest.approx(gaps[0] / 2, rel=0.05)


def test_frictionloss_sticks_below_its_level_and_slides_above(ur5):
    plant = MujocoPlant.from_model(ur5, unmodelled=Unmodelled(frictionloss=2.0))
    g = ur5.gravity(Q0)
    moved = []
    for extra in (1.5, 2.5):
        plant.reset(Q0, np.zeros(6))
        for _ in range(200):
            q, _ = plant.step(g + extra, 1e-3)
        moved.append(np.abs(q - Q0).max())
    assert moved[0] < 1e-6 and moved[1] > 0.3


def test_stick_slip_friction_is_refused_pointing_to_frictionloss(ur5):
    # MuJoCo's dry friction has one level for sticking and sliding: the break-away model
    # is the built-in plant's, and MuJoCo says so rather than dropping it
    for friction in (
        rc.Imperfections(coulomb=0.3, static_friction=0.45),
        Friction.from_imperfections(rc.Imperfections(static_friction=0.45), 6),
    ):
        with pytest.raises(InvalidInputError, match=r"Unmodelled\(frictionloss=\.\.\.\)"):
            MujocoPlant.from_model(ur5, friction=friction)


def test_a_floor_stops_a_falling_arm(ur5):
    plant = MujocoPlant.from_model(ur5, unmodelled=Unmodelled(floor=0.0))
    free = MujocoPlant.from_model(ur5)
    low = []
    for p in (plant, free):
        p.reset(Q0, np.zeros(6))
        z = np.inf
        for _ in range(600):
            p.step(np.zeros(6), 1e-3)
            z = min(z, p.mj_data.xpos[1:, 2].min())
        low.append(z)
    assert low[0] > -0.05 > low[1]  # body origins stay near the floor only with it
    table = MujocoPlant.from_model(
        ur5, unmodelled=Unmodelled(table=Table((0.4, 0.1, 0.1), (0.3, 0.3, 0.1)))
    )
    assert table.mj_model.geom("_table").size.tolist() == [0.3, 0.3, 0.1]
    contacts = []
    for p in (table, free):  # the arm falls onto the table (measured: 3 contacts)
        p.reset(Q0, np.zeros(6))
        n = 0
        for _ in range(600):
            p.step(np.zeros(6), 1e-3)
            n = max(n, p.mj_data.ncon)
        contacts.append(n)
    assert contacts[0] >= 1 and contacts[1] == 0


def test_the_mit_arms_four_bar_is_a_soft_equality_close_to_the_reduced_plant():
    arm = rc.ClosedChainModel.from_urdf(MIT_ARM_URDF)
    plant = MujocoPlant.from_model(arm)
    assert plant.mj_model.neq == 1 and plant.closure_solref == (2e-4, 1.0)
    q0, v0, tau = np.deg2rad([20.0, 100.0]), np.array([0.5, 1.0]), np.array([0.1, 0.1])
    plant.reset(q0, v0)
    assert plant.closure_error() < 1e-12
    worst = 0.0
    for _ in range(100):
        q, _ = plant.step(tau, 5e-3)
        worst = max(worst, plant.closure_error())
    # reference: the reduced dynamics in the paper's closed form (the same to 1e-13,
    # tests/test_models_mit_arm.py) and 20 times faster than the URDF reduction
    from regressor_ctrl.models.mit_arm import paper_parameters_of

    paper = PaperArmModel(paper_parameters_of(arm))
    qr, vr = q0.copy(), v0.copy()
    for _ in range(2000):
        qr, vr = rk4_step(lambda a, b: paper.forward_dynamics(a, b, tau), qr, vr, 2.5e-4)
    assert worst < 1e-9
    assert np.abs(q - qr).max() < 1e-8
    # the dependent joints follow the loop: the tree state is the reduced model's
    qt, _ = plant.tree_state()
    np.testing.assert_allclose(qt, arm.tree_configuration(q), atol=1e-8)


def test_joints_that_do_not_match_by_name_are_reported(ur5):
    text = ur5.urdf_xml.replace('"elbow_joint"', '"elbow"')
    with pytest.raises(JointMappingError, match=r"missing in MuJoCo: \['elbow_joint'\].*"
                       r"unknown to the controller: \['elbow'\]"):  # fmt: skip
        MujocoPlant.from_urdf(text, ur5.joint_names)
    with pytest.raises(UnknownNameError, match="'nope'"):
        MujocoPlant.from_urdf(text, ur5.joint_names, locked_joints=["nope"])


def test_a_urdf_mujoco_cannot_compile_gives_its_reason(planar_arm_urdf):
    massless = planar_arm_urdf.replace('<mass value="0.6"/>', '<mass value="0"/>')
    massless = massless.replace('<inertia ixx="0.006"', '<inertia ixx="0"')
    with pytest.raises(MujocoCompileError, match="inertia must have positive eigenvalues"):
        MujocoPlant.from_urdf(massless, ["shoulder", "elbow"])


def test_mujocos_divergence_warning_is_in_the_error_not_on_stdout_or_in_a_log_file(
    tmp_path, monkeypatch, capfd
):
    # MuJoCo's default warning handler prints "WARNING: Nan, Inf or huge value in QACC
    # ..." on stdout and appends it to MUJOCO_LOG.TXT in the working directory; the
    # plant collects it into its SimulationDivergedError instead.
    from pathlib import Path

    from regressor_ctrl.exceptions import SimulationDivergedError

    mujoco = import_mujoco()
    monkeypatch.chdir(tmp_path)
    arm = Path(__file__).parent / "data" / "three_link_arm.xml"
    plant = MujocoPlant.from_mjcf(arm, ["yaw", "pitch1", "pitch2"])
    plant.reset(np.zeros(3), np.zeros(3))
    with pytest.raises(SimulationDivergedError, match=r"non-finite qacc \(MuJoCo: Nan, Inf"):
        plant.step(np.full(3, 1e300), 0.002)
    assert capfd.readouterr() == ("", "")
    assert list(tmp_path.iterdir()) == []  # no MUJOCO_LOG.TXT
    assert mujoco.get_mju_user_warning() is None  # the default handler is back


def test_an_mjcf_with_a_free_joint_is_refused_for_a_fixed_base(tmp_path):
    from pathlib import Path

    arm = Path(__file__).parent / "data" / "three_link_arm.xml"
    model = rc.RobotModel.from_mjcf(arm)
    assert MujocoPlant.from_model(model).nv == 3
    path = tmp_path / "floating.xml"
    path.write_text(arm.read_text().replace('pos="0 0 0.1">', 'pos="0 0 0.1"><freejoint/>', 1))
    with pytest.raises(UnsupportedJointError, match=r"fixed-base robots.*<freejoint>"):
        MujocoPlant.from_mjcf(path, model.joint_names)


def test_bad_options():
    arm = rc.ClosedChainModel.from_urdf(MIT_ARM_URDF)
    with pytest.raises(InvalidInputError, match="integer multiple of the MuJoCo timestep"):
        MujocoPlant.from_model(arm, timestep=3e-4).substeps(5e-3)
    with pytest.raises(InvalidInputError, match="integrator"):
        MujocoPlant.from_model(arm, integrator="rk45")  # type: ignore[arg-type]
    with pytest.raises(InvalidInputError, match="payload_link and payload"):
        Unmodelled(payload_link="link2")
    with pytest.raises(UnknownNameError, match="'hand'"):
        MujocoPlant.from_model(
            arm, unmodelled=Unmodelled(payload_link="hand", payload=rc.Payload(1.0))
        )
    with pytest.raises(rc.exceptions.ShapeError):
        MujocoPlant.from_model(arm, unmodelled=Unmodelled(damping=[0.1, 0.2, 0.3]))
    with pytest.raises(rc.exceptions.ModelError, match="no URDF or MJCF source"):
        MujocoPlant.from_model(rc.RobotModel.from_pinocchio(arm.tree.pinocchio_model))


def test_a_missing_mujoco_package_gives_one_line_naming_the_extra(monkeypatch):
    monkeypatch.setitem(sys.modules, "mujoco", None)  # import mujoco -> ImportError
    with pytest.raises(MissingDependencyError) as info:
        import_mujoco()
    assert str(info.value) == (
        "the MuJoCo plant needs the 'mujoco' package: pip install 'regressor_ctrl[mujoco]'"
    )
    assert isinstance(info.value, ImportError)


# --- matched physics: 2 s of adaptive control, MuJoCo vs the built-in plant -------------
# Tolerance. Both plants run classical RK4 at the same 1e-4 s step on the same ODE, so
# their truncation errors are the same to leading order and cancel in the difference.
# Step halving measures MuJoCo's own error on these runs: between 1e-3 s and 5e-4 s steps
# q changes by 4.9e-10 (Panda), 3.0e-11 (UR5), 6.4e-11 rad (Kinova); RK4's h^4 puts the
# error at 1e-4 s at ~5e-14, and halving 1e-4 s indeed changes q by 5.1e-14 / 1.2e-14 /
# 2.8e-14 rad (benchmarks/mujoco_plant.py): round-off. The tolerance, 1e-9 rad, is the
# truncation error at the coarsest step measured (1e-3 s), rounded up: what two different
# fourth-order integrators could disagree by. Measured gaps: 2.0e-14 (Panda), 1.4e-14
# (UR5), 3.2e-14 rad (Kinova, whose continuous joints are unbounded angles).
MATCHED_TOL = 1e-9
MATCHED_ROBOTS = {  # name -> a pose away from singularities (rad)
    "panda": [0.0, -0.4, 0.0, -2.0, 0.0, 1.6, 0.8],
    "ur5": [0.0, -1.2, 1.0, -1.0, -1.5, 0.3],
    "kinova": [0.0, 3.6, 1.2, -1.0, 1.0, 0.5],  # continuous joints: unbounded angles
}


def adaptive_run(model, plant, q0, duration=2.0):
    q0 = np.asarray(q0)
    param = rc.all_parameters(model)
    H0 = model.mass_matrix(q0)
    n = model.nv
    traj = rc.SinusoidTrajectory(
        amplitudes=np.full((n, 1), 0.5), frequencies=np.full((n, 1), 1.0), offset=q0
    )
    Kd = 20.0 * H0
    # adaptation rates capped at 2 Lambda along the trajectory (light distal links)
    Gamma = rc.control.rate_limited_gamma(param, traj, Kd, np.linspace(0.0, duration, 41))
    controller = rc.AdaptiveController(param, Lambda=10.0, Kd=Kd, Gamma=Gamma)
    # the built-in plant at MuJoCo's 10 kHz (explicit: its default rate is the accuracy
    # rule's, 2-4 kHz here), so that both integrate with the same step
    rate = None if isinstance(plant, MujocoPlant) else 1e4
    return rc.simulate(plant, controller, traj, duration, control_rate=1000.0, plant_rate=rate)


@pytest.mark.parametrize("name", sorted(MATCHED_ROBOTS))
def test_matched_physics_reproduces_the_builtin_plant(name):
    model = rc.RobotModel.from_example_robot_data(name)
    q0 = MATCHED_ROBOTS[name]
    builtin = adaptive_run(model, model, q0)  # RK4 at 10 x 1 kHz
    mj = adaptive_run(model, MujocoPlant.from_model(model), q0)
    assert builtin.plant_rate == mj.plant_rate == 1e4
    gap = np.abs(mj.q - builtin.q).max()
    assert gap < MATCHED_TOL, gap
    # the runs are not trivial: the arm moves and the estimates move
    assert np.ptp(mj.q, axis=0).min() > 0.5
    assert np.abs(mj.a_hat[-1] - mj.a_hat[0]).max() > 1e-3


def test_every_unmodelled_term_together_matches_the_builtin_plant_that_has_them(panda):
    # the Panda of examples/against_mujoco.py: payload + armature + damping in MuJoCo,
    # and a Pinocchio model with the same three; measured 2.0e-14 rad over 3 s
    payload = rc.Payload(2.0, (0.0, 0.0, 0.1), np.eye(3) * 2.0 * 0.1**2 / 6)
    pm = panda.pinocchio_model.copy()
    pm.armature[:], pm.damping[:] = 0.1, 1.0
    truth = rc.RobotModel.from_pinocchio(pm, extra_columns=("armature", "viscous"))
    truth = rc.add_payload(truth, "panda_hand", payload.mass, payload.com, payload.inertia)
    plant = MujocoPlant.from_model(
        panda,
        unmodelled=Unmodelled(
            damping=1.0, armature=0.1, payload_link="panda_hand", payload=payload
        ),
    )
    q0 = np.array([0.0, -0.4, 0.0, -2.0, 0.0, 1.6, 0.8])
    traj = rc.SinusoidTrajectory(np.full((7, 1), 0.25), np.full((7, 1), 0.5), offset=q0)
    logs = [
        rc.simulate(p, rc.PDController(Kp=400.0, Kd=40.0, nv=7), traj, 0.5, control_rate=500.0)
        for p in (plant, truth)
    ]
    assert np.abs(logs[0].q - logs[1].q).max() < 1e-10
    np.testing.assert_allclose(plant.parameters, truth.parameters[: plant.parameters.size])


def test_a_mimic_follower_is_driven_through_mujocos_joint_equality():
    # the Panda with its fingers free: finger 2 mimics finger 1; RobotModel reduces it
    # (q = leaders), MuJoCo keeps both joints and its mimic equality, made as stiff as the
    # loop closures. Measured over 0.2 s: 5.9e-11 rad from the reduced model.
    model = rc.RobotModel.from_example_robot_data("panda", locked_joints=())
    plant = MujocoPlant.from_model(model)
    assert (plant.nv, plant.mj_model.nv, plant.mj_model.neq) == (8, 9, 1)
    q0 = np.r_[0.0, -0.4, 0.0, -2.0, 0.0, 1.6, 0.8, 0.02]
    v0 = np.full(8, 0.1)
    tau = model.gravity(q0) + 0.3
    tau[-1] -= 0.8  # close the fingers
    plant.reset(q0, v0)
    for _ in range(200):
        q_mj, _ = plant.step(tau, 1e-3)
    q, v = q0.copy(), v0.copy()
    for _ in range(2000):
        q, v = rk4_step(lambda a, b: model.forward_dynamics(a, b, tau), q, v, 1e-4)
    assert np.abs(q_mj - q).max() < 1e-9
    assert abs(q[-1] - q0[-1]) > 0.1  # the fingers moved, both together
    assert plant.mj_data.qpos[7] == pytest.approx(plant.mj_data.qpos[8], abs=1e-9)
