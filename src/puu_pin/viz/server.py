"""The meshcat server, bound to 127.0.0.1 only, that dies with the process that started it.

meshcat's own server (``meshcat.servers.zmqserver``) binds its zmq socket to 127.0.0.1 but its web
server to every interface (tornado's ``listen(port)`` without an address), and the process it starts
outlives its parent when that parent is killed (it runs in its own session and is only stopped by
an ``atexit`` hook). :func:`start_server` runs this module instead: the same bridge with the web
server's address forced to :data:`LOCALHOST`, and a watchdog thread that ends the server as soon as
its parent is gone (SIGTERM, SIGKILL or a crash of the parent all end it within
:data:`WATCH_PERIOD`).
"""

from __future__ import annotations

import atexit
import os
import re
import subprocess
import sys
import threading
import time
from typing import Any

LOCALHOST = "127.0.0.1"
"""The only address the meshcat servers (web and zmq) bind to."""
WATCH_PERIOD = 0.2
"""Seconds between two checks that the parent process is still alive."""
START_TIMEOUT = 30.0
"""Seconds to wait for the server to print its addresses."""


def _watch_parent(parent: int) -> None:
    """End this process when its parent ``parent`` (a pid) is gone (the child is then re-parented)."""
    while os.getppid() == parent:
        time.sleep(WATCH_PERIOD)
    os._exit(0)


def serve() -> None:
    """Run meshcat's zmq/websocket bridge on 127.0.0.1 (web and zmq); print both addresses."""
    from meshcat.servers.zmqserver import ZMQWebSocketBridge

    class LocalBridge(ZMQWebSocketBridge):
        """meshcat's bridge whose web server listens on ``self.host`` only."""

        def make_app(self) -> Any:
            app = super().make_app()
            listen = app.listen

            def listen_local(port: int, address: str = "", **kwargs: Any) -> Any:
                return listen(port, address=self.host, **kwargs)

            app.listen = listen_local
            return app

    parent = int(sys.argv[1]) if len(sys.argv) > 1 else os.getppid()
    threading.Thread(target=_watch_parent, args=(parent,), daemon=True).start()
    bridge = LocalBridge(host=LOCALHOST)
    print(f"zmq_url={bridge.zmq_url}", flush=True)
    print(f"web_url={bridge.web_url}", flush=True)
    try:
        bridge.run()
    except KeyboardInterrupt:
        pass


def launch_server() -> subprocess.Popen:
    """Start :func:`serve` in a child process and return at once; :func:`server_addresses` waits.

    The child runs this file loaded by its path (:func:`puu_pin.script_command.script_command`),
    so that it imports meshcat only (0.3 s of CPU), not ``puu_pin`` and ``puu_pin.viz`` (1.5 s).
    It takes a moment to import meshcat and bind its sockets; a caller that has other
    work first (the study, whose scene is its last section) launches it early and reads its
    addresses when it needs them. The process is stopped at exit if nobody stopped it before.
    """
    # here, not at the top: the server child loads this file and must not import puu_pin
    from puu_pin.script_command import script_command

    proc = subprocess.Popen(
        # this file by its path: the server imports meshcat, not puu_pin (Pinocchio) and puu_pin.viz
        script_command(__file__, "serve", str(os.getpid()), unbuffered=True),
        stdout=subprocess.PIPE,
        stderr=subprocess.DEVNULL,
        stdin=subprocess.DEVNULL,
        env=dict(os.environ),
        start_new_session=True,  # Ctrl-C reaches the parent, which stops the server itself
    )
    atexit.register(stop_server, proc)
    return proc


def server_addresses(proc: subprocess.Popen) -> tuple[str, str]:
    """The zmq and web addresses a launched server prints, waiting for them (once per server).

    Raises:
        RuntimeError: If the server exits or stays silent before printing its addresses (it is
            stopped then).
    """
    urls: dict[str, str] = {}
    deadline = time.monotonic() + START_TIMEOUT
    assert proc.stdout is not None
    while len(urls) < 2:
        line = proc.stdout.readline().decode("utf-8", "replace").strip()
        match = re.match(r"(zmq_url|web_url)=(\S+)", line)
        if match:
            urls[match.group(1)] = match.group(2)
        elif not line and (proc.poll() is not None or time.monotonic() > deadline):
            stop_server(proc)
            raise RuntimeError(f"the meshcat server did not start (exit status {proc.poll()})")
    return urls["zmq_url"], urls["web_url"]


def start_server() -> tuple[subprocess.Popen, str, str]:
    """Start :func:`serve` in a child process; returns the process, its zmq and web addresses.

    Raises:
        RuntimeError: If the server exits or stays silent before printing its addresses.
    """
    proc = launch_server()
    zmq_url, web_url = server_addresses(proc)
    return proc, zmq_url, web_url


def stop_server(proc: subprocess.Popen) -> None:
    """Stop the server process ``proc`` and wait for it (nothing left listening; idempotent)."""
    if proc.poll() is None:
        proc.kill()
    proc.wait()
    if proc.stdout is not None:
        proc.stdout.close()


if __name__ == "__main__":
    serve()
