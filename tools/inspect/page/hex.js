// The hex view: 16 bytes a row, only the rows in sight in the DOM (streams reach megabytes).
// Each byte is shaded by the element it belongs to, so that element boundaries show; the
// selected element's bytes are highlighted, its payload lighter; findings are outlined, the
// byte where parsing stopped is red and what follows it hatched.
'use strict';

FI.hex = (function () {
  const ROW = 18, PER_ROW = 16, OVERSCAN = 8;
  let box, spacer, rowsBox, bytes, n, rowCount;
  let sel = [0, 0], pay = null;
  const findBytes = new Set();
  let failAt = -1, parsedEnd = Infinity;
  let first = -1, last = -1;

  function hex2(v) { return (v < 16 ? '0' : '') + v.toString(16).toUpperCase(); }

  // A byte's classes: the element it belongs to (alternating shades, z0/z1 for an element's
  // own bytes, pz0/pz1 for its payload's), then the selection, findings and failure.
  function classOf(i) {
    let c = '';
    const o = FI.syntax.owner(i);
    if (i >= parsedEnd) c += ' unp';
    else if (o >= 0) {
      const r = FI.syntax.rows[o];
      const [lo, hi] = FI.syntax.byteRange(r);
      c += (i >= lo && i < hi ? ' z' : ' pz') + (o % 2);
    }
    if (i >= sel[0] && i < sel[1]) c += ' sel';
    else if (pay && i >= pay[0] && i < pay[0] + pay[1]) c += ' pay';
    if (findBytes.has(i)) c += ' find';
    if (i === failAt) c += ' fail';
    return c.trim();
  }

  // A row is its offset, then the bytes in hex and as characters, each as runs of bytes of the
  // same classes: one element per run, not per byte, keeps the layout fast. A run carries its
  // first byte (data-b) and its length (data-n); a click finds its byte from its x.
  function rowHtml(row) {
    const base = row * PER_ROW, end = Math.min(n, base + PER_ROW);
    let hex = '', ascii = '', runStart = base, runClass = null, hexText = '', asciiText = '';
    const flush = (upTo) => {
      if (upTo <= runStart) return;
      const attrs = ' data-b="' + runStart + '" data-n="' + (upTo - runStart) + '"' + (runClass ? ' class="' + runClass + '"' : '');
      hex += '<span' + attrs + '>' + hexText + '</span>';
      ascii += '<span' + attrs + '>' + asciiText + '</span>';
      runStart = upTo;
      hexText = asciiText = '';
    };
    for (let i = base; i < end; i++) {
      const c = classOf(i);
      if (c !== runClass) { flush(i); runClass = c; }
      hexText += hex2(bytes[i]) + (i - base === 7 ? '  ' : ' ');
      asciiText += bytes[i] >= 32 && bytes[i] < 127 ? FI.esc(String.fromCharCode(bytes[i])) : '.';
    }
    flush(end);
    return '<div class="hx"><span class="o">' + base.toString(16).toUpperCase().padStart(8, '0') +
      '</span><span class="h">' + hex + '</span><span class="a">' + ascii + '</span></div>';
  }

  let charWidth = 0;
  function measureChar() {
    const probe = FI.el('span', {class: 'hx', style: 'position:absolute;visibility:hidden'}, '0123456789'.repeat(4));
    box.append(probe);
    charWidth = probe.getBoundingClientRect().width / 40;
    probe.remove();
  }

  // The byte under a click in a run: from the x of the click within the row's hex or
  // character column (3 characters a byte, and one more after the eighth; or one).
  function byteAt(ev) {
    const run = ev.target.closest('span[data-b]');
    if (!run) return -1;
    const area = run.parentElement;
    if (!charWidth) measureChar();
    const col = Math.floor((ev.clientX - area.getBoundingClientRect().left) / (charWidth || 7));
    const rowBase = Math.floor(Number(run.getAttribute('data-b')) / PER_ROW) * PER_ROW;
    const k = area.classList.contains('h') ? (col < 24 ? Math.floor(col / 3) : Math.floor((col - 1) / 3)) : col;
    return Math.min(Math.max(rowBase + k, rowBase), Math.min(n, rowBase + PER_ROW) - 1);
  }

  function render(force) {
    const top = box.scrollTop, h = box.clientHeight || 600;
    const a = Math.max(0, Math.floor(top / ROW) - OVERSCAN);
    const b = Math.min(rowCount, Math.ceil((top + h) / ROW) + OVERSCAN);
    if (!force && a === first && b === last) return;
    first = a;
    last = b;
    rowsBox.style.transform = 'translateY(' + a * ROW + 'px)';
    let html = '';
    for (let row = a; row < b; row++) html += rowHtml(row);
    rowsBox.innerHTML = html;
  }

  function status(i) {
    const s = document.getElementById('hex-status');
    if (i < 0 || i >= n) { s.textContent = ''; return; }
    const o = FI.syntax.owner(i);
    let text = 'byte ' + i + ' (0x' + i.toString(16).toUpperCase() + ') = 0x' + hex2(bytes[i]);
    if (i >= parsedEnd) text += ' · not parsed';
    else if (o >= 0) {
      const r = FI.syntax.rows[o];
      const [lo, hi] = FI.syntax.byteRange(r);
      text += (i >= lo && i < hi ? ' · ' : ' · payload of ') + r.name;
    }
    s.textContent = text;
  }

  return {
    init() {
      box = document.getElementById('hex');
      bytes = FI.syntax.bytes;
      n = bytes.length;
      rowCount = Math.ceil(n / PER_ROW);
      spacer = FI.el('div', {class: 'hex-spacer', style: 'height:' + rowCount * ROW + 'px'});
      rowsBox = FI.el('div', {class: 'hex-rows'});
      box.append(spacer, rowsBox);
      const f = FI.syntax.failure;
      if (f) {
        failAt = Math.min(f.offset, n - 1);
        // What the trace reached: the end of its last element.
        let end = 0;
        for (const r of FI.syntax.rows) {
          if (r.kind !== 'el') continue;
          end = Math.max(end, FI.syntax.byteRange(r)[1], r.pay ? r.pay[0] + r.pay[1] : 0);
        }
        parsedEnd = Math.max(end, failAt + 1);
      }
      box.addEventListener('scroll', () => render(false));
      box.addEventListener('click', (ev) => {
        const i = byteAt(ev);
        if (i >= 0) FI.hex.clickByte(i);
      });
      box.addEventListener('mousemove', (ev) => status(byteAt(ev)));
      render(true);
    },

    clickByte(i) {
      const o = FI.syntax.owner(i);
      status(i);
      if (o >= 0) FI.syntax.select(o, 'hex');
      else if (FI.syntax.failure && i >= failAt) FI.syntax.selectFailure();
    },

    // Bytes [lo, hi) selected, `payload` ([offset, size]) lighter; `scroll` brings lo in sight.
    highlight(lo, hi, payload, scroll) {
      sel = [lo, hi];
      pay = payload;
      if (scroll && n > 0) FI.hex.scrollTo(lo);
      else render(true);
    },

    scrollTo(i) {
      if (!box) return;
      const row = Math.floor(Math.min(Math.max(i, 0), n - 1) / PER_ROW);
      const h = box.clientHeight || 600;
      const y = row * ROW;
      if (y < box.scrollTop || y + ROW > box.scrollTop + h) box.scrollTop = Math.max(0, y - h / 3);
      render(true);
    },

    addFinding(offset) {
      if (offset >= 0 && offset < n) findBytes.add(offset);
    },
    refresh() { render(true); },

    // For the self-test: the bytes in the DOM, index -> classes (from the hex column's runs).
    renderedCells() {
      const out = new Map();
      for (const run of rowsBox.querySelectorAll('.h > span[data-b]')) {
        const b0 = Number(run.getAttribute('data-b')), len = Number(run.getAttribute('data-n'));
        for (let i = b0; i < b0 + len; i++) out.set(i, run.className);
      }
      return out;
    },
    // Clicks byte i where it is drawn, as a user would (for the self-test); false if not in sight.
    clickAt(i) {
      const run = [...rowsBox.querySelectorAll('.h > span[data-b]')].find((r) => {
        const b0 = Number(r.getAttribute('data-b'));
        return i >= b0 && i < b0 + Number(r.getAttribute('data-n'));
      });
      if (!run) return false;
      if (!charWidth) measureChar();
      const area = run.parentElement.getBoundingClientRect();
      const k = i % PER_ROW;
      const x = area.left + (3 * k + (k >= 8 ? 1 : 0) + 1) * charWidth;
      const y = run.getBoundingClientRect().top + ROW / 2;
      run.dispatchEvent(new MouseEvent('click', {bubbles: true, clientX: x, clientY: y}));
      return true;
    },
    classesOf(i) { const c = FI.hex.renderedCells(); return c.has(i) ? c.get(i) : null; },
  };
})();
