#!/usr/bin/env bash
# Line and branch coverage of the decoder by the conformance suites:
#
#   bash tools/coverage/line_coverage.sh              # the suites: build-coverage/coverage/
#   bash tools/coverage/line_coverage.sh --with-tests # the suites, then the GoogleTest suite too
#
# Builds famc with gcc --coverage (-O0) in build-coverage/, runs every suite with `famc conform`
# and `famc coverage` (reference-software when ../shared/conformance is there, famc-streams,
# famc-encoded, famc-coverage: valid and invalid streams, decoded, traced and rewritten, the
# encoder cases encoded), decodes each of their streams every way famc decodes (validate,
# trace --level bins, decode with the symbol dump, frame hashes and each scalability option;
# the invalid ones with --lenient), then reports with
# Debian's gcovr the line and branch coverage of codec/decoder, codec/ld, codec/entropy and
# codec/syntax (with the code generated from syntax/famc.xml): a summary per folder on stdout,
# coverage.txt, and coverage.html (per file, per line). Exception-only branches and branches
# the compiler proves dead are left out of the branch count (--exclude-throw-branches,
# --exclude-unreachable-branches). With --with-tests the unit tests (ctest: the error paths,
# truncations and bit flips of tests/robustness_test.cc, the limits, the bit-level table) run
# after the suites, and both figures are printed. Exit 1 when the last figure is below the
# targets: lines 95 %, branches 85 %.
set -euo pipefail
cd "$(dirname "$0")/../.."
with_tests=0
[ "${1:-}" = --with-tests ] && with_tests=1
build=build-coverage
out=$build/coverage
command -v gcovr >/dev/null || { echo "gcovr is missing: apt-get install gcovr" >&2; exit 1; }

# Atomic counters: the decoder runs its transforms on several threads.
tests=OFF
[ $with_tests = 1 ] && tests=ON
cmake -S . -B $build -G Ninja -DCMAKE_BUILD_TYPE=Debug -DFAMC_BUILD_TESTS=$tests -DFAMC_BUILD_BENCH=OFF \
  -DCMAKE_CXX_FLAGS="--coverage -O0 -fprofile-update=atomic" \
  -DCMAKE_EXE_LINKER_FLAGS="--coverage" >/dev/null
if [ $with_tests = 1 ]; then cmake --build $build -j2; else cmake --build $build -j2 --target famc; fi
find $build -name '*.gcda' -delete
# Notes files of sources that are gone (moved or deleted since an earlier run) would be reported
# as unexecuted files: the object path names its source (`__` for `..`).
while IFS= read -r gcno; do
  rel=${gcno#$build/}
  src=$(echo "$rel" | sed -E 's|CMakeFiles/[^/]+\.dir/||; s|\.gcno$||; s|(^\|/)__/|\1../|g')
  [ -e "$build/$src" ] || [ -e "$src" ] || rm -f "$gcno"
done < <(find $build -name '*.gcno')

suites=(famc-streams famc-encoded famc-coverage)
[ -d ../shared/conformance ] && suites=(reference-software "${suites[@]}")
export FAMC_SHARED=${FAMC_SHARED:-$(cd .. && pwd)/shared}
famc=./$build/famc
for s in "${suites[@]}"; do
  $famc conform conformance/suites/$s.xml -q -j 2
  $famc coverage conformance/suites/$s.xml -j 2 >/dev/null
done
$famc coverage --rules conformance/suites/famc-streams.xml >/dev/null

# Every stream of the suites decoded the ways a user decodes it: checked (famc validate decodes
# leniently and decodes every CABAC block), traced down to the bins, decoded to text with the
# frame hashes and the symbol dump, and with each scalability option.
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
valid=(streams/coverage/*.famc streams/encoded/*.famc streams/syntax/demo.famc)
[ -d ../shared/conformance ] && valid+=(../shared/conformance/streams/*.famc)
for f in "${valid[@]}"; do
  $famc validate "$f" >/dev/null
  $famc decode "$f" -o $tmp/out.txt --frame-hashes --symbols $tmp/symbols.tsv >/dev/null
  # Each scalability option, and the limits (a second segment over --max-frames, a segment
  # over --max-memory).
  for option in "--snr-layers 1" "--spatial-layers 1" "--temporal-layers 1" "--max-frames 5" \
                "--max-memory 1"; do
    $famc decode "$f" -o $tmp/out.txt $option >/dev/null 2>&1 || true
  done
done
# The other outputs: glTF, and one mesh file a frame (OBJ refuses fewer-normals: one normal a
# vertex).
for f in streams/coverage/*.famc; do
  $famc decode "$f" -o $tmp/out.glb >/dev/null
  $famc decode "$f" -o "$tmp/frame_%03d.obj" >/dev/null 2>&1 || true
done
for f in streams/coverage/*.famc streams/encoded/*.famc; do
  $famc trace "$f" --level bins -o $tmp/trace.tsv
done
while IFS=$'\t' read -r name mesh _; do
  [[ $name == \#* ]] && continue
  $famc validate streams/syntax/invalid/$name --static-mesh streams/syntax/invalid/$mesh \
    >/dev/null || true
  $famc decode streams/syntax/invalid/$name --static-mesh streams/syntax/invalid/$mesh \
    -o $tmp/out.txt --lenient >/dev/null 2>&1 || true
done < streams/syntax/invalid/expected.tsv

mkdir -p $out
filter=(--filter 'codec/(decoder|ld|entropy|syntax)/' --filter "$build/generated/codec/syntax/")
common=(--root . --object-directory $build --exclude-throw-branches --exclude-unreachable-branches
        --gcov-ignore-parse-errors)
# One summary line: "lines L% (n of N), branches B% (n of N)" of the folders given as filters.
summary() {
  # Not --txt /dev/null: gcovr replaces the file it writes, and /dev/null would become a
  # regular file for everyone on the machine.
  gcovr "${common[@]}" "$@" --print-summary --txt $tmp/summary.txt 2>/dev/null |
    sed -n 's/^\(lines\|branches\): \([0-9.]*%\) (\([0-9]*\) out of \([0-9]*\)).*/\1 \2 (\3 of \4)/p' |
    paste -sd, - | sed 's/,/, /'
}
report() {
  echo "$1: $(summary "${filter[@]}")"
  for dir in decoder ld entropy syntax; do
    f=(--filter "codec/$dir/")
    [ $dir = syntax ] && f+=(--filter "$build/generated/codec/syntax/")
    printf '  codec/%-8s %s\n' "$dir" "$(summary "${f[@]}")"
  done
}
report "the suites"
if [ $with_tests = 1 ]; then
  # Without the bit flips and truncations of the 63 reference streams (the project's streams
  # keep theirs): unoptimised and counted, they take over an hour on two cores.
  ctest --test-dir $build -j2 --timeout 1800 -E '^Shared/(FlippedStream|ReferenceStream)\.Every' \
    >$out/ctest.log 2>&1 ||
    { echo "ctest failed in $build (see $out/ctest.log)" >&2; exit 1; }
  report "the suites and the unit tests"
fi
gcovr "${common[@]}" "${filter[@]}" --txt $out/coverage.txt --html-details $out/coverage.html \
  >/dev/null 2>&1
echo "report: $out/coverage.html, $out/coverage.txt"
last=$(summary "${filter[@]}")
lines=$(echo "$last" | sed -n 's/^lines \([0-9.]*\)%.*/\1/p')
branches=$(echo "$last" | sed -n 's/.*branches \([0-9.]*\)%.*/\1/p')
awk -v l="$lines" -v b="$branches" 'BEGIN { exit !(l >= 95 && b >= 85) }' ||
  { echo "below the targets (lines 95 %, branches 85 %)" >&2; exit 1; }
