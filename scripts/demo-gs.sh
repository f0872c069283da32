#!/usr/bin/env bash
# The ground-station demo: the agent flies the simulator in real time and pingpose-gs is
# connected to it. Without a display the GUI runs under Xvfb (xvfb-run) or, with
# --screenshot, offscreen and saves a PNG of a simulated hover.
#
#   scripts/demo-gs.sh [--build DIR] [--port P] [--screenshot FILE [--after S] [--size WxH]]
#
# --screenshot: arms, takes off (with pingpose-ctl), waits S seconds (default 25) of flight
# and saves the window as FILE, then stops everything (used for docs/img/groundstation.png);
# --size sets the window size (default 1600x1000; docs/img/groundstation-1280x720.png and
# -1920x1080.png are made with it).
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
build="$root/build"
port=14650
shot=""
after=25
size=1600x1000
while [[ $# -gt 0 ]]; do
  case "$1" in
    --build) build="$2"; shift 2 ;;
    --port) port="$2"; shift 2 ;;
    --screenshot) shot="$2"; shift 2 ;;
    --after) after="$2"; shift 2 ;;
    --size) size="$2"; shift 2 ;;
    *) echo "usage: $0 [--build DIR] [--port P] [--screenshot FILE [--after S] [--size WxH]]" >&2; exit 2 ;;
  esac
done
agent="$build/onboard/agent/pingpose-agent"
ctl="$build/groundstation/ctl/pingpose-ctl"
gs="$build/groundstation/app/pingpose-gs"
for b in "$agent" "$ctl" "$gs"; do
  [[ -x "$b" ]] || { echo "missing $b: cmake --build $build --target pingpose-agent pingpose-ctl pingpose-gs" >&2; exit 2; }
done
work="$(mktemp -d)"
key="$work/link.key"
cleanup() {
  [[ -n "${agent_pid:-}" ]] && kill "$agent_pid" 2>/dev/null || true
  wait 2>/dev/null || true
  rm -rf "$work"
}
trap cleanup EXIT
"$agent" --sim --realtime --listen "127.0.0.1:$port" --key "$key" > "$work/agent.log" 2>&1 &
agent_pid=$!
for _ in $(seq 50); do [[ -f "$key" ]] && break; sleep 0.1; done

if [[ -n "$shot" ]]; then
  # Offscreen needs no X server; the GUI saves the PNG and quits by itself.
  QT_QPA_PLATFORM=offscreen "$gs" --connect "127.0.0.1:$port" --key "$key" \
    --screenshot "$shot" --screenshot-after "$after" --window-size "$size" &
  gs_pid=$!
  sleep 3
  "$ctl" --agent "127.0.0.1:$port" --key "$key" arm
  "$ctl" --agent "127.0.0.1:$port" --key "$key" take-off 0.8
  # A height step after the climb, so the step-response readout has something to show.
  sleep 8
  "$ctl" --agent "127.0.0.1:$port" --key "$key" setpoint 1.6 0.0 0.95 180
  wait "$gs_pid"
  echo "saved $shot"
  exit 0
fi

echo "agent on 127.0.0.1:$port (log $work/agent.log); arm and take off from the window"
if [[ -z "${DISPLAY:-}" && -z "${WAYLAND_DISPLAY:-}" ]]; then
  if command -v xvfb-run > /dev/null; then
    echo "no display: running under Xvfb (view it with a VNC server on the Xvfb display, or use --screenshot FILE)"
    xvfb-run -a -s "-screen 0 1600x1000x24" "$gs" --connect "127.0.0.1:$port" --key "$key"
  else
    echo "no display and no xvfb-run: use --screenshot FILE to get a picture" >&2
    exit 2
  fi
else
  "$gs" --connect "127.0.0.1:$port" --key "$key"
fi
