"""Meshcat's server bound to one chosen interface (private; run as a subprocess).

meshcat 0.3's ``meshcat-server`` binds its ZeroMQ command socket to 127.0.0.1 but its web
server (the page and the WebSocket that streams the scene) to every interface
(``0.0.0.0`` and ``[::]``): anyone on the network could open the scene. This module runs
the same server with the web server bound to ``--host`` (default ``127.0.0.1``) and the
ZeroMQ socket always on the loopback interface (commands come only from this machine).
It prints the two lines meshcat's own launcher prints (``zmq_url=...``, ``web_url=...``)
and serves until killed.

:func:`start_server` starts it as a subprocess and returns the process and both URLs.
"""

from __future__ import annotations

import argparse
import contextlib
import functools
import ipaddress
import os
import socket
import subprocess
import sys
from typing import Any

#: Interface the viewer's web server binds to unless told otherwise (loopback only).
DEFAULT_HOST = "127.0.0.1"

_ZMQ_HOST = "127.0.0.1"


def is_loopback(host: str) -> bool:
    """Whether ``host`` (an IP address or ``localhost``) is a loopback address."""
    if host == "localhost":
        return True
    try:
        return ipaddress.ip_address(host.strip("[]")).is_loopback
    except ValueError:
        return False


def _display_host(host: str) -> str:
    """Host name to print in the URL (the machine's name for a wildcard address)."""
    if host in ("", "0.0.0.0", "::"):
        return socket.gethostname()
    return f"[{host}]" if ":" in host else host


def _serve(host: str) -> None:  # pragma: no cover - runs in the subprocess
    from meshcat.servers.zmqserver import ZMQWebSocketBridge

    class Bridge(ZMQWebSocketBridge):
        """meshcat's bridge with the web server listening on ``host`` only."""

        def make_app(self) -> Any:
            app = super().make_app()
            # ZMQWebSocketBridge calls app.listen(port) (every interface): bind it.
            app.listen = functools.partial(app.listen, address=host)
            return app

    bridge = Bridge(host=_ZMQ_HOST)
    bridge.web_url = f"http://{_display_host(host)}:{bridge.fileserver_port}/static/"
    print(f"zmq_url={bridge.zmq_url}", flush=True)
    print(f"web_url={bridge.web_url}", flush=True)
    with contextlib.suppress(KeyboardInterrupt):
        bridge.run()


def start_server(host: str = DEFAULT_HOST, timeout: float = 30.0) -> tuple[Any, str, str]:
    """Start the server in a subprocess; return ``(process, zmq_url, web_url)``.

    Raises
    ------
    RuntimeError
        The server exited before printing its addresses (its stderr in the message).
    """
    env = dict(os.environ)
    # the package (and meshcat) must be importable by the child as in this interpreter
    here = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    env["PYTHONPATH"] = os.pathsep.join(
        [here, *[p for p in env.get("PYTHONPATH", "").split(os.pathsep) if p]]
    )
    proc = subprocess.Popen(
        [sys.executable, "-u", "-m", __name__, "--host", host],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        env=env,
        start_new_session=True,
    )
    urls: dict[str, str] = {}
    assert proc.stdout is not None
    try:
        while len(urls) < 2:
            line = proc.stdout.readline().decode("utf-8", "replace").strip()
            if not line and proc.poll() is not None:
                err = b"" if proc.stderr is None else proc.stderr.read()
                raise RuntimeError(
                    f"the meshcat server exited with code {proc.returncode}: "
                    + err.decode("utf-8", "replace").strip()[-2000:]
                )
            key, sep, value = line.partition("=")
            if sep and key in ("zmq_url", "web_url"):
                urls[key] = value
    except BaseException:
        proc.kill()
        proc.wait()
        for stream in (proc.stdout, proc.stderr):
            if stream is not None:
                stream.close()
        raise
    return proc, urls["zmq_url"], urls["web_url"]


def main(argv: list[str] | None = None) -> None:  # pragma: no cover - subprocess
    """Entry point of the subprocess: ``python -m regressor_ctrl.viz._meshcat_server``."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--host", default=DEFAULT_HOST)
    _serve(parser.parse_args(argv).host)


if __name__ == "__main__":  # pragma: no cover
    main()
