#!/usr/bin/env bash
# The main job: install what is needed, build vkrot, and rotate the sample point cloud with the
# default backend and on the default Vulkan device, printing for each the device, the point
# count, the times and the largest deviation from the CPU reference; then start the rotation
# service (vkrot serve) on a Unix socket, rotate the same cloud through it (vkrot rotate
# --remote), check that the result is the same bytes as the local run, and stop the service;
# last, rotate it from Python (the package vkrot, from the build tree) and compare.
#   scripts/quickstart.sh            (as root, or with sudo available, on Debian 12)
set -euo pipefail
cd "$(dirname "$0")/.."

scripts/install-deps.sh
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release -DVKROT_BUILD_TESTS=OFF >/dev/null
cmake --build build --target vkrot_cli vkrot_python
./build/vkrot devices
# The default backend (auto: a hardware GPU if there is one, else the CPU fast path), then the
# Vulkan device itself, each checked against the CPU reference.
./build/vkrot rotate --axis-angle-deg 0,0,1,30 --check --stats data/sample.xyz -o build/sample-rotated.xyz
./build/vkrot rotate --backend vulkan --axis-angle-deg 0,0,1,30 --check --stats data/sample.xyz \
  -o build/sample-rotated-vulkan.xyz
echo "rotated points written to build/sample-rotated.xyz and build/sample-rotated-vulkan.xyz"

# The service, on its default backend (the same automatic choice as above), on a private socket.
sockdir=$(mktemp -d /tmp/vkrot-quickstart.XXXXXX)
sock="$sockdir/vkrot.sock"
./build/vkrot serve --listen "unix:$sock" &
server=$!
stop_server() {
  kill -TERM "$server" 2>/dev/null || true
  wait "$server" 2>/dev/null || true
  rm -rf "$sockdir"
}
trap stop_server EXIT
for _ in $(seq 300); do
  [[ -S "$sock" ]] && break
  kill -0 "$server" 2>/dev/null || { echo "quickstart: vkrot serve exited early" >&2; exit 1; }
  sleep 0.1
done
./build/vkrot rotate --remote "unix:$sock" --axis-angle-deg 0,0,1,30 data/sample.xyz \
  -o build/sample-rotated-remote.xyz
cmp build/sample-rotated.xyz build/sample-rotated-remote.xyz
echo "through vkrot serve: build/sample-rotated-remote.xyz, the same bytes as the local run"
trap - EXIT
kill -TERM "$server"
wait "$server"  # the drain: exits 0 once every call has finished
rm -rf "$sockdir"

# Python: the same rotation through vkrot.Engine on numpy arrays (read_points gives float64 for
# text, so this takes the double path), compared with the CLI's output file.
python=$(sed -n 's/^VKROT_PYTHON_EXECUTABLE:FILEPATH=//p' build/CMakeCache.txt)
PYTHONPATH=build/python "${python:-python3}" -c "import vkrot, numpy as np; p, _ = vkrot.read_points('data/sample.xyz'); e = vkrot.Engine(); e.rotate(p, vkrot.Rotation.from_euler('z', 30, degrees=True).as_quat()); c, _ = vkrot.read_points('build/sample-rotated.xyz'); d = np.abs(p - c).max(); print(f'from Python on {e.describe()}: {len(p)} points, largest difference from the CLI output {d:.1e}'); assert d < 1e-5"
