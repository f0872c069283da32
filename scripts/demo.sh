#!/usr/bin/env bash
# The main job: builds pingpose and runs the simulated estimator demo.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$here/scripts/build.sh"
build="${PINGPOSE_BUILD_DIR:-$here/build}"
exec "$build/onboard/tools/pingpose-sequence-demo" "$@"
