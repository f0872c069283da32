#!/usr/bin/env bash
# Installs pingpose's build and test dependencies from Debian 12 packages.
# Idempotent: packages already present are skipped, and apt is not touched at all
# when everything is installed.
set -euo pipefail

PACKAGES=(
  build-essential cmake ninja-build ccache pkg-config git clang clang-format
  # opencv-doc: OpenCV's samples, and the photographs of pingpose-benchset (tests too)
  libopencv-dev libopencv-contrib-dev opencv-doc libeigen3-dev libboost-dev libyaml-cpp-dev
  qt6-base-dev libqcustomplot-dev libgl-dev
  libgtest-dev libgmock-dev libbenchmark-dev libapriltag-dev libsodium-dev libssl-dev libzstd-dev
  libclang-rt-14-dev libhwy-dev
  xvfb xauth
  stress-ng  # the CPU load of scripts/bench-realtime.sh
  gstreamer1.0-plugins-base  # videotestsrc, rawvideoparse, appsink: the GStreamer camera tests
)

# Node.js and npm run the MCAP conformance check; a machine may already have them from
# another packager (whose nodejs bundles npm and conflicts with Debian's npm package).
if ! command -v node > /dev/null || ! command -v npm > /dev/null; then
  PACKAGES+=(nodejs npm)
fi

missing=()
for p in "${PACKAGES[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#PACKAGES[@]} packages present"
  exit 0
fi

echo "install-deps: installing ${missing[*]}"
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
