#!/usr/bin/env bash
# The test command: installs dependencies, builds with warnings as errors, checks formatting,
# and runs the whole ctest suite. Exit status is non-zero on any failure.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$here"
bash scripts/build.sh -DPINGPOSE_WERROR=ON -DPINGPOSE_BUILD_TESTS=ON
bash scripts/check-format.sh
build="${PINGPOSE_BUILD_DIR:-$here/build}"
export QT_QPA_PLATFORM=offscreen
ctest --test-dir "$build" --output-on-failure -j"$(nproc)" --timeout 900
