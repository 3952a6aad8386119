// The syntax panel: the canonical trace (famc trace) as a tree, segment -> structure -> element,
// every element with its bits in the stream, linked both ways with the hex view.
'use strict';

FI.syntax = (function () {
  const trace = FI.data.trace;
  const rows = [];  // one per trace line: {i, kind: 'el'|'mark', offset, name, value, comment, b, e, pay, dom}
  let byteOwner = null;  // per stream byte: the row of the innermost element holding it (-1: none)
  let selected = -1;
  let failRow = null;  // the DOM row that marks where parsing stopped
  const findingsByRow = new Map();  // row -> [violation index]
  let symbolGroups = null;  // byte offset -> [lines], parsed on first use

  function parseRows() {
    const spans = trace.spans;
    trace.lines.forEach((line, i) => {
      const b = spans[2 * i], e = spans[2 * i + 1];
      if (line.startsWith('#')) {
        rows.push({i, kind: 'mark', text: line.replace(/^# ?/, ''), b: -1, e: -1, offset: -1});
        return;
      }
      const f = line.split('\t');
      rows.push({i, kind: 'el', offset: Number(f[0]), name: f[1] || '', value: f[2] || '',
                 comment: f.slice(3).join('\t'), b, e, pay: null});
    });
    // A payload starts where its size element ends.
    const byEnd = new Map();
    for (const r of rows) if (r.kind === 'el' && r.e > r.b) byEnd.set(r.e, r);
    for (const [offset, size] of trace.payloads) {
      const r = byEnd.get(8 * offset);
      if (r) r.pay = [offset, size];
    }
  }

  function buildOwners() {
    const n = FI.data.stream.bytes;
    byteOwner = new Int32Array(n).fill(-1);
    const fromElement = new Uint8Array(n);
    for (const r of rows) {
      if (!r.pay) continue;
      const end = Math.min(n, r.pay[0] + r.pay[1]);
      for (let k = r.pay[0]; k < end; k++) byteOwner[k] = r.i;
    }
    // Elements take their bytes from the payloads around them; a byte two elements share goes
    // to the first.
    for (const r of rows) {
      if (r.kind !== 'el' || r.e <= r.b) continue;
      const [lo, hi] = FI.syntax.byteRange(r);
      for (let k = lo; k < hi && k < n; k++) {
        if (fromElement[k]) continue;
        byteOwner[k] = r.i;
        fromElement[k] = 1;
      }
    }
  }

  // The structure an element belongs to: the first part of its path.
  function structureOf(name) {
    const dot = name.indexOf('.');
    if (dot < 0) return 'header';
    return name.slice(0, dot).replace(/\[\d+\]$/, '');
  }

  function rowDom(r, depth, prefix) {
    const d = FI.el('div', {class: 'row el', 'data-i': r.i, style: '--d:' + depth});
    d.append(FI.el('span', {class: 'tw'}));
    d.append(FI.el('span', {class: 'off', text: r.offset}));
    const nm = FI.el('span', {class: 'nm'});
    if (prefix && r.name.startsWith(prefix)) {
      nm.append(FI.el('span', {class: 'pre', text: prefix}), r.name.slice(prefix.length));
    } else {
      nm.textContent = r.name;
    }
    d.append(nm);
    if (r.value !== '') d.append(FI.el('span', {class: 'val', text: r.value}));
    if (r.comment) d.append(FI.el('span', {class: 'cm', text: r.comment}));
    r.dom = d;
    return d;
  }

  function nodeDom(cls, label, summary, depth, row) {
    const node = FI.el('div', {class: 'node'});
    const head = FI.el('div', {class: 'row ' + cls, style: '--d:' + depth});
    if (row) {
      head.setAttribute('data-i', row.i);
      row.dom = head;
    }
    head.append(FI.el('span', {class: 'tw', text: '▾'}), label);
    if (summary) head.append(FI.el('span', {class: 'sum', text: summary}));
    const kids = FI.el('div', {class: 'kids'});
    node.append(head, kids);
    node.head = head;
    node.kids = kids;
    node.depth = depth;
    return node;
  }

  function buildTree(container) {
    const root = {kids: container, depth: -1};
    let seg = null, group = null, marks = [];
    const groups = [];
    const parentOfMark = () => (marks.length ? marks[marks.length - 1] : group || seg || root);
    for (const r of rows) {
      if (r.kind === 'mark') {
        if (/^-+ animation segment/.test(r.text)) {
          seg = nodeDom('segment', r.text.replace(/-/g, '').trim(), '', 0, r);
          root.kids.append(seg);
          seg.segmentIndex = Number((/segment (\d+)/.exec(r.text) || [0, 0])[1]);
          group = null;
          marks = [];
          continue;
        }
        const depth = Math.floor((r.text.length - r.text.trimStart().length) / 2);
        marks.length = Math.min(marks.length, depth);
        const parent = parentOfMark();
        const n = nodeDom('mark', r.text.trim(), '', parent.depth + 1, r);
        parent.kids.append(n);
        if (/^LD frame/.test(r.text.trim())) n.classList.add('closed');
        marks.push(n);
        continue;
      }
      if (r.name === 'end_of_segment' || r.name === 'end_of_stream') {
        marks = [];
        group = null;
        const p = r.name === 'end_of_stream' ? root : seg || root;
        p.kids.append(rowDom(r, p.depth + 1, ''));
        continue;
      }
      if (marks.length) {
        const m = marks[marks.length - 1];
        m.kids.append(rowDom(r, m.depth + 1, ''));
        continue;
      }
      const key = structureOf(r.name);
      if (!group || group.key !== key) {
        const parent = seg || root;
        group = nodeDom('group', key, '', parent.depth + 1, null);
        group.key = key;
        group.segment = seg ? seg.segmentIndex : 0;
        group.first = r;
        group.count = 0;
        group.lo = r.offset;
        parent.kids.append(group);
        groups.push(group);
      }
      group.count++;
      group.hi = FI.syntax.byteRange(r)[1];
      if (r.pay) group.hi = Math.max(group.hi, r.pay[0] + r.pay[1]);
      group.kids.append(rowDom(r, group.depth + 1, key === 'header' ? '' : key + '.'));
    }
    for (const g of groups) {
      g.head.append(FI.el('span', {class: 'sum', text: g.count + (g.count === 1 ? ' element, ' : ' elements, ') +
        'bytes ' + g.lo + '–' + (g.hi - 1) + ' (' + FI.bytes(g.hi - g.lo) + ')'}));
    }
    FI.syntax.groups = groups;
  }

  // The blocks' toggles come from the index in the data; their lines are parsed on the first
  // expansion.
  function addSymbolToggles() {
    const index = FI.data.symbols;
    if (!index) return;
    for (const [offset, count] of index.groups) {
      const owner = offset < byteOwner.length ? byteOwner[offset] : -1;
      if (owner < 0) continue;
      const r = rows[owner];
      if (!r.dom || r.symbols !== undefined) continue;
      r.symbols = offset;
      const t = FI.el('span', {class: 'symt', text: '▸ ' + count + ' symbols'});
      t.addEventListener('click', (ev) => {
        ev.stopPropagation();
        toggleSymbols(r, t);
      });
      r.dom.append(t);
    }
  }

  // The symbols script element is parsed on the first expansion only: on large streams it
  // is much bigger than the syntax.
  function symbolGroupsMap() {
    if (symbolGroups) return symbolGroups;
    symbolGroups = new Map();
    const el = document.getElementById('famc-symbols');
    if (!el) return symbolGroups;
    for (const [offset, lines] of JSON.parse(el.textContent)) symbolGroups.set(offset, lines);
    return symbolGroups;
  }

  function toggleSymbols(r, toggle) {
    if (r.symbolBox) {
      const open = r.symbolBox.style.display === 'none';
      r.symbolBox.style.display = open ? '' : 'none';
      toggle.textContent = (open ? '▾ ' : '▸ ') + toggle.textContent.slice(2);
      return;
    }
    const lines = symbolGroupsMap().get(r.symbols) || [];
    const depth = Number(r.dom.style.getPropertyValue('--d')) + 1;
    const box = FI.el('div', {class: 'symbols'});
    for (const line of lines) {
      const f = line.split('\t');
      const d = FI.el('div', {class: 'row sym', style: '--d:' + depth},
        FI.el('span', {class: 'tw'}), FI.el('span', {class: 'off', text: f[0]}),
        FI.el('span', {class: 'nm', text: f[1]}), FI.el('span', {class: 'val', text: f[2] || ''}),
        f[3] ? FI.el('span', {class: 'cm', text: f[3]}) : null);
      box.append(d);
    }
    r.dom.after(box);
    r.symbolBox = box;
    toggle.textContent = '▾ ' + toggle.textContent.slice(2);
  }

  // A structure line's bytes: those of the elements (and payloads) under it.
  function markRange(r) {
    let lo = Infinity, hi = -Infinity;
    const node = r.dom && r.dom.parentElement;
    if (node && node.kids) {
      for (const el of node.kids.querySelectorAll('.row.el')) {
        const x = rows[Number(el.getAttribute('data-i'))];
        const [a, b] = FI.syntax.byteRange(x);
        lo = Math.min(lo, a);
        hi = Math.max(hi, x.pay ? x.pay[0] + x.pay[1] : b);
      }
    }
    return lo < hi ? [lo, hi] : [0, 0];
  }

  function expandTo(dom) {
    for (let n = dom.parentElement; n; n = n.parentElement) {
      if (n.classList && n.classList.contains('node')) n.classList.remove('closed');
    }
  }

  function onTreeClick(ev) {
    const row = ev.target.closest('.row');
    if (!row) return;
    if (row.classList.contains('fail')) {
      FI.syntax.selectFailure();
      return;
    }
    const node = row.parentElement;
    const isHead = node && node.classList.contains('node') && node.head === row;
    if (isHead && (ev.target.classList.contains('tw') || !row.hasAttribute('data-i'))) {
      node.classList.toggle('closed');
      row.querySelector('.tw').textContent = node.classList.contains('closed') ? '▸' : '▾';
      return;
    }
    if (row.hasAttribute('data-i')) FI.syntax.select(Number(row.getAttribute('data-i')), 'tree');
  }

  function describeBits(b, e) {
    const at = (x) => 'byte ' + Math.floor(x / 8) + (x % 8 ? ' bit ' + (x % 8) : '');
    if (e <= b) return 'at ' + at(b) + ' (no bits)';
    return at(b) + ' – ' + at(e) + ' (' + (e - b) + (e - b === 1 ? ' bit' : ' bits') + ')';
  }

  function bitString(b, e) {
    const bytes = FI.syntax.bytes;
    let s = '';
    for (let x = b; x < e && s.length < 96; x++) s += (bytes[x >> 3] >> (7 - (x & 7))) & 1;
    return s + (e - b > 96 ? '…' : '');
  }

  function showDetail(r) {
    const box = document.getElementById('detail');
    box.textContent = '';
    if (!r) return;
    if (r.kind === 'mark') {
      box.append(FI.el('div', {class: 'path', text: '# ' + r.text}));
      return;
    }
    const [lo, hi] = FI.syntax.byteRange(r);
    const t = FI.el('table');
    const add = (k, v) => t.append(FI.el('tr', null, FI.el('th', {text: k}), FI.el('td', null, v)));
    add('offset', 'byte ' + r.offset);
    add('bits', describeBits(r.b, r.e));
    if (hi > lo) add('bytes', lo + '–' + (hi - 1) + ' (' + FI.bytes(hi - lo) + ')');
    if (r.e > r.b && r.e - r.b <= 64) add('bit string', FI.el('span', {class: 'bits', text: bitString(r.b, r.e)}));
    if (r.value !== '') add('value', FI.el('span', {class: 'mono', text: r.value}));
    if (r.comment) add('comment', r.comment);
    if (r.pay) add('payload', FI.bytes(r.pay[1]) + ' at ' + r.pay[0] + '–' + (r.pay[0] + r.pay[1] - 1));
    for (const k of findingsByRow.get(r.i) || []) {
      const v = FI.data.validation.violations[k];
      add('finding', FI.el('span', {class: 'bad-line', text: v.rule + ': ' + v.message}));
    }
    box.append(FI.el('div', {class: 'path', text: r.name}), t);
  }

  return {
    rows,
    bytes: null,
    groups: [],
    failure: null,  // {offset, message, rule, element} when parsing stopped early

    // The bytes an element's bits touch: [first, end).
    byteRange(r) {
      if (r.kind !== 'el' || r.e <= r.b) return [Math.max(r.offset, 0), Math.max(r.offset, 0)];
      return [Math.floor(r.b / 8), Math.ceil(r.e / 8)];
    },
    owner(byte) { return byteOwner && byte >= 0 && byte < byteOwner.length ? byteOwner[byte] : -1; },
    selected() { return selected; },

    init(bytes) {
      FI.syntax.bytes = bytes || new Uint8Array(0);
      parseRows();
      buildOwners();
      const tree = document.getElementById('tree');
      buildTree(tree);
      if (!trace.ok) {
        const e = trace.error;
        FI.syntax.failure = e;
        failRow = FI.el('div', {class: 'row fail'},
          '✖ parsing stopped at byte ' + e.offset + (e.element ? ' (' + e.element + ')' : '') + ': ' + e.message +
          (e.message.includes(e.rule) ? '' : ' [' + e.rule + ']'));
        tree.append(failRow);
      }
      tree.addEventListener('click', onTreeClick);
      addSymbolToggles();
      const nEl = rows.filter((r) => r.kind === 'el').length;
      document.getElementById('tree-info').textContent =
        FI.int(nEl) + ' elements, ' + FI.int(rows.length - nEl) + ' structure lines' +
        (trace.unparsedLdBuffers ? ' · ' + trace.unparsedLdBuffers + ' LD frame buffers left opaque (no static mesh)' : '') +
        (FI.data.symbols ? ' · CABAC blocks expand to their symbols' + (FI.data.symbols.ok ? '' : ' (up to: ' + FI.data.symbols.error + ')') : '');
      document.getElementById('tree-expand').addEventListener('click', () => {
        for (const n of tree.querySelectorAll('.node')) { n.classList.remove('closed'); n.head.querySelector('.tw').textContent = '▾'; }
      });
      document.getElementById('tree-collapse').addEventListener('click', () => {
        for (const n of tree.querySelectorAll('.node')) { n.classList.add('closed'); n.head.querySelector('.tw').textContent = '▸'; }
      });
      document.getElementById('tree-filter').addEventListener('input', (ev) => {
        const q = ev.target.value.trim().toLowerCase();
        for (const r of rows) {
          if (r.kind !== 'el' || !r.dom) continue;
          const hit = !q || r.name.toLowerCase().includes(q) || r.value.toLowerCase().includes(q);
          r.dom.classList.toggle('hidden-by-filter', !hit);
          if (q && hit) expandTo(r.dom);
        }
      });
    },

    // The row of a finding: the element holding its byte whose name is the finding's element
    // (or a part of it), else the innermost one holding the byte, else where parsing stopped.
    rowOf(offset, element) {
      let best = -1, bestScore = 0;
      for (const r of rows) {
        if (r.kind !== 'el') continue;
        const [lo, hi] = FI.syntax.byteRange(r);
        const inside = (offset >= lo && offset < hi) || (r.pay && offset >= r.pay[0] && offset < r.pay[0] + r.pay[1]) ||
          (hi === lo && offset === lo);
        if (!inside) continue;
        let score = 1;
        if (element && r.name === element) score = 4;
        else if (element && (r.name.startsWith(element + '.') || r.name.startsWith(element + '['))) score = 3;
        else if (element && r.name.endsWith('.' + element)) score = 3;
        else if (r.pay === null || !(offset >= r.pay[0])) score = 2;
        if (score > bestScore) { best = r.i; bestScore = score; }
      }
      return {i: best, score: bestScore};
    },

    // Where a finding is shown: its row, or -1 for the mark of where parsing stopped.
    markFinding(k, v) {
      const f = FI.syntax.failure;
      const found = FI.syntax.rowOf(v.offset, v.element);
      let i = found.i;
      if (f && v.offset >= f.offset && found.score < 3) i = -1;
      if (i < 0 && !f) {
        for (const r of rows) if (r.kind === 'el' && r.offset <= v.offset) i = r.i;
      }
      if (i >= 0) {
        if (!findingsByRow.has(i)) findingsByRow.set(i, []);
        findingsByRow.get(i).push(k);
        const d = rows[i].dom;
        if (d) {
          d.classList.add('finding');
          if (!d.querySelector('.flag')) d.append(FI.el('span', {class: 'flag', text: '⚠ ' + v.rule, title: v.message}));
        }
      }
      return i;
    },

    select(i, from) {
      const r = rows[i];
      if (!r) return;
      if (selected >= 0 && rows[selected].dom) rows[selected].dom.classList.remove('selected');
      if (failRow) failRow.classList.remove('selected');
      selected = i;
      if (r.dom) {
        expandTo(r.dom);
        r.dom.classList.add('selected');
        if (from !== 'tree') r.dom.scrollIntoView({block: 'center'});
      }
      const [lo, hi] = r.kind === 'mark' ? markRange(r) : FI.syntax.byteRange(r);
      FI.hex.highlight(lo, hi, r.kind === 'mark' ? null : r.pay, from !== 'hex');
      showDetail(r);
    },

    selectFailure() {
      const f = FI.syntax.failure;
      if (!f) return;
      if (selected >= 0 && rows[selected].dom) rows[selected].dom.classList.remove('selected');
      selected = -1;
      failRow.classList.add('selected');
      failRow.scrollIntoView({block: 'center'});
      FI.hex.highlight(f.offset, f.offset + 1, null, true);
      const box = document.getElementById('detail');
      box.textContent = '';
      box.append(FI.el('div', {class: 'path bad-line', text: 'parsing stopped at byte ' + f.offset}),
        FI.el('div', {text: f.message}), FI.el('div', {class: 'muted', text: 'rule ' + f.rule}));
    },

    // The first row of a structure ("globalMotion", "LD", "residualLayer1") in a segment.
    rowOfStructure(segment, structure) {
      const layer = /^residualLayer(\d+)$/.exec(structure);
      for (const g of FI.syntax.groups) {
        if (g.segment !== segment) continue;
        if (layer) {
          const k = '.layer[' + layer[1] + ']';
          for (const el of g.kids.querySelectorAll('.row.el')) {
            const r = rows[Number(el.getAttribute('data-i'))];
            if (/Residuals$/.test(g.key) && r.name.includes(k)) return r.i;
          }
        } else if (g.key === structure) {
          return g.first.i;
        }
      }
      return -1;
    },

    // The mark row of LD frame j of a segment.
    rowOfLdFrame(segment, j) {
      let seg = -1;
      for (const r of rows) {
        if (r.kind !== 'mark') continue;
        const m = /animation segment (\d+)/.exec(r.text);
        if (m) { seg = Number(m[1]); continue; }
        if (seg === segment && r.text.trim() === 'LD frame (decoding order ' + j + ')') return r.i;
      }
      return -1;
    },

    symbolsParsed() { return symbolGroups !== null; },
    elementRowCount() { return document.querySelectorAll('#tree .row.el').length; },
    markRowCount() { return document.querySelectorAll('#tree .row.mark, #tree .row.segment').length; },
  };
})();
