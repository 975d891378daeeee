#!/usr/bin/env bash
# Builds the frame-decoder fuzz target with clang's libFuzzer (+ AddressSanitizer and
# UndefinedBehaviorSanitizer) and runs it for SECONDS (default 20) from a seed corpus of valid
# frames. A longer run: tests/fuzz/run_fuzz.sh 3600
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
top=$(cd "$here/../.." && pwd)
seconds=${1:-20}
work=${FUZZ_WORK:-$top/build/fuzz}
mkdir -p "$work/corpus"
clang++-14 -std=c++20 -O1 -g -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined \
  -I"$top/comm/src" -I"$top/comm/include" -I"$top/core/include" -I"$top/agent/include" "$here/fuzz_frame_decoder.cpp" "$top/comm/src/frame_codec.cpp" -o "$work/fuzz_frame_decoder"
# Seeds: one valid frame of each type, written by the real encoder.
clang++-14 -std=c++20 -O1 -I"$top/comm/src" -I"$top/comm/include" -I"$top/core/include" -I"$top/agent/include" "$here/make_seed_corpus.cpp" "$top/comm/src/frame_codec.cpp" -o "$work/make_seed_corpus"
"$work/make_seed_corpus" "$work/corpus"
"$work/fuzz_frame_decoder" -max_total_time="$seconds" -rss_limit_mb=1024 -timeout=5 -print_final_stats=1 "$work/corpus" 2>&1 | tail -n 15
