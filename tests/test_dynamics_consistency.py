"""Physically impossible models are refused at load and in with_parameters (issue 9.4).

Each case writes a one- or two-link URDF (the moving link ``arm`` on the revolute joint
``j``) and loads it three ways: with the check (the default), with ``check_physics=False``
(the opt-out) and with Pinocchio alone (what would happen without the check).
"""

from __future__ import annotations

import warnings

import numpy as np
import pinocchio as pin
import pytest

from regressor_ctrl import load_model
from regressor_ctrl.cli import main
from regressor_ctrl.dynamics import RobotModel
from regressor_ctrl.dynamics.consistency import (
    MIN_AXIS_NORM,
    ROUNDING_REFUSED,
    ROUNDING_SILENT,
    check_model,
    check_xml,
    inertia_scale,
    parameter_violations,
    rigid_body_violations,
    rounding_level,
)
from regressor_ctrl.exceptions import (
    InertiaError,
    InvalidInputError,
    ModelError,
    PhysicalConsistencyError,
    PhysicalConsistencyWarning,
    UrdfError,
)

CUBE = 'ixx="0.01" ixy="0" ixz="0" iyy="0.01" iyz="0" izz="0.01"'


def arm_urdf(
    mass: str = "1",
    inertia: str = CUBE,
    axis: str = "0 0 1",
    origin: str = 'xyz="0.1 0 0"',
    welded: str = "",
) -> str:
    """One moving link ``arm`` (joint ``j``), optionally with a link welded to it."""
    extra = ""
    if welded:
        extra = (
            f'<link name="tool"><inertial><mass value="0.5"/><inertia {welded}/></inertial>'
            '</link><joint name="weld" type="fixed"><parent link="arm"/><child link="tool"/>'
            "</joint>"
        )
    return (
        '<robot name="one"><link name="base"/>'
        f'<link name="arm"><inertial><origin {origin}/><mass value="{mass}"/>'
        f"<inertia {inertia}/></inertial></link>"
        '<joint name="j" type="revolute"><parent link="base"/><child link="arm"/>'
        f'<axis xyz="{axis}"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>'
        f"{extra}</robot>"
    )


def diagonal(ixx: float, iyy: float, izz: float, ixy: float = 0.0) -> str:
    return f'ixx="{ixx}" ixy="{ixy}" ixz="0" iyy="{iyy}" iyz="0" izz="{izz}"'


def _quiet(load):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return load()


# (case, URDF, words the message must contain, what Pinocchio alone makes of it)
REFUSED = [
    ("mass -1", arm_urdf(mass="-1"), ["link 'arm'", "mass -1 kg < 0"], "H < 0"),
    (
        "mass nan",
        arm_urdf(mass="nan"),
        ["link 'arm'", "<mass value> 'nan' is not a finite number", "urdfdom drops"],
        "massless",
    ),
    (
        "inertia nan",
        arm_urdf(inertia=CUBE.replace('ixx="0.01"', 'ixx="nan"')),
        ["<inertia ixx> 'nan'", "zero inertia"],
        "zero inertia",
    ),
    (
        "negative inertia",
        arm_urdf(inertia=diagonal(-0.01, -0.01, -0.01)),
        ["link 'arm'", "moment Ixx = -0.01 kg.m^2 < 0", "(-0.01, -0.01, -0.01)"],
        "H ~ 0",
    ),
    (
        "indefinite inertia",
        arm_urdf(inertia=diagonal(0.01, 0.01, 0.01, ixy=0.02)),
        ["not positive semi-definite", "(-0.01, 0.01, 0.03)", "tolerance 0.0025"],
        "loads",
    ),
    (
        "triangle violated",
        arm_urdf(inertia=diagonal(0.01, 0.01, 0.03)),
        ["triangle inequality I1 + I2 >= I3 by 0.01 kg.m^2", "tolerance 0.0075"],
        "loads",
    ),
    ("zero axis", arm_urdf(axis="0 0 0"), ["joint 'j'", "axis '0 0 0' has norm 0"], "H = 0"),
    (
        "axis of rounding noise",
        arm_urdf(axis="2e-16 0 1e-16"),
        ["joint 'j'", "norm 2.236e-16"],
        "random axis",
    ),
    ("axis nan", arm_urdf(axis="nan 0 1"), ["axis 'nan 0 1' is not 3 finite"], "UrdfError"),
]


@pytest.mark.parametrize(
    ("case", "urdf", "words", "pinocchio"), REFUSED, ids=[c[0] for c in REFUSED]
)
def test_impossible_urdf_is_refused_naming_link_condition_numbers_and_opt_out(
    case, urdf, words, pinocchio, tmp_path
):
    path = tmp_path / "arm.urdf"
    path.write_text(urdf)
    with pytest.raises(PhysicalConsistencyError) as info:
        RobotModel.from_urdf(path)
    err = info.value
    assert isinstance(err, InertiaError) and isinstance(err, ModelError)
    text = str(err)
    assert text.startswith(f"{path}: physically impossible model (")
    for word in words:
        assert word in text, (word, text)
    assert "pass check_physics=False (command line: --no-physics-check)" in text
    assert err.source == str(path) and len(err.violations) == 1 and err.violations[0].refused
    # Pinocchio on its own loads all but the NaN axis, mostly as something else:
    if pinocchio == "UrdfError":  # urdfdom refuses it; with the check off, so do we
        with pytest.raises(UrdfError, match="not a valid URDF"):
            RobotModel.from_urdf(path, check_physics=False)
        return
    model = _quiet(lambda: RobotModel.from_urdf(path, check_physics=False))
    assert model.check_physics is False
    H = model.mass_matrix(np.zeros(1))[0, 0]
    body = model.pinocchio_model.inertias[1]
    if pinocchio == "massless":  # urdfdom dropped the whole <inertial>
        assert body.mass == 0.0 and H == 0.0
    elif pinocchio == "zero inertia":  # urdfdom kept the mass, zeroed the inertia
        assert body.mass == 1.0 and np.all(body.inertia == 0.0)
    elif pinocchio == "H < 0":  # the issue's -4.6e77: here -4.1e60 (c = h / m broken)
        assert H < -1e50
    elif pinocchio == "H ~ 0":
        assert abs(H) < 1e-15
    elif pinocchio == "H = 0":
        assert H == 0.0
    elif pinocchio == "random axis":  # normalising (2, 0, 1) 1e-16 made a direction
        assert pytest.approx(0.012, rel=1e-9) == H
    else:
        assert H > 0.0


def test_pinocchio_alone_prints_urdfdom_errors_that_the_check_prevents(capfd, tmp_path):
    path = tmp_path / "arm.urdf"
    path.write_text(arm_urdf(mass="nan"))
    with pytest.raises(PhysicalConsistencyError):
        RobotModel.from_urdf(path)
    assert capfd.readouterr().err == ""  # refused before urdfdom saw it
    pin.buildModelFromUrdf(str(path))
    assert "mass [nan] is not a float" in capfd.readouterr().err


def test_every_violation_is_listed_at_once():
    urdf = arm_urdf(mass="-2", axis="0 0 0", inertia=CUBE.replace('izz="0.01"', 'izz="x"'))
    with pytest.raises(PhysicalConsistencyError) as info:
        RobotModel.from_urdf(urdf)
    found = [(v.where, v.condition) for v in info.value.violations]
    assert found == [
        ("link 'arm'", "finite"),
        ("link 'arm'", "mass >= 0"),
        ("joint 'j'", "unit axis"),
    ]
    assert info.value.violations[0].detail.startswith("<inertia izz> 'x' is not a finite")
    assert "mass -2 kg < 0" in str(info.value)


def test_a_point_mass_and_a_disk_are_consistent():
    # zero inertia about the CoM: a point mass (the closure of real bodies, as the
    # library's own default payload); a thin disk: I1 + I2 = I3 exactly
    for inertia in (diagonal(0, 0, 0), diagonal(0.01, 0.01, 0.02)):
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            model = RobotModel.from_urdf(arm_urdf(inertia=inertia))
        assert model.mass_matrix(np.zeros(1))[0, 0] > 0.0  # m c^2 about the axis


def test_tolerance_bands_silent_warned_refused():
    # principal moments (a, a, 2a (1 + x)): the triangle defect is 2 a x and the scale
    # s = 4 a + 2 a x + m l^2, so 2 a x > 3 rho s for
    # x > 3 rho (4 a + m l^2) / (2 a (1 - 3 rho))
    a, m = 0.01, 1.0
    assert inertia_scale(m, np.array([a, a, 2 * a])) == pytest.approx(0.04 + 1e-6, rel=1e-12)

    def edge(rho: float) -> float:
        return 3 * rho * (4 * a + m * 1e-6) / (2 * a * (1 - 3 * rho))

    silent, refused = edge(ROUNDING_SILENT), edge(ROUNDING_REFUSED)
    for x, outcome in (
        (0.9 * silent, "silent"),
        (1.1 * silent, "warned"),
        (0.99 * refused, "warned"),
        (1.01 * refused, "refused"),
    ):
        found = rigid_body_violations("b", m, np.diag([a, a, 2 * a * (1 + x)]))
        got = "silent" if not found else ("refused" if found[0].refused else "warned")
        assert got == outcome, (x, found)
    # the bands are the worst-case rounding of the entries to 6 and to 2 digits
    assert (rounding_level(6), rounding_level(2)) == (ROUNDING_SILENT, ROUNDING_REFUSED)
    assert pytest.approx(5e-6) == ROUNDING_SILENT and pytest.approx(0.05) == ROUNDING_REFUSED


def test_rounding_a_consistent_inertia_to_two_digits_is_never_refused(rng):
    # random consistent inertias (point clouds), every entry rounded to 2 significant
    # digits: the worst case the refusal band allows for (Weyl's bound on the moments)
    for _ in range(300):
        pts, w = rng.normal(size=(int(rng.integers(2, 6)), 3)), rng.uniform(0.1, 1, 5)
        w = w[: len(pts)]
        I_c = sum(
            wi * (p @ p * np.eye(3) - np.outer(p, p)) for wi, p in zip(w, pts, strict=True)
        )
        rounded = np.vectorize(lambda x: float(f"{x:.1e}"))(I_c)
        assert not [v for v in rigid_body_violations("b", 0.0, rounded) if v.refused]


def test_borderline_inertia_warns_and_loads():
    # a slender rod written with 2 digits: (5e-5, 0.0030, 0.0031) violates the triangle
    # inequality by 5e-5 kg.m^2 (0.8 % of s), beyond 6-digit rounding, within 2-digit
    inertia = diagonal(5e-5, 0.0030, 0.0031)
    with pytest.warns(PhysicalConsistencyWarning, match="within the tolerance") as record:
        model = RobotModel.from_urdf(arm_urdf(inertia=inertia))
    assert "link 'arm'" in str(record[0].message) and model.check_physics


def test_rounding_level_defects_pass_silently():
    # icub's r_upper_leg: a point mass whose zero inertia was computed in floating point
    inertia = 'ixx="0" ixy="0" ixz="0" iyy="4.07592e-18" iyz="-2.71051e-20" izz="0"'
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        RobotModel.from_urdf(arm_urdf(mass="2.175", inertia=inertia))


def test_a_welded_link_is_judged_with_its_body():
    # pr2's sensor_mount_link (0.001, 0.001, 0.01) welded into a consistent body: warned
    bad = diagonal(0.001, 0.001, 0.01)
    with pytest.warns(PhysicalConsistencyWarning) as record:
        model = RobotModel.from_urdf(arm_urdf(inertia=diagonal(0.5, 0.5, 0.5), welded=bad))
    text = str(record[0].message)
    assert "link 'tool'" in text and "welded into the body of link 'arm'" in text
    assert model.pinocchio_model.nbodies == 2  # the tool merged into the arm's body
    # ... but a welded link's negative mass or moment is refused whatever it is welded to
    with pytest.raises(PhysicalConsistencyError, match="link 'tool': moment Izz"):
        RobotModel.from_urdf(arm_urdf(welded=diagonal(0.001, 0.001, -0.01)))
    # a welded link whose defect is below the body's rounding is silent (tiago's 1e-6 kg
    # antennas on its 30 kg base; not the unit tensor, which warns as a placeholder)
    tiny = diagonal(2e-8, 2e-8, 9e-8)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        RobotModel.from_urdf(arm_urdf(mass="30", inertia=diagonal(1, 1, 1.5), welded=tiny))


def test_a_link_welded_to_the_world_moves_nothing_and_is_not_judged_on_inertia():
    urdf = arm_urdf().replace(
        '<link name="base"/>',
        f'<link name="base"><inertial><mass value="1"/><inertia {diagonal(1, 1, 9)}/>'
        "</inertial></link>",
    )
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        RobotModel.from_urdf(urdf)
    with pytest.raises(PhysicalConsistencyError, match="link 'base': mass -1"):
        RobotModel.from_urdf(
            urdf.replace(
                '<mass value="1"/><inertia ixx="1"', '<mass value="-1"/><inertia ixx="1"'
            )
        )


def test_with_parameters_refuses_impossible_bodies_and_honours_the_opt_out(planar_arm):
    pi = planar_arm.parameters.copy()
    pi[0] = -1.0
    with pytest.raises(PhysicalConsistencyError, match="mass -1 kg < 0") as info:
        planar_arm.with_parameters(pi)
    assert planar_arm.link_names[0] in str(info.value)
    negative = planar_arm.with_parameters(pi, check_physics=False)
    assert negative.pinocchio_model.inertias[1].mass == -1.0
    # I_O = 0 with m > 0 and c != 0: I_c = -m (|c|^2 1 - c c^T), not PSD
    pi = planar_arm.parameters.copy()
    pi[4:10] = 0.0
    with pytest.raises(PhysicalConsistencyError, match=r"link 'link1': moment Iyy = -0\.0268"):
        planar_arm.with_parameters(pi)
    # a model loaded without the check keeps the choice for its copies (add_payload too)
    unchecked = _quiet(lambda: RobotModel.from_urdf(arm_urdf(mass="-1"), check_physics=False))
    assert unchecked.with_parameters(unchecked.parameters).check_physics is False
    with pytest.raises(PhysicalConsistencyError):
        unchecked.with_parameters(unchecked.parameters, check_physics=True)


def test_parameter_check_reads_the_inertia_about_the_centre_of_mass():
    # a 2 kg point mass at c = (0.3, 0, 0): I_O = m (|c|^2 1 - c c^T) = diag(0, .18, .18)
    phi = np.array([2.0, 0.6, 0, 0, 0.0, 0, 0.18, 0, 0, 0.18])
    assert parameter_violations(phi, ["p"]) == []
    phi[6] = 0.17  # I_c = diag(0, -0.01, 0)
    (v,) = parameter_violations(phi, ["p"])
    assert v.refused and v.condition == "moment >= 0" and "Iyy = -0.01" in v.detail


def test_from_pinocchio_refuses_a_zero_axis_and_a_negative_mass():
    def one_joint(axis, mass: float) -> pin.Model:
        model = pin.Model()
        jid = model.addJoint(
            0, pin.JointModelRevoluteUnaligned(*axis), pin.SE3.Identity(), "j"
        )
        body = pin.Inertia(mass, np.array([0.1, 0.0, 0.0]), 0.01 * np.eye(3))
        model.appendBodyToJoint(jid, body, pin.SE3.Identity())
        return model

    with pytest.raises(PhysicalConsistencyError, match=f"joint 'j'.*below {MIN_AXIS_NORM:g}"):
        RobotModel.from_pinocchio(one_joint((0.0, 0.0, 0.0), 1.0))
    with pytest.raises(PhysicalConsistencyError, match="mass -1 kg < 0"):
        RobotModel.from_pinocchio(one_joint((0.0, 0.0, 1.0), -1.0))
    assert RobotModel.from_pinocchio(one_joint((0, 0, 1), -1.0), check_physics=False).nv == 1


def test_mjcf_is_checked_before_pinocchio_turns_a_negative_mass_into_zero(tmp_path):
    def mjcf(mass: str) -> str:
        return (
            '<mujoco model="one"><worldbody><body name="arm"><joint name="j" type="hinge" '
            f'axis="0 0 1" range="-1 1"/><inertial pos="0.1 0 0" mass="{mass}" '
            'diaginertia="0.01 0.01 0.01"/></body></worldbody></mujoco>'
        )

    path = tmp_path / "arm.xml"
    path.write_text(mjcf("-1"))
    with pytest.raises(PhysicalConsistencyError, match="body 'arm': mass -1 kg < 0"):
        RobotModel.from_mjcf(path)
    # what Pinocchio's MJCF parser makes of it: mass 0
    assert (
        RobotModel.from_mjcf(path, check_physics=False).pinocchio_model.inertias[1].mass == 0
    )
    path.write_text(mjcf("nan"))
    with pytest.raises(PhysicalConsistencyError, match="mass='nan'> is not a finite number"):
        RobotModel.from_mjcf(path)


def test_closed_chains_and_load_model_are_checked(tmp_path):
    from conftest import DATA
    from regressor_ctrl.closed_chain import ClosedChainModel

    text = (DATA / "crank_rocker.urdf").read_text()
    bad = tmp_path / "bad_loop.urdf"
    bad.write_text(text.replace('<mass value="0.4"/>', '<mass value="-0.4"/>', 1))
    for load in (load_model, ClosedChainModel.from_urdf):
        with pytest.raises(PhysicalConsistencyError, match=r"link 'coupler': mass -0\.4 kg"):
            load(bad)
        model = _quiet(lambda load=load: load(bad, check_physics=False))
        assert isinstance(model, ClosedChainModel) and not model.tree.check_physics
        with pytest.raises(PhysicalConsistencyError):
            model.with_parameters(model.parameters, check_physics=True)


def test_example_robots_with_vendor_rounding_still_load():
    # measured over all 78 robots of example-robot-data 5.0.0 and the 9 practice URDFs:
    # none refused, 7 warned (welded links), e.g. pr2's sensor_mount_link below
    with pytest.warns(PhysicalConsistencyWarning, match="link 'sensor_mount_link'"):
        RobotModel.from_example_robot_data("pr2")


def test_cli_refuses_in_one_line_and_no_physics_check_runs(tmp_path, capsys):
    path = tmp_path / "arm.urdf"
    path.write_text(arm_urdf(inertia=diagonal(0.01, 0.01, 0.03)))
    argv = ["simulate", str(path), "--controller", "pd", "--duration", "0.05", "--no-progress"]
    assert main(argv) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith(f"regressor-ctrl: error: {path}: physically")
    assert "triangle inequality" in err[0] and "--no-physics-check" in err[0]
    assert main([*argv, "--no-physics-check"]) == 0


def test_sweep_spec_and_command_carry_the_opt_out(tmp_path):
    import argparse

    from regressor_ctrl.exceptions import SweepSpecError
    from regressor_ctrl.sweep.command import add_parser
    from regressor_ctrl.sweep.spec import SweepSpec, load_spec

    spec = {
        "robot": {"urdf": "arm.urdf", "check_physics": False},
        "controllers": [{"kind": "pd", "name": "pd", "Kp": [40.0], "Kd": 2.0}],
        "trajectory": {
            "kind": "quintic",
            "q_start_deg": [0.0],
            "q_end_deg": [10.0],
            "motion_time": 0.5,
        },
    }
    (tmp_path / "arm.urdf").write_text(arm_urdf(mass="-1"))
    parsed = _quiet(lambda: SweepSpec.from_dict(spec, base_dir=tmp_path))
    assert parsed.robot.check_physics is False
    spec["robot"].pop("check_physics")  # the default: checked while the spec is parsed
    with pytest.raises(SweepSpecError, match=r"robot: .*link 'arm': mass -1 kg < 0"):
        SweepSpec.from_dict(spec, base_dir=tmp_path)
    toml = tmp_path / "s.toml"
    toml.write_text(
        '[robot]\nurdf = "arm.urdf"\n[[controllers]]\nname = "pd"\nkind = "pd"\n'
        'Kp = [40.0]\nKd = 2.0\n[trajectory]\nkind = "quintic"\nq_start_deg = [0.0]\n'
        "q_end_deg = [10.0]\nmotion_time = 0.5\n"
    )
    assert _quiet(lambda: load_spec(toml, check_physics=False)).robot.check_physics is False
    sub = argparse.ArgumentParser().add_subparsers()
    args = add_parser(sub).parse_args([str(toml), "--out", "o", "--no-physics-check"])
    assert args.no_physics_check is True


@pytest.mark.parametrize(
    ("call", "exc"),
    [
        (lambda: rigid_body_violations("b", "abc", np.eye(3)), InvalidInputError),
        (lambda: rigid_body_violations("b", 1.0, np.eye(2)), InvalidInputError),
        (lambda: inertia_scale(1.0, [1.0, 2.0]), InvalidInputError),
        (lambda: rounding_level(1.5), InvalidInputError),
        (lambda: parameter_violations(np.ones(9), ["a"]), InvalidInputError),
        (lambda: check_model("not a model", "s"), ModelError),
        (lambda: check_xml("<robot/>", "s"), InvalidInputError),
    ],
)
def test_bad_arguments_to_the_checks_are_the_package_errors(call, exc):
    with pytest.raises(exc):
        call()
