// The page's self-test, run when the address ends in #selftest (tests/inspect/browser_test.py
// reads its result from #selftest-result): it clicks every element of the tree (a sample on
// large streams: 400 of them) and checks the bytes highlighted, clicks their first byte and checks the
// element selected, follows every finding, and moves the frame slider, reading the canvas.
'use strict';

FI.selftest = async function () {
  const D = FI.data, S = FI.syntax, rows = S.rows;
  const out = {ok: true, problems: [], counts: {}, clicks: {}, findings: [], viewer: null, legend: null};
  const fail = (what) => { out.ok = false; out.problems.push(what); };
  const holds = (r, offset) => {
    const [lo, hi] = S.byteRange(r);
    return (offset >= lo && offset < hi) || (hi === lo && offset === lo) ||
      (r.pay !== null && offset >= r.pay[0] && offset < r.pay[0] + r.pay[1]);
  };

  out.counts = {
    elementRows: S.elementRowCount(),
    markRows: S.markRowCount(),
    traceLines: D.trace.lines.length,
    elementLines: D.trace.lines.filter((l) => !l.startsWith('#')).length,
    markLines: D.trace.lines.filter((l) => l.startsWith('#')).length,
  };
  if (out.counts.elementRows !== out.counts.elementLines) fail('the tree has ' + out.counts.elementRows + ' element rows for ' + out.counts.elementLines + ' trace elements');

  FI.showTab('syntax');
  await FI.nextFrame();
  const els = rows.filter((r) => r.kind === 'el' && r.dom);
  const every = Math.max(1, Math.ceil(els.length / 400));
  const bad = [];
  let tested = 0;
  for (let k = 0; k < els.length; k += every) {
    const r = els[k];
    r.dom.click();
    const [lo, hi] = S.byteRange(r);
    const cells = FI.hex.renderedCells();
    let wrong = null;
    if (S.selected() !== r.i) wrong = 'the row is not selected';
    for (const [i, cls] of cells) {
      if (wrong !== null) break;
      const on = /(^| )sel( |$)/.test(cls);
      if (on !== (i >= lo && i < hi)) wrong = 'byte ' + i + (on ? ' highlighted' : ' not highlighted');
    }
    if (wrong === null && hi > lo && !cells.has(lo)) wrong = 'its first byte is not in sight';
    if (wrong === null && hi > lo) {
      FI.hex.clickAt(lo);
      const s = S.selected();
      if (s < 0 || !holds(rows[s], lo)) wrong = 'clicking byte ' + lo + ' selected ' + (s >= 0 ? rows[s].name : 'nothing');
    }
    tested++;
    if (wrong !== null) bad.push({row: r.i, name: r.name, bytes: [lo, hi], wrong});
    if (tested % 25 === 0) await new Promise((resolve) => setTimeout(resolve, 0));  // stay responsive
  }
  out.clicks = {tested, failures: bad.length, first: bad.slice(0, 5)};
  if (bad.length) fail(bad.length + ' of ' + tested + ' element clicks highlighted the wrong bytes');

  // The symbols: parsed only now, on the first expansion of a CABAC block.
  if (D.symbols && D.symbols.groups.length) {
    const parsedBefore = S.symbolsParsed();
    const toggle = document.querySelector('#tree .symt');
    const row = toggle && rows[Number(toggle.closest('.row').getAttribute('data-i'))];
    const expected = row ? D.symbols.groups.find((g) => g[0] === row.symbols)[1] : 0;
    if (toggle) toggle.click();
    const box = row && row.symbolBox;
    out.symbols = {toggles: document.querySelectorAll('#tree .symt').length, parsedBefore,
                   expected, rows: box ? box.querySelectorAll('.row.sym').length : 0};
    if (parsedBefore) fail('the symbols were parsed before a block was expanded');
    if (!toggle || out.symbols.rows !== expected) fail('expanding a CABAC block shows ' + out.symbols.rows + ' of ' + expected + ' symbols');
    if (toggle) toggle.click();
  }

  D.validation.violations.forEach((v, k) => {
    FI.showTab('validation');
    document.querySelector('.finding-link[data-k="' + k + '"]').click();
    const cls = FI.hex.classesOf(v.offset);
    const hexShown = cls !== null && /(^| )find( |$)/.test(cls);
    const link = FI.validation.links[k];
    const f = S.failure;
    const r = link >= 0 ? rows[link] : null;
    const rowHolds = r ? holds(r, v.offset) : !!f && v.offset >= f.offset;
    const flagged = r ? r.dom.classList.contains('finding') : !!document.querySelector('#tree .row.fail.selected');
    const where = r ? {row: r.i, name: r.name, offset: r.offset, bytes: S.byteRange(r)} : {failure: f ? f.offset : null};
    out.findings.push({rule: v.rule, element: v.element, offset: v.offset, where, hexShown, rowHolds, flagged});
    if (!hexShown || !rowHolds || !flagged) fail('finding ' + v.rule + ' at byte ' + v.offset + ' is not shown there');
  });

  if (FI.viewer.available()) {
    FI.showTab('view');
    await FI.nextFrame();
    const slider = document.getElementById('view-slider');
    const n = FI.viewer.frames();
    const set = async (k) => {
      slider.value = String(k);
      slider.dispatchEvent(new Event('input', {bubbles: true}));
      await FI.nextFrame();
    };
    const bg = FI.viewer.background;
    const differs = (px, i, c) => Math.abs(px[i] - c[0]) > 6 || Math.abs(px[i + 1] - c[1]) > 6 || Math.abs(px[i + 2] - c[2]) > 6;
    await set(0);
    const a = FI.viewer.pixels();
    const kB = Math.floor(n / 2);
    await set(kB);
    const b = FI.viewer.pixels();
    let fg = 0, changed = 0;
    for (let i = 0; i < a.px.length; i += 4) {
      if (differs(a.px, i, bg)) fg++;
      if (differs(a.px, i, [b.px[i], b.px[i + 1], b.px[i + 2]])) changed++;
    }
    const total = a.px.length / 4;
    out.viewer = {frames: n, frameB: kB, size: [a.w, a.h], nonBackground: fg / total, changed: changed / total};
    if (fg / total <= 0.01) fail('the 3D canvas is blank');
    if (n > 1 && changed === 0) fail('the 3D canvas does not change between frames 0 and ' + kB);
    await set(0);
  }
  const legend = document.getElementById('heat-legend');
  if (legend) out.legend = {text: document.getElementById('legend-caption').textContent, max: Number(legend.getAttribute('data-max'))};
  out.pageErrors = FI.errors.slice();
  if (out.pageErrors.length) fail('errors: ' + out.pageErrors.join('; '));
  FI.showTab('summary');
  return out;
};
