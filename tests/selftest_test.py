#!/usr/bin/python3
"""`vkrot selftest` as a program (ctest: selftest.*). Standard library only.

  selftest_test.py quick VKROT JSON     --quick on lavapipe: exit 0, a passing row for every library
                                        function, builtin and kernel (scripts/glsl-reference.py
                                        --check-json), the table on stdout; --all-devices --json -
  selftest_test.py violation VKROT JSON a bound tightened through the hidden --testing-bound: exit 1,
                                        the row named on stderr and failed in the JSON, others pass
  selftest_test.py usage VKROT          bad flags: exit 2 with a message naming the flag
"""
import json
import os
import subprocess
import sys

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def run(args):
    p = subprocess.run(args, capture_output=True, text=True, timeout=300)
    return p.returncode, p.stdout, p.stderr


def fail(message, out="", err=""):
    print(f"FAIL: {message}\n--- stdout\n{out}\n--- stderr\n{err}", file=sys.stderr)
    sys.exit(1)


def quick(vkrot, path):
    if os.path.exists(path):
        os.remove(path)
    code, out, err = run([vkrot, "selftest", "--quick", "--device", "llvmpipe", "--json", path])
    print(out)
    if code != 0:
        fail(f"exit {code}, expected 0", out, err)
    if "llvmpipe" not in out or "all " not in out or "rows within their bounds" not in out:
        fail("the table does not name the device or the summary", out, err)
    data = json.load(open(path, encoding="utf-8"))
    device = data["devices"][0]
    if data["vkrot_selftest"] != 1 or len(data["devices"]) != 1 or not device["quick"] or not device["passed"]:
        fail("JSON header", json.dumps(data)[:2000])
    groups = {r["group"] for r in device["rows"]}
    if groups != {"glsl", "builtin", "kernel"}:
        fail(f"groups {groups}")
    for r in device["rows"]:
        if r["cases"] <= 0 or r["max_error"] is None or (r["bound"] is None) != r["informational"]:
            fail(f"row {r}")
    builtins = {r["name"] for r in device["rows"] if r["group"] == "builtin"}
    if builtins != {"sin", "cos", "sqrt", "inversesqrt", "fma", "acos", "atan2"}:
        fail(f"builtins {builtins}")
    code = subprocess.run([sys.executable, os.path.join(ROOT, "scripts", "glsl-reference.py"),
                           "--check-json", path]).returncode
    if code != 0:
        fail("glsl-reference.py --check-json")
    # --all-devices with the JSON on standard output (the table on stderr): one report per device.
    code, out, err = run([vkrot, "selftest", "--quick", "--all-devices", "--json", "-"])
    devices = json.loads(out)["devices"]
    if code != 0 or not devices or not all(d["passed"] for d in devices) or "rows within" not in err:
        fail(f"--all-devices --json -: exit {code}", out[:2000], err)


def violation(vkrot, path):
    code, out, err = run([vkrot, "selftest", "--quick", "--device", "llvmpipe", "--json", path,
                          "--testing-bound", "quat_rotate=1e-3", "--testing-bound", "slerp_each=1e-12"])
    if code != 1:
        fail(f"exit {code}, expected 1", out, err)
    named = [line for line in err.splitlines() if "selftest:" in line]
    if len(named) != 2 or "quat_rotate:" not in err or "slerp_each:" not in err or "> bound" not in err:
        fail("stderr should name exactly the two tightened rows", out, err)
    rows = {r["name"]: r for r in json.load(open(path, encoding="utf-8"))["devices"][0]["rows"]}
    if rows["quat_rotate"]["passed"] or rows["slerp_each"]["passed"] or rows["quat_rotate"]["bound"] != 1e-3:
        fail("the tightened rows should fail in the JSON")
    if [n for n, r in rows.items() if not r["passed"]] != ["quat_rotate", "slerp_each"]:
        fail("only the tightened rows should fail")
    if "FAIL" not in out:
        fail("the table should mark the failures", out, err)


def usage(vkrot):
    for args, word in ((["--bogus"], "--bogus"), (["--testing-bound", "quat_rotate"], "NAME=VALUE"),
                       (["--all-devices", "--device", "0"], "--all-devices"), (["--json"], "--json")):
        code, out, err = run([vkrot, "selftest"] + args)
        if code != 2 or word not in err:
            fail(f"selftest {' '.join(args)}: exit {code}, expected 2 naming {word}", out, err)
    code, out, err = run([vkrot, "selftest", "--quick", "--device", "no-such-device"])
    if code != 4 or "no-such-device" not in err:
        fail(f"an unknown device: exit {code}, expected 4 naming it", out, err)


if __name__ == "__main__":
    mode = sys.argv[1]
    if mode == "quick":
        quick(sys.argv[2], sys.argv[3])
    elif mode == "violation":
        violation(sys.argv[2], sys.argv[3])
    elif mode == "usage":
        usage(sys.argv[2])
    else:
        fail(f"unknown mode {mode}")
