#!/usr/bin/env python3
"""famc inspect in a real browser (ctest inspect_browser): for each stream below, writes the
report with `famc inspect`, opens it in headless Chromium (DevTools protocol, tests/inspect/
cdp.py) with #selftest and checks:
  - no console error, uncaught exception or request of any kind (the page fetches nothing),
    and no URL in the file;
  - the tree holds as many element rows as `famc trace` has element lines (and as many
    structure rows as it has '#' lines);
  - clicking each element highlights exactly its bytes in the hex view, and clicking its
    first byte selects it (the page's self-test does the clicks);
  - every `famc validate` finding is shown at its offset (tree row and hex byte);
  - the 3D canvas is not blank (a screenshot has more than 1% non-background pixels) and
    changes between two positions of the frame slider;
  - with --original, the heat map's legend holds `famc metrics`' max error.
It writes a screenshot of each panel to OUT (build/inspect-screenshots/CASE-PANEL.png).
Exit 77 (ctest SKIP_RETURN_CODE) when Chromium or three.js is not installed.

  browser_test.py --famc build/famc --source . --out build/inspect-screenshots
  browser_test.py --famc build/famc --measure STREAM [--static-mesh M]   # load time only
"""

import argparse
import json
import os
import re
import subprocess
import sys
import tempfile
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import cdp  # noqa: E402

SKIP = 77
BACKGROUND = (233, 236, 241)  # the viewer's clear colour (viewer.js)

# name, stream, options (paths relative to the source tree), what it stands for
CASES = [
    ("dct-normals", "streams/encoded/blob-n-dct.famc",
     ["--original", "streams/encoded/inputs/blob-n.wrl"],
     "DCT, animated normals, 2 quality layers, with the original"),
    ("ld-b-frames", "streams/encoded/blob-n-ld.famc",
     ["--original", "streams/encoded/inputs/blob-n.wrl"],
     "LD, I/P/B frames, 3 spatial layers, normals, with the original"),
    ("multi-segment", "streams/encoded/tube-lift.famc",
     ["--original", "streams/encoded/inputs/tube.wrl"],
     "lifting, 3 segments, 3 clusters, with the original"),
    ("demo-symbols", "streams/syntax/demo.famc", ["--level", "symbols"],
     "DCT then LD segment (2 spatial layers, transmitted decomposition), symbols level"),
    ("invalid", "streams/syntax/invalid/reference-before-first-frame.famc",
     ["--static-mesh", "streams/syntax/demo.static.wrl"],
     "an LD frame referring to a frame before the first: the stream stops at byte 753"),
]

PANELS = ["summary", "syntax", "ld", "validation", "view"]


def run(cmd, **kw):
    return subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, **kw)


def non_background(png):
    w, h, px = cdp.decode_png(png)
    fg = 0
    for i in range(0, len(px), 3):
        if (abs(px[i] - BACKGROUND[0]) > 6 or abs(px[i + 1] - BACKGROUND[1]) > 6 or
                abs(px[i + 2] - BACKGROUND[2]) > 6):
            fg += 1
    return fg / (w * h), px


def set_slider(browser, k):
    browser.evaluate(
        "(() => { const s = document.getElementById('view-slider'); s.value = String(%d);"
        " s.dispatchEvent(new Event('input', {bubbles: true})); return s.value; })()" % k)
    browser.evaluate("FI.nextFrame().then(() => true)", await_promise=True)


def check_case(browser, famc, source, out_dir, name, stream, options, work):
    failures = []
    fail = failures.append
    report = os.path.join(work, name + ".html")
    args = [famc, "inspect", os.path.join(source, stream), "-o", report]
    args += [os.path.join(source, o) if o.startswith("streams/") else o for o in options]
    r = run(args)
    if r.returncode != 0:
        return [f"famc inspect failed ({r.returncode}): {r.stderr.strip()}"], {}
    html = open(report, encoding="utf-8").read()
    if "://" in html:
        at = html.index("://")
        fail("the page holds a URL: ..." + html[max(0, at - 40):at + 40] + "...")
    if re.search(r"<(script|link|img|iframe)[^>]+(src|href)=", html):
        fail("the page refers to an outside file")

    # famc trace, with the same static mesh as the report.
    trace_args = [famc, "trace", os.path.join(source, stream)]
    if "--static-mesh" in options:
        trace_args += ["--static-mesh", os.path.join(source, options[options.index("--static-mesh") + 1])]
    t = run(trace_args)
    lines = [l for l in t.stdout.split("\n") if l]
    trace_elements = sum(1 for l in lines if not l.startswith("#"))
    trace_marks = len(lines) - trace_elements

    url = "file://" + os.path.abspath(report) + "#selftest"
    browser.navigate(url)
    if not browser.wait_for("document.getElementById('selftest-result') && "
                            "document.getElementById('selftest-result').getAttribute('data-done')", 180):
        return failures + ["the self-test did not finish: " + "; ".join(browser.problems())], {}
    result = json.loads(browser.evaluate("document.getElementById('selftest-result').textContent"))
    for p in result.get("problems", []):
        fail("self-test: " + p)
    c = result["counts"]
    if c["elementRows"] != trace_elements:
        fail(f"the tree has {c['elementRows']} element rows, famc trace {trace_elements} element lines")
    if c["markRows"] != trace_marks:
        fail(f"the tree has {c['markRows']} structure rows, famc trace {trace_marks} '#' lines")
    if result["clicks"]["tested"] < min(trace_elements, 400) * 0.9:
        fail(f"only {result['clicks']['tested']} element clicks were tested")

    # The symbols level: the blocks expand, their lines parsed on the first expansion.
    if "symbols" in options:
        sym = result.get("symbols")
        if not sym or sym["rows"] == 0 or sym["rows"] != sym["expected"] or sym["parsedBefore"]:
            fail(f"the CABAC blocks do not expand to their symbols: {sym}")

    # Every finding of famc validate, shown at its offset.
    v = run([famc, "validate", os.path.join(source, stream), "--json"] +
            (["--static-mesh", trace_args[-1]] if "--static-mesh" in options else []))
    expected = json.loads(v.stdout)["violations"] if v.stdout.strip().startswith("{") else []
    shown = {(f["rule"], f["offset"]) for f in result["findings"] if f["hexShown"] and f["rowHolds"]}
    for x in expected:
        if (x["rule"], x["byte_offset"]) not in shown:
            fail(f"finding {x['rule']} at byte {x['byte_offset']} is not shown at its offset")
    if name == "invalid" and not expected:
        fail("the invalid stream has no finding")

    # The canvas, from screenshots: not blank, and changing with the slider.
    viewer = result.get("viewer")
    if viewer is None:
        fail("no 3D view")
    else:
        browser.evaluate("FI.showTab('view')")
        browser.evaluate("FI.nextFrame().then(() => true)", await_promise=True)
        rect = browser.evaluate("(() => { const r = document.getElementById('view-canvas')"
                                ".getBoundingClientRect(); return {x: r.x, y: r.y, width: r.width, height: r.height}; })()")
        frames = viewer["frames"]
        set_slider(browser, 0)
        fg0, px0 = non_background(browser.screenshot(clip=rect, scale=0.5))
        set_slider(browser, frames // 2)
        fg1, px1 = non_background(browser.screenshot(clip=rect, scale=0.5))
        changed = sum(1 for i in range(0, len(px0), 3) if
                      max(abs(px0[i] - px1[i]), abs(px0[i + 1] - px1[i + 1]), abs(px0[i + 2] - px1[i + 2])) > 6)
        viewer["screenshot"] = {"nonBackground0": round(fg0, 4), "nonBackground1": round(fg1, 4),
                                "changedPixels": changed}
        if fg0 <= 0.01:
            fail(f"the 3D canvas is blank ({100 * fg0:.2f}% non-background pixels)")
        if frames > 1 and changed == 0:
            fail(f"the canvas does not change between frames 0 and {frames // 2}")
        set_slider(browser, 0)

    # The legend holds famc metrics' max error.
    if "--original" in options:
        m = run([famc, "metrics", os.path.join(source, options[options.index("--original") + 1]),
                 os.path.join(source, stream), "--json", "--no-hausdorff"])
        if m.returncode != 0:
            fail("famc metrics failed: " + m.stderr.strip())
        else:
            metric = json.loads(m.stdout)["max_abs_err"]
            legend = result.get("legend")
            numbers = [float(x) for x in re.findall(r"[-+]?\d*\.?\d+(?:e[-+]?\d+)?", legend["text"])] if legend else []
            if not legend:
                fail("no heat map legend")
            elif not numbers or abs(numbers[0] - metric) > 5e-6 * max(metric, 1e-30):
                fail(f"the legend says {legend['text']!r}, famc metrics max_abs_err {metric}")
            elif abs(legend["max"] - metric) > 1e-6 * max(metric, 1e-30):
                fail(f"the legend's max {legend['max']} is not famc metrics' {metric}")

    # The syntax panel's screenshot with a CABAC block selected: its size element and payload.
    browser.evaluate("FI.showTab('syntax'); (() => { const r = FI.syntax.rows.find((x) => x.pay && x.pay[1] > 8);"
                     " if (r) FI.syntax.select(r.i, 'link'); })()")
    for panel in PANELS:
        browser.evaluate(f"FI.showTab('{panel}')")
        browser.evaluate("FI.nextFrame().then(() => true)", await_promise=True)
        browser.screenshot(os.path.join(out_dir, f"{name}-{panel}.png"))
    browser.drain(0.3)
    for p in browser.problems():
        fail("browser: " + p)
    for u in browser.fetches(url):
        fail("the page fetched " + u)
    return failures, {"counts": c, "clicks": result["clicks"]["tested"], "findings": len(result["findings"]),
                      "viewer": viewer, "bytes": len(html)}


def measure(browser, famc, stream, extra, work, runs=5):
    report = os.path.join(work, "measure.html")
    t0 = time.time()
    r = run([famc, "inspect", stream, "-o", report] + extra)
    made = time.time() - t0
    if r.returncode != 0:
        sys.exit("famc inspect failed: " + r.stderr)
    size = os.path.getsize(report)
    url = "file://" + os.path.abspath(report)
    figures = []
    for _ in range(runs):
        browser.navigate("about:blank")
        time.sleep(0.2)
        start = time.time()
        browser.navigate(url)
        browser.wait_for("document.documentElement.getAttribute('data-ready')", 120)
        wall = time.time() - start
        ready = browser.evaluate("FI.readyAt")
        figures.append((ready / 1000, wall))
        print("  steps (ms since navigation start):",
              json.dumps({k: round(v) for k, v in browser.evaluate("FI.timings").items()}))
    problems = browser.problems()
    print(f"{stream}: report {size:,} bytes, written in {made:.2f} s")
    for ready, wall in figures:
        print(f"  ready {ready:.2f} s after navigation start (performance.now), {wall:.2f} s wall")
    ready = sorted(f[0] for f in figures)
    print(f"  ready: best {ready[0]:.2f} s, median {ready[len(ready) // 2]:.2f} s, worst {ready[-1]:.2f} s" +
          (f"; problems: {problems}" if problems else ""))


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--famc", required=True)
    ap.add_argument("--source", default=".")
    ap.add_argument("--out", default="inspect-screenshots")
    ap.add_argument("--case", action="append", help="only these cases")
    ap.add_argument("--measure", help="measure the load time of this stream's report")
    ap.add_argument("--static-mesh")
    args = ap.parse_args()

    chromium = cdp.find_chromium()
    if not chromium:
        print("SKIP: chromium is not installed (apt-get install chromium)")
        return SKIP
    three = os.environ.get("FAMC_THREE_DIR") or "/usr/share/javascript/three"
    if not os.path.exists(os.path.join(three, "three.min.js")):
        print("SKIP: three.js is not installed (apt-get install libjs-three)")
        return SKIP

    work = tempfile.mkdtemp(prefix="famc-inspect-test-")
    browser = cdp.Browser(chromium)
    try:
        if args.measure:
            measure(browser, args.famc, args.measure,
                    ["--static-mesh", args.static_mesh] if args.static_mesh else [], work)
            return 0
        os.makedirs(args.out, exist_ok=True)
        bad = 0
        for name, stream, options, what in CASES:
            if args.case and name not in args.case:
                continue
            failures, facts = check_case(browser, args.famc, args.source, args.out, name, stream, options, work)
            status = "FAIL" if failures else "ok"
            print(f"{status:4} {name}: {stream} ({what}) {json.dumps(facts)}")
            for f in failures:
                print("     - " + f)
            bad += bool(failures)
        print(f"screenshots in {os.path.abspath(args.out)}")
        return 1 if bad else 0
    finally:
        browser.close()
        for f in os.listdir(work):
            os.remove(os.path.join(work, f))
        os.rmdir(work)


if __name__ == "__main__":
    sys.exit(main())
