// The LD frames panel: per LD segment, the bytes of every frame in coding order and in display
// order, coloured by type (I, P, B), with arcs to the frames each one predicts from, and the
// predictor modes.
'use strict';

FI.ldframes = (function () {
  const D = FI.data;
  const TYPE = FI.frameTypeNames;

  // x of frame f in the chart: coding order or display order.
  function chart(seg, order) {
    const frames = seg.ld.frames;
    const n = frames.length;
    const bw = Math.max(6, Math.min(26, Math.floor(900 / Math.max(n, 1))));
    const left = 56, top = 70, plotH = 150, W = left + n * bw + 20;
    const maxBytes = Math.max(1, ...frames.map((f) => f.bytes));
    const pos = (f) => (order === 'coding' ? f.j : f.display);
    const cx = (f) => left + pos(f) * bw + bw / 2;
    const base = top + plotH;
    let svg = '<svg width="' + W + '" height="' + (base + 46) + '" role="img" aria-label="LD frames in ' + order + ' order">';
    // Axis and scale.
    svg += '<line class="axis" x1="' + left + '" y1="' + base + '" x2="' + (W - 10) + '" y2="' + base + '"/>';
    svg += '<line class="axis" x1="' + left + '" y1="' + top + '" x2="' + left + '" y2="' + base + '"/>';
    svg += '<text x="' + (left - 6) + '" y="' + (top + 4) + '" text-anchor="end">' + FI.int(maxBytes) + '</text>';
    svg += '<text x="' + (left - 6) + '" y="' + base + '" text-anchor="end">0 B</text>';
    // References as arcs above the bars, from the reference to the frame.
    const byJ = new Map(frames.map((f) => [f.j, f]));
    for (const f of frames) {
      for (const [k, ref] of [[0, f.ref0], [1, f.ref1]]) {
        if (ref < 0 || !byJ.has(ref)) continue;
        const x1 = cx(byJ.get(ref)), x2 = cx(f);
        const hgt = Math.min(top - 8, 10 + Math.abs(x2 - x1) * 0.35);
        const y = top - 2;
        svg += '<path class="arc r' + k + '" d="M' + x1 + ' ' + y + ' Q' + ((x1 + x2) / 2) + ' ' + (y - 2 * hgt) + ' ' + x2 + ' ' + y + '">' +
          '<title>frame ' + f.j + ' (' + TYPE[f.type] + ') predicts from frame ' + ref + '</title></path>';
      }
    }
    for (const f of frames) {
      const h = Math.max(1, plotH * f.bytes / maxBytes);
      const x = left + pos(f) * bw + 1;
      svg += '<rect class="bar ftype-' + f.type + '" data-j="' + f.j + '" x="' + x + '" y="' + (base - h).toFixed(1) + '" width="' +
        (bw - 2) + '" height="' + h.toFixed(1) + '"><title>' + FI.esc('coding ' + f.j + ', display ' + f.display + ', ' + TYPE[f.type] +
        ' frame, level ' + f.level + ': ' + FI.bytes(f.bytes) + '; predictors coord ' + FI.ldPredNames[f.pred[0]]) + '</title></rect>';
      if (bw >= 10) {
        svg += '<text x="' + cx(f) + '" y="' + (base + 12) + '" text-anchor="middle">' + TYPE[f.type] + '</text>';
        svg += '<text x="' + cx(f) + '" y="' + (base + 24) + '" text-anchor="middle" class="muted">' + f.pred[0] + '</text>';
      }
    }
    svg += '<text x="' + (left - 6) + '" y="' + (base + 12) + '" text-anchor="end">type</text>';
    svg += '<text x="' + (left - 6) + '" y="' + (base + 24) + '" text-anchor="end">pred</text>';
    svg += '<text x="' + left + '" y="' + (base + 40) + '">' + (order === 'coding' ? 'coding (decoding) order →' : 'display order →') + '</text>';
    const el = FI.svg(svg + '</svg>');
    el.addEventListener('click', (ev) => {
      const b = ev.target.closest('.bar');
      if (b) open(seg, Number(b.getAttribute('data-j')));
    });
    return el;
  }

  function open(seg, j) {
    const i = FI.syntax.rowOfLdFrame(seg.index, j);
    if (i >= 0) { FI.showTab('syntax'); FI.syntax.select(i, 'link'); }
  }

  function table(seg, vertices) {
    const t = FI.el('table', {class: 'grid'});
    const attrs = seg.attributes;
    const head = ['coding', 'display', 'type', 'references (coding)', 'level'];
    for (const a of attrs) head.push(a + ' predictor');
    head.push('bytes', 'bits/vertex');
    t.append(FI.el('tr', null, ...head.map((h) => FI.el('th', {text: h}))));
    for (const f of seg.ld.frames) {
      const refs = [f.ref0, f.ref1].filter((r) => r >= 0).join(', ') || '–';
      const cells = [f.j, f.display, TYPE[f.type], refs, f.level];
      const predIndex = {coord: 0, normal: 1, color: 2};
      for (const a of attrs) cells.push(f.pred[predIndex[a]] + ' ' + FI.ldPredNames[f.pred[predIndex[a]]]);
      cells.push(FI.int(f.bytes), vertices ? FI.num(8 * f.bytes / vertices, 4) : '–');
      const tr = FI.el('tr', null, ...cells.map((c) => FI.el('td', {text: c})));
      tr.firstChild.replaceChildren(FI.el('a', {text: f.j, onclick: () => open(seg, f.j)}));
      t.append(tr);
    }
    return t;
  }

  return {
    has() { return D.segments.some((s) => s.ld); },
    init() {
      const panel = document.getElementById('panel-ld');
      const vertices = D.stream.vertices;
      for (const seg of D.segments) {
        if (!seg.ld) continue;
        const ld = seg.ld;
        const counts = [0, 0, 0];
        for (const f of ld.frames) counts[f.type]++;
        const card = FI.el('div', {class: 'card'});
        card.append(FI.el('h2', {text: 'Segment ' + seg.index + ' (' + FI.transformName(seg.transform) + '): ' + ld.frames.length +
          ' LD frames, I ' + counts[0] + ' · P ' + counts[1] + ' · B ' + counts[2]}));
        card.append(FI.el('div', {class: 'muted', text: ld.encoded + ' of ' + ld.decomposed + ' spatial layers coded, decomposition ' +
          ld.decomposition + (ld.coordStep !== undefined ? ', coordinate step ' + FI.num(ld.coordStep, 6) : '') +
          (ld.framesError ? ' · ' + ld.framesError : '')}));
        const legend = FI.el('div', {class: 'legend'},
          ...[0, 1, 2].map((t) => FI.el('span', null, FI.el('span', {class: 'sw', style: 'background:' + ['#d9480f', '#1c7ed6', '#37b24d'][t]}), TYPE[t] + ' frame')),
          FI.el('span', {text: '— first reference, ┄ second reference (B); "pred": the coordinate predictor mode'}));
        card.append(legend);
        card.append(FI.el('h3', {text: 'Bytes per frame, coding order'}), FI.el('div', {class: 'chart-wrap'}, chart(seg, 'coding')));
        card.append(FI.el('h3', {text: 'Bytes per frame, display order'}), FI.el('div', {class: 'chart-wrap'}, chart(seg, 'display')));
        card.append(FI.el('h3', {text: 'Frames'}), table(seg, vertices));
        panel.append(card);
      }
    },
  };
})();
