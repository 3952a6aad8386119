// The validation panel: famc validate's findings (rule id, element, offset, message), each
// linked to its element in the tree and its byte in the hex view.
'use strict';

FI.validation = (function () {
  const D = FI.data;
  const links = [];  // per finding: its row, or -1 for where parsing stopped

  function open(k) {
    const v = D.validation.violations[k];
    FI.showTab('syntax');
    if (links[k] >= 0) FI.syntax.select(links[k], 'link');
    else FI.syntax.selectFailure();
    FI.hex.scrollTo(v.offset);
  }

  return {
    links,
    open,
    init() {
      const V = D.validation;
      V.violations.forEach((v, k) => {
        links.push(FI.syntax.markFinding(k, v));
        FI.hex.addFinding(v.offset);
      });
      FI.hex.refresh();
      const panel = document.getElementById('panel-validation');
      const card = FI.el('div', {class: 'card'});
      card.append(FI.el('h2', {text: 'famc validate'}));
      const scope = V.meshChecked ? 'syntax, CABAC consumption and the decoding process checked (with the static mesh)'
        : 'syntax checked' + (D.stream.vertices === undefined ? ' (no static mesh: the decoding rules were not checked)' : '');
      if (V.conforms) card.append(FI.el('div', {class: 'ok-line', text: 'The stream conforms: ' + scope + '.'}));
      else card.append(FI.el('div', {class: 'bad-line', text: V.violations.length + (V.violations.length === 1 ? ' finding' : ' findings') + ' (' + scope + ')'}));
      if (V.violations.length) {
        const t = FI.el('table', {class: 'grid findings'});
        t.append(FI.el('tr', null, ...['rule', 'element', 'offset', 'message', 'shown'].map((h) => FI.el('th', {text: h}))));
        V.violations.forEach((v, k) => {
          const at = FI.el('a', {text: 'byte ' + v.offset, class: 'finding-link', 'data-k': k});
          at.addEventListener('click', () => open(k));
          const where = links[k] >= 0 ? FI.syntax.rows[links[k]].name : 'where parsing stopped';
          t.append(FI.el('tr', null, FI.el('td', {class: 'rule', text: v.rule}), FI.el('td', {class: 'mono', text: v.element || '–'}),
            FI.el('td', null, at), FI.el('td', {class: 'msg', text: v.message}), FI.el('td', {class: 'mono', text: where})));
        });
        card.append(t);
      }
      const f = FI.syntax.failure;
      if (f) {
        card.append(FI.el('h3', {text: 'Where the trace stopped'}),
          FI.el('div', null, FI.el('a', {text: 'byte ' + f.offset, onclick: () => { FI.showTab('syntax'); FI.syntax.selectFailure(); }}),
            ': ' + f.message + (f.message.includes(f.rule) ? '' : ' [' + f.rule + ']')),
          FI.el('div', {class: 'muted', text: 'The tree, the hex view and the 3D view show the stream up to there.'}));
      }
      if (D.view && D.view.decodeError) {
        card.append(FI.el('h3', {text: 'Decoding'}), FI.el('div', {class: 'bad-line', text: D.view.decodeError}),
          FI.el('div', {class: 'muted', text: D.view.staticMesh ? 'Nothing decoded: the 3D view shows the static mesh.'
            : 'The 3D view shows the frames decoded before the failure.'}));
      }
      panel.append(card);
      const badge = document.getElementById('stream-status');
      if (V.conforms && D.trace.ok) { badge.textContent = 'conforms'; badge.className = 'badge ok'; }
      else { badge.textContent = V.violations.length + (V.violations.length === 1 ? ' finding' : ' findings'); badge.className = 'badge bad'; }
    },
  };
})();
