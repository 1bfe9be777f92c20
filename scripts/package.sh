#!/usr/bin/env bash
# Builds the Debian package: installs what is needed, configures a Release build without the
# tests, bench and probe in build-package/, and runs cpack there. Prints the .deb's path:
#   scripts/package.sh            -> build-package/vkrot_<version>_amd64.deb
#   sudo dpkg -i build-package/vkrot_*_amd64.deb
# (CI tests the package made from its test build instead: ctest's consumer.deb.)
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
cmake -S . -B build-package -G Ninja -DCMAKE_BUILD_TYPE=Release -DVKROT_BUILD_TESTS=OFF \
  -DVKROT_BUILD_BENCH=OFF -DVKROT_BUILD_PROBE=OFF -DVKROT_BUILD_EXAMPLES=OFF >/dev/null
cmake --build build-package
(cd build-package && cpack -G DEB >/dev/null)
ls -1 "$PWD"/build-package/vkrot_*_amd64.deb
