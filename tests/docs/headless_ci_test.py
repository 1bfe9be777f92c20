#!/usr/bin/python3
"""docs/headless-ci.md stays true: its quotes are in the scripts they name, the Dockerfile and
the CI example run only the project's scripts, and the lavapipe pinning it describes works.

usage: headless_ci_test.py SOURCE_DIR VKROT_BINARY
"""
import os
import re
import subprocess
import sys

src, vkrot = sys.argv[1], sys.argv[2]
failures = []


def fail(message):
    failures.append(message)
    print("FAIL:", message)


def read(rel):
    with open(os.path.join(src, rel), encoding="utf-8") as f:
        return f.read()


# 1. Each block after "<!-- quote: FILE -->" is a contiguous run of FILE's lines.
doc = read("docs/headless-ci.md")
quotes = re.findall(r"<!-- quote: (\S+) -->\n```\w*\n(.*?)```", doc, re.S)
if len(quotes) < 6:
    fail(f"docs/headless-ci.md: expected at least 6 quoted blocks, found {len(quotes)}")
for rel, block in quotes:
    lines = [l.rstrip() for l in read(rel).splitlines()]
    want = [l.rstrip() for l in block.rstrip("\n").splitlines()]
    found = any(lines[i:i + len(want)] == want for i in range(len(lines) - len(want) + 1))
    if not found:
        fail(f"docs/headless-ci.md quotes {rel}, which no longer has these lines:\n" + "\n".join(want))
print(f"{len(quotes)} quoted blocks checked")


# 2. The Dockerfile's and the CI example's steps are the project's own scripts.
def check_script_steps(rel, commands):
    if not commands:
        fail(f"{rel}: no steps found")
    for cmd in commands:
        words = [w for w in re.split(r"[\s\[\]\",]+", cmd) if w and "=" not in w]
        if not words:
            fail(f"{rel}: empty step {cmd!r}")
            continue
        script = words[0]
        path = os.path.join(src, script)
        if not (script.startswith(("scripts/", ".ci/")) and os.access(path, os.X_OK)):
            fail(f"{rel}: step {cmd!r} is not one of the project's scripts")


docker = read("Dockerfile")
check_script_steps("Dockerfile", re.findall(r"^(?:RUN|CMD)\s+(.*)$", docker, re.M))
if not re.search(r"^FROM debian:12\b", docker, re.M):
    fail("Dockerfile: not FROM debian:12")
workflow = read("examples/ci/github-actions.yml")
check_script_steps("examples/ci/github-actions.yml", re.findall(r"^\s*- run:\s*(.*)$", workflow, re.M))


# 3. The pinning: lavapipe-env.sh leaves the loader lavapipe alone; a manifest that does not
# exist leaves it no driver (no quiet fallback to another device).
def devices(env_setup):
    script = f"set -e; cd {src!r}; {env_setup} exec {vkrot!r} devices"
    env = {k: v for k, v in os.environ.items() if k not in ("VK_DRIVER_FILES", "VK_ICD_FILENAMES")}
    return subprocess.run(["bash", "-c", script], env=env, capture_output=True, text=True, timeout=60)


pinned = devices(". scripts/lavapipe-env.sh;")
listed = re.findall(r"^[* ] (\d+)  (.*)$", pinned.stdout, re.M)
if pinned.returncode != 0 or len(listed) != 1 or "llvmpipe" not in listed[0][1]:
    fail(f"pinned to lavapipe: exit {pinned.returncode}, devices {listed}\n{pinned.stdout}{pinned.stderr}")
else:
    print("pinned:", listed[0][1])
nowhere = devices("export VK_DRIVER_FILES=/nonexistent/lvp_icd.json VK_ICD_FILENAMES=/nonexistent/lvp_icd.json;")
if nowhere.returncode == 0 or "no Vulkan driver" not in nowhere.stderr:
    fail(f"pinned to a missing manifest: exit {nowhere.returncode}\n{nowhere.stdout}{nowhere.stderr}")
else:
    print("missing manifest: no driver, exit", nowhere.returncode)

sys.exit(1 if failures else 0)
