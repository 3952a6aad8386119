#!/usr/bin/env python3
"""Regenerates streams/encoded and famc-encoded.xml, the regression suite of the project's own
encoder, with one command:

    python3 conformance/suites/make_famc_encoded_suite.py build/famc

For each synthetic animation (`famc synth`, written to streams/encoded/inputs/) and each of its
option sets below (every transform mode, with several segment sizes, cluster counts, LD layer
counts, a 2-band SNR case, normals and colours where the animation has them), it runs
`famc encode` (twice, on 1 and on 2 threads: the bytes must be the same), `famc validate`,
`famc decode` (the canonical decoded text) and `famc trace`, then writes the manifest: per stream
a decode case (stream md5, decoded text, trace, round trip) and an encode case (input, options,
expected stream md5 and copy, decoded text). Finally it runs the suite with `famc conform`.
The encoder's output changes when the encoder does: rerun this after changing it."""
import hashlib
import os
import shutil
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, "..", ".."))
OUT = os.path.join(ROOT, "streams", "encoded")
SUITE = os.path.join(HERE, "famc-encoded.xml")
FRAMES = 10

# name: (shape, flags of famc synth, what it covers)
ANIMATIONS = {
    "blob-n": ("blob", ["--normals"], "closed surface, animated normals"),
    "flag-nc": ("flag", ["--normals", "--colors"], "open surface, animated normals and colours"),
    "tube": ("tube", [], "closed surface, three bending bones"),
    "twist-c": ("twist", ["--colors"], "open surface, animated colours"),
}

# (animation, stream suffix, encoder options by name: famc encode's flags without the dashes).
# LD streams give ld-layers, so that the layer count does not follow the encoder's default.
STREAMS = [
    ("blob-n", "lift", {"transform": "lift", "segment-size": "6"}),
    ("blob-n", "dct", {"transform": "dct", "clusters": "1", "snr-layers": "2",
                       "snr-coded-layers": "2"}),
    ("blob-n", "ld", {"transform": "ld", "ld-layers": "3"}),
    ("blob-n", "lift-ld", {"transform": "lift+ld", "segment-size": "4", "ld-layers": "1"}),
    ("blob-n", "dct-ld", {"transform": "dct+ld", "clusters": "4", "ld-layers": "3",
                          "normal-pred": "2"}),
    ("flag-nc", "lift", {"transform": "lift", "clusters": "1", "normal-pred": "0"}),
    ("flag-nc", "dct", {"transform": "dct", "segment-size": "4", "clusters": "4",
                        "normal-pred": "3"}),
    ("flag-nc", "ld", {"transform": "ld", "segment-size": "6", "ld-layers": "1"}),
    ("flag-nc", "lift-ld", {"transform": "lift+ld", "ld-layers": "3"}),
    ("flag-nc", "dct-ld", {"transform": "dct+ld", "segment-size": "6", "ld-layers": "3",
                           "max-error": "0.002"}),
    ("tube", "lift", {"transform": "lift", "segment-size": "4", "clusters": "3"}),
    ("tube", "dct", {"transform": "dct", "clusters": "3", "max-error": "0.001"}),
    ("tube", "ld", {"transform": "ld", "segment-size": "6", "clusters": "3", "ld-layers": "3"}),
    ("tube", "lift-ld", {"transform": "lift+ld", "clusters": "1", "ld-layers": "1"}),
    ("tube", "dct-ld", {"transform": "dct+ld", "segment-size": "4", "ld-layers": "1"}),
    ("twist-c", "lift", {"transform": "lift", "segment-size": "6", "snr-layers": "2",
                         "snr-coded-layers": "2"}),
    ("twist-c", "dct", {"transform": "dct", "clusters": "4", "max-error": "0.5%"}),
    ("twist-c", "ld", {"transform": "ld", "segment-size": "4", "ld-layers": "3", "ld-auto": "1"}),
    ("twist-c", "lift-ld", {"transform": "lift+ld", "clusters": "1", "ld-layers": "3"}),
    ("twist-c", "dct-ld", {"transform": "dct+ld", "clusters": "1", "ld-layers": "1"}),
]

# Extra decode cases: a stream decoded with decoder options (quality, spatial scalability).
SCALED = [
    ("blob-n-dct", "snr1", {"snr-layers": "1"}),
    ("tube-ld", "spatial2", {"spatial-layers": "2"}),
]


def run(famc, *args, capture=False):
    cmd = [famc] + list(args)
    r = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    if r.returncode != 0:
        sys.exit(f"failed ({r.returncode}): {' '.join(cmd)}\n{r.stdout}{r.stderr}")
    return r.stdout


def md5(path):
    return hashlib.md5(open(path, "rb").read()).hexdigest()


def attrs(d):
    return " ".join(f'{k}="{v}"' for k, v in d.items())


def main():
    if len(sys.argv) != 2:
        sys.exit(f"usage: {sys.argv[0]} PATH/TO/famc")
    famc = os.path.abspath(sys.argv[1])
    work = tempfile.mkdtemp(prefix="famc-encoded-", dir=os.path.dirname(OUT))
    try:
        os.makedirs(os.path.join(work, "inputs"))
        for name, (shape, flags, _) in ANIMATIONS.items():
            run(famc, "synth", shape, "-o", os.path.join(work, "inputs", name + ".wrl"),
                "--frames", str(FRAMES), *flags)
        summaries = {}
        for anim, suffix, options in STREAMS:
            name = f"{anim}-{suffix}"
            stream = os.path.join(work, name + ".famc")
            flags = [x for k, v in options.items() for x in ("--" + k, v)]
            source = os.path.join(work, "inputs", anim + ".wrl")
            summaries[name] = run(famc, "encode", source, "-o", stream, *flags, "--threads", "1",
                                  "--quiet").strip()
            # The encoder's output does not depend on the thread count.
            again = os.path.join(work, "again.famc")
            run(famc, "encode", source, "-o", again, *flags, "--threads", "2", "--quiet")
            if open(again, "rb").read() != open(stream, "rb").read():
                sys.exit(f"{name}: the stream differs on 2 threads (the encoder is not "
                         "deterministic)")
            os.remove(again)
            os.remove(os.path.join(work, "again.static.wrl"))
            run(famc, "validate", stream)
            run(famc, "decode", stream, "-o", os.path.join(work, name + ".decoded.txt"))
            run(famc, "trace", stream, "-o", os.path.join(work, name + ".trace.tsv"))
            print(summaries[name].replace(work + "/", ""))
        for stream, suffix, options in SCALED:
            flags = [x for k, v in options.items() for x in ("--" + k, v)]
            run(famc, "decode", os.path.join(work, stream + ".famc"), "-o",
                os.path.join(work, f"{stream}.{suffix}.decoded.txt"), *flags)
        if os.path.isdir(OUT):
            shutil.rmtree(OUT)
        os.rename(work, OUT)
    finally:
        if os.path.isdir(work):
            shutil.rmtree(work)

    d = OUT + "/"
    out = ['<?xml version="1.0" encoding="UTF-8"?>',
           "<!-- The project's own encoder-made streams (streams/encoded): synthetic animations",
           "     (famc synth) encoded in every transform mode by famc encode. Per stream a decode",
           "     case (stream md5, decoded text, trace, round trip) and an encode case (the input",
           "     and options must give the same stream, decoding to the same text).",
           "     Generated by make_famc_encoded_suite.py: do not edit. -->",
           '<conformance-suite name="famc-encoded" version="1" timeout="60" '
           'base="../../streams/encoded">']
    for anim, suffix, options in STREAMS:
        name = f"{anim}-{suffix}"
        # famc encode's summary without its timing, so that an unchanged stream leaves the
        # manifest unchanged.
        summary = summaries[name].split(": ", 1)[-1].rsplit(", ", 1)[0]
        decoded = (f'<decoded path="{name}.decoded.txt" md5="{md5(d + name + ".decoded.txt")}" '
                   'coord-tolerance-bbox="1e-6" normal-tolerance="1e-5"/>')
        out += [f"  <!-- {anim} ({ANIMATIONS[anim][2]}), {attrs(options)}: {summary} -->",
                f'  <case name="{name}" type="decode">',
                f'    <stream path="{name}.famc" md5="{md5(d + name + ".famc")}"/>',
                f'    <mesh path="{name}.static.wrl"/>',
                f"    {decoded}",
                f'    <trace path="{name}.trace.tsv"/>',
                "    <roundtrip/>",
                "  </case>",
                f'  <case name="encode-{name}" type="encode">',
                f'    <input path="inputs/{anim}.wrl"/>',
                f"    <encoder-options {attrs(options)}/>",
                f'    <stream path="{name}.famc" md5="{md5(d + name + ".famc")}"/>',
                f"    {decoded}",
                "  </case>"]
    for stream, suffix, options in SCALED:
        name = f"{stream}.{suffix}"
        out += [f'  <case name="{stream}-{suffix}" type="decode">',
                f'    <stream path="{stream}.famc" md5="{md5(d + stream + ".famc")}"/>',
                f'    <mesh path="{stream}.static.wrl"/>',
                f"    <options {attrs(options)}/>",
                f'    <decoded path="{name}.decoded.txt" md5="{md5(d + name + ".decoded.txt")}" '
                'coord-tolerance-bbox="1e-6" normal-tolerance="1e-5"/>',
                "  </case>"]
    out.append("</conformance-suite>")
    open(SUITE, "w").write("\n".join(out) + "\n")

    size = sum(os.path.getsize(os.path.join(dp, f)) for dp, _, fs in os.walk(OUT) for f in fs)
    print(f"wrote {SUITE}: {2 * len(STREAMS) + len(SCALED)} cases; streams/encoded: {size} bytes")
    r = subprocess.run([famc, "conform", SUITE, "-q"])
    sys.exit(r.returncode)


if __name__ == "__main__":
    main()
