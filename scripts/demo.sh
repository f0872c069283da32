#!/usr/bin/env bash
# The main job: builds pingpose, then flies the simulator in real time with the agent and the
# Qt ground station connected to it.
#  - With a display: the ground-station window opens; arm, take off, tune and land from it.
#  - Without one (a server, CI): a scripted flight (arm, take-off, a height step) is flown
#    through pingpose-ctl while the window runs offscreen, and a screenshot of it is saved to
#    build/demo-groundstation.png (look at it with any image viewer).
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$here/scripts/build.sh"
build="${PINGPOSE_BUILD_DIR:-$here/build}"
if [[ -n "${DISPLAY:-}" || -n "${WAYLAND_DISPLAY:-}" ]]; then
  exec bash "$here/scripts/demo-gs.sh" --build "$build" "$@"
fi
echo "demo: no display; flying a scripted simulated flight with the ground station offscreen"
bash "$here/scripts/demo-gs.sh" --build "$build" --screenshot "$build/demo-groundstation.png" --after 25 "$@"
echo "demo: the ground station during the flight: $build/demo-groundstation.png"
