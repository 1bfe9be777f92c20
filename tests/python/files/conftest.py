"""Fixtures of the file tests: the CLI binary (VKROT_CLI) to compare vkrot.transform_file with,
and a CPU fast path Engine."""

import os
import subprocess

import pytest


@pytest.fixture(scope="session")
def cli():
    path = os.environ.get("VKROT_CLI")
    assert path and os.access(path, os.X_OK), "VKROT_CLI must name the vkrot binary"

    def run(*args, stdin=None):
        r = subprocess.run([path, *map(str, args)], input=stdin, capture_output=True,
                           timeout=60)
        assert r.returncode == 0, r.stderr.decode()
        return r.stdout
    return run


@pytest.fixture(scope="session")
def engine():
    import vkrot
    return vkrot.Engine(backend="cpu-fast")
