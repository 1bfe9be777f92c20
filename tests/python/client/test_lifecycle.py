"""SIGTERM with calls in flight, seen from Python clients: every call either completes with the
right result or gets ServiceError UNAVAILABLE, the server exits 0, and its stop line accounts
for what the clients saw (no call lost)."""

import threading
import time

import grpc
import numpy as np

import quat_reference as ref
import vkrot
from conftest import ServerProcess
from test_client import cloud

CLIENTS = 4
RUN_BEFORE_SIGTERM_S = 0.5
WORKER_LIMIT_S = 30


def test_sigterm_under_load():
    server = ServerProcess()
    points = cloud(50_000, 31)
    R = ref.axis_angle_matrix([0, 0, 1], 0.5)
    expected = ref.apply(R, points)
    tolerance = 8 * ref.EPS32 * np.linalg.norm(points, axis=1).max()
    lock = threading.Lock()
    outcomes = {"ok": 0, "unavailable": 0, "wrong": 0, "other": []}
    ready = threading.Barrier(CLIENTS + 1)

    def worker():
        with vkrot.Client(server.unix, timeout=WORKER_LIMIT_S) as c:
            c.wait_ready(timeout=WORKER_LIMIT_S)
            ready.wait()
            deadline = time.monotonic() + WORKER_LIMIT_S
            while time.monotonic() < deadline:
                try:
                    out = c.rotate(points, matrix=R)
                except vkrot.ServiceError as e:
                    with lock:
                        if e.code == grpc.StatusCode.UNAVAILABLE:
                            outcomes["unavailable"] += 1
                        else:
                            outcomes["other"].append(e)
                    return
                good = np.abs(out - expected).max() <= tolerance
                with lock:
                    outcomes["ok" if good else "wrong"] += 1

    threads = [threading.Thread(target=worker, daemon=True) for _ in range(CLIENTS)]
    for t in threads:
        t.start()
    try:
        ready.wait(timeout=WORKER_LIMIT_S)
        time.sleep(RUN_BEFORE_SIGTERM_S)
    finally:
        stop = server.check_stopped_cleanly()
    for t in threads:
        t.join(timeout=WORKER_LIMIT_S)
        assert not t.is_alive(), "a client was still calling a stopped server"

    assert outcomes["other"] == [] and outcomes["wrong"] == 0, (stop, outcomes)
    assert outcomes["ok"] > 0 and outcomes["unavailable"] == CLIENTS, outcomes
    assert stop["completed"] == outcomes["ok"], (stop, outcomes)
    refused = stop["refused_draining"] + stop["refused_at_drain_timeout"]
    assert refused <= outcomes["unavailable"], (stop, outcomes)
