"""RobotModel.from_mjcf (dynamics/mjcf.py): Pinocchio's MJCF parser, checked against MuJoCo.

The independent check is MuJoCo's own compilation of the same file: its joint-space mass
matrix ``M(q)`` and bias ``C(q, v) v + g(q)`` against ``mass_matrix`` and
``inverse_dynamics(q, v, 0)`` (measured worst gaps over 10 states: 2.8e-17 and 7.8e-16
absolute; tolerance 1e-12). The fixture ``tests/data/three_link_arm.xml`` has tilted and
offset inertials and an unnormalised body quaternion, which both parsers normalise.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from regressor_ctrl.dynamics import RobotModel
from regressor_ctrl.exceptions import MjcfError, UnknownNameError, UnsupportedJointError

ARM = Path(__file__).parent / "data" / "three_link_arm.xml"


def test_from_mjcf_loads_joints_links_and_remembers_the_file():
    model = RobotModel.from_mjcf(ARM)
    assert (model.nq, model.nv, model.n_params) == (3, 3, 30)
    assert model.joint_names == ["yaw", "pitch1", "pitch2"]
    assert model.link_names == ["link1", "link2", "link3"]
    assert "tip" in model.frame_names
    assert model.mjcf_path == ARM.resolve()
    assert model.regressor_path == "fast"
    # with_parameters (and so add_payload) keeps the source file
    assert model.with_parameters(model.parameters).mjcf_path == ARM.resolve()
    assert model.parameters[0] == pytest.approx(1.2)  # link1's mass


def test_from_mjcf_dynamics_match_mujoco_on_the_same_file():
    mujoco = pytest.importorskip("mujoco", reason="mujoco (extra `mujoco`) is needed")
    model = RobotModel.from_mjcf(ARM)
    m = mujoco.MjModel.from_xml_path(str(ARM))
    d = mujoco.MjData(m)
    rng = np.random.default_rng(3)
    for _ in range(10):
        q, v = rng.uniform(-2.0, 2.0, 3), rng.uniform(-2.0, 2.0, 3)
        d.qpos[:], d.qvel[:] = q, v
        mujoco.mj_forward(m, d)
        M = np.zeros((3, 3))
        mujoco.mj_fullM(m, d, M)
        np.testing.assert_allclose(model.mass_matrix(q), M, rtol=0, atol=1e-12)
        bias = model.inverse_dynamics(q, v, np.zeros(3))
        np.testing.assert_allclose(bias, d.qfrc_bias, rtol=0, atol=1e-12)
    # the regressor holds on the MJCF model as on any other
    vr, ar = rng.standard_normal((2, 3))
    tau = model.mass_matrix(q) @ ar + model.coriolis_matrix(q, v) @ vr + model.gravity(q)
    Y = model.regressor(q, v, vr, ar)
    np.testing.assert_allclose(Y @ model.parameters, tau, atol=1e-12)


def test_locked_joints_and_gravity():
    model = RobotModel.from_mjcf(ARM, locked_joints=["pitch2"], gravity=(0.0, 0.0, -1.62))
    assert model.joint_names == ["yaw", "pitch1"]
    np.testing.assert_allclose(model.pinocchio_model.gravity.linear, [0.0, 0.0, -1.62])
    with pytest.raises(UnknownNameError, match="'elbow'"):
        RobotModel.from_mjcf(ARM, locked_joints=["elbow"])


def _variant(tmp_path, old: str, new: str) -> Path:
    path = tmp_path / "variant.xml"
    text = ARM.read_text()
    assert old in text
    path.write_text(text.replace(old, new, 1))
    return path


def test_a_free_joint_is_refused_for_a_fixed_base_and_kept_on_request(tmp_path):
    path = _variant(tmp_path, '<body name="base" pos="0 0 0.1">',
                    '<body name="base" pos="0 0 0.1"><freejoint name="float"/>')  # fmt: skip
    with pytest.raises(UnsupportedJointError, match=r"'float'.*fixed base.*floating_base"):
        RobotModel.from_mjcf(path)
    floating = RobotModel.from_mjcf(path, floating_base=True)
    assert (floating.nq, floating.nv) == (10, 9)


def test_an_equality_coupled_joint_must_be_locked(tmp_path):
    path = _variant(
        tmp_path, "</worldbody>",
        '</worldbody><equality><joint joint1="pitch2" joint2="pitch1"/></equality>',
    )  # fmt: skip
    with pytest.raises(UnsupportedJointError, match=r"'pitch2'.*locked_joints=\['pitch2'\]"):
        RobotModel.from_mjcf(path)
    assert RobotModel.from_mjcf(path, locked_joints=["pitch2"]).nv == 2


@pytest.mark.parametrize(
    ("content", "match"),
    [
        (None, "file not found"),
        ("<mujoco><worldbody>", "malformed XML"),
        ('<robot name="r"><link name="a"/></robot>', r"<robot>.*from_urdf"),
    ],
)
def test_bad_files_give_an_mjcf_error(tmp_path, content, match):
    path = tmp_path / "bad.xml"
    if content is not None:
        path.write_text(content)
    with pytest.raises(MjcfError, match=match):
        RobotModel.from_mjcf(path)


def test_xml_text_instead_of_a_path_is_refused():
    with pytest.raises(MjcfError, match="path of the MJCF file, not its text"):
        RobotModel.from_mjcf(ARM.read_text())


# --- what Pinocchio's parser prints (dynamics/mjcf.py through regressor_ctrl._native) ----
def _arm_with(tmp_path, asset: str, geom: str = "") -> Path:
    text = ARM.read_text().replace(
        '<compiler angle="radian"/>', f'<compiler angle="radian"/>\n  <asset>{asset}</asset>'
    )
    text = text.replace('<site name="tip"', f'{geom}<site name="tip"')
    path = tmp_path / "arm.xml"
    path.write_text(text)
    return path


def test_what_the_parser_prints_on_an_accepted_file_is_a_warning_not_terminal_text(
    tmp_path, capfd
):
    # A texture without a file (the form MuJoCo scenes use for generated textures):
    # Pinocchio 4.1 prints "Warning - Only texture with files are supported" on its
    # stdout; it used to reach the terminal untouched, now it is one warning.
    from regressor_ctrl.exceptions import NativeMessageWarning

    path = _arm_with(tmp_path, '<texture name="grid" type="2d"/>')
    with pytest.warns(NativeMessageWarning, match="Only texture with files") as record:
        model = RobotModel.from_mjcf(path)
    assert record[0].message.library == "Pinocchio's MJCF parser"
    assert record[0].message.source == str(path)
    assert model.nv == 3
    assert capfd.readouterr() == ("", "")


def test_a_file_the_parser_rejects_gives_its_reason_without_the_cpp_location(tmp_path, capfd):
    # Pinocchio's exception text is "From file: .../mjcf-graph.cpp in function: ... at
    # line: ... message: hfields are not supported yet": the error keeps the message.
    path = _arm_with(
        tmp_path,
        '<hfield name="floor" nrow="2" ncol="2" size="1 1 1 1"/>',
        '<geom type="hfield" hfield="floor"/>',
    )
    with pytest.raises(MjcfError, match=r"cannot parse it \(hfields are not supported yet\)$"):
        RobotModel.from_mjcf(path)
    assert capfd.readouterr() == ("", "")
