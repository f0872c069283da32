#!/usr/bin/env bash
# Builds Release and runs the estimator benchmarks and the accuracy sweep; prints a markdown
# report (medians over repetitions, ratios against baselines measured in the same run).
# Usage: scripts/bench.sh [OUT.md]   (default: build/benchmarks.md)
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bash "$here/scripts/build.sh" -DPINGPOSE_BUILD_BENCHMARKS=ON
build="${PINGPOSE_BUILD_DIR:-$here/build}"
out="${1:-$build/benchmarks.md}"
# Repetitions of all benchmarks run interleaved in random order, so the drift of this shared
# machine hits the baselines and ours alike.
reps="${PINGPOSE_BENCH_REPETITIONS:-7}"
"$build/bench/pingpose-bench-estimator" --benchmark_repetitions="$reps" \
  --benchmark_min_time=0.2 --benchmark_enable_random_interleaving=true --benchmark_out="$build/bench-estimator.json" --benchmark_out_format=json >/dev/null
{
  python3 "$here/scripts/bench_report.py" "$build/bench-estimator.json"
  echo
  echo "## Accuracy over the operating range (rendered VGA, nominal noise)"
  echo
  "$build/onboard/tools/pingpose-accuracy" --frames "${PINGPOSE_ACCURACY_FRAMES:-1000}"
} | tee "$out"
