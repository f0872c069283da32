#!/usr/bin/env bash
# Real-time timing of the agent with and without a CPU load, with and without agent.realtime,
# with the simulated vehicle and with a simulated PX4 over MAVLink/UDP (docs/realtime.md).
#
# Each run: pingpose-agent --scenario paper-hover --realtime --flights 1 --hover $HOVER
# (about 30 s; the MAVLink hand-over adds about 2 s). The load: stress-ng --cpu $(nproc)
# --cpu-method matrixprod, one busy worker per CPU at normal priority, started 1 s before the
# agent and stopped after it (a compiler on every core looks much the same to the scheduler),
# for at most 40 s: a run that falls more than 9 s behind the wall clock ends unloaded.
# Prints per run and a table of medians over the runs of each case.
#
# Usage: scripts/bench-realtime.sh [--runs N] [--hover S] [--out DIR] [--cases LIST]
#   --runs N     runs per case (default 3)
#   --hover S    hover seconds per flight (default 20)
#   --out DIR    reports and logs (default $BUILD/bench-realtime)
#   --cases LIST comma-separated subset of: sim,sim-rt,sim-load,sim-load-rt,mavlink,
#                mavlink-rt,mavlink-load,mavlink-load-rt (default all)
#   --summary    no runs: the table from the reports already in --out
# Environment: PINGPOSE_BUILD_DIR (default build), PINGPOSE_RT_SETTINGS (the agent.realtime
# overrides of the -rt cases; default priority 50 and locked memory).
# SCHED_FIFO and mlockall need root or the grants in docs/realtime.md; without them the -rt
# cases print the agent's fallback lines and measure normal scheduling.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${PINGPOSE_BUILD_DIR:-$here/build}"
agent="$build/onboard/agent/pingpose-agent"
runs=3
hover=20
out="$build/bench-realtime"
all_cases="sim,sim-rt,sim-load,sim-load-rt,mavlink,mavlink-rt,mavlink-load,mavlink-load-rt"
cases="$all_cases"
summary=0
while [ $# -gt 0 ]; do
  case "$1" in
    --runs) runs="$2"; shift 2 ;;
    --hover) hover="$2"; shift 2 ;;
    --out) out="$2"; shift 2 ;;
    --cases) cases="$2"; shift 2 ;;
    --summary) summary=1; shift ;;
    *) echo "bench-realtime: unknown option $1" >&2; exit 2 ;;
  esac
done
IFS=',' read -r -a case_list <<< "$cases"
for c in "${case_list[@]}"; do
  [[ ",$all_cases," == *",$c,"* ]] || { echo "bench-realtime: unknown case $c (one of $all_cases)" >&2; exit 2; }
done
[ -x "$agent" ] || { echo "bench-realtime: $agent not built (cmake --build $build --target pingpose-agent)" >&2; exit 2; }
command -v stress-ng > /dev/null || { echo "bench-realtime: stress-ng missing (scripts/install-deps.sh)" >&2; exit 2; }
read -r -a rt_settings <<< "${PINGPOSE_RT_SETTINGS:---set agent.realtime.priority=50 --set agent.realtime.lock_memory=true}"
mavlink=(--set vehicle=mavlink --set vehicle.mavlink.url=udp-listen:127.0.0.1:0 --set sim.autopilot.type=px4)
mkdir -p "$out"

stress_pid=""
stop_load() {
  if [ -n "$stress_pid" ]; then
    kill "$stress_pid" 2> /dev/null || true
    wait "$stress_pid" 2> /dev/null || true
    stress_pid=""
  fi
}
trap stop_load EXIT

echo "bench-realtime: $(nproc) CPUs, $(uname -r), $runs run(s) per case, hover $hover s, reports in $out"
for c in "${case_list[@]}"; do
  [ "$summary" = 1 ] && break
  args=(--scenario paper-hover --realtime --flights 1 --hover "$hover")
  case "$c" in mavlink*) args+=("${mavlink[@]}") ;; esac
  case "$c" in *-rt) args+=("${rt_settings[@]}") ;; esac
  for ((i = 1; i <= runs; i++)); do
    report="$out/$c-$i.json"
    load_before="$(cut -d' ' -f1 /proc/loadavg)"
    case "$c" in
      *load*)
        # At most 40 s (a shared machine): a run that falls behind finishes without it.
        stress-ng --cpu "$(nproc)" --cpu-method matrixprod --timeout 40s --quiet &
        stress_pid=$!
        sleep 1
        ;;
    esac
    rc=0
    steal_before="$(awk '/^cpu /{print $9}' /proc/stat)"
    "$agent" "${args[@]}" --report "$report" > "$out/$c-$i.log" 2>&1 || rc=$?
    # Time the hypervisor ran something else on this VM's CPUs, in USER_HZ ticks (10 ms).
    steal=$(($(awk '/^cpu /{print $9}' /proc/stat) - steal_before))
    if [ -n "$stress_pid" ]; then
      stop_load
      sleep 5  # the machine is shared: a pause between loads
    fi
    grep -h "agent.realtime" "$out/$c-$i.log" >&2 || true
    python3 - "$report" "$c" "$i" "$load_before" "$rc" "$steal" <<'EOF'
import json, sys
path, case, run, load, rc, steal = sys.argv[1:]
def full_hover(r):  # landed by command after the whole hover (not by a failsafe)
    return all(any(e.endswith("land accepted") for e in f["events"]) for f in r["flights"])
r = json.load(open(path))
t = r["timing_us"]
print(f"  {case} #{run}: latency p99 {t['frame_to_command_latency']['p99']:.0f} us, jitter p99 "
      f"{t['loop_period_jitter']['p99']:.0f} us, worst tick {t['tick_lateness']['max'] / 1000:.1f} ms late, "
      f"{r['ticks_late_over_one_frame']} ticks >= 1 frame late; "
      f"{'full hover' if full_hover(r) else 'hover CUT SHORT'}; load before {load}; "
      f"steal {int(steal) * 10} ms; exit {rc}")
EOF
  done
done

python3 - "$out" "$runs" "${case_list[@]}" <<'EOF'
import json, statistics, sys
out, runs, cases = sys.argv[1], int(sys.argv[2]), sys.argv[3:]
def reports(case):
    return [json.load(open(f"{out}/{case}-{i}.json")) for i in range(1, runs + 1)]
def full_hover(r):  # landed by command after the whole hover (not by a failsafe)
    return all(any(e.endswith("land accepted") for e in f["events"]) for f in r["flights"])
def med(rs, f):
    return statistics.median(f(r) for r in rs)
rows = {}
for c in cases:
    rs = reports(c)
    t = lambda r: r["timing_us"]
    rows[c] = dict(
        lat50=med(rs, lambda r: t(r)["frame_to_command_latency"]["median"]),
        lat99=med(rs, lambda r: t(r)["frame_to_command_latency"]["p99"]),
        jit99=med(rs, lambda r: t(r)["loop_period_jitter"]["p99"]),
        late99=med(rs, lambda r: t(r)["tick_lateness"]["p99"]),
        latemax=med(rs, lambda r: t(r)["tick_lateness"]["max"]),
        worst=max(t(r)["tick_lateness"]["max"] for r in rs),
        missed=sum(r["ticks_late_over_one_frame"] for r in rs),
        ok=sum(full_hover(r) for r in rs))
print(f"\nMedians over {runs} run(s) per case (us unless noted); 'worst' is the worst of all runs.\n")
print("| case | latency median | latency p99 | jitter p99 | tick lateness p99 | worst tick late (median / worst, ms) | ticks >= 1 frame late (all runs) | MAVLink - sim latency p99 | full hover |")
print("|---|---|---|---|---|---|---|---|---|")
for c in cases:
    x = rows[c]
    diff = ""
    if c.startswith("mavlink"):
        s = "sim" + c[len("mavlink"):]
        if s in rows:
            diff = f"{x['lat99'] - rows[s]['lat99']:+.0f}"
    print(f"| {c} | {x['lat50']:.0f} | {x['lat99']:.0f} | {x['jit99']:.0f} | {x['late99']:.0f} | "
          f"{x['latemax'] / 1000:.1f} / {x['worst'] / 1000:.1f} | {x['missed']} | {diff} | {x['ok']}/{runs} |")
EOF
