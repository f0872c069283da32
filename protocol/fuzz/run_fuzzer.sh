#!/bin/sh
# Builds a libFuzzer target with clang++ (-fsanitize=fuzzer,address,undefined) and runs it
# for a bounded number of inputs on a seed corpus of valid inputs the target writes itself.
# usage: [PINGPOSE_FUZZ_SECONDS=30] run_fuzzer.sh SOURCE_ROOT OUT_DIR [RUNS] [TARGET]
#   TARGET: decode (the link's datagram decoder, default) or mavlink_parser (the MAVLink parser)
set -eu
src=$1
out=$2
runs=${3:-20000}
target=${4:-decode}
cxx=${CLANGXX:-clang++}
case "$target" in
  decode)
    sources="$src/protocol/fuzz/decode_fuzzer.cpp $src/protocol/src/codec.cpp $src/protocol/src/auth.cpp
      $src/protocol/src/messages.cpp $src/protocol/src/fragment.cpp"
    headers="$src/protocol/include $src/common/include"
    libs="libsodium"
    max_len=1300 ;;
  mavlink_parser)
    sources="$src/protocol/mavlink/fuzz/parser_fuzzer.cpp $src/protocol/mavlink/src/codec.cpp"
    headers="$src/protocol/mavlink/include"
    libs="libcrypto"
    max_len=2048 ;;
  *)
    echo "run_fuzzer: unknown target '$target' (decode, mavlink_parser)" >&2
    exit 2 ;;
esac
if ! command -v "$cxx" >/dev/null 2>&1; then
  echo "run_fuzzer: $cxx not found (Debian: apt-get install clang)" >&2
  exit 1
fi
mkdir -p "$out/corpus"
bin="$out/${target}_fuzzer"
stale=1
if [ -x "$bin" ] && [ -z "$(find $sources $headers -newer "$bin" 2>/dev/null)" ]; then
  stale=0
fi
includes=""
for h in $headers; do includes="$includes -I$h"; done
if [ "$stale" = 1 ] && ! "$cxx" -std=c++20 -O1 -g -fsanitize=fuzzer,address,undefined \
    -fno-sanitize-recover=undefined \
    $includes \
    $sources \
    $(pkg-config --cflags --libs $libs) -o "$bin"; then
  echo "run_fuzzer: build failed (libFuzzer runtime: apt-get install libclang-rt-14-dev)" >&2
  exit 1
fi
PINGPOSE_FUZZ_WRITE_SEEDS="$out/corpus" "$bin" \
  -runs="$runs" -max_total_time="${PINGPOSE_FUZZ_SECONDS:-30}" -max_len="$max_len" -seed=1 \
  -artifact_prefix="$out/" "$out/corpus"
echo "run_fuzzer: $target, $runs inputs, no crash"
