#!/usr/bin/env bash
# Builds and runs examples/consumer (a separate CMake project using vkrot::vkrot, vkrot::glsl and
# vkrot_add_shaders) against vkrot found one way, as a downstream project would. Run by ctest
# (tests consumer.*, registered in examples/CMakeLists.txt):
#   scripts/consumer-test.sh install      BUILD WORK  cmake --install BUILD into WORK/prefix, then
#                                                     find_package(vkrot) there; also pkg-config
#   scripts/consumer-test.sh subdirectory BUILD WORK  add_subdirectory(vkrot) with
#                                                     BUILD_SHARED_LIBS=ON: a versioned libvkrot.so
#                                                     exporting only the public API
#   scripts/consumer-test.sh fetchcontent BUILD WORK  FetchContent from this source tree: configured
#                                                     (the build is the subdirectory one's)
#   scripts/consumer-test.sh deb          BUILD WORK  cpack's .deb of BUILD: dpkg -i, vkrot
#                                                     devices, the consumer against /usr, dpkg -r,
#                                                     and nothing of it left (needs root; refuses
#                                                     when a vkrot package is installed already)
# Exit 0 only when every step passed; the consumer checks its results against vkrot's reference.
set -euo pipefail

mode=${1:?usage: consumer-test.sh install|subdirectory|fetchcontent|deb BUILD WORK}
build=$(cd "${2:?build directory}" && pwd)
work=${3:?work directory}
src=$(cd "$(dirname "$0")/.." && pwd)
consumer=$src/examples/consumer
rm -rf "$work"
mkdir -p "$work"
work=$(cd "$work" && pwd)
generator=()
command -v ninja >/dev/null && generator=(-G Ninja)

fail() {
  echo "consumer-test ($mode): $*" >&2
  exit 1
}

# configure_and_run DIR CMAKE-ARGS...: the consumer built in DIR, then run.
configure_and_run() {
  local dir=$1
  shift
  cmake -S "$consumer" -B "$dir" "${generator[@]}" -DCMAKE_BUILD_TYPE=Release "$@"
  cmake --build "$dir"
  "$dir/vkrot_consumer"
}

case "$mode" in
  install)
    prefix=$work/prefix
    cmake --install "$build" --prefix "$prefix"
    for f in bin/vkrot include/vkrot/engine.hpp include/vkrot/export.hpp share/vkrot/glsl/vkrot/quat.glsl \
      lib/cmake/vkrot/vkrotConfig.cmake lib/cmake/vkrot/vkrotConfigVersion.cmake \
      lib/cmake/vkrot/vkrotTargets.cmake lib/cmake/vkrot/vkrotAddShaders.cmake \
      lib/pkgconfig/vkrot.pc share/man/man1/vkrot.1 lib/libvkrot.a; do
      [[ -e "$prefix/$f" ]] || fail "cmake --install did not install $f"
    done
    "$prefix/bin/vkrot" --version
    man -l "$prefix/share/man/man1/vkrot.1" >/dev/null 2>&1 || grep -q '^\.SH COMMANDS' "$prefix/share/man/man1/vkrot.1" ||
      fail "vkrot.1 is not a man page"
    configure_and_run "$work/consumer" -DVKROT_CONSUMER_MODE=package -DCMAKE_PREFIX_PATH="$prefix"
    # A version of another major is refused (SameMajorVersion).
    if cmake -S "$consumer" -B "$work/major" -DVKROT_CONSUMER_MODE=package -DCMAKE_PREFIX_PATH="$prefix" \
      -DVKROT_REQUIRED_VERSION=1.0 >/dev/null 2>&1; then
      fail "find_package(vkrot 1.0) accepted version 0.x"
    fi
    # pkg-config, with the prefix moved elsewhere (vkrot.pc is relocatable).
    mv "$prefix" "$work/moved"
    export PKG_CONFIG_PATH=$work/moved/lib/pkgconfig
    cat >"$work/pc.cpp" <<'EOF'
#include <cstdio>
#include "vkrot/engine.hpp"
int main() {
  vkrot::EngineOptions options;
  options.backend = vkrot::Backend::Cpu;
  vkrot::Engine engine(options);
  std::vector<glm::vec3> p{{1, 0, 0}};
  engine.rotate(vkrot::ref::quatFromWxyz(0.70710678f, 0.0f, 0.0f, 0.70710678f), p);
  std::printf("%s: (%g %g %g)\n", engine.describe().c_str(), p[0].x, p[0].y, p[0].z);
  return (std::abs(p[0].y - 1.0f) < 1e-6f && std::abs(p[0].x) < 1e-6f) ? 0 : 1;
}
EOF
    # shellcheck disable=SC2046
    c++ -std=c++20 -o "$work/pc" "$work/pc.cpp" $(pkg-config --cflags --libs vkrot)
    "$work/pc"
    glsl=$(pkg-config --variable=glsldir vkrot)
    [[ -f "$glsl/vkrot/quat.glsl" ]] || fail "pkg-config's glsldir ($glsl) has no vkrot/quat.glsl"
    ;;
  subdirectory)
    # -O1 and a unity build (CMAKE_UNITY_BUILD): this compiles the library from its sources
    # again, and the consumer's checks need no speed; the batches parse the Vulkan-Hpp headers a
    # few times instead of once per source. What is checked (SONAME, the exported symbols, the
    # consumer's results) does not depend on either.
    configure_and_run "$work/consumer" -DVKROT_CONSUMER_MODE=subdirectory -DVKROT_SOURCE_DIR="$src" \
      -DBUILD_SHARED_LIBS=ON -DCMAKE_BUILD_TYPE=None -DCMAKE_CXX_FLAGS=-O1 -DCMAKE_UNITY_BUILD=ON
    lib=$(find "$work/consumer" -name 'libvkrot.so.*.*.*' | head -n 1)
    [[ -n "$lib" ]] || fail "no versioned libvkrot.so.X.Y.Z was built"
    soname=$(objdump -p "$lib" | awk '/SONAME/ {print $2}')
    [[ "$soname" == libvkrot.so.0 ]] || fail "SONAME is '$soname', not libvkrot.so.0"
    # Exported: the public API (vkrot::, not its internal namespaces); nothing of the internals.
    nm -D --defined-only -C "$lib" >"$work/exports.txt"
    grep -q 'vkrot::Engine::Engine' "$work/exports.txt" || fail "vkrot::Engine is not exported"
    grep -q 'vkrot::ref::' "$work/exports.txt" || fail "vkrot::ref is not exported"
    if grep -E 'vkrot::(gpu|engine|cpufast|service|io|pointcloud)::|hwy::| vk::' "$work/exports.txt"; then
      fail "internal symbols are exported (above)"
    fi
    echo "libvkrot.so: SONAME $soname, $(grep -c ' [TW] ' "$work/exports.txt") exported functions, no internal ones"
    ;;
  fetchcontent)
    cmake -S "$consumer" -B "$work/consumer" "${generator[@]}" -DVKROT_CONSUMER_MODE=fetchcontent \
      -DVKROT_SOURCE_DIR="$src"
    ;;
  deb)
    [[ $(id -u) == 0 ]] || fail "needs root (dpkg -i)"
    if dpkg -s vkrot >/dev/null 2>&1; then
      fail "a vkrot package is installed already; not touching it (dpkg -r vkrot first)"
    fi
    (cd "$build" && cpack -G DEB -B "$work/deb")
    deb=$(find "$work/deb" -maxdepth 1 -name 'vkrot_*_amd64.deb' | head -n 1)
    [[ -n "$deb" ]] || fail "cpack made no vkrot_<version>_amd64.deb"
    echo "== $(basename "$deb")"
    dpkg-deb --field "$deb" Package Version Architecture Depends
    dpkg-deb --contents "$deb"
    dpkg-deb --field "$deb" Depends | grep -q 'libc6' || fail "Depends lacks the shared libraries (shlibdeps)"
    trap 'dpkg -r vkrot >/dev/null 2>&1 || true' EXIT
    dpkg -i "$deb"
    dpkg -L vkrot | while read -r f; do if [[ -f "$f" ]]; then echo "$f"; fi; done >"$work/files.txt"
    vkrot devices
    # The Python package, when the .deb has it: imported by Debian's python3 from /usr (from /, so
    # never from a source tree), its Depends (numpy) satisfied.
    if grep -q 'dist-packages/vkrot/__init__.py' <<<"$(dpkg-deb --contents "$deb")"; then
      (cd / && /usr/bin/python3 -c 'import vkrot; assert vkrot.__file__.startswith("/usr/lib/"), vkrot.__file__
print("python: vkrot from", vkrot.__file__)') || fail "the package's Python module does not import"
    else
      echo "python: the package has no Python module"
    fi
    configure_and_run "$work/consumer" -DVKROT_CONSUMER_MODE=package
    dpkg -r vkrot
    trap - EXIT
    if dpkg -s vkrot 2>/dev/null | grep -q '^Status: install'; then fail "dpkg -r left vkrot installed"; fi
    left=$(while read -r f; do if [[ -e "$f" ]]; then echo "$f"; fi; done <"$work/files.txt")
    [[ -z "$left" ]] || fail "dpkg -r left files behind: $left"
    echo "dpkg -r removed all $(wc -l <"$work/files.txt") files"
    ;;
  *) fail "unknown mode" ;;
esac
echo "consumer-test ($mode): OK"
