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

  function classOf(i) {
    let c = 'b';
    if (i % PER_ROW === 8) c += ' g8';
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
    return c;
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
    for (let row = a; row < b; row++) {
      const base = row * PER_ROW;
      html += '<div class="hx"><span class="o">' + base.toString(16).toUpperCase().padStart(8, '0') + '</span>';
      let ascii = '';
      for (let k = 0; k < PER_ROW; k++) {
        const i = base + k;
        if (i >= n) { html += '<span class="b' + (k === 8 ? ' g8' : '') + '"> </span>'; continue; }
        const cls = classOf(i);
        html += '<span class="' + cls + '" data-i="' + i + '">' + hex2(bytes[i]) + '</span>';
        const ch = bytes[i] >= 32 && bytes[i] < 127 ? FI.esc(String.fromCharCode(bytes[i])) : '.';
        ascii += '<span' + (i >= sel[0] && i < sel[1] ? ' class="sel"' : '') + '>' + ch + '</span>';
      }
      html += '<span class="a">' + ascii + '</span></div>';
    }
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
        const t = ev.target.closest('.b[data-i]');
        if (t) FI.hex.clickByte(Number(t.getAttribute('data-i')));
      });
      box.addEventListener('mousemove', (ev) => {
        const t = ev.target.closest('.b[data-i]');
        status(t ? Number(t.getAttribute('data-i')) : -1);
      });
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
      render(true);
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

    // For the self-test: the byte cells in the DOM, as {index: classes}.
    renderedCells() {
      const out = new Map();
      for (const c of rowsBox.querySelectorAll('.b[data-i]')) out.set(Number(c.getAttribute('data-i')), c.className);
      return out;
    },
    cell(i) { return rowsBox.querySelector('.b[data-i="' + i + '"]'); },
  };
})();
