#!/usr/bin/env bash
# Seeds the fuzz corpora in BUILD/corpus/<target>/ (default build-fuzz) from streams/ and, when
# it is there, ../shared/conformance/streams. Nothing is written into the repository.
#   tests/fuzz/make_corpus.sh [BUILD]
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
build=${1:-$root/build-fuzz}
shared=${FAMC_SHARED:-$root/../shared}
famc=${FAMC:-$build/famc}
corpus=$build/corpus
mkdir -p "$corpus"/{fuzz_syntax,fuzz_cabac_blocks,fuzz_decode_demo,fuzz_decode_dance,fuzz_mesh_readers,fuzz_animation_readers}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT

# prefix BYTE IN OUT: the file with one selector byte before it.
prefix() { { printf "\\x$(printf %02x "$1")"; cat "$2"; } >"$3"; }

# Streams: ours (valid and invalid) for every stream target; the reference ones (the "dance"
# streams decode against fuzz_decode_dance's mesh; all of them are syntax seeds).
for f in "$root"/streams/syntax/*.famc "$root"/streams/syntax/invalid/*.famc "$root"/streams/encoded/*.famc; do
  cp "$f" "$corpus/fuzz_syntax/"
  cp "$f" "$corpus/fuzz_decode_demo/"
done
if [ -d "$shared/conformance/streams" ]; then
  for f in "$shared"/conformance/streams/*.famc; do
    cp "$f" "$corpus/fuzz_syntax/"
    case $(basename "$f") in dance_*) cp "$f" "$corpus/fuzz_decode_dance/" ;; esac
  done
fi

# CABAC blocks: each decoder's selector and parameter bytes before slices of real payloads
# (any bytes make a CABAC stream; slices of real ones reach deeper than zeros).
demo=$root/streams/syntax/demo.famc
n=0
for sel in 0 1 2 3 4 5 6 7; do
  for off in 16 64 128 176 300 500 753; do
    {
      printf "\\x$(printf %02x $sel)\\x03\\x00\\x20\\x05\\x10\\x08\\x02\\x01"
      dd if="$demo" bs=1 skip=$off count=96 2>/dev/null
    } >"$corpus/fuzz_cabac_blocks/seed-$sel-$off"
    n=$((n + 1))
  done
done

# Meshes: the demo's static mesh and the reference ones (VRML), and the demo's first frame in
# each other format, through famc convert.
prefix 0 "$root/streams/syntax/demo.static.wrl" "$corpus/fuzz_mesh_readers/demo.wrl"
prefix 0 "$root/streams/syntax/invalid/no-normals.static.wrl" "$corpus/fuzz_mesh_readers/no-normals.wrl"
for f in "$root"/streams/encoded/*.static.wrl; do
  prefix 0 "$f" "$corpus/fuzz_mesh_readers/$(basename "$f")"
done
if [ -x "$famc" ]; then
  i=1
  for ext in off obj ply drc; do
    mkdir -p "$tmp/$ext"
    "$famc" convert "$root/streams/syntax/demo.decoded.txt" "$tmp/$ext/f%02d.$ext" \
      --static-mesh "$root/streams/syntax/demo.static.wrl" >/dev/null 2>&1 || true
    [ -f "$tmp/$ext/f00.$ext" ] && prefix $i "$tmp/$ext/f00.$ext" "$corpus/fuzz_mesh_readers/demo.$ext"
    i=$((i + 1))
  done
  # Animations: the demo's decoded text and its point caches (against the demo's mesh, as the
  # target reads them), and small VRML animations.
  prefix 3 "$root/streams/syntax/demo.decoded.txt" "$corpus/fuzz_animation_readers/demo.txt"
  "$famc" convert "$root/streams/syntax/demo.decoded.txt" "$tmp/demo.pc2" \
    --static-mesh "$root/streams/syntax/demo.static.wrl" >/dev/null 2>&1 &&
    prefix 1 "$tmp/demo.pc2" "$corpus/fuzz_animation_readers/demo.pc2"
  "$famc" convert "$root/streams/syntax/demo.decoded.txt" "$tmp/demo.mdd" \
    --static-mesh "$root/streams/syntax/demo.static.wrl" >/dev/null 2>&1 &&
    prefix 2 "$tmp/demo.mdd" "$corpus/fuzz_animation_readers/demo.mdd"
  for name in blob flag tube twist; do
    "$famc" synth $name -o "$tmp/$name.wrl" --frames 3 --normals --colors >/dev/null 2>&1 &&
      prefix 0 "$tmp/$name.wrl" "$corpus/fuzz_animation_readers/$name.wrl" &&
      prefix 128 "$tmp/$name.wrl" "$corpus/fuzz_animation_readers/$name-mesh.wrl"
  done
fi

for d in "$corpus"/*/; do echo "$(basename "$d"): $(ls "$d" | wc -l) seeds"; done
