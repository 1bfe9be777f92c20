"""Fixtures: a real `vkrot serve` child (the binary in $VKROT_CLI, with --backend
$VKROT_TEST_BACKEND when that is set) on a temporary Unix socket and 127.0.0.1:0, found through
its JSON start line, stopped with SIGTERM at the end, which must exit 0 after logging its stop
line; clients on either address."""

import json
import os
import queue
import shutil
import signal
import subprocess
import tempfile
import threading
import time

import pytest

import vkrot

START_TIMEOUT_S = 60  # a cold device or a sanitizer build
STOP_TIMEOUT_S = 30   # the server's --drain-timeout is 10 s by default
CALL_TIMEOUT_S = 60


class ServerProcess:
    """`vkrot serve --log-format json` with the given extra flags, started and waited for."""

    def __init__(self, *flags):
        binary = os.environ.get("VKROT_CLI")
        if not binary or not os.access(binary, os.X_OK):
            pytest.fail("VKROT_CLI must name the vkrot binary (ctest sets it: "
                        "ctest --test-dir build -R python)")
        self.dir = tempfile.mkdtemp(prefix="vkrot-py-")
        if len(self.dir) > 80:  # sun_path holds 108 bytes
            shutil.rmtree(self.dir)
            self.dir = tempfile.mkdtemp(prefix="vkrot-py-", dir="/tmp")
        self.socket = os.path.join(self.dir, "vkrot.sock")
        backend = os.environ.get("VKROT_TEST_BACKEND")  # --backend for every server; default auto
        self.args = [binary, "serve", "--listen", "unix:" + self.socket, "--listen", "127.0.0.1:0",
                     "--log-format", "json", *(["--backend", backend] if backend else []), *flags]
        self.log = []
        self._lines = queue.Queue()
        self.proc = subprocess.Popen(self.args, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE,
                                     stderr=subprocess.STDOUT, text=True)
        self._reader = threading.Thread(target=self._read, daemon=True)
        self._reader.start()
        try:
            self.start = self._wait_for("start", START_TIMEOUT_S)
            listen = self.start["listen"]
            self.unix = next(a for a in listen if a.startswith("unix:"))
            self.tcp = next(a for a in listen if not a.startswith("unix:"))
            assert self.unix == "unix:" + self.socket, self.start
            assert not self.tcp.endswith(":0"), f"the start line must give the bound port: {self.start}"
        except BaseException:
            self.proc.kill()
            self.proc.wait()
            shutil.rmtree(self.dir, ignore_errors=True)
            raise

    def _read(self):
        for line in self.proc.stdout:
            self.log.append(line)
            self._lines.put(line)
        self._lines.put(None)

    def _wait_for(self, event, timeout):
        deadline = time.monotonic() + timeout
        while True:
            try:
                line = self._lines.get(timeout=max(0.0, deadline - time.monotonic()))
            except queue.Empty:
                pytest.fail(f"no {event!r} line from {' '.join(self.args)} within {timeout} s; "
                            f"its output:\n{''.join(self.log)}")
            if line is None:
                pytest.fail(f"{' '.join(self.args)} ended (exit {self.proc.wait()}) before its "
                            f"{event!r} line; its output:\n{''.join(self.log)}")
            if line.lstrip().startswith("{"):
                try:
                    record = json.loads(line)
                except json.JSONDecodeError:
                    continue
                if record.get("event") == event:
                    return record

    def stop(self):
        """SIGTERM; returns (exit code, the stop line). Kills it if it outlives STOP_TIMEOUT_S."""
        self.proc.send_signal(signal.SIGTERM)
        try:
            stop = self._wait_for("stop", STOP_TIMEOUT_S)
            code = self.proc.wait(timeout=STOP_TIMEOUT_S)
        except BaseException:
            self.proc.kill()
            self.proc.wait()
            raise
        finally:
            self._reader.join(timeout=5)
        return code, stop

    def check_stopped_cleanly(self):
        """stop(), then: exit 0 and the socket file gone."""
        try:
            code, stop = self.stop()
            assert code == 0, f"vkrot serve exited {code} after SIGTERM; its output:\n{''.join(self.log)}"
            assert not os.path.exists(self.socket), "the socket file outlived the server"
        finally:
            shutil.rmtree(self.dir, ignore_errors=True)
        return stop


@pytest.fixture(scope="session")
def server():
    """One server for the whole run, with its default limits."""
    process = ServerProcess()
    yield process
    process.check_stopped_cleanly()


@pytest.fixture(scope="session")
def small_server():
    """A server whose unary messages are limited to 1 MiB."""
    process = ServerProcess("--max-message-bytes", str(1 << 20))
    yield process
    process.check_stopped_cleanly()


def _client(address, **kwargs):
    c = vkrot.Client(address, timeout=CALL_TIMEOUT_S, **kwargs)
    c.wait_ready(timeout=CALL_TIMEOUT_S)
    return c


@pytest.fixture(scope="session")
def unix_client(server):
    with _client(server.unix) as c:
        yield c


@pytest.fixture(scope="session")
def tcp_client(server):
    with _client(server.tcp) as c:
        yield c


@pytest.fixture(params=["unix", "tcp"])
def client(request, unix_client, tcp_client):
    """The same tests over the Unix socket and over TCP loopback."""
    return unix_client if request.param == "unix" else tcp_client


@pytest.fixture
def make_client(server):
    """Clients with other options (chunk sizes) on the shared server, closed after the test."""
    made = []

    def make(transport="unix", **kwargs):
        c = _client(server.unix if transport == "unix" else server.tcp, **kwargs)
        made.append(c)
        return c

    yield make
    for c in made:
        c.close()
