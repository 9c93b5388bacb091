"""Meshcat 3-D viewer for any regressor_ctrl model, with a ghost of the desired motion.

``MeshcatViewer(model)`` starts a Meshcat server (a subprocess serving the viewer on
``viewer.url``, no browser needed; bound to the loopback interface 127.0.0.1 unless
``host`` says otherwise), draws the robot from its URDF visuals (or as a stick
figure) and, optionally, a translucent second copy, the *ghost*, showing the desired
configuration. Closed chains (:class:`regressor_ctrl.closed_chain.ClosedChainModel`) are
drawn with every body of their spanning tree placed by ``tree_configuration(q)``, so a
four-bar appears closed. :meth:`MeshcatViewer.close` always stops the server (it is also
called at interpreter exit and by the context manager)::

    with MeshcatViewer(model) as viewer:
        viewer.display(q, q_desired)
        viewer.replay(log)                      # a SimulationLog, in real time
        log = simulate(..., callback=viewer.live_callback())

meshcat is an optional dependency (``pip install regressor_ctrl[viz]``), imported when a
viewer is created.
"""

from __future__ import annotations

import atexit
import contextlib
import io
import os
import socket
import time
import weakref
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np

from .._validation import as_scalar, as_vector
from ..exceptions import InvalidInputError, ModelError
from ._meshcat_server import DEFAULT_HOST, start_server
from .geometry import build_visual_model, robot_reach

__all__ = ["DEFAULT_GHOST_COLOR", "DEFAULT_HOST", "MeshcatViewer", "check_host"]

#: RGBA colour of the ghost (translucent blue).
DEFAULT_GHOST_COLOR: tuple[float, float, float, float] = (0.25, 0.55, 1.0, 0.35)

_ROOT = "regressor_ctrl"


def _import_meshcat():
    try:
        import meshcat
        from pinocchio.visualize import MeshcatVisualizer
    except ImportError as exc:  # pragma: no cover - depends on the installation
        raise ImportError(
            "the Meshcat viewer needs the 'meshcat' package: pip install 'regressor_ctrl[viz]'"
        ) from exc
    return meshcat, MeshcatVisualizer


class _TreeView:
    """What the viewer needs of a model: its tree, the map q -> q_tree, its URDF."""

    def __init__(self, model: Any):
        import pinocchio as pin

        self.nq: int
        self.xml_text: str | None = None
        self.urdf_path: str | None = None
        self.to_tree: Callable[[np.ndarray], np.ndarray]
        if isinstance(model, pin.Model):
            self.pin_model = model
            self.nq = model.nq
            self.to_tree = lambda q: q
            return
        source = model
        if hasattr(model, "tree_configuration"):  # closed chain: draw the whole tree
            tree = getattr(model, "tree", None)
            source = tree if tree is not None else model
            self.to_tree = model.tree_configuration
        else:
            self.to_tree = lambda q: q
        pin_model = getattr(source, "pinocchio_model", None)
        if pin_model is None:
            raise ModelError(
                f"cannot display {type(model).__name__}: the viewer needs a model built from "
                "a URDF (RobotModel, ClosedChainModel) or a pinocchio.Model; for the paper's "
                "closed-form arm, view ClosedChainModel.from_urdf(MIT_ARM_URDF) instead"
            )
        self.pin_model = pin_model
        self.nq = int(model.nq)
        # RobotModel keeps its source (``urdf_xml``, ``urdf_path``: from_urdf,
        # from_example_robot_data, with_parameters, add_payload); a closed chain's tree
        # does. The file also gives the folders for ``package://`` meshes.
        text = getattr(source, "urdf_xml", None)
        if isinstance(text, str):
            self.xml_text = text
        path = getattr(source, "urdf_path", None)
        if isinstance(path, (str, os.PathLike)) and os.path.isfile(path):
            self.urdf_path = os.fspath(path)


class MeshcatViewer:
    """Show a robot (and a ghost of its desired motion) in a Meshcat viewer.

    Parameters
    ----------
    model : RobotModel, ClosedChainModel or pinocchio.Model
        The model whose configurations ``q`` (shape ``(nq,)``, rad or m) are displayed.
    urdf : str or os.PathLike, optional
        URDF file with the ``<visual>`` shapes, if the model does not know its own.
    package_dirs : sequence of str, optional
        Folders resolving ``package://`` mesh URIs.
    visual_model : pinocchio.GeometryModel, optional
        Shapes to draw (overrides ``urdf``).
    ghost : bool
        Also draw the translucent ghost for the desired configuration.
    color : sequence of 4 floats, optional
        RGBA colour overriding the URDF colours of the robot.
    ghost_color : sequence of 4 floats
        RGBA colour of the ghost (alpha < 1 makes it translucent).
    zmq_url : str, optional
        Connect to a running ``meshcat-server`` instead of starting one (then
        :meth:`close` leaves that server alone, and ``host`` is not used).
    host : str
        Interface the web server of the viewer listens on. The default, ``"127.0.0.1"``,
        lets only this machine open the page. ``"0.0.0.0"`` (every IPv4 interface), a
        given address of this machine or ``"::"`` make the scene reachable from the
        network: **anyone who can reach the port can then watch the scene and send it
        drawing commands** (no authentication, no encryption) -- use it only on a
        trusted network, or prefer an SSH tunnel (``ssh -L 7000:127.0.0.1:7000``). The
        command socket (ZeroMQ) always stays on 127.0.0.1.
    open_browser : bool
        Open the viewer's page in the default web browser.
    camera : "auto", "top", "oblique" or None
        Initial camera: "top" looks down the z axis (planar arms in the horizontal plane),
        "oblique" from the side; "auto" picks "top" when every joint turns about z.

    Attributes
    ----------
    url : str
        Web address of the viewer page.
    camera : str or None
        The camera preset in use ("top" or "oblique" once "auto" is resolved).
    last_tree_q : numpy.ndarray or None
        Tree configuration of the last :meth:`display` (for a closed chain, all its joints).
    """

    def __init__(
        self,
        model: Any,
        *,
        urdf: str | os.PathLike | None = None,
        package_dirs: Sequence[str] | None = None,
        visual_model: Any = None,
        ghost: bool = True,
        color: Sequence[float] | None = None,
        ghost_color: Sequence[float] = DEFAULT_GHOST_COLOR,
        zmq_url: str | None = None,
        open_browser: bool = False,
        camera: str | None = "auto",
        host: str = DEFAULT_HOST,
    ) -> None:
        meshcat, PinMeshcatVisualizer = _import_meshcat()
        check_host(host)

        self._tree = _TreeView(model)
        if color is not None:
            color = as_vector("color", color, 4).tolist()
        ghost_rgba = as_vector("ghost_color", ghost_color, 4).tolist()
        if camera not in ("auto", "top", "oblique", None):
            raise InvalidInputError(
                f"camera must be 'auto', 'top', 'oblique' or None, got {camera!r}"
            )
        pin_model = self._tree.pin_model
        if visual_model is None:
            visual_model = build_visual_model(
                pin_model,
                xml_text=self._tree.xml_text if urdf is None else None,
                urdf_path=urdf if urdf is not None else self._tree.urdf_path,
                package_dirs=package_dirs,
            )
        self.visual_model = visual_model
        self._server_proc = None
        #: Interface the viewer's web server listens on (None: a server not started here).
        self.host: str | None = None
        if zmq_url is None:
            # meshcat's own launcher binds the web server to every interface: start it
            # bound to ``host`` instead (regressor_ctrl.viz._meshcat_server)
            self._server_proc, zmq_url, _ = start_server(host)
            self.host = host
        try:
            with contextlib.redirect_stdout(io.StringIO()):  # meshcat prints the URL
                self._vis = meshcat.Visualizer(zmq_url=zmq_url)
        except BaseException:
            _stop_server(None, self._server_proc)
            raise
        self._finalizer = weakref.finalize(
            self, _stop_server, self._vis.window, self._server_proc
        )
        atexit.register(self._finalizer)
        self.url: str = self._vis.url()
        try:
            self._robot = PinMeshcatVisualizer(
                pin_model, None, visual_model, copy_models=False
            )
            self._robot.initViewer(viewer=self._vis)
            self._robot.loadViewerModel(rootNodeName=f"{_ROOT}/robot", visual_color=color)
            self._ghost = None
            if ghost:
                # COLLADA files keep their own materials in Meshcat; the ghost's copy of
                # the shapes sends such meshes as plain triangles (already loaded by
                # coal), so that every shape is drawn in the translucent ghost colour.
                ghost_model = visual_model.copy()
                for obj in ghost_model.geometryObjects:
                    if obj.meshPath.lower().endswith(".dae") and hasattr(
                        obj.geometry, "num_vertices"
                    ):
                        obj.meshPath = ""
                self._ghost = PinMeshcatVisualizer(
                    pin_model, None, ghost_model, copy_models=False
                )
                self._ghost.initViewer(viewer=self._vis)
                self._ghost.loadViewerModel(
                    rootNodeName=f"{_ROOT}/ghost", visual_color=ghost_rgba
                )
            self._set_camera(camera)
            if open_browser:
                self._vis.open()
        except BaseException:
            self.close()
            raise
        #: Tree configuration last displayed for the robot (``(tree nq,)``), e.g. to
        #: check that a closed chain is drawn closed.
        self.last_tree_q: np.ndarray | None = None

    # --- life cycle ---------------------------------------------------------------
    @property
    def is_running(self) -> bool:
        """Whether this viewer's own server process is alive."""
        return self._server_proc is not None and self._server_proc.poll() is None

    @property
    def server_pid(self) -> int | None:
        """Process id of this viewer's own meshcat server (None if it has none)."""
        return None if self._server_proc is None else int(self._server_proc.pid)

    def close(self) -> None:
        """Stop the Meshcat server this viewer started (idempotent, never raises)."""
        self._finalizer()
        with contextlib.suppress(Exception):
            atexit.unregister(self._finalizer)

    def __enter__(self) -> MeshcatViewer:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def __repr__(self) -> str:
        state = "running" if self.is_running else "closed"
        return f"<MeshcatViewer {self.url} ({state})>"

    # --- drawing ------------------------------------------------------------------
    def _set_camera(self, camera: str | None) -> None:
        self.camera = camera
        if camera is None:
            return
        import pinocchio as pin

        model = self._tree.pin_model
        data = model.createData()
        q0 = pin.neutral(model)
        pin.framesForwardKinematics(model, data, q0)
        # size of the robot: farthest frame from the origin at the neutral configuration,
        # plus the longest end body (a tip frame may be missing)
        reach = max(float(np.linalg.norm(f.translation)) for f in data.oMf)
        reach = max(reach, 0.5 * robot_reach(model), 0.3)
        if camera == "auto":
            # "top" when every joint axis is the world z axis (a horizontal planar arm)
            planar = model.njoints > 1 and all(
                model.joints[j].shortname() in ("JointModelRZ", "JointModelRevoluteUnaligned")
                and abs(abs(float(_joint_axis_world(model, data, j)[2])) - 1.0) < 1e-9
                for j in range(1, model.njoints)
            )
            camera = "top" if planar else "oblique"
        self.camera = camera
        # Meshcat's camera node is Y-up ("rotated"): [x, height, -y].
        if camera == "top":
            position = [0.0, 1.6 * reach, 1e-3]
        else:
            position = [1.4 * reach, 1.0 * reach, 1.4 * reach]
        self._vis["/Cameras/default/rotated/<object>"].set_property("position", position)

    def _tree_q(self, name: str, q: Any) -> np.ndarray:
        q = as_vector(name, q, self._tree.nq)
        return np.asarray(self._tree.to_tree(q), dtype=np.float64)

    def display(self, q: Any, q_desired: Any | None = None) -> None:
        """Place the robot at ``q`` and, if given, the ghost at ``q_desired``.

        Parameters
        ----------
        q, q_desired : array_like, shape (nq,)
            Configurations of the model (rad or m; for a closed chain its independent
            coordinates, the whole linkage is drawn).
        """
        q_tree = self._tree_q("q", q)
        self._robot.display(q_tree)
        self.last_tree_q = q_tree
        if q_desired is not None:
            self.display_ghost(q_desired)

    def display_ghost(self, q_desired: Any) -> None:
        """Place the ghost at ``q_desired`` (shape ``(nq,)``); no-op without a ghost."""
        if self._ghost is not None:
            self._ghost.display(self._tree_q("q_desired", q_desired))

    def show_ghost(self, visible: bool) -> None:
        """Show or hide the ghost."""
        if self._ghost is not None:
            self._vis[f"{_ROOT}/ghost"].set_property("visible", bool(visible))

    def static_html(self) -> str:
        """Return the current scene as a self-contained HTML page (works offline)."""
        return self._vis.static_html()

    def save_html(self, path: str | os.PathLike) -> None:
        """Write :meth:`static_html` to ``path``."""
        with open(path, "w", encoding="utf-8") as fh:
            fh.write(self.static_html())

    # --- motion -------------------------------------------------------------------
    def replay(
        self,
        log: Any,
        *,
        realtime: bool = True,
        speed: float = 1.0,
        fps: float = 30.0,
    ) -> int:
        """Play a :class:`~regressor_ctrl.simulation.SimulationLog` back.

        Parameters
        ----------
        log : SimulationLog
            Needs ``t`` (N,), ``q`` (N, nq) and, for the ghost, ``q_d`` (N, nq) (a
            Cartesian log, with ``frame`` set, is replayed without the ghost).
        realtime : bool
            Pace the frames by the wall clock (``speed`` times real time); if False, send
            them as fast as possible.
        speed : float
            Playback speed factor (> 0).
        fps : float
            Frames per second of playback (> 0).

        Returns
        -------
        int
            Number of frames displayed.
        """
        speed = as_scalar("speed", speed, positive=True)
        fps = as_scalar("fps", fps, positive=True, unit="frames/s")
        t = np.asarray(log.t, dtype=np.float64)
        q = np.asarray(log.q, dtype=np.float64)
        # a Cartesian log's q_d holds x_d (m): no joint-space ghost then
        q_d = None if getattr(log, "frame", None) is not None else getattr(log, "q_d", None)
        if t.size == 0:
            return 0
        frame_times = np.arange(t[0], t[-1] + 1e-12, speed / fps)
        indices = np.unique(np.searchsorted(t, frame_times).clip(0, t.size - 1))
        start = time.perf_counter()
        for i in indices:
            if realtime:
                delay = (t[i] - t[0]) / speed - (time.perf_counter() - start)
                if delay > 0:
                    time.sleep(delay)
            self.display(q[i], None if q_d is None else q_d[i])
        return int(indices.size)

    def live_callback(
        self, *, fps: float = 30.0, realtime: bool = False
    ) -> Callable[..., None]:
        """Return a ``callback`` for :func:`regressor_ctrl.simulation.simulate`.

        The callback draws the robot at the simulated ``q`` and the ghost at the desired
        ``q_d`` at most ``fps`` times per simulated second; with ``realtime`` it also
        slows the simulation down to the wall clock, so the motion is seen at its true
        speed.
        """
        fps = as_scalar("fps", fps, positive=True, unit="frames/s")
        state: dict[str, Any] = {"next": -np.inf, "start": None}

        def callback(t: float, q: Any, *args: Any, q_d: Any = None, **kwargs: Any) -> None:
            if t < state["next"]:
                return
            state["next"] = t + 1.0 / fps
            if realtime:
                now = time.perf_counter()
                if state["start"] is None:
                    state["start"] = now - t
                delay = t - (now - state["start"])
                if delay > 0:
                    time.sleep(delay)
            self.display(q, q_d)

        return callback


def _joint_axis_world(model: Any, data: Any, j: int) -> np.ndarray:
    """World direction of revolute joint ``j``'s axis (after ``forwardKinematics``)."""
    joint = model.joints[j]
    axis = np.array([0.0, 0.0, 1.0]) if joint.shortname() == "JointModelRZ" else None
    if axis is None:
        axis = np.asarray(joint.extract().axis, dtype=float)
    return data.oMi[j].rotation @ axis


def check_host(host: object) -> str:
    """Return ``host`` if the viewer's web server can listen on it, else raise.

    Raises
    ------
    InvalidInputError
        ``host`` is not a non-empty string, or no socket can be bound to it (not an
        address of this machine, unknown name).
    """
    if not isinstance(host, str) or not host.strip():
        raise InvalidInputError(
            f"host must be an address of this machine such as '127.0.0.1' (the default, "
            f"loopback only) or '0.0.0.0' (every interface), got {host!r}"
        )
    try:
        infos = socket.getaddrinfo(host, 0, type=socket.SOCK_STREAM)
        family, kind, proto, _, address = infos[0]
        with socket.socket(family, kind, proto) as probe:
            probe.bind(address)
    except OSError as exc:
        raise InvalidInputError(
            f"the viewer cannot listen on host {host!r} ({exc}): give an address of this "
            "machine, e.g. '127.0.0.1' (the default) or '0.0.0.0' for every interface"
        ) from None
    return host


def _stop_server(window: Any, proc: Any) -> None:
    """Close the ZMQ socket and kill the server process a viewer started."""
    if window is not None:
        with contextlib.suppress(Exception):
            window.zmq_socket.close(linger=0)
    if proc is not None and proc.poll() is None:
        with contextlib.suppress(Exception):
            proc.kill()
        with contextlib.suppress(Exception):
            proc.wait(timeout=5)
    if proc is not None:
        for stream in (proc.stdout, proc.stderr):
            with contextlib.suppress(Exception):
                stream.close()
