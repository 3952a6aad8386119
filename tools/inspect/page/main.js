// Starts the page: builds every panel, opens the tab the address names (#tab=syntax), runs the
// self-test on #selftest, and records when it was ready (FI.readyAt, ms since navigation).
'use strict';

FI.showTab = function (name) {
  if (!document.getElementById('panel-' + name)) name = 'summary';
  for (const b of document.querySelectorAll('#tabs button')) b.classList.toggle('on', b.getAttribute('data-tab') === name);
  for (const p of document.querySelectorAll('.panel')) p.classList.toggle('shown', p.id === 'panel-' + name);
  FI.tab = name;
  if (name === 'syntax') FI.hex.refresh();
  if (name === 'view') FI.viewer.shown();
};

(async function start() {
  const D = FI.data;
  document.getElementById('stream-title').textContent = D.stream.name + ' · ' + FI.bytes(D.stream.bytes);
  const bytes = await FI.blob(D.stream.blob);
  const steps = [['summary', FI.summary.init], ['syntax', () => FI.syntax.init(bytes)], ['hex', FI.hex.init],
    ['validation', FI.validation.init], ['ld', FI.ldframes.init], ['view', FI.viewer.init]];
  FI.timings = {scriptsStart: FI.scriptsStart, start: performance.now()};
  for (const [name, init] of steps) {
    try {
      await init();
      FI.timings[name] = performance.now();
    } catch (e) {
      FI.errors.push(name + ': ' + (e && e.message ? e.message : e));
      console.error('famc inspect: the ' + name + ' panel failed:', e);
    }
  }
  const ld = document.querySelector('#tabs button[data-tab="ld"]');
  if (!FI.ldframes.has()) {
    ld.disabled = true;
    ld.title = 'the stream has no LD segment';
  }
  for (const b of document.querySelectorAll('#tabs button')) b.addEventListener('click', () => FI.showTab(b.getAttribute('data-tab')));
  const hash = new URLSearchParams(location.hash.slice(1));
  FI.showTab(hash.get('tab') || 'summary');
  if (hash.has('frame')) FI.viewer.setFrame(Number(hash.get('frame')));
  FI.readyAt = performance.now();
  document.documentElement.setAttribute('data-ready', String(FI.readyAt));
  if (hash.has('selftest')) {
    FI.selftest().then((r) => {
      const pre = document.getElementById('selftest-result');
      pre.textContent = JSON.stringify(r);
      pre.setAttribute('data-done', r.ok ? 'pass' : 'fail');
    }, (e) => {
      const pre = document.getElementById('selftest-result');
      pre.textContent = JSON.stringify({ok: false, problems: ['self-test threw: ' + e], pageErrors: FI.errors});
      pre.setAttribute('data-done', 'fail');
      console.error('famc inspect self-test:', e);
    });
  }
})();
