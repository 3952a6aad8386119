#!/usr/bin/env bash
# Line and branch coverage of the decoder by the conformance suites:
#
#   bash tools/coverage/line_coverage.sh            # build-coverage/, report in build-coverage/coverage/
#
# Builds famc with gcc --coverage (-O0) in build-coverage/, runs every suite with `famc conform`
# (reference-software when ../shared/conformance is there, famc-streams, famc-encoded,
# famc-coverage: valid and invalid streams, decoded, traced and rewritten), then reports with
# Debian's gcovr the line and branch coverage of codec/decoder, codec/ld, codec/entropy and
# codec/syntax (with the code generated from syntax/famc.xml): a summary per folder on stdout,
# coverage.txt, and coverage.html (per file, per line). Exception-only branches and branches
# the compiler proves dead are left out of the branch count (--exclude-throw-branches,
# --exclude-unreachable-branches). Exit 1 below the targets: lines 95 %, branches 85 %.
set -euo pipefail
cd "$(dirname "$0")/../.."
build=build-coverage
out=$build/coverage
command -v gcovr >/dev/null || { echo "gcovr is missing: apt-get install gcovr" >&2; exit 1; }

cmake -S . -B $build -G Ninja -DCMAKE_BUILD_TYPE=Debug -DFAMC_BUILD_TESTS=OFF \
  -DCMAKE_CXX_FLAGS="--coverage -O0" -DCMAKE_EXE_LINKER_FLAGS="--coverage" >/dev/null
cmake --build $build -j2 --target famc
find $build -name '*.gcda' -delete

suites=(famc-streams famc-encoded famc-coverage)
[ -d ../shared/conformance ] && suites=(reference-software "${suites[@]}")
export FAMC_SHARED=${FAMC_SHARED:-$(cd .. && pwd)/shared}
for s in "${suites[@]}"; do
  ./$build/famc conform conformance/suites/$s.xml -q -j 2
done

mkdir -p $out
filter=(--filter 'codec/(decoder|ld|entropy|syntax)/' --filter "$build/generated/codec/syntax/")
common=(--root . --object-directory $build "${filter[@]}" --exclude-throw-branches
        --exclude-unreachable-branches --gcov-ignore-parse-errors)
gcovr "${common[@]}" --txt $out/coverage.txt --html-details $out/coverage.html >/dev/null
summary=$(gcovr "${common[@]}" --print-summary --txt /dev/null)
echo "$summary"
echo "per folder:"
for dir in decoder ld entropy syntax; do
  f=(--filter "codec/$dir/")
  [ $dir = syntax ] && f+=(--filter "$build/generated/codec/syntax/")
  s=$(gcovr --root . --object-directory $build "${f[@]}" --exclude-throw-branches \
        --exclude-unreachable-branches --gcov-ignore-parse-errors --print-summary --txt /dev/null)
  printf '  codec/%-8s %s\n' "$dir" "$(echo "$s" | tr '\n' ' ')"
done
echo "report: $out/coverage.html, $out/coverage.txt"
lines=$(echo "$summary" | sed -n 's/^lines: \([0-9.]*\)%.*/\1/p')
branches=$(echo "$summary" | sed -n 's/^branches: \([0-9.]*\)%.*/\1/p')
awk -v l="$lines" -v b="$branches" 'BEGIN { exit !(l >= 95 && b >= 85) }' ||
  { echo "below the targets (lines 95 %, branches 85 %)" >&2; exit 1; }
