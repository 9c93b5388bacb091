"""Meshcat viewer: server life cycle, display, replay, live callback, headless rendering."""

from __future__ import annotations

import shutil
import signal
import subprocess
from contextlib import contextmanager
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from regressor_ctrl.closed_chain import ClosedChainModel

pytest.importorskip("meshcat")
pin = pytest.importorskip("pinocchio")

from regressor_ctrl.exceptions import InvalidInputError, ModelError, ShapeError  # noqa: E402
from regressor_ctrl.viz import MeshcatViewer, build_visual_model, stick_figure  # noqa: E402

L1, L2 = 0.4, 0.3  # link lengths of the test arm (m)

TWO_LINK_URDF = f"""<?xml version="1.0"?>
<robot name="two_link">
  <link name="base"/>
  <link name="link1">
    <inertial><origin xyz="{L1 / 2} 0 0"/><mass value="1.0"/>
      <inertia ixx="0.001" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="{L1 / 2} 0 0"/><geometry><box size="{L1} 0.04 0.04"/></geometry>
    </visual>
  </link>
  <link name="link2">
    <inertial><origin xyz="{L2 / 2} 0 0"/><mass value="0.5"/>
      <inertia ixx="0.001" iyy="0.005" izz="0.005" ixy="0" ixz="0" iyz="0"/></inertial>
    <visual><origin xyz="{L2 / 2} 0 0"/><geometry><box size="{L2} 0.04 0.04"/></geometry>
    </visual>
  </link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="link1"/>
    <axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="10" velocity="10"/></joint>
  <joint name="j2" type="revolute"><parent link="link1"/><child link="link2"/>
    <origin xyz="{L1} 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-3" upper="3" effort="10" velocity="10"/></joint>
</robot>
"""


def _alive(pid: int) -> bool:
    """Whether process ``pid`` is still running (a zombie counts as ended)."""
    try:
        with open(f"/proc/{pid}/stat") as f:
            return f.read().rsplit(")", 1)[1].split()[0] != "Z"
    except FileNotFoundError:
        return False


@pytest.fixture
def two_link_urdf(tmp_path: Path) -> Path:
    path = tmp_path / "two_link.urdf"
    path.write_text(TWO_LINK_URDF)
    return path


@pytest.fixture
def two_link_model(two_link_urdf: Path):
    return pin.buildModelFromUrdf(str(two_link_urdf))


@contextmanager
def time_limit(seconds: int):
    """Fail the test (instead of hanging CI) if the block takes longer than ``seconds``."""

    def handler(signum, frame):
        raise TimeoutError(f"viewer test exceeded {seconds} s")

    old = signal.signal(signal.SIGALRM, handler)
    signal.alarm(seconds)
    try:
        yield
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, old)


def test_viewer_starts_without_browser_displays_and_always_stops(
    two_link_model, two_link_urdf
):
    viewer = None
    try:
        with time_limit(30):
            viewer = MeshcatViewer(two_link_model, urdf=two_link_urdf)
            assert viewer.is_running
            assert viewer.url.startswith("http://")
            viewer.display([0.3, 0.8], [0.5, 0.6])
            viewer.show_ghost(False)
            viewer.show_ghost(True)
            html = viewer.static_html()
            assert "<html" in html.lower()  # the content is checked by the chromium test
            with pytest.raises(ShapeError):
                viewer.display([0.1, 0.2, 0.3])
    finally:
        if viewer is not None:
            pid = viewer.server_pid
            viewer.close()
            assert not _alive(pid), "meshcat server still running after close()"
            viewer.close()  # idempotent
            assert not viewer.is_running


def test_viewer_context_manager_stops_server_on_error(two_link_model):
    with time_limit(30):
        with (
            pytest.raises(RuntimeError, match="boom"),
            MeshcatViewer(two_link_model) as viewer,
        ):
            pid = viewer.server_pid
            raise RuntimeError("boom")
        assert not _alive(pid)


def test_replay_shows_every_frame_of_a_log_and_live_callback_throttles(two_link_model):
    t = np.arange(0.0, 1.0 + 1e-9, 0.005)  # 201 samples at 200 Hz
    q = np.column_stack([np.sin(t), np.cos(t)])
    log = SimpleNamespace(t=t, q=q, q_d=q + 0.01)
    with time_limit(30), MeshcatViewer(two_link_model) as viewer:
        # 1 s at 30 fps -> frames at 0, 1/30, ..., 30/30: 31 distinct samples.
        assert viewer.replay(log, realtime=False, fps=30) == 31
        calls = []
        viewer.display = lambda q, q_d=None: calls.append((q, q_d))  # spy
        callback = viewer.live_callback(fps=10)
        for ti, qi in zip(t, q, strict=True):
            callback(ti, qi, q_d=qi)
        # 10 frames per simulated second over 1 s: t = 0, 0.1, ..., 1.0 (float rounding
        # may merge the last one), so 10 or 11 frames out of 201 steps.
        assert len(calls) in (10, 11)
        with pytest.raises(InvalidInputError):
            viewer.replay(log, speed=0.0)
        # a Cartesian log (q_d holds x_d, 3 columns) is replayed without the ghost
        calls.clear()
        cartesian = SimpleNamespace(t=t, q=q, q_d=np.zeros((t.size, 3)), frame="tip")
        assert viewer.replay(cartesian, realtime=False, fps=10) == 11
        assert all(q_d is None for _, q_d in calls)


def test_stick_figure_draws_models_without_visuals(two_link_model):
    geom = stick_figure(two_link_model)
    names = [g.name for g in geom.geometryObjects]
    # a sphere per joint, the link1->j2 offset, and link2's tip (towards 2 x its com).
    assert "joint_j1" in names and "joint_j2" in names
    assert "link_to_j2" in names and "tip_of_j2" in names
    tip = next(g for g in geom.geometryObjects if g.name == "tip_of_j2")
    assert tip.geometry.halfLength * 2 == pytest.approx(L2)  # 2 x com = 2 x L2/2
    # A URDF with visuals gives its own shapes; one without falls back to the stick figure.
    from_urdf = build_visual_model(two_link_model, xml_text=TWO_LINK_URDF)
    assert from_urdf.ngeoms == 2
    bare = TWO_LINK_URDF.replace("<visual>", "<!--").replace("</visual>", "-->")
    assert build_visual_model(two_link_model, xml_text=bare).ngeoms == geom.ngeoms


def test_viewer_rejects_models_it_cannot_draw():
    with pytest.raises(ModelError, match="cannot display"):
        MeshcatViewer(object())


def _find_chromium() -> str | None:
    for name in ("chromium", "chromium-browser", "google-chrome"):
        path = shutil.which(name)
        if path:
            return path
    return None


def render_png(html: str, tmp_path: Path, size=(640, 480)) -> np.ndarray:
    """Render an HTML page with headless Chromium; return the RGB pixels (H, W, 3)."""
    from PIL import Image

    chromium = _find_chromium()
    page, png = tmp_path / "scene.html", tmp_path / "scene.png"
    page.write_text(html, encoding="utf-8")
    cmd = [
        chromium,
        "--headless",
        "--no-sandbox",
        "--use-angle=swiftshader",
        "--enable-unsafe-swiftshader",
        "--disable-gpu",
        f"--screenshot={png}",
        f"--window-size={size[0]},{size[1]}",
        "--virtual-time-budget=10000",
        "--no-first-run",
        "--disable-background-networking",
        f"--user-data-dir={tmp_path / 'chromium-profile'}",
        page.as_uri(),
    ]
    subprocess.run(cmd, capture_output=True, timeout=90, check=False)
    assert png.is_file(), "chromium did not write a screenshot"
    return np.asarray(Image.open(png).convert("RGB")).astype(int)


@pytest.mark.skipif(
    _find_chromium() is None, reason="chromium not installed (.ci/run installs it)"
)
def test_headless_chromium_render_shows_the_arm_where_it_is(two_link_model, tmp_path):
    q = np.array([0.5, 0.9])  # j2 is relative: link 2 points at 1.4 rad
    with time_limit(120):
        with MeshcatViewer(two_link_model, color=(1.0, 0.0, 0.0, 1.0), camera="top") as viewer:
            viewer.display(q, q_desired=q + 0.4)
            html = viewer.static_html()
        (tmp_path / "copy.html").write_text(html)
        rgb = render_png(html, tmp_path)
    r, g, b = rgb[..., 0], rgb[..., 1], rgb[..., 2]
    red = (r > 150) & (g < 90) & (b < 90)  # the robot (Phong-lit pure red)
    # A blank canvas (the blue gradient background) has no red pixel at all; the arm
    # covers 2.0 % of the picture (measured).
    assert red.mean() > 0.005, f"only {red.mean():.4%} red pixels: the arm is not drawn"
    # The arm is where its kinematics put it: with the top camera the base is at the
    # picture's centre, x to the right, y up. Compare the direction of the red pixels'
    # centroid with the direction of the arm's centroid (points along both links).
    s = np.linspace(0, 1, 50)[:, None]
    elbow = L1 * np.array([np.cos(q[0]), np.sin(q[0])])
    tip = elbow + L2 * np.array([np.cos(q.sum()), np.sin(q.sum())])
    points = np.vstack([s * elbow, elbow + s * (tip - elbow)])
    expected = np.arctan2(points[:, 1].mean(), points[:, 0].mean())
    rows, cols = np.nonzero(red)
    height, width = red.shape
    measured = np.arctan2(-(rows.mean() - height / 2), cols.mean() - width / 2)
    # 10 degrees: the perspective of a slightly tilted top view and the boxes' width shift
    # the centroid a little; a wrong configuration (or a mirrored axis) is off by >> 10.
    assert abs(np.rad2deg(expected - measured)) < 10


@pytest.fixture(scope="module")
def mit_arm():
    from regressor_ctrl.models.mit_arm import MIT_ARM_URDF

    return ClosedChainModel.from_urdf(MIT_ARM_URDF), MIT_ARM_URDF


def test_closed_chain_is_displayed_closed_with_its_whole_tree(mit_arm):
    arm, urdf = mit_arm
    q = np.deg2rad([20.0, 100.0])
    with time_limit(30), MeshcatViewer(arm, urdf=urdf) as viewer:
        assert viewer.camera == "top"  # every joint turns about the world z axis
        viewer.display(q, np.deg2rad([70.0, 160.0]))
        q_tree = viewer.last_tree_q
    # all four tree joints (shoulder, elbow, crank, coupler) are placed, and the loop is
    # closed in what is drawn (closure residual in m)
    assert q_tree.shape == (arm.pinocchio_model.nq,) == (4,)
    np.testing.assert_allclose(q_tree, arm.tree_configuration(q))
    assert np.linalg.norm(arm.closure_residual(q_tree)) < 1e-9
    # the URDF's own shapes are used (not the stick figure): base, links, rotors, linkage
    assert viewer.visual_model.ngeoms >= 6
    assert not any(g.name.startswith("joint_") for g in viewer.visual_model.geometryObjects)


def test_the_mit_arm_finds_its_own_urdf_shapes_without_being_told(mit_arm):
    arm, urdf = mit_arm
    with time_limit(30), MeshcatViewer(arm, ghost=False) as viewer:
        names = sorted(g.name for g in viewer.visual_model.geometryObjects)
    with time_limit(30), MeshcatViewer(arm, urdf=urdf, ghost=False) as viewer:
        assert names == sorted(g.name for g in viewer.visual_model.geometryObjects)


@pytest.mark.skipif(
    _find_chromium() is None, reason="chromium not installed (.ci/run installs it)"
)
def test_headless_chromium_render_shows_the_mit_arm(mit_arm, tmp_path):
    arm, urdf = mit_arm
    q = np.deg2rad([20.0, 100.0])
    with time_limit(120):
        with MeshcatViewer(arm, urdf=urdf, color=(1.0, 0.0, 0.0, 1.0), ghost=False) as viewer:
            viewer.display(q)
            html = viewer.static_html()
        rgb = render_png(html, tmp_path)
    r, g, b = rgb[..., 0], rgb[..., 1], rgb[..., 2]
    red = (r > 150) & (g < 90) & (b < 90)
    # measured: 1.0 % of the 640x480 pixels are the arm (links, linkage, motors); none on
    # a blank canvas (blue gradient, grey grid)
    assert red.mean() > 0.004, f"only {red.mean():.4%} red pixels: the arm is not drawn"
    # the tip is at l1 e(q1) + l2 e(q2) (paper frame, top view: x right, y up); the red
    # pixel farthest from the base (the picture's centre) points that way
    tip = arm.frame_position(q, "end_effector")[:2]
    rows, cols = np.nonzero(red)
    height, width = red.shape
    dx, dy = cols - width / 2, -(rows - height / 2)
    k = int(np.argmax(dx**2 + dy**2))
    measured = np.arctan2(dy[k], dx[k])
    assert abs(np.rad2deg(measured - np.arctan2(tip[1], tip[0]))) < 8


def test_a_loaded_robot_is_drawn_from_its_own_urdf_meshes_without_urdf_argument():
    # RobotModel keeps urdf_path / urdf_xml (kept by add_payload): the viewer finds the
    # UR5's mesh files (package:// URIs resolved next to the file), not the stick figure.
    from regressor_ctrl.dynamics import RobotModel, add_payload

    ur5 = add_payload(RobotModel.from_example_robot_data("ur5"), "wrist_3_link", 1.0)
    with time_limit(30), MeshcatViewer(ur5, ghost=False) as viewer:
        geoms = list(viewer.visual_model.geometryObjects)
    assert len(geoms) == 7  # one mesh per link: base, shoulder, upper arm, ..., wrist 3
    assert all(g.meshPath.endswith((".dae", ".stl", ".obj")) for g in geoms)
    assert not any(g.name.startswith("joint_") for g in geoms)


def test_mimic_followers_are_drawn_where_the_coupling_puts_them():
    # tests/data/mimic_arm.urdf: 3 coordinates, 7 tree joints; the viewer places the
    # whole tree at q_t = G q + o (the continuous roll as its angle)
    from regressor_ctrl.dynamics import RobotModel

    arm = RobotModel.from_urdf(Path(__file__).parent / "data" / "mimic_arm.urdf")
    q = np.array([0.3, -0.8, 0.015])
    with time_limit(30), MeshcatViewer(arm, ghost=False) as viewer:
        viewer.display(q)
        q_tree = viewer.last_tree_q
    expected = [0.3, -0.8, 0.6, 1.1, 0.015, -0.015, 0.0175]  # wrist, roll, fingers, pad
    np.testing.assert_allclose(q_tree, expected, rtol=0, atol=1e-15)


def test_missing_mesh_files_are_named_in_one_warning_and_a_stick_figure_fills_in(tmp_path):
    from regressor_ctrl.exceptions import MissingMeshWarning

    missing = "package://nowhere/meshes/link2.stl"
    text = TWO_LINK_URDF.replace(
        f'<geometry><box size="{L2} 0.04 0.04"/></geometry>',
        f'<geometry><mesh filename="{missing}"/></geometry>',
    )
    path = tmp_path / "two_link_mesh.urdf"
    path.write_text(text)
    model = pin.buildModelFromUrdf(str(path))
    with pytest.warns(MissingMeshWarning) as record:
        geom = build_visual_model(model, urdf_path=path)
    assert len(record) == 1
    message = str(record[0].message)
    assert "\n" not in message
    assert f"1 of 1 mesh files of the URDF not found: '{missing}' (link2)" in message
    assert "the shapes that were found, plus a stick figure" in message
    names = [g.name for g in geom.geometryObjects]
    assert any(n.startswith("link1") for n in names)  # the box that exists
    assert "joint_j2" in names and not any(n.startswith("link2_") for n in names)
    # nothing found at all: the stick figure alone, said so
    only_mesh = text.replace(
        f'<geometry><box size="{L1} 0.04 0.04"/></geometry>',
        '<geometry><mesh filename="meshes/link1.dae"/></geometry>',
    )
    path.write_text(only_mesh)
    with pytest.warns(MissingMeshWarning, match=r"2 of 2 .*drawing the robot as a stick"):
        geom = build_visual_model(model, urdf_path=path)
    assert all(
        g.name.startswith(("joint_", "link_to_", "tip_of_")) for g in geom.geometryObjects
    )


def test_an_unreadable_mesh_is_named_with_the_loaders_reason_and_nothing_is_printed(
    tmp_path, capfd
):
    # The file exists but is not a mesh: coal's assimp loader raised, and the viewer used
    # to fall back to the stick figure without a word.
    from regressor_ctrl.exceptions import MissingMeshWarning

    (tmp_path / "link2.stl").write_text("not a mesh\n")
    text = TWO_LINK_URDF.replace(
        f'<geometry><box size="{L2} 0.04 0.04"/></geometry>',
        '<geometry><mesh filename="link2.stl"/></geometry>',
    )
    path = tmp_path / "two_link_mesh.urdf"
    path.write_text(text)
    model = pin.buildModelFromUrdf(str(path))
    with pytest.warns(MissingMeshWarning) as record:
        geom = build_visual_model(model, urdf_path=path)
    message = str(record[0].message)
    assert "\n" not in message and "From file" not in message
    assert f"Could not load resource {tmp_path / 'link2.stl'}" in message
    assert "drawing the robot as a stick figure" in message
    assert all(
        g.name.startswith(("joint_", "link_to_", "tip_of_")) for g in geom.geometryObjects
    )
    assert capfd.readouterr() == ("", "")


# --- the server's bound address (issue 9, item 6) ---------------------------------------
def _listening(pid: int) -> set[tuple[str, int]]:
    """(address, port) of every TCP socket process ``pid`` listens on, from /proc."""
    import ipaddress
    import os

    inodes = set()
    for fd in os.listdir(f"/proc/{pid}/fd"):
        try:
            target = os.readlink(f"/proc/{pid}/fd/{fd}")
        except OSError:
            continue
        if target.startswith("socket:["):
            inodes.add(target[8:-1])
    found = set()
    for table, size in (("/proc/net/tcp", 4), ("/proc/net/tcp6", 16)):
        if not os.path.exists(table):
            continue
        with open(table) as f:
            next(f)
            for line in f:
                fields = line.split()
                local, state, inode = fields[1], fields[3], fields[9]
                if state != "0A" or inode not in inodes:  # 0A: TCP_LISTEN
                    continue
                hex_addr, hex_port = local.split(":")
                # /proc prints the address as 32-bit words in host (little-endian) order
                raw = b"".join(
                    bytes.fromhex(hex_addr[i : i + 8])[::-1] for i in range(0, 2 * size, 8)
                )
                found.add((str(ipaddress.ip_address(raw)), int(hex_port, 16)))
    return found


def _outward_address() -> str | None:
    """An address of this machine other than loopback (None if it has none)."""
    import socket

    with socket.socket(socket.AF_INET, socket.SOCK_DGRAM) as s:
        try:
            s.connect(("192.0.2.1", 9))  # TEST-NET-1: no packet is sent by connect
            address = s.getsockname()[0]
        except OSError:
            return None
    return None if address.startswith("127.") else address


def _reachable(address: str, port: int) -> bool:
    import socket

    try:
        with socket.create_connection((address, port), timeout=2):
            return True
    except OSError:
        return False


@pytest.mark.skipif(not Path("/proc/net/tcp").exists(), reason="needs /proc/net/tcp")
def test_the_viewer_listens_on_the_loopback_interface_only_by_default(two_link_model):
    # meshcat's own launcher binds the web server to 0.0.0.0 and [::] (seen with
    # `ss -ltnp`): the viewer starts it bound to 127.0.0.1 instead.
    with time_limit(30), MeshcatViewer(two_link_model, ghost=False) as viewer:
        assert viewer.host == "127.0.0.1"
        bound = _listening(viewer.server_pid)
        port = int(viewer.url.rsplit(":", 1)[1].split("/")[0])
        # two sockets: the web server (the page, its WebSocket) and ZeroMQ's commands
        assert len(bound) == 2 and (("127.0.0.1", port) in bound), bound
        assert {address for address, _ in bound} == {"127.0.0.1"}
        assert _reachable("127.0.0.1", port)
        outward = _outward_address()
        if outward is not None:  # and for real: not from the machine's network address
            assert not _reachable(outward, port)
            assert all(not _reachable(outward, p) for _, p in bound)


@pytest.mark.skipif(not Path("/proc/net/tcp").exists(), reason="needs /proc/net/tcp")
def test_host_opens_the_viewer_to_the_network_but_keeps_the_commands_local(two_link_model):
    outward = _outward_address()
    with time_limit(30), MeshcatViewer(two_link_model, ghost=False, host="0.0.0.0") as viewer:
        bound = _listening(viewer.server_pid)
        port = int(viewer.url.rsplit(":", 1)[1].split("/")[0])
        assert ("0.0.0.0", port) in bound
        (zmq,) = bound - {("0.0.0.0", port)}
        assert zmq[0] == "127.0.0.1"  # ZeroMQ's command socket: loopback only
        if outward is not None:
            assert _reachable(outward, port)
            assert not _reachable(outward, zmq[1])
        pid = viewer.server_pid
    assert not _alive(pid)


@pytest.mark.parametrize("host", ["", 7000, "192.0.2.77", "no-such-host.invalid"])
def test_a_host_the_viewer_cannot_listen_on_is_refused_before_any_server_starts(
    two_link_model, host, monkeypatch
):
    import regressor_ctrl.viz.meshcat_viewer as viewer_module

    def no_server(*args, **kwargs):
        raise AssertionError("a server was started for a host that cannot be used")

    monkeypatch.setattr(viewer_module, "start_server", no_server)
    with pytest.raises(InvalidInputError, match="host"):
        MeshcatViewer(two_link_model, host=host)
