#!/usr/bin/env python3
"""Regenerates streams/coverage and famc-coverage.xml, the coverage suite: streams made to reach
every reachable coverage point of `famc coverage` (codec/coverage), with one command:

    python3 conformance/suites/make_famc_coverage_suite.py build

It writes two kinds of stream:
- encoder-made (ENCODED below): synthetic animations (`famc synth`) encoded by `famc encode`
  with option sets that pick predictors, modes, clusters, layers and segmentations;
- hand-built (`famc-coverage-streams`, conformance/coverage_streams.cc): the cases an encoder has
  no reason to write (field bounds, empty units, init values 0 and 127, static coordinates,
  spliced segments, ...).
Each stream gets its static mesh, `famc validate` must accept it, then its decoded text
(`famc decode`) and trace (`famc trace`) are written. The manifest has one decode case per
stream with a line saying what it is for (`purpose`), and, where the reference decoder is known
to mishandle a valid stream, how (`reference-decoder`). Finally the suite runs with
`famc conform` and `famc coverage ... --complete` must find every reachable point reached."""
import hashlib
import os
import shutil
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, "..", ".."))
OUT = os.path.join(ROOT, "streams", "coverage")
SUITE = os.path.join(HERE, "famc-coverage.xml")

# name: (shape, frames, flags of famc synth)
INPUTS = {
    "blob-n": ("blob", 10, ["--normals"]),
    "flag-nc": ("flag", 10, ["--normals", "--colors"]),
    "tube": ("tube", 12, []),
    "twist-c": ("twist", 10, ["--colors"]),
}

# (name, input, famc encode options without the dashes, purpose)
ENCODED = [
    ("lift-clusters-tangent", "flag-nc",
     {"transform": "lift", "clusters": "3", "normal-pred": "2"},
     "lifting, three clusters, normals by tangent skinning, colours"),
    ("lift-one-cluster-delta", "blob-n",
     {"transform": "lift", "clusters": "1", "normal-pred": "0", "snr-layers": "2",
      "snr-coded-layers": "2"},
     "lifting, one cluster, normals by delta, two quality layers"),
    ("lift-skinning-segments", "blob-n",
     {"transform": "lift", "segment-size": "4", "normal-pred": "1"},
     "lifting in three segments of 4, 4 and 2 frames, normals by skinning"),
    ("dct-one-cluster", "blob-n",
     {"transform": "dct", "clusters": "1", "normal-pred": "1"},
     "DCT, one cluster, normals by skinning"),
    ("dct-per-normal", "flag-nc",
     {"transform": "dct", "clusters": "4", "normal-pred": "3"},
     "DCT, four clusters, per-normal predictors, colours"),
    ("dct-tangent-bands", "blob-n",
     {"transform": "dct", "normal-pred": "2", "snr-layers": "3", "snr-coded-layers": "2"},
     "DCT, normals by tangent skinning, 2 of 3 quality layers coded"),
    ("dct-weights", "tube",
     {"transform": "dct", "clusters": "3", "ratio-weights": "1"},
     "DCT, three clusters, explicit animation weights"),
    ("ld-pred-3", "flag-nc",
     {"transform": "ld", "ld-pred": "3", "normal-pred": "0", "ld-layers": "3"},
     "LD, prediction mode 3 for every attribute, normals by delta, 3 layers"),
    ("ld-pred-4", "flag-nc",
     {"transform": "ld", "ld-pred": "4", "normal-pred": "2", "clusters": "1", "ld-layers": "2"},
     "LD, prediction mode 4 for every attribute, normals by tangent skinning, one cluster"),
    ("ld-auto-coded-layers", "twist-c",
     {"transform": "ld", "ld-auto": "1", "ld-layers": "3", "ld-coded-layers": "2",
      "clusters": "3"},
     "LD, a transmitted decomposition of 3 layers with 2 coded, three clusters, colours"),
    ("ld-tube", "tube",
     {"transform": "ld", "ld-layers": "4", "ld-b": "3", "ld-p": "1"},
     "LD on a tube, 4 layers (valence-6 retriangulations), hierarchical B frames, periodic I"),
    ("ld-blob", "blob-n",
     {"transform": "ld", "ld-layers": "5", "normal-pred": "1"},
     "LD on a sphere, 5 layers, normals by skinning"),
    ("lift-ld-pred-3", "flag-nc",
     {"transform": "lift+ld", "ld-pred": "3", "normal-pred": "0", "clusters": "3",
      "ld-layers": "3"},
     "lifting + LD, mode 3 for every attribute, normals by delta, three clusters"),
    ("lift-ld-pred-4", "flag-nc",
     {"transform": "lift+ld", "ld-pred": "4", "normal-pred": "2", "clusters": "1",
      "ld-layers": "2"},
     "lifting + LD, mode 4 for every attribute, normals by tangent skinning"),
    ("lift-ld-delta", "blob-n",
     {"transform": "lift+ld", "ld-pred": "0", "normal-pred": "1", "ld-layers": "1"},
     "lifting + LD, the delta predictor, normals by skinning"),
    ("dct-ld-pred-3", "flag-nc",
     {"transform": "dct+ld", "ld-pred": "3", "normal-pred": "0", "ld-layers": "3"},
     "DCT + LD, mode 3 for every attribute, normals by delta, colours"),
    ("dct-ld-clusters", "tube",
     {"transform": "dct+ld", "clusters": "3", "ld-layers": "3", "segment-size": "6"},
     "DCT + LD, three clusters, two segments"),
]

# Where the reference decoder is known to mishandle a valid stream (spec notes, section 2.7
# and 8, and its decoding process): the conformance comparison does not use colours.
COLOUR_BUG = ("the DCT and lifting colour path computes the colours and never stores them "
              "(famc-bitstream.md 2.7): the reference outputs uninitialised colours")
REFERENCE_NOTES = {
    "lift-clusters-tangent": COLOUR_BUG,
    "dct-per-normal": COLOUR_BUG,
    "dct-31-bits": COLOUR_BUG,
    "empty-units": COLOUR_BUG,
    "open-mesh": COLOUR_BUG,
    "static-coordinates": COLOUR_BUG + "; its decoded animation holds no coordinates when "
                          "they are not animated (Animation::IFSToAnim copies frame 0 only into "
                          "the attributes the header allocated), so its output has none where "
                          "famc outputs the static ones",
}


def run(famc, *args):
    cmd = [famc] + list(args)
    r = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    if r.returncode != 0:
        sys.exit(f"failed ({r.returncode}): {' '.join(cmd)}\n{r.stdout}{r.stderr}")
    return r.stdout


def md5(path):
    return hashlib.md5(open(path, "rb").read()).hexdigest()


def xml(text):
    return (text.replace("&", "&amp;").replace('"', "&quot;").replace("<", "&lt;")
            .replace(">", "&gt;"))


def main():
    if len(sys.argv) != 2:
        sys.exit(f"usage: {sys.argv[0]} BUILD_DIR (with famc and famc-coverage-streams)")
    build = os.path.abspath(sys.argv[1])
    famc = os.path.join(build, "famc")
    made_tool = os.path.join(build, "famc-coverage-streams")
    work = tempfile.mkdtemp(prefix="famc-coverage-", dir=os.path.dirname(OUT))
    streams = []  # (name, purpose)
    try:
        inputs = os.path.join(work, "inputs")
        os.makedirs(inputs)
        for name, (shape, frames, flags) in INPUTS.items():
            run(famc, "synth", shape, "-o", os.path.join(inputs, name + ".wrl"),
                "--frames", str(frames), *flags)
        for name, source, options, purpose in ENCODED:
            flags = [x for k, v in options.items() for x in ("--" + k, v)]
            run(famc, "encode", os.path.join(inputs, source + ".wrl"), "-o",
                os.path.join(work, name + ".famc"), *flags, "--threads", "1", "--quiet")
            streams.append((name, f"{purpose} (famc encode of {source}: "
                            + " ".join(f"--{k} {v}" for k, v in options.items()) + ")"))
        run(made_tool, work)
        for line in open(os.path.join(work, "made.tsv")):
            if line.startswith("#") or not line.strip():
                continue
            name, purpose = line.rstrip("\n").split("\t", 1)
            streams.append((name, purpose + " (hand-built: conformance/coverage_streams.cc)"))
        os.remove(os.path.join(work, "made.tsv"))
        shutil.rmtree(inputs)
        for name, _ in streams:
            stream = os.path.join(work, name + ".famc")
            run(famc, "validate", stream)
            run(famc, "decode", stream, "-o", os.path.join(work, name + ".decoded.txt"))
            run(famc, "trace", stream, "-o", os.path.join(work, name + ".trace.tsv"))
        if os.path.isdir(OUT):
            shutil.rmtree(OUT)
        os.rename(work, OUT)
    finally:
        if os.path.isdir(work):
            shutil.rmtree(work)

    d = OUT + "/"
    out = ['<?xml version="1.0" encoding="UTF-8"?>',
           "<!-- The coverage suite (streams/coverage): streams made to reach every reachable",
           "     point of famc coverage; each case says what it is for. Generated by",
           "     make_famc_coverage_suite.py: do not edit. -->",
           '<conformance-suite name="famc-coverage" version="1" timeout="60" '
           'base="../../streams/coverage">']
    for name, purpose in streams:
        note = REFERENCE_NOTES.get(name)
        extra = f' reference-decoder="{xml(note)}"' if note else ""
        out += [f'  <case name="{name}" type="decode" purpose="{xml(purpose)}"{extra}>',
                f'    <stream path="{name}.famc" md5="{md5(d + name + ".famc")}"/>',
                f'    <mesh path="{name}.static.wrl"/>',
                f'    <decoded path="{name}.decoded.txt" md5="{md5(d + name + ".decoded.txt")}" '
                'coord-tolerance-bbox="1e-6" normal-tolerance="1e-5"/>',
                f'    <trace path="{name}.trace.tsv"/>',
                "    <roundtrip/>",
                "  </case>"]
    out.append("</conformance-suite>")
    open(SUITE, "w").write("\n".join(out) + "\n")

    size = sum(os.path.getsize(os.path.join(dp, f)) for dp, _, fs in os.walk(OUT) for f in fs)
    print(f"wrote {SUITE}: {len(streams)} cases; streams/coverage: {size} bytes")
    if size > 5 * 1024 * 1024:
        sys.exit("streams/coverage is above 5 MB")
    if subprocess.run([famc, "conform", SUITE, "-q"]).returncode != 0:
        sys.exit("the coverage suite does not pass")
    sys.exit(subprocess.run([famc, "coverage", SUITE, "--complete"]).returncode)


if __name__ == "__main__":
    main()
