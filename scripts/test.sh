#!/usr/bin/env bash
# The test command: installs dependencies, builds with warnings as errors, checks formatting,
# and runs the whole ctest suite; then builds the Qt-free libraries, tools and their tests
# again with AddressSanitizer and UndefinedBehaviorSanitizer and runs those tests.
# Exit status is non-zero on any failure.
#   PINGPOSE_BUILD_DIR       the Release tree (default build/)
#   PINGPOSE_ASAN_BUILD_DIR  the sanitizer tree (default build-asan/)
#   PINGPOSE_SANITIZER_TESTS=0 skips the sanitizer tree (a quicker local run; CI runs it)
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$here"
bash scripts/build.sh -DPINGPOSE_WERROR=ON -DPINGPOSE_BUILD_TESTS=ON
bash scripts/check-format.sh
build="${PINGPOSE_BUILD_DIR:-$here/build}"
export QT_QPA_PLATFORM=offscreen
ctest --test-dir "$build" --output-on-failure -j"$(nproc)" --timeout 900

if [ "${PINGPOSE_SANITIZER_TESTS:-1}" = 0 ]; then
  exit 0
fi
# Debug, so assertions (assert, Eigen's) are on, at -O1: at -O0 the closed-loop and envelope
# tests run several times longer under ASan. No ground station (Qt) and no benchmarks.
asan="${PINGPOSE_ASAN_BUILD_DIR:-$here/build-asan}"
PINGPOSE_BUILD_DIR="$asan" bash scripts/build.sh -DCMAKE_BUILD_TYPE=Debug \
  "-DCMAKE_CXX_FLAGS_DEBUG=-g -O1" -DPINGPOSE_SANITIZE=ON -DPINGPOSE_WERROR=ON \
  -DPINGPOSE_BUILD_TESTS=ON -DPINGPOSE_BUILD_BENCHMARKS=OFF -DPINGPOSE_SKIP_MODULES=groundstation
# Left out (ctest -E), so that the stage fits CI's time:
# - protocol_decode_fuzzer, mavlink_parser_fuzzer: build their own clang++
#   -fsanitize=fuzzer,address,undefined binaries, which the Release tree's run already ran;
#   mavlink_emulator_selftest: node only, run by the Release tree;
# - Envelope.CheckMoveIsCheapEnoughForACommandHandler: a speed bound, meaningless under ASan;
# - the long simulated flights and sweeps, 10-20x slower under ASan (minutes each): the
#   ClosedLoop scenarios but the lockstep one, EnvelopeFlight, LinkEndToEnd, LinkSafety,
#   ScriptedFlight, Envelope.VisibleFlightVolume..., Rendered.MovingHoverFrames...,
#   ClosedLoopMavlink and the MavlinkVehicleLink tests that fly; the same code runs in the
#   shorter tests kept here (the MAVLink refusals);
# - OnboardLog.SurvivesKillNine..., ReplayAcrossRestart... and MavlinkEmulator: wall-clock
#   bounds on a real-time agent, which under ASan runs slower than real time.
# Leak checking is on (ASan's default on Linux); UB already aborts (-fno-sanitize-recover).
export UBSAN_OPTIONS="print_stacktrace=1"
excluded='^(protocol_decode_fuzzer|Envelope\.CheckMoveIsCheapEnoughForACommandHandler'
excluded+='|Envelope\.VisibleFlightVolumeFixedYawVersusYawTowardsThePattern'
excluded+='|Rendered\.MovingHoverFramesAlwaysGiveFourMarkers'
excluded+='|ClosedLoop\.(ShortPaperHover|PatternLoss|LinkLoss|ManualFlight|SimulatedFlight).*'
excluded+='|OnboardLog\.SurvivesKillNineLosingAtMostTheLastSecond'
excluded+='|ReplayAcrossRestart\.ACapturedArmFromTheLastRunIsRefused'
excluded+='|mavlink_parser_fuzzer|mavlink_emulator_selftest'
excluded+='|MavlinkVehicleLink\.(Px4HandOver|ArduPilot|PilotTakeOver|HeartbeatLoss|EmergencyStop|PoseLoss|LostCommands).*'
excluded+='|MavlinkVehicleLink\.(SignedLink|GarbageFlood).*'
excluded+='|(EnvelopeFlight|LinkEndToEnd|LinkSafety|ScriptedFlight|ClosedLoopMavlink|MavlinkEmulator)\..*)$'
ctest --test-dir "$asan" --output-on-failure -j"$(nproc)" --timeout 900 -E "$excluded"
