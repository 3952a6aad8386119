#!/usr/bin/env bash
# Runs one fuzz target on its corpus, at low priority, logging to BUILD/fuzz-logs/TARGET.log:
#   tests/fuzz/run.sh TARGET [SECONDS] [BUILD]
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
target=$1
seconds=${2:-1200}
build=${3:-$root/build-fuzz}
mkdir -p "$build/fuzz-logs" "$build/fuzz-artifacts/$target" "$build/corpus/$target"
dict=()
case $target in fuzz_syntax | fuzz_decode_*) dict=(-dict="$root/tests/fuzz/famc.dict") ;; esac
cd "$build/fuzz-artifacts/$target"
exec nice -n 19 "$build/fuzz/$target" "$build/corpus/$target" "${dict[@]}" \
  -max_total_time="$seconds" -rss_limit_mb=2048 -timeout=10 -max_len=131072 \
  -print_final_stats=1 -artifact_prefix="$build/fuzz-artifacts/$target/" \
  >"$build/fuzz-logs/$target.log" 2>&1
