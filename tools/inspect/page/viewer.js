// The 3D view: the decoded animation with three.js (Debian's libjs-three, inlined), played,
// scrubbed, orbited, shaded flat or smooth, with its wireframe; the quality, spatial and
// temporal layers the stream has are each one decode of the report; with the original, the
// per-vertex error as a heat map, its legend and the per-frame max error and RMSE.
'use strict';

FI.viewer = (function () {
  const D = FI.data;
  const V = D.view || {available: false};
  const BG = 0xe9ecf1;
  let renderer, scene, camera, controls, mesh, wire, geometry, material;
  let cur = null;  // the prepared variant shown
  let frame = 0;
  let playing = false, speed = 1, clock = 0, lastTick = 0;
  const ui = {};
  let colorMode = 'none', relative = false, normalsMode = 'computed', smooth = true;
  let follow = null;  // the camera follows the mesh (chosen on the first frame shown)
  const prepared = new Map();

  // 16-bit coordinates from their stored form: per frame the difference from the frame
  // before, high bytes then low bytes (report_view.cc).
  function coordinates(planes, perFrame) {
    const count = planes.length / 2;
    const q = new Uint16Array(count);
    for (let i = 0; i < count; i++) q[i] = (planes[i] << 8) | planes[count + i];
    for (let i = perFrame; i < count; i++) q[i] += q[i - perFrame];  // modulo 2^16, as stored
    return q;
  }

  // A variant's arrays, decoded from its blobs on first use.
  async function prepare(k) {
    if (prepared.has(k)) return prepared.get(k);
    const v = V.variants[k];
    const src = v.base !== undefined ? V.variants[v.base] : v;
    const p = {v, k, src, n: v.frames.length, verts: v.vertices};
    p.pick = v.pick || null;
    p.vmap = v.vertexMap !== undefined ? new Uint32Array((await FI.blob(v.vertexMap)).buffer) : null;
    p.srcVerts = src.vertices;
    p.coords = coordinates(await FI.blob(src.coords), 3 * src.vertices);
    p.lo = src.lo;
    p.step = src.step;
    const f = await FI.blob(v.faces);
    p.index = v.wideIndex ? new Uint32Array(f.buffer) : new Uint16Array(f.buffer);
    p.normals = src.normals >= 0 ? new Int8Array((await FI.blob(src.normals)).buffer) : null;
    p.colors = await FI.blob(src.colors);
    p.heat = v.error ? await FI.blob(v.error.heat) : null;
    p.times = v.frames.map((g) => (V.times && V.times[g] !== undefined ? V.times[g] : g * 40));
    p.rel = p.times.map((t) => t - p.times[0]);
    prepared.set(k, p);
    return p;
  }

  function sourceFrame(p, k) { return p.pick ? p.pick[k] : k; }

  function setGeometry(p) {
    if (geometry) geometry.dispose();
    geometry = new THREE.BufferGeometry();
    const pos = new THREE.BufferAttribute(new Float32Array(p.verts * 3), 3);
    pos.setUsage(THREE.DynamicDrawUsage);
    geometry.setAttribute('position', pos);
    const col = new THREE.BufferAttribute(new Float32Array(p.verts * 3), 3);
    col.setUsage(THREE.DynamicDrawUsage);
    geometry.setAttribute('color', col);
    const nor = new THREE.BufferAttribute(new Float32Array(p.verts * 3), 3);
    nor.setUsage(THREE.DynamicDrawUsage);
    geometry.setAttribute('normal', nor);
    geometry.setIndex(new THREE.BufferAttribute(p.index, 1));
    mesh.geometry = geometry;
    wire.geometry = geometry;
  }

  // The bounding sphere of every frame shown (lo, step: the quantisation's box).
  function animationSphere(p) {
    const lo = p.lo, hi = [0, 1, 2].map((c) => p.lo[c] + 65535 * p.step[c]);
    return {center: new THREE.Vector3((lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, (lo[2] + hi[2]) / 2),
            radius: Math.max(1e-9, Math.hypot(hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]) / 2)};
  }

  // The camera holds the whole animation in view; or, when the mesh travels far compared to
  // its size ('follow'), the current frame, moving with it.
  function fitCamera(p) {
    const s = follow ? geometry.boundingSphere : animationSphere(p);
    const center = s.center.clone(), r = Math.max(1e-9, s.radius);
    const dist = r / Math.sin((camera.fov * Math.PI) / 360) * 1.05;
    camera.near = dist / 100;
    camera.far = dist * 100;
    camera.position.set(center.x + dist * 0.35, center.y + dist * 0.3, center.z + dist * 0.89);
    camera.updateProjectionMatrix();
    controls.target.copy(center);
    controls.update();
  }

  function fillFrame() {
    const p = cur, k = frame, n = p.verts;
    const s = sourceFrame(p, k);
    const pos = geometry.attributes.position.array;
    // Vertex i of the frame is vertex at(i) of the stored frame it comes from.
    const q = p.coords, base = s * p.srcVerts * 3, vmap = p.vmap;
    const at = (i) => base + 3 * (vmap ? vmap[i] : i);
    for (let i = 0; i < n; i++) {
      const a = at(i);
      for (let c = 0; c < 3; c++) pos[3 * i + c] = p.lo[c] + q[a + c] * p.step[c];
    }
    geometry.attributes.position.needsUpdate = true;
    if (smooth) {
      if (normalsMode === 'decoded' && p.normals) {
        const nor = geometry.attributes.normal.array, src = p.normals;
        for (let i = 0; i < n; i++) {
          const a = at(i);
          for (let c = 0; c < 3; c++) nor[3 * i + c] = src[a + c] / 127;
        }
        geometry.attributes.normal.needsUpdate = true;
      } else {
        geometry.computeVertexNormals();
      }
    }
    const col = geometry.attributes.color.array;
    if (colorMode === 'heat' && p.heat) {
      // A derived decode's heat map is its root's (the same values), picked like its frames.
      const e = p.v.error, scale = e.heatMax / 255 / (e.max || 1);
      const fromBase = e.heatFromBase, hb = fromBase ? s * p.srcVerts : k * n;
      for (let i = 0; i < n; i++) FI.heatColor(p.heat[hb + (fromBase && vmap ? vmap[i] : i)] * scale, col, 3 * i);
      geometry.attributes.color.needsUpdate = true;
    } else if (colorMode === 'colors' && p.colors) {
      for (let i = 0; i < n; i++) {
        const a = at(i);
        for (let c = 0; c < 3; c++) col[3 * i + c] = p.colors[a + c] / 255;
      }
      geometry.attributes.color.needsUpdate = true;
    }
    geometry.computeBoundingSphere();
  }

  function render() {
    if (renderer) renderer.render(scene, camera);
  }

  function resize() {
    if (!renderer) return;
    const wrap = document.getElementById('view-canvas-wrap');
    const w = wrap.clientWidth, h = wrap.clientHeight;
    if (!w || !h) return;
    renderer.setSize(w, h, false);
    camera.aspect = w / h;
    camera.updateProjectionMatrix();
    render();
  }

  function updateMaterial() {
    material.flatShading = !smooth;
    material.vertexColors = colorMode === 'none' ? THREE.NoColors : THREE.VertexColors;
    material.color.set(colorMode === 'none' ? 0xb9c6d8 : 0xffffff);
    material.needsUpdate = true;
  }

  function label() {
    const p = cur;
    const g = p.v.frames[frame];
    const t = V.times && V.times[g] !== undefined ? ' · t = ' + (V.times[g] / 1000).toFixed(3) + ' s' : '';
    ui.frameLabel.textContent = V.staticMesh ? 'static mesh (nothing decoded)'
      : 'frame ' + (frame + 1) + ' / ' + p.n + ' (output frame ' + g + ')' + t;
  }

  function setFrame(k) {
    if (!cur) return;
    frame = Math.min(Math.max(0, k | 0), cur.n - 1);
    ui.slider.value = String(frame);
    fillFrame();
    if (follow && ui.fitted) {
      const d = geometry.boundingSphere.center.clone().sub(controls.target);
      camera.position.add(d);
      controls.target.add(d);
      controls.update();
    }
    label();
    plotMarker();
    render();
  }

  function tick(now) {
    if (!playing) return;
    const dt = lastTick ? now - lastTick : 0;
    lastTick = now;
    const p = cur;
    const t0 = p.times[0], span = p.times[p.n - 1] - t0;
    const step = p.n > 1 ? Math.max(1, span / (p.n - 1)) : 40;
    clock += dt * speed;
    if (clock > span + step) clock = 0;
    const k = FI.floorIndex(p.rel, clock);
    if (k !== frame) setFrame(k);
    requestAnimationFrame(tick);
  }

  function play(on) {
    playing = on && cur && cur.n > 1;
    ui.play.textContent = playing ? '❚❚ Pause' : '▶ Play';
    if (playing) {
      clock = cur.times[frame] - cur.times[0];
      lastTick = 0;
      requestAnimationFrame(tick);
    }
  }

  async function useVariant(k) {
    const keepFrame = cur ? cur.v.frames[frame] : 0;
    const p = await prepare(k);
    cur = p;
    setGeometry(cur);
    ui.slider.max = String(Math.max(0, cur.n - 1));
    ui.slider.disabled = cur.n < 2;
    ui.decodeInfo.textContent = cur.v.label + ': ' + FI.int(cur.verts) + ' vertices, ' + FI.int(cur.v.triangles) + ' triangles, ' +
      cur.n + ' frames shown' + (cur.n < cur.v.decodedFrames ? ' of ' + cur.v.decodedFrames : '') +
      (cur.v.ok ? '' : ' · decoding failed: ' + cur.v.message);
    updateHeatUi();
    const k2 = FI.floorIndex(cur.v.frames, keepFrame);
    if (!ui.fitted) {
      frame = k2;
      fillFrame();
      if (follow === null) follow = animationSphere(cur).radius > 2.5 * geometry.boundingSphere.radius;
      ui.follow.value = follow ? 'follow' : 'fixed';
      fitCamera(cur);
      ui.fitted = true;
    }
    setFrame(k2);
    drawPlot();
  }

  // The selects: each layer kind the stream has; a choice is a decode of the report.
  function layerSelects(box) {
    const dims = [['q', 'quality layers', V.qualityLayers], ['s', 'spatial layers', V.spatialLayers], ['t', 'temporal levels', V.temporalLevels]];
    ui.selects = {};
    for (const [d, name, count] of dims) {
      const values = [...new Set(V.variants.map((v) => v[d]))].sort((a, b) => (a < 0 ? 1e9 : a) - (b < 0 ? 1e9 : b));
      if (values.length < 2) continue;
      const sel = FI.el('select', {id: 'layer-' + d});
      for (const x of values) sel.append(FI.el('option', {value: x, text: x < 0 ? 'all (' + count + ')' : x + ' of ' + count}));
      sel.value = '-1';
      sel.addEventListener('change', () => chooseLayers(d));
      ui.selects[d] = sel;
      box.append(FI.el('div', null, FI.el('label', null, name + ' ', sel)));
    }
  }

  async function chooseLayers(changed) {
    const want = {q: -1, s: -1, t: -1};
    for (const d of Object.keys(ui.selects)) want[d] = Number(ui.selects[d].value);
    let k = V.variants.findIndex((v) => v.q === want.q && v.s === want.s && v.t === want.t);
    if (k < 0) {
      // Not decoded in this combination: keep the choice just made, the others at all layers.
      k = V.variants.findIndex((v) => ['q', 's', 't'].every((d) => v[d] === (d === changed ? want[d] : -1)));
      for (const d of Object.keys(ui.selects)) ui.selects[d].value = String(k >= 0 ? V.variants[k][d] : -1);
    }
    if (k >= 0) await useVariant(k);
  }

  function updateHeatUi() {
    const e = cur && cur.v.error;
    if (!ui.legend) return;
    ui.legend.style.display = e ? '' : 'none';
    if (!e) return;
    const diag = e.diagonal || 1;
    const show = (x) => (relative ? FI.short(100 * x / diag) + '%' : FI.short(x));
    ui.legendTicks.replaceChildren(FI.el('span', {text: show(0)}), FI.el('span', {text: show(e.max / 2)}),
      FI.el('span', {text: show(e.max)}));
    ui.legendCap.textContent = 'max |error| = ' + FI.num(e.max, 6) + ' (' + FI.num(100 * e.max / diag, 4) + '% of the diagonal ' +
      FI.num(diag, 5) + '), frame ' + e.maxFrame + ', vertex ' + e.maxVertex + ' · RMSE ' + FI.num(e.rmse, 6) + ' · KG ' + FI.num(e.kg, 5) + '%';
    ui.legend.setAttribute('data-max', String(e.max));
  }

  // Per-frame max error and RMSE of the decode shown.
  function drawPlot() {
    if (!ui.plot) return;
    const e = cur && cur.v.error;
    ui.plotBox.style.display = e ? '' : 'none';
    if (!e) return;
    const W = 300, H = 150, L = 58, B = 20, T = 8;
    const xs = e.frameIndex, n = xs.length;
    const x0 = xs[0], x1 = Math.max(xs[n - 1], x0 + 1);
    const ymax = Math.max(...e.frameMax, 1e-30);
    const X = (g) => L + (W - L - 6) * (g - x0) / (x1 - x0);
    const Y = (y) => T + (H - T - B) * (1 - y / ymax);
    const line = (arr) => arr.map((y, i) => X(xs[i]).toFixed(1) + ',' + Y(y).toFixed(1)).join(' ');
    let svg = '<svg width="' + W + '" height="' + H + '" role="img" aria-label="error per frame">';
    svg += '<line class="axis" x1="' + L + '" y1="' + (H - B) + '" x2="' + (W - 6) + '" y2="' + (H - B) + '"/>';
    svg += '<line class="axis" x1="' + L + '" y1="' + T + '" x2="' + L + '" y2="' + (H - B) + '"/>';
    svg += '<text x="' + (L - 4) + '" y="' + (T + 8) + '" text-anchor="end">' + FI.short(ymax) + '</text>';
    svg += '<text x="' + (L - 4) + '" y="' + (H - B) + '" text-anchor="end">0</text>';
    svg += '<text x="' + L + '" y="' + (H - 4) + '">frame ' + x0 + '</text><text x="' + (W - 6) + '" y="' + (H - 4) + '" text-anchor="end">' + x1 + '</text>';
    svg += '<polyline fill="none" stroke="#e03131" stroke-width="1.5" points="' + line(e.frameMax) + '"/>';
    svg += '<polyline fill="none" stroke="#1c7ed6" stroke-width="1.5" points="' + line(e.frameRmse) + '"/>';
    svg += '<line id="plot-marker" x1="0" y1="' + T + '" x2="0" y2="' + (H - B) + '" stroke="#1d2330" stroke-dasharray="2 2"/>';
    svg += '<rect x="' + L + '" y="' + T + '" width="' + (W - L - 6) + '" height="' + (H - T - B) + '" fill="transparent" id="plot-hit"/>';
    const el = FI.svg(svg + '</svg>');
    el.addEventListener('click', (ev) => {
      const r = el.getBoundingClientRect();
      const g = x0 + (ev.clientX - r.left - L) / (W - L - 6) * (x1 - x0);
      setFrame(FI.floorIndex(cur.v.frames, Math.round(g)));
    });
    ui.plot.replaceChildren(el);
    plotMarker();
  }

  function plotMarker() {
    const m = document.getElementById('plot-marker');
    const e = cur && cur.v.error;
    if (!m || !e) return;
    const xs = e.frameIndex, x0 = xs[0], x1 = Math.max(xs[xs.length - 1], x0 + 1);
    const x = 58 + (300 - 58 - 6) * (cur.v.frames[frame] - x0) / (x1 - x0);
    m.setAttribute('x1', x.toFixed(1));
    m.setAttribute('x2', x.toFixed(1));
  }

  function buildUi() {
    const side = document.getElementById('view-side');
    const bar = document.getElementById('view-bar');
    ui.play = FI.el('button', {type: 'button', id: 'view-play', text: '▶ Play'});
    ui.play.addEventListener('click', () => play(!playing));
    ui.slider = FI.el('input', {type: 'range', id: 'view-slider', min: 0, max: 0, value: 0, step: 1});
    ui.slider.addEventListener('input', () => setFrame(Number(ui.slider.value)));
    ui.frameLabel = FI.el('span', {id: 'view-frame', class: 'muted'});
    const speedSel = FI.el('select', {id: 'view-speed', title: 'playback speed'});
    for (const s of [0.1, 0.25, 0.5, 1, 2, 4]) speedSel.append(FI.el('option', {value: s, text: s + '×'}));
    speedSel.value = '1';
    speedSel.addEventListener('change', () => { speed = Number(speedSel.value); });
    bar.append(ui.play, ui.slider, ui.frameLabel, FI.el('label', null, 'speed ', speedSel));

    const grp = (title, ...kids) => FI.el('div', {class: 'grp'}, FI.el('div', {class: 't', text: title}), ...kids);
    const layers = FI.el('div');
    layerSelects(layers);
    if (!layers.childNodes.length) layers.append(FI.el('div', {class: 'muted', text: 'the stream has no scalable layers'}));
    ui.decodeInfo = FI.el('div', {class: 'muted'});
    side.append(grp('Decode', layers, ui.decodeInfo));

    const flat = FI.el('input', {type: 'radio', name: 'shade', value: 'flat', id: 'shade-flat'});
    const sm = FI.el('input', {type: 'radio', name: 'shade', value: 'smooth', id: 'shade-smooth', checked: true});
    const wf = FI.el('input', {type: 'checkbox', id: 'wireframe'});
    const onShade = () => { smooth = sm.checked; updateMaterial(); fillFrame(); render(); };
    flat.addEventListener('change', onShade);
    sm.addEventListener('change', onShade);
    wf.addEventListener('change', () => { wire.visible = wf.checked; render(); });
    const shading = [FI.el('label', null, flat, 'flat'), FI.el('label', null, sm, 'smooth'), FI.el('label', null, wf, 'wireframe')];
    if (V.variants.some((v) => (v.base !== undefined ? V.variants[v.base] : v).normals >= 0)) {
      const ns = FI.el('select', {id: 'normals-mode'}, FI.el('option', {value: 'computed', text: 'normals from the surface'}),
        FI.el('option', {value: 'decoded', text: 'decoded normals'}));
      ns.addEventListener('change', () => { normalsMode = ns.value; fillFrame(); render(); });
      shading.push(FI.el('div', null, ns));
    }
    const reset = FI.el('button', {type: 'button', text: 'Reset view'});
    reset.addEventListener('click', () => { fitCamera(cur); render(); });
    ui.follow = FI.el('select', {id: 'camera-mode', title: 'what the camera keeps in view'},
      FI.el('option', {value: 'fixed', text: 'camera: the whole animation'}),
      FI.el('option', {value: 'follow', text: 'camera: follow the mesh'}));
    ui.follow.addEventListener('change', () => { follow = ui.follow.value === 'follow'; fitCamera(cur); render(); });
    shading.push(FI.el('div', null, ui.follow));
    shading.push(FI.el('div', {style: 'margin-top:6px'}, reset,
      FI.el('span', {class: 'muted', text: ' drag: orbit · right-drag / shift-drag: pan · wheel: zoom'})));
    side.append(grp('Shading', ...shading));

    const colour = FI.el('select', {id: 'color-mode'}, FI.el('option', {value: 'none', text: 'plain'}));
    const hasError = V.variants.some((v) => v.error);
    if (hasError) colour.append(FI.el('option', {value: 'heat', text: 'error heat map'}));
    if (V.variants.some((v) => (v.base !== undefined ? V.variants[v.base] : v).colors >= 0)) colour.append(FI.el('option', {value: 'colors', text: 'decoded colours'}));
    colour.addEventListener('change', () => { colorMode = colour.value; updateMaterial(); fillFrame(); render(); });
    const colourKids = [colour];
    if (hasError) {
      const scale = FI.el('select', {id: 'heat-scale'}, FI.el('option', {value: 'abs', text: 'absolute error'}),
        FI.el('option', {value: 'rel', text: 'relative to the diagonal'}));
      scale.addEventListener('change', () => { relative = scale.value === 'rel'; updateHeatUi(); });
      ui.legendTicks = FI.el('div', {class: 'ticks'});
      ui.legendCap = FI.el('div', {class: 'cap', id: 'legend-caption'});
      ui.legend = FI.el('div', {class: 'heat-legend', id: 'heat-legend'}, FI.el('div', {class: 'ramp'}), ui.legendTicks, ui.legendCap);
      colourKids.push(FI.el('div', null, scale), ui.legend,
        FI.el('div', {class: 'muted', text: 'per vertex, its largest coordinate error |original − decoded| in the frame'}));
      colorMode = 'heat';
      colour.value = 'heat';
    }
    side.append(grp('Colour', ...colourKids));
    if (hasError) {
      ui.plot = FI.el('div', {id: 'error-plot'});
      ui.plotBox = grp('Error per frame', FI.el('div', {class: 'legend'},
        FI.el('span', null, FI.el('span', {class: 'sw', style: 'background:#e03131'}), 'max abs error'),
        FI.el('span', null, FI.el('span', {class: 'sw', style: 'background:#1c7ed6'}), 'RMSE')), ui.plot);
      side.append(ui.plotBox);
    }
    if (V.decodeError) side.append(grp('Decoding', FI.el('div', {class: 'bad-line', text: V.decodeError})));
  }

  return {
    available() { return !!(V.available && V.variants && V.variants.length); },
    async init() {
      const panel = document.getElementById('panel-view');
      if (!FI.viewer.available()) {
        panel.replaceChildren(FI.el('div', {class: 'view-msg'}, FI.el('h2', {text: 'No 3D view'}),
          FI.el('div', {text: V.reason || 'nothing was decoded'})));
        return;
      }
      if (typeof THREE === 'undefined') throw new Error('three.js is missing from the page');
      const canvas = document.getElementById('view-canvas');
      renderer = new THREE.WebGLRenderer({canvas, antialias: true, preserveDrawingBuffer: true});
      renderer.setPixelRatio(window.devicePixelRatio || 1);
      renderer.setClearColor(BG, 1);
      scene = new THREE.Scene();
      camera = new THREE.PerspectiveCamera(35, 1, 0.01, 100);
      scene.add(camera);
      scene.add(new THREE.HemisphereLight(0xffffff, 0x444455, 0.55));
      const key = new THREE.DirectionalLight(0xffffff, 0.75);
      key.position.set(0.5, 1, 1.5);
      camera.add(key);
      material = new THREE.MeshPhongMaterial({color: 0xb9c6d8, specular: 0x222222, shininess: 25, side: THREE.DoubleSide});
      mesh = new THREE.Mesh(new THREE.BufferGeometry(), material);
      wire = new THREE.Mesh(mesh.geometry, new THREE.MeshBasicMaterial({color: 0x1b2430, wireframe: true, transparent: true, opacity: 0.35}));
      wire.visible = false;
      scene.add(mesh, wire);
      controls = new THREE.OrbitControls(camera, canvas);
      controls.screenSpacePanning = true;
      controls.addEventListener('change', render);
      buildUi();
      updateMaterial();
      FI.timings.viewSetup = performance.now();
      await prepare(0);
      FI.timings.viewData = performance.now();
      await useVariant(0);
      if (typeof ResizeObserver !== 'undefined') new ResizeObserver(resize).observe(document.getElementById('view-canvas-wrap'));
      window.addEventListener('resize', resize);
    },
    shown() { resize(); },
    setFrame,
    frames() { return cur ? cur.n : 0; },
    current() { return frame; },
    play,
    // The drawing buffer's pixels that differ from the background (self-test).
    pixels() {
      render();
      const gl = renderer.getContext();
      const w = gl.drawingBufferWidth, h = gl.drawingBufferHeight;
      const px = new Uint8Array(w * h * 4);
      gl.readPixels(0, 0, w, h, gl.RGBA, gl.UNSIGNED_BYTE, px);
      return {w, h, px};
    },
    background: [(BG >> 16) & 255, (BG >> 8) & 255, BG & 255],
  };
})();
