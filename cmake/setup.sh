#!/usr/bin/env bash
# Sets partix up on Debian 12 and runs it.
#   bash cmake/setup.sh run SCENE [partix run options]   build, then run a scene
#   bash cmake/setup.sh test                             build, then the whole test suite
# Installs missing Debian packages (as root, or through sudo), configures
# and builds Release in build/. PARTIX_SANITIZE=address,undefined (or
# thread) builds that configuration in build-<name>/ instead.
# PARTIX_COMPILER=clang builds with clang++ in build-clang/ (or
# build-clang-<name>/). CI=true turns warnings into errors.
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(build-essential cmake ninja-build pkg-config libtbb-dev libeigen3-dev libnanoflann-dev
          libbenchmark-dev libgtest-dev libtomlplusplus-dev libcli11-dev doxygen librandom123-dev
          libhdf5-dev libpng-dev libpugixml-dev python3-h5py python3-numpy python3-yt python3-matplotlib
          python3-dev pybind11-dev python3-pytest libopenmpi-dev openmpi-bin)
# gcc leaves the compiler to CMake (CXX, else c++), as before.
compiler="${PARTIX_COMPILER:-gcc}"
compiler_args=()
case "$compiler" in
  gcc) prefix=build ;;
  clang) prefix=build-clang compiler_args=(-DCMAKE_CXX_COMPILER=clang++) packages+=(clang) ;;
  *) echo "partix setup: PARTIX_COMPILER must be gcc or clang, not '$compiler'" >&2; exit 64 ;;
esac
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  sudo=""
  [ "$(id -u)" -eq 0 ] || sudo="sudo"
  echo "partix setup: installing ${missing[*]}"
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

sanitize="${PARTIX_SANITIZE:-}"
build=$prefix
build_type=Release
if [ -n "$sanitize" ]; then
  build="$prefix-${sanitize//,/-}"
  build_type=RelWithDebInfo
fi
werror=OFF
[ "${CI:-}" = "true" ] && werror=ON
# ThreadSanitizer needs an instrumented oneTBB (Debian's own source, built
# once into the build folder): see cmake/tbb_tsan.sh.
tbb_args=()
if [ "$sanitize" = "thread" ]; then
  bash cmake/tbb_tsan.sh "$PWD/$build/tbb-tsan"
  tbb_args=(-DTBB_DIR="$PWD/$build/tbb-tsan/lib/cmake/TBB")
fi
cmake -S . -B "$build" -G Ninja "${compiler_args[@]}" "${tbb_args[@]}" -DCMAKE_BUILD_TYPE="$build_type" \
  -DPARTIX_WERROR="$werror" -DPARTIX_SANITIZE="$sanitize" >/dev/null
cmake --build "$build" -j2

mode="${1:-}"
[ $# -gt 0 ] && shift
case "$mode" in
  run) exec "$build/bin/partix" run "$@" ;;
  test) exec ctest --test-dir "$build" -j2 --output-on-failure ;;
  "") ;;
  *) echo "usage: bash cmake/setup.sh [run SCENE [options] | test]" >&2; exit 64 ;;
esac
