// The summary panel: what the stream holds, where its bytes go (a stacked bar per segment) and
// what they buy (bits per vertex per frame, and with the original its error).
'use strict';

FI.summary = (function () {
  const D = FI.data;

  function fact(k, v, title) {
    return FI.el('div', {class: 'fact', title}, FI.el('div', {class: 'k', text: k}), FI.el('div', {class: 'v', text: v}));
  }

  function layersText(seg) {
    const parts = [];
    for (const u of seg.units) {
      if (!/Residuals$/.test(u.name) || !u.nbits) continue;
      parts.push(u.name.replace('Residuals', '') + ' ' + u.layers + '/' + u.maxLayers);
    }
    if (seg.ld) parts.push('LD ' + seg.ld.encoded + '/' + seg.ld.decomposed + ' spatial');
    return parts.join(', ') || '–';
  }

  function errorFacts(box) {
    const v = D.view && D.view.variants && D.view.variants[0];
    if (!v || !v.error) return;
    const e = v.error, diag = e.diagonal || 1;
    box.append(
      fact('max abs error', FI.num(e.max, 6), 'largest |original - decoded| over every frame, vertex and axis; ' +
        FI.num(100 * e.max / diag, 4) + '% of the diagonal'),
      fact('RMSE', FI.num(e.rmse, 6), 'root mean square vertex error; ' + FI.num(100 * e.rmse / diag, 4) + '% of the diagonal'),
      fact('KG error', FI.num(e.kg, 6) + ' %', 'Karni & Gotsman: 100 ||A - B|| / ||A - E(A)||'),
      fact('original', D.view.original.name, FI.int(D.view.original.frames) + ' frames'));
  }

  // One bar per segment, its length the segment's bytes, split into parts.
  function stackedBars(segments) {
    const W = 760, left = 150, barH = 22, gap = 10, right = 90;
    const maxBytes = Math.max(1, ...segments.map((s) => s.bytes));
    const h = segments.length * (barH + gap) + 10;
    let svg = '<svg width="' + (left + W + right) + '" height="' + h + '" role="img" aria-label="bytes per part">';
    const seen = new Map();
    segments.forEach((s, k) => {
      const y = 5 + k * (barH + gap);
      svg += '<text x="0" y="' + (y + 15) + '">segment ' + s.index + ' (' + FI.esc(FI.transformName(s.transform)) + ')</text>';
      let x = left;
      for (const [key, bytes] of s.parts || []) {
        const p = FI.partInfo(key);
        seen.set(key, p);
        const w = Math.max(0.5, W * bytes / maxBytes);
        svg += '<rect class="part" data-seg="' + s.index + '" data-part="' + key + '" x="' + x.toFixed(2) + '" y="' + y +
          '" width="' + w.toFixed(2) + '" height="' + barH + '" fill="' + p.color + '"><title>' +
          FI.esc(p.label + ': ' + FI.bytes(bytes) + ' (' + (100 * bytes / s.bytes).toFixed(1) + '%)') + '</title></rect>';
        x += w;
      }
      svg += '<text x="' + (x + 6).toFixed(1) + '" y="' + (y + 15) + '">' + FI.esc(FI.int(s.bytes)) + ' B</text>';
    });
    svg += '</svg>';
    const chart = FI.svg(svg);
    chart.addEventListener('click', (ev) => {
      const r = ev.target.closest('.part');
      if (!r) return;
      const i = FI.syntax.rowOfStructure(Number(r.getAttribute('data-seg')), FI.partInfo(r.getAttribute('data-part')).structure);
      if (i >= 0) { FI.showTab('syntax'); FI.syntax.select(i, 'link'); }
    });
    const legend = FI.el('div', {class: 'legend'});
    for (const p of seen.values()) legend.append(FI.el('span', null, FI.el('span', {class: 'sw', style: 'background:' + p.color}), p.label));
    return FI.el('div', null, FI.el('div', {class: 'chart-wrap'}, chart), legend);
  }

  // Bits per vertex per frame of each segment, as bars.
  function bpvfBars(segments) {
    const withRate = segments.filter((s) => s.bpvf !== undefined);
    if (!withRate.length) return null;
    const W = 760, left = 150, barH = 14, gap = 6;
    const max = Math.max(...withRate.map((s) => s.bpvf), 1e-9);
    let svg = '<svg width="' + (left + W + 90) + '" height="' + (withRate.length * (barH + gap) + 8) + '" role="img" aria-label="bits per vertex per frame">';
    withRate.forEach((s, k) => {
      const y = 4 + k * (barH + gap);
      const w = W * s.bpvf / max;
      svg += '<text x="0" y="' + (y + 11) + '">segment ' + s.index + '</text>';
      svg += '<rect x="' + left + '" y="' + y + '" width="' + w.toFixed(2) + '" height="' + barH + '" fill="#4c6ef5"><title>' +
        FI.num(s.bpvf, 4) + ' bits per vertex per frame</title></rect>';
      svg += '<text x="' + (left + w + 6).toFixed(1) + '" y="' + (y + 11) + '">' + FI.num(s.bpvf, 4) + '</text>';
    });
    return FI.svg(svg + '</svg>');
  }

  return {
    init() {
      const panel = document.getElementById('panel-summary');
      const S = D.stream, segs = D.segments;
      const transforms = [...new Set(segs.map((s) => FI.transformName(s.transform)))].join(', ');
      const attrs = [...new Set(segs.flatMap((s) => s.attributes))].join(', ');
      const clusters = [...new Set(segs.filter((s) => s.clusters !== undefined).map((s) => s.clusters))].join(', ');
      const facts = FI.el('div', {class: 'facts'},
        fact('stream', S.name),
        fact('bytes', FI.int(S.bytes)),
        fact('segments', String(segs.length) + (S.complete ? '' : ' (then a failure)')),
        fact('transform', transforms || '–'),
        fact('frames', FI.int(S.frames)),
        fact('vertices', S.vertices !== undefined ? FI.int(S.vertices) : '– (no static mesh)'),
        fact('animated', attrs || 'nothing'),
        fact('clusters', clusters || '–'),
        fact('layers', [...new Set(segs.map(layersText))].join('; ')),
        fact('bits per vertex per frame', S.bpvf !== undefined ? FI.num(S.bpvf, 4) : '–', '8 bytes / (vertices × frames)'));
      if (D.view && D.view.available) {
        const v = D.view;
        const scal = [];
        if (v.qualityLayers) scal.push(v.qualityLayers + ' quality');
        if (v.spatialLayers) scal.push(v.spatialLayers + ' spatial');
        if (v.temporalLevels) scal.push(v.temporalLevels + ' temporal');
        facts.append(fact('scalability', scal.join(', ') || 'none'));
      }
      errorFacts(facts);
      panel.append(FI.el('div', {class: 'card'}, FI.el('h2', {text: 'Stream'}), facts));

      const table = FI.el('table', {class: 'grid'});
      table.append(FI.el('tr', null, ...['segment', 'offset', 'bytes', 'transform', 'frames', 'keys (ms)', 'animated',
        'clusters', 'layers', 'bpvf'].map((h, k) => FI.el('th', {class: k === 1 || k === 2 || k === 4 || k === 9 ? 'num' : null, text: h}))));
      for (const s of segs) {
        const off = FI.el('a', {text: s.offset});
        off.addEventListener('click', () => {
          const i = FI.syntax.rowOfStructure(s.index, 'header');
          if (i >= 0) { FI.showTab('syntax'); FI.syntax.select(i, 'link'); }
        });
        table.append(FI.el('tr', null,
          FI.el('td', {text: s.index}), FI.el('td', {class: 'num'}, off), FI.el('td', {class: 'num', text: FI.int(s.bytes)}),
          FI.el('td', {text: FI.transformName(s.transform)}), FI.el('td', {class: 'num', text: s.frames}),
          FI.el('td', {text: s.times.length ? s.times[0] + ' – ' + s.times[s.times.length - 1] : '–'}),
          FI.el('td', {text: s.attributes.join(', ')}), FI.el('td', {text: s.clusters !== undefined ? s.clusters : '–'}),
          FI.el('td', {text: layersText(s)}), FI.el('td', {class: 'num', text: s.bpvf !== undefined ? FI.num(s.bpvf, 4) : '–'})));
      }
      const card = FI.el('div', {class: 'card'}, FI.el('h2', {text: 'Segments'}), table);
      if (segs.length) {
        card.append(FI.el('h3', {text: 'Bytes per part (click a part to see it in the syntax tree)'}), stackedBars(segs));
        const b = bpvfBars(segs);
        if (b) card.append(FI.el('h3', {text: 'Bits per vertex per frame'}), FI.el('div', {class: 'chart-wrap'}, b));
      }
      panel.append(card);
      if (D.notes && D.notes.length) {
        const ul = FI.el('ul');
        for (const n of D.notes) ul.append(FI.el('li', {text: n}));
        panel.append(FI.el('div', {class: 'card'}, FI.el('h2', {text: 'Notes'}), ul));
      }
      if (S.info) panel.append(FI.el('div', {class: 'card'}, FI.el('h2', {text: 'famc info'}), FI.el('pre', {class: 'info', text: S.info})));
      panel.append(FI.el('p', {class: 'muted', text: D.generator + ' · this page is self-contained and fetches nothing'}));
    },
  };
})();
