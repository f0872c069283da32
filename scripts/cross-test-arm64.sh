#!/usr/bin/env bash
# Cross-builds the onboard part of pingpose (every module but the Qt ground station) for
# aarch64 and runs its tests under qemu-user. Exit status is non-zero on any failure.
#
# Usage: scripts/cross-test-arm64.sh [extra ctest arguments, e.g. -R Detector]
# Environment:
#   PINGPOSE_ARM64_BUILD_DIR  build tree (default build-arm64 in the checkout)
#   PINGPOSE_ARM64_SYSROOT    arm64 sysroot (default $HOME/.cache/pingpose-arm64-sysroot)
#   PINGPOSE_ARM64_EXCLUDE    ctest -E pattern of tests not run (default below)
#
# Idempotent like install-deps.sh: host packages already present are skipped, and the sysroot
# is made again only when its package list below changes.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$here"

SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi

# The host's tools: the cross compiler, qemu-user, and mmdebstrap for the sysroot.
HOST_PACKAGES=(crossbuild-essential-arm64 qemu-user mmdebstrap cmake ninja-build ccache)
missing=()
for p in "${HOST_PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "cross-test-arm64: installing ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

# The arm64 -dev packages, extracted (not installed) into a sysroot of their own: Debian 12's
# libyaml-cpp-dev and libgdal32 (a dependency of libopencv-imgcodecs406) are not
# Multi-Arch: same, so their arm64 builds cannot sit beside the host's amd64 ones.
# libopencv-dev because it alone ships OpenCV's CMake package files.
SYSROOT_PACKAGES=(
  libc6-dev libstdc++-12-dev
  libopencv-dev libyaml-cpp-dev libeigen3-dev libboost-dev
  libsodium-dev libzstd-dev libgtest-dev libgmock-dev libhwy-dev
)
sysroot="${PINGPOSE_ARM64_SYSROOT:-$HOME/.cache/pingpose-arm64-sysroot}"
stamp="$sysroot/.pingpose-packages"
if [ "$(cat "$stamp" 2>/dev/null)" != "${SYSROOT_PACKAGES[*]}" ]; then
  echo "cross-test-arm64: making the arm64 sysroot in $sysroot"
  # The host's own apt sources, so the sysroot comes from the same archive as the host.
  sources=$(mktemp)
  trap 'rm -f "$sources"' EXIT
  if compgen -G "/etc/apt/sources.list.d/*.sources" > /dev/null; then
    cat /etc/apt/sources.list.d/*.sources > "$sources"
  else
    grep -h '^deb ' /etc/apt/sources.list > "$sources"
  fi
  $SUDO rm -rf "$sysroot.new"
  mkdir -p "$(dirname "$sysroot")"
  $SUDO mmdebstrap --variant=extract --arch=arm64 --skip=check/qemu \
    --include="$(IFS=,; echo "${SYSROOT_PACKAGES[*]}")" \
    --dpkgopt='path-exclude=/usr/share/doc/*' --dpkgopt='path-exclude=/usr/share/man/*' \
    --dpkgopt='path-exclude=/usr/share/locale/*' \
    bookworm "$sysroot.new" - < "$sources"
  # No device nodes or /tmp of its own: qemu-user -L would take them for the host's.
  $SUDO rm -rf "$sysroot.new/dev" "$sysroot.new/tmp"
  # Absolute symlinks (libm.so -> /lib/aarch64-linux-gnu/libm.so.6) would point into the
  # host: make them relative, within the sysroot.
  $SUDO find "$sysroot.new" -type l -lname '/*' -print0 |
    while IFS= read -r -d '' link; do
      target="$sysroot.new$(readlink "$link")"
      $SUDO ln -sfn "$(realpath -s -m --relative-to="$(dirname "$link")" "$target")" "$link"
    done
  # What update-alternatives would have made (extracted packages run no maintainer scripts):
  # the reference BLAS and LAPACK that libopencv-core links.
  for lib in blas lapack; do
    $SUDO ln -sfn "$lib/lib$lib.so.3" "$sysroot.new/usr/lib/aarch64-linux-gnu/lib$lib.so.3"
  done
  $SUDO rm -rf "$sysroot"
  $SUDO mv "$sysroot.new" "$sysroot"
  echo "${SYSROOT_PACKAGES[*]}" | $SUDO tee "$stamp" > /dev/null
fi

export CCACHE_DIR="${CCACHE_DIR:-$HOME/.cache/pingpose-ccache}"
export CCACHE_MAXSIZE="${CCACHE_MAXSIZE:-6G}"
export CCACHE_BASEDIR="${CCACHE_BASEDIR:-$here}"
build="${PINGPOSE_ARM64_BUILD_DIR:-$here/build-arm64}"
cmake -S "$here" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_TOOLCHAIN_FILE="$here/cmake/toolchains/aarch64-linux-gnu.cmake" \
  -DPINGPOSE_ARM64_SYSROOT="$sysroot" -DPINGPOSE_WERROR=ON -DPINGPOSE_BUILD_TESTS=ON \
  -DPINGPOSE_BUILD_BENCHMARKS=OFF -DPINGPOSE_SKIP_MODULES="groundstation" > /dev/null
cmake --build "$build" -j"$(nproc)"

# Not run here by default (PINGPOSE_ARM64_EXCLUDE= runs everything):
# - the decoder fuzzer: it builds and runs a host (x86-64) binary, nothing of the arm64 build;
# - Envelope.CheckMoveIsCheapEnough...: it bounds native speed, which emulation is not;
# - the closed-loop flights (simulated agent with the renderer: ClosedLoop, EnvelopeFlight,
#   LinkEndToEnd, LinkSafety, ScriptedFlight, ReplayAcrossRestart, OnboardLog): the renderer
#   runs about 100 times slower under qemu-user, so each exceeds its 600 s timeout (8-70 s
#   natively), and the real-time ones cannot keep their pace.
exclude="${PINGPOSE_ARM64_EXCLUDE-^(protocol_decode_fuzzer|Envelope\.CheckMoveIsCheapEnoughForACommandHandler|(ClosedLoop|EnvelopeFlight|LinkEndToEnd|LinkSafety|ScriptedFlight|ReplayAcrossRestart|OnboardLog)\..*)$}"
ctest --test-dir "$build" --output-on-failure -j"$(nproc)" --timeout 900 ${exclude:+-E "$exclude"} "$@"
