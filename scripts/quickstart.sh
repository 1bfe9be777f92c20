#!/usr/bin/env bash
# The main job: install what is needed, build vkrot, and rotate the sample point cloud on the
# default Vulkan device, printing the device, the point count, the time and the largest
# deviation from the CPU reference.
#   scripts/quickstart.sh            (as root, or with sudo available, on Debian 12)
set -euo pipefail
cd "$(dirname "$0")/.."

scripts/install-deps.sh
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release -DVKROT_BUILD_TESTS=OFF >/dev/null
cmake --build build --target vkrot_cli
./build/vkrot devices
./build/vkrot rotate --axis-angle-deg 0,0,1,30 --check --stats data/sample.xyz -o build/sample-rotated.xyz
echo "rotated points written to build/sample-rotated.xyz"
