#!/bin/sh
# Builds the decoder fuzzer with clang++ (-fsanitize=fuzzer,address,undefined) and runs it
# for a bounded number of inputs on a seed corpus of valid datagrams.
# usage: run_fuzzer.sh SOURCE_ROOT OUT_DIR [RUNS]
set -eu
src=$1
out=$2
runs=${3:-20000}
cxx=${CLANGXX:-clang++}
if ! command -v "$cxx" >/dev/null 2>&1; then
  echo "run_fuzzer: $cxx not found (Debian: apt-get install clang)" >&2
  exit 1
fi
mkdir -p "$out/corpus"
sources="$src/protocol/fuzz/decode_fuzzer.cpp $src/protocol/src/codec.cpp $src/protocol/src/auth.cpp
  $src/protocol/src/messages.cpp $src/protocol/src/fragment.cpp"
stale=1
if [ -x "$out/decode_fuzzer" ] &&
   [ -z "$(find $sources "$src/protocol/include" "$src/common/include" -newer "$out/decode_fuzzer" 2>/dev/null)" ]; then
  stale=0
fi
if [ "$stale" = 1 ] && ! "$cxx" -std=c++20 -O1 -g -fsanitize=fuzzer,address,undefined \
    -fno-sanitize-recover=undefined \
    -I"$src/protocol/include" -I"$src/common/include" \
    $sources \
    $(pkg-config --cflags --libs libsodium) -o "$out/decode_fuzzer"; then
  echo "run_fuzzer: build failed (libFuzzer runtime: apt-get install libclang-rt-14-dev)" >&2
  exit 1
fi
PINGPOSE_FUZZ_WRITE_SEEDS="$out/corpus" "$out/decode_fuzzer" \
  -runs="$runs" -max_total_time=30 -max_len=1300 -seed=1 \
  -artifact_prefix="$out/" "$out/corpus"
echo "run_fuzzer: $runs inputs, no crash"
