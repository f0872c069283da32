#!/usr/bin/env bash
# The benchmark set of ordinary images (docs/benchmarks.md, "Real photographs"): the pattern in
# front of opencv-doc's photographs under a real camera's conditions, and photographs without
# it. Prints three tables: the estimator as configured by default; without the detector's
# region limit; and, for the conditions whose colours differ from the renderer's, after a
# per-condition colour calibration (pingpose-calibrate-colour on 5 frames of another seed).
# Usage: bash scripts/bench-photos.sh [OUT_DIR]   (FRAMES=200 SEED=1 BUILD=build by default;
# PARTS=default,no-limit,calibrated chooses the tables, e.g. one per process on a busy machine;
# CALIBRATE="COND..." the conditions of the third)
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$here"
build="${BUILD:-build}"
frames="${FRAMES:-200}"
seed="${SEED:-1}"
parts=",${PARTS:-default,no-limit,calibrated},"
out="${1:-$build/bench-photos}"
bin="$build/onboard/tools"
for t in pingpose-benchset pingpose-calibrate-colour; do
  if [ ! -x "$bin/$t" ]; then
    echo "bench-photos: $bin/$t missing: cmake --build $build --target $t" >&2
    exit 2
  fi
done
mkdir -p "$out"

if [[ $parts == *,default,* ]]; then
  echo "## Default configuration"
  "$bin/pingpose-benchset" --seed "$seed" --frames "$frames" 2> "$out/default.err" |
    tee "$out/default.md"
  echo
fi
if [[ $parts == *,no-limit,* ]]; then
  echo "## No region limit (estimator.detector.max_regions=100000)"
  "$bin/pingpose-benchset" --seed "$seed" --frames "$frames" \
    --set estimator.detector.max_regions=100000 2> "$out/no-limit.err" | tee "$out/no-limit.md"
  echo
fi
[[ $parts == *,calibrated,* ]] || exit 0
echo "## After a colour calibration per condition"
echo
first=1
for c in ${CALIBRATE:-raw-rggb raw-bggr raw-grbg raw-gbrg debayered phone-jpeg wb-warm wb-cool under over}; do
  dir="$out/calib-$c"
  rm -rf "$dir" "$dir.yaml" "$dir.log"
  "$bin/pingpose-benchset" --seed $((seed + 1000)) --frames 5 --conditions "$c" --write "$dir" \
    > /dev/null 2>&1
  bayer=()
  case "$c" in raw-*) bayer=(--bayer "${c#raw-}") ;; esac
  if ! "$bin/pingpose-calibrate-colour" "${bayer[@]}" --out "$dir.yaml" --overlay "$dir/overlay" \
    "$dir/$c"/*.png > "$dir.log" 2>&1; then
    echo "bench-photos: $c: calibration: $(tail -1 "$dir.log")" >&2
    [ -f "$dir.yaml" ] || continue
  fi
  grep '^fitted' "$dir.log" | sed "s/^/$c: /" >&2 || true
  if [ $first -eq 1 ]; then
    "$bin/pingpose-benchset" --seed "$seed" --frames "$frames" --conditions "$c" \
      --config "$dir.yaml" 2>> "$out/calibrated.err" | tail -n +3 | tee "$out/calibrated.md"
    first=0
  else
    "$bin/pingpose-benchset" --seed "$seed" --frames "$frames" --conditions "$c" \
      --config "$dir.yaml" 2>> "$out/calibrated.err" | tail -n 1 | tee -a "$out/calibrated.md"
  fi
done
