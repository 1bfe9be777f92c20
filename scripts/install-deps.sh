#!/usr/bin/env bash
# Installs everything vkrot needs to build, test and run, from Debian 12 packages.
# Idempotent: packages already present are left alone. Run as root (or with sudo).
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config
  libvulkan-dev          # Vulkan loader and Vulkan-Hpp headers
  mesa-vulkan-drivers    # lavapipe, the software Vulkan device used by the tests
  vulkan-validationlayers
  vulkan-tools           # vulkaninfo, handy for diagnosing devices
  glslang-tools spirv-tools
  libglm-dev libcli11-dev
  googletest libgtest-dev libgmock-dev
  libhwy-dev  # the SIMD CPU fast path (its thread pool is its own: no TBB)
  libeigen3-dev libbenchmark-dev nlohmann-json3-dev  # Eigen: the reductions' host solves (header-only) and a bench peer; bench JSON output
  clang libclang-rt-14-dev  # libFuzzer targets for the file readers
  python3-matplotlib     # the benchmark plot
  time                   # /usr/bin/time for peak-memory measurements
  # vkrot serve (the gRPC service), its clients and their tests
  libgrpc++-dev libprotobuf-dev protobuf-compiler protobuf-compiler-grpc prometheus-cpp-dev
  python3-grpcio python3-protobuf python3-numpy python3-pytest
  openssl                # the TLS test's certificates are made with it
  # the Python package: the pybind11 extension, vkrot.Rotation's SciPy comparison, vkrot.dask
  python3-dev pybind11-dev python3-scipy python3-dask python3-distributed python3-tqdm
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done

if ((${#missing[@]})); then
  if [[ $(id -u) -ne 0 ]]; then
    if command -v sudo >/dev/null; then SUDO=sudo; else
      echo "install-deps: need root to install: ${missing[*]}" >&2; exit 1
    fi
  else
    SUDO=
  fi
  echo "install-deps: installing ${missing[*]}" >&2
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
else
  echo "install-deps: all packages present" >&2
fi
