"""Servers bind 127.0.0.1 only and stop with the command: meshcat (web and zmq) and Dask.

The listening sockets are read from /proc/net/tcp and /proc/net/tcp6 (state 0A, LISTEN) and
matched to the processes through their socket inodes, so the check does not trust any address the
code prints.
"""

import os
import re
import signal
import subprocess
import sys
import time

import pytest
from support import process_alive


def _listening() -> dict[int, tuple[str, int]]:
    """Every listening TCP socket of this machine: inode -> (address, port)."""
    out = {}
    for name in ("/proc/net/tcp", "/proc/net/tcp6"):
        with open(name) as table:
            next(table)
            for line in table:
                fields = line.split()
                local, state, inode = fields[1], fields[3], int(fields[9])
                if state != "0A":
                    continue
                hexaddr, hexport = local.split(":")
                raw = bytes.fromhex(hexaddr)
                if len(raw) == 4:
                    address = ".".join(str(b) for b in raw[::-1])
                else:
                    words = [raw[i : i + 4][::-1] for i in range(0, 16, 4)]
                    address = b"".join(words).hex()
                    address = ":".join(address[i : i + 4] for i in range(0, 32, 4))
                out[inode] = (address, int(hexport, 16))
    return out


def _tree(pid: int) -> list[int]:
    """``pid`` and every process whose chain of parents leads to it, or that names it (our server)."""
    parents = {}
    for entry in os.listdir("/proc"):
        if entry.isdigit():
            try:
                with open(f"/proc/{entry}/stat") as stat:
                    parents[int(entry)] = int(stat.read().rsplit(")", 1)[1].split()[1])
            except OSError:
                continue
    tree = {pid}
    changed = True
    while changed:
        changed = False
        for child, parent in parents.items():
            if parent in tree and child not in tree:
                tree.add(child)
                changed = True
    return sorted(tree)


def _sockets_of(pids: list[int]) -> list[tuple[int, str, int]]:
    """(pid, address, port) of every listening TCP socket the processes ``pids`` hold."""
    listening = _listening()
    found = []
    for pid in pids:
        try:
            fds = os.listdir(f"/proc/{pid}/fd")
        except OSError:
            continue
        for fd in fds:
            try:
                target = os.readlink(f"/proc/{pid}/fd/{fd}")
            except OSError:
                continue
            match = re.fullmatch(r"socket:\[(\d+)\]", target)
            if match and int(match.group(1)) in listening:
                found.append((pid, *listening[int(match.group(1))]))
    return found


@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGTERM])
def test_view_listens_on_localhost_only_and_leaves_nothing_after_a_signal(signum):
    process = subprocess.Popen(
        [sys.executable, "-m", "puu_pin.cli.main", "view", "--trajectory", "home"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        line = process.stdout.readline()
        assert "127.0.0.1" in line, (line, process.stderr.read() if process.poll() is not None else "")
        pids = _tree(process.pid)
        assert len(pids) >= 2, "the meshcat server should be a child process"
        sockets = _sockets_of(pids)
        ports = {port for _, _, port in sockets}
        assert len(ports) >= 2, f"web and zmq servers expected, found {sockets}"
        assert all(address == "127.0.0.1" for _, address, _ in sockets), sockets
        process.send_signal(signum)
        status = process.wait(timeout=30)
        err = process.stderr.read()
        assert status == 128 + signum, err  # like every command: 130 for SIGINT, 143 for SIGTERM
        assert err.strip().splitlines() == ["puu-pin view: interrupted"], err
        deadline = time.monotonic() + 5
        while any(process_alive(p) for p in pids) and time.monotonic() < deadline:
            time.sleep(0.1)
        assert not [p for p in pids if process_alive(p)], "a process outlived the viewer"
        left = {port for _, port in _listening().values()} & ports
        assert not left, f"ports still listening after {signal.Signals(signum).name}: {left}"
    finally:
        if process.poll() is None:
            process.kill()


def test_meshcat_server_dies_with_its_parent_even_after_sigkill():
    code = (
        "from puu_pin.viz.server import start_server\n"
        "proc, zmq, web = start_server()\n"
        "print(proc.pid, web, flush=True)\n"
        "import time; time.sleep(60)\n"
    )
    parent = subprocess.Popen([sys.executable, "-c", code], stdout=subprocess.PIPE, text=True)
    try:
        pid_text, web = parent.stdout.readline().split()
        server = int(pid_text)
        assert web.startswith("http://127.0.0.1:")
        assert _sockets_of([server]) and all(a == "127.0.0.1" for _, a, _ in _sockets_of([server]))
        parent.kill()
        parent.wait()
        deadline = time.monotonic() + 5
        while process_alive(server) and time.monotonic() < deadline:
            time.sleep(0.1)
        assert not process_alive(server), "the meshcat server outlived a SIGKILL of its parent"
    finally:
        if parent.poll() is None:
            parent.kill()


class _Foreign:
    """A TCP server on 127.0.0.1 that is not Dask: it answers every connection with ``reply``."""

    def __init__(self, reply: bytes | None):
        import socket
        import threading

        self.reply = reply
        self.sock = socket.socket()
        self.sock.bind(("127.0.0.1", 0))
        self.sock.listen()
        self.port = self.sock.getsockname()[1]
        self.held = []
        threading.Thread(target=self._serve, daemon=True).start()

    def _serve(self):
        while True:
            try:
                conn, _ = self.sock.accept()
            except OSError:
                return
            if self.reply is not None:
                conn.sendall(self.reply)
            self.held.append(conn)  # keep it open, like a server waiting for a request

    def close(self):
        for conn in self.held:
            conn.close()
        self.sock.close()


@pytest.mark.parametrize(
    "reply",
    [None, b"HTTP/1.0 400 Bad Request\r\n\r\n", b"\xff" * 64],
    ids=["silent", "http", "garbage"],
)
def test_sweep_against_a_server_that_is_not_dask_gives_one_line_within_the_timeout(tmp_path, reply):
    server = _Foreign(reply)
    try:
        start = time.monotonic()
        result = subprocess.run(
            [
                *(sys.executable, "-m", "puu_pin.cli.main", "sweep", "--grid", "leg_length=50mm:100mm:3"),
                *("--scheduler", f"tcp://127.0.0.1:{server.port}", "--timeout", "2"),
                *("--out", str(tmp_path / "s")),
            ],
            capture_output=True,
            text=True,
            timeout=60,
        )
        elapsed = time.monotonic() - start
    finally:
        server.close()
    assert result.returncode == 2, result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and "Dask scheduler" in lines[0], result.stderr
    assert elapsed < 30


def test_local_cluster_binds_every_service_to_localhost():
    from puu_pin.studies.execution import connect

    with connect(None, workers=1) as client:
        info = client.scheduler_info()
        addresses = [client.scheduler.address, *info["workers"]]
        pids = _tree(os.getpid())
        sockets = _sockets_of(pids)
    assert all(a.startswith("tcp://127.0.0.1:") for a in addresses), addresses
    assert len(sockets) >= 3, sockets  # scheduler, its HTTP server, the worker (and its nanny)
    assert all(address == "127.0.0.1" for _, address, _ in sockets), sockets


@pytest.mark.parametrize(
    ("signum", "group"), [(signal.SIGINT, True), (signal.SIGTERM, False)], ids=["SIGINT-group", "SIGTERM"]
)
def test_a_sweep_stopped_by_a_signal_leaves_no_dask_process_and_no_port(tmp_path, signum, group):
    # Ctrl-C reaches the terminal's whole process group; `kill PID` only the command itself.
    process = subprocess.Popen(
        [
            *(sys.executable, "-m", "puu_pin.cli.main", "sweep", "--grid", "leg_length=50mm:100mm:40"),
            *("--grid", "platform_radius=40mm:60mm:5", "--workers", "2", "--no-progress"),
            *("--out", str(tmp_path / "s")),
        ],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
    )
    try:
        deadline = time.monotonic() + 60
        while not (tmp_path / "s" / "chunks").exists() and time.monotonic() < deadline:
            time.sleep(0.2)
        assert process.poll() is None, process.communicate()
        pids = _tree(process.pid)
        sockets = _sockets_of(pids)
        ports = {port for _, _, port in sockets}
        assert len(pids) >= 3 and len(ports) >= 3, (pids, sockets)  # scheduler, 2 workers, nannies
        assert all(address == "127.0.0.1" for _, address, _ in sockets), sockets
        if group:
            os.killpg(process.pid, signum)
        else:
            process.send_signal(signum)
        status = process.wait(timeout=60)
        assert status == 128 + signum, process.stderr.read()
        deadline = time.monotonic() + 10
        while any(process_alive(p) for p in pids) and time.monotonic() < deadline:
            time.sleep(0.1)
        assert not [p for p in pids if process_alive(p)], "a Dask process outlived the sweep"
        left = {port for _, port in _listening().values()} & ports
        assert not left, f"ports still listening after {signal.Signals(signum).name}: {left}"
    finally:
        if process.poll() is None:
            os.killpg(process.pid, signal.SIGKILL)


def _launched_servers(monkeypatch):
    """Record every meshcat server the study launches (the study's own launch_server, wrapped)."""
    from puu_pin.report import study
    from puu_pin.viz import server

    launched = []

    def launch():
        launched.append(server.launch_server())
        return launched[-1]

    monkeypatch.setattr(study, "launch_server", launch)
    return launched


def test_the_study_launches_the_scene_server_early_and_stops_it(tmp_path, monkeypatch):
    from puu_pin.design import Design
    from puu_pin.report.study import run_study

    launched = _launched_servers(monkeypatch)
    run_study(Design(), tmp_path / "no_scene", quick=True, progress=False, only=["design"])
    assert launched == []  # no scene, no server
    only = ["design", "scene"]
    _, sections = run_study(Design(), tmp_path / "scene", quick=True, progress=False, only=only)
    assert [s.error for s in sections] == [None, None]
    assert len(launched) == 1 and launched[0].poll() is not None  # the scene used it, and it is gone
    assert (tmp_path / "scene" / "scene.html").stat().st_size > 0


def test_a_failed_scene_does_not_leave_the_early_server_running(tmp_path, monkeypatch):
    from puu_pin.design import Design
    from puu_pin.report import study
    from puu_pin.report.study import run_study

    def broken(ctx):
        raise RuntimeError("the scene failed (test)")

    launched = _launched_servers(monkeypatch)
    monkeypatch.setattr(study, "SECTIONS", [(n, broken if n == "scene" else f) for n, f in study.SECTIONS])
    _, sections = run_study(Design(), tmp_path, quick=True, progress=False, only=["scene"])
    assert "the scene failed (test)" in sections[0].error
    assert len(launched) == 1 and launched[0].poll() is not None


def _mapped_libraries(pid: int) -> str:
    with open(f"/proc/{pid}/maps") as maps:
        return maps.read()


def test_the_meshcat_server_imports_meshcat_but_not_puu_pin_or_pinocchio():
    """The server child loads its file by path: no Pinocchio (1.5 s of imports it never used)."""
    from puu_pin.viz.server import start_server, stop_server

    proc, zmq_url, web_url = start_server()
    try:
        assert zmq_url.startswith("tcp://127.0.0.1:") and web_url.startswith("http://127.0.0.1:")
        maps = _mapped_libraries(proc.pid)
        assert "zmq" in maps  # the bridge is running (pyzmq's extension is loaded)
        assert "pinocchio" not in maps and "coal" not in maps
    finally:
        stop_server(proc)


def test_script_command_runs_a_file_without_its_package(tmp_path):
    """``script_command`` runs a file's function with its arguments; the package is not imported."""
    from puu_pin.script_command import script_command

    script = tmp_path / "html.py"  # a name that would hide the standard library's run as a script
    script.write_text(
        "import sys, json\n"
        "def report():\n"
        "    import html.parser\n"  # the standard library's, not this file
        "    print(json.dumps([sys.argv[1:], __name__, 'puu_pin' in sys.modules]))\n"
    )
    done = subprocess.run(
        script_command(script, "report", "a", "b c"), capture_output=True, text=True, timeout=60, check=True
    )
    import json

    assert json.loads(done.stdout) == [["a", "b c"], "puu_pin_html", False]
