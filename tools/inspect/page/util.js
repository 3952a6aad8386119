// famc inspect: shared helpers and the page's data. Plain scripts in one global, FI; standard
// DOM, SVG and WebGL only, so that the page works alike in Chromium and Firefox.
'use strict';

const FI = {
  scriptsStart: performance.now(),
  errors: [],  // failures of the page itself, for the self-test
  tabs: {},    // name -> {show(), hide()}
};

window.addEventListener('error', (e) => FI.errors.push(String(e.message || e)));

FI.data = JSON.parse(document.getElementById('famc-data').textContent);

// An element: FI.el('div', {class: 'x', onclick: f}, child, 'text', ...).
FI.el = function (tag, attrs, ...kids) {
  const e = document.createElement(tag);
  if (attrs) {
    for (const [k, v] of Object.entries(attrs)) {
      if (v === undefined || v === null || v === false) continue;
      if (k.startsWith('on')) e.addEventListener(k.slice(2), v);
      else if (k === 'text') e.textContent = v;
      else if (k === 'html') e.innerHTML = v;
      else e.setAttribute(k, v === true ? '' : v);
    }
  }
  for (const k of kids) {
    if (k === undefined || k === null || k === false) continue;
    e.append(k instanceof Node ? k : String(k));
  }
  return e;
};

FI.esc = (s) => String(s).replace(/[&<>"]/g, (c) => ({'&': '&amp;', '<': '&lt;', '>': '&gt;', '"': '&quot;'}[c]));

// An SVG element from markup: the HTML parser puts <svg> in the SVG namespace by itself.
FI.svg = function (markup) {
  const d = document.createElement('div');
  d.innerHTML = markup;
  return d.firstElementChild;
};

FI.int = (n) => Number(n).toLocaleString('en-US');
FI.num = (x, digits = 4) => {
  if (x === null || x === undefined || !isFinite(x)) return '–';
  if (x === 0) return '0';
  return Number(x).toPrecision(digits).replace(/(\.\d*?)0+(e|$)/, '$1$2').replace(/\.(e|$)/, '$1');
};
// Short, for axis ticks: 3 digits, exponents below 0.001.
FI.short = (x) => (x !== 0 && Math.abs(x) < 1e-3 ? Number(x).toExponential(2) : FI.num(x, 3));
FI.bytes = (n) => FI.int(n) + (n === 1 ? ' byte' : ' bytes');

// The binary arrays: base64 in script elements, decoded once, on first use; those marked
// data-deflated are zlib streams, inflated with the standard DecompressionStream. A promise
// of a Uint8Array (null for id -1).
FI.blobCache = new Map();
FI.blob = function (id) {
  if (id === undefined || id === null || id < 0) return Promise.resolve(null);
  if (!FI.blobCache.has(id)) FI.blobCache.set(id, FI.decodeBlob(id));
  return FI.blobCache.get(id);
};
FI.decodeBlob = async function (id) {
  const el = document.getElementById('famc-blob-' + id);
  const bin = atob(el.textContent);
  let out = new Uint8Array(bin.length);
  for (let i = 0; i < bin.length; i++) out[i] = bin.charCodeAt(i);
  if (el.hasAttribute('data-deflated')) {
    // One write in, the chunks read by hand: several times faster than through a Response.
    const ds = new DecompressionStream('deflate');
    const writer = ds.writable.getWriter();
    writer.write(out);
    writer.close();
    const reader = ds.readable.getReader();
    const parts = [];
    let total = 0;
    for (;;) {
      const {value, done} = await reader.read();
      if (done) break;
      parts.push(value);
      total += value.length;
    }
    out = new Uint8Array(total);
    let at = 0;
    for (const p of parts) {
      out.set(p, at);
      at += p.length;
    }
  }
  return out;
};

FI.transformNames = ['lifting', 'DCT', 'LD', 'lifting+LD', 'DCT+LD'];
FI.transformName = (t) => FI.transformNames[t] || ('transform ' + t);
FI.normalPredNames = ['delta', 'skinning', 'tangent skinning', 'per normal'];
FI.ldPredNames = ['delta', 'linear', 'non-linear', 'per vertex {linear, non-linear}', 'per vertex {linear, delta}'];
FI.frameTypeNames = ['I', 'P', 'B'];

// The parts of a segment's stacked bar: label, colour, the tree structure they are in.
FI.partInfo = function (key) {
  const fixed = {
    header: ['segment header', '#868e96', 'header'],
    globalMotion: ['global motion', '#f59f00', 'globalMotion'],
    partition: ['partition', '#ae3ec9', 'partition'],
    affineTransforms: ['affine transforms', '#c2255c', 'affineTransforms'],
    weights: ['weights', '#74b816', 'weights'],
    normalPredictors: ['normal predictors', '#0ca678', 'normalPredictors'],
    residualHeaders: ['residual headers', '#495057', 'coordResiduals'],
    liftLD: ['lifting+LD header', '#5f3dc4', 'liftLD'],
    ldHeader: ['LD header', '#343a40', 'LD'],
    ldI: ['LD I frames', '#d9480f', 'LD'],
    ldP: ['LD P frames', '#1c7ed6', 'LD'],
    ldB: ['LD B frames', '#37b24d', 'LD'],
  };
  if (fixed[key]) return {label: fixed[key][0], color: fixed[key][1], structure: fixed[key][2]};
  const m = /^residualLayer(\d+)$/.exec(key);
  if (m) {
    const l = Number(m[1]);
    const blues = ['#1864ab', '#1c7ed6', '#4dabf7', '#74c0fc', '#a5d8ff'];
    return {label: 'residual layer ' + l, color: blues[l % blues.length], structure: 'residualLayer' + l};
  }
  return {label: key, color: '#adb5bd', structure: key};
};

// The heat map's colours (the turbo ramp, seven stops), for t in [0, 1].
FI.heatStops = [[48, 18, 59], [70, 134, 251], [26, 228, 182], [162, 252, 60], [250, 187, 57], [228, 70, 10], [122, 4, 3]];
FI.heatColor = function (t, out, at) {
  const s = FI.heatStops;
  const x = Math.min(Math.max(t, 0), 1) * (s.length - 1);
  const i = Math.min(Math.floor(x), s.length - 2);
  const f = x - i;
  for (let c = 0; c < 3; c++) out[at + c] = (s[i][c] + (s[i + 1][c] - s[i][c]) * f) / 255;
};

// Sorted numbers: the index of the last entry <= x (or 0).
FI.floorIndex = function (sorted, x) {
  let lo = 0, hi = sorted.length - 1, best = 0;
  while (lo <= hi) {
    const mid = (lo + hi) >> 1;
    if (sorted[mid] <= x) { best = mid; lo = mid + 1; } else hi = mid - 1;
  }
  return best;
};

FI.nextFrame = () => new Promise((resolve) => requestAnimationFrame(() => requestAnimationFrame(resolve)));
