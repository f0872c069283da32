#!/usr/bin/env bash
# Installs dependencies (if missing), configures and builds pingpose in build/ (Release).
# Usage: scripts/build.sh [extra cmake -D options]
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$here/scripts/install-deps.sh"
export CCACHE_DIR="${CCACHE_DIR:-$HOME/.cache/pingpose-ccache}"
export CCACHE_MAXSIZE="${CCACHE_MAXSIZE:-6G}"
# Paths relative to the checkout, so a fresh clone in another folder (CI) hits the cache.
export CCACHE_BASEDIR="${CCACHE_BASEDIR:-$here}"
build="${PINGPOSE_BUILD_DIR:-$here/build}"
cmake -S "$here" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release "$@" >/dev/null
cmake --build "$build" -j"$(nproc)"
