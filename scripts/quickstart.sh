#!/usr/bin/env bash
# The main job: install what is needed, build vkrot, and rotate the sample point cloud with the
# default backend and on the default Vulkan device, printing for each the device, the point
# count, the times and the largest deviation from the CPU reference.
#   scripts/quickstart.sh            (as root, or with sudo available, on Debian 12)
set -euo pipefail
cd "$(dirname "$0")/.."

scripts/install-deps.sh
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release -DVKROT_BUILD_TESTS=OFF >/dev/null
cmake --build build --target vkrot_cli
./build/vkrot devices
# The default backend (auto: a hardware GPU if there is one, else the CPU fast path), then the
# Vulkan device itself, each checked against the CPU reference.
./build/vkrot rotate --axis-angle-deg 0,0,1,30 --check --stats data/sample.xyz -o build/sample-rotated.xyz
./build/vkrot rotate --backend vulkan --axis-angle-deg 0,0,1,30 --check --stats data/sample.xyz \
  -o build/sample-rotated-vulkan.xyz
echo "rotated points written to build/sample-rotated.xyz and build/sample-rotated-vulkan.xyz"
