#!/usr/bin/env bash
# Build the libFuzzer target (clang, ASan + UBSan) and fuzz the protocol parser and the
# coefficient store for SECONDS (default 60) from the committed seed corpus.
set -euo pipefail
cd "$(dirname "$0")"
seconds=${1:-60}
out=../../build/fuzz
mkdir -p "$out/corpus"
clang++ -std=c++17 -O1 -g -ffp-contract=off -fsanitize=fuzzer,address,undefined \
  -fno-sanitize-recover=undefined -I../core -I. \
  fuzz_protocol.cpp ../core/*.cpp durable_file.cpp -o "$out/fuzz_protocol"
"$out/fuzz_protocol" -max_total_time="$seconds" -max_len=4096 -print_final_stats=1 \
  -artifact_prefix="$out/" \
  "$out/corpus" fuzz_corpus 2>&1 | tail -n 25
