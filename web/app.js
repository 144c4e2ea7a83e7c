// The playground page: scenario and formula editing with live errors, risk bounds,
// Monte Carlo runs in Web Workers, and the results (SVG figure rendered here on the main
// thread: plotters measures text through the DOM). All maths is in the wasm package.
import init, * as rs from './pkg/riskstl.js';
import { WorkerPool, defaultWorkerCount } from './pool.js';
import { renderSummary } from './summary.js';

const $ = (id) => document.getElementById(id);
const state = {
  scenario: null, // the scenario object being edited (the source of truth)
  preset: 'paper',
  mode: 'both',
  workers: defaultWorkerCount(),
  summary: null, // ScenarioSummary of the last valid scenario
  running: false,
};
window.riskstl = { ready: false, lastResult: null, lastRuns: null, lastSvg: null, state };

// ---------- URL hash: the whole state, so a link reproduces it ----------
function toBase64Url(text) {
  const bytes = new TextEncoder().encode(text);
  let bin = '';
  for (const b of bytes) bin += String.fromCharCode(b);
  return btoa(bin).replace(/\+/g, '-').replace(/\//g, '_').replace(/=+$/, '');
}
function fromBase64Url(s) {
  const bin = atob(s.replace(/-/g, '+').replace(/_/g, '/'));
  return new TextDecoder().decode(Uint8Array.from(bin, (c) => c.charCodeAt(0)));
}
function saveHash() {
  const payload = { scenario: state.scenario, preset: state.preset, mode: state.mode, workers: state.workers };
  history.replaceState(null, '', `#state=${toBase64Url(JSON.stringify(payload))}`);
}
/** The state in the URL hash: null without one, { error } when it cannot be read. */
function loadHash() {
  if (!location.hash || location.hash === '#') return null;
  const m = /^#state=([A-Za-z0-9_-]+)$/.exec(location.hash);
  if (!m) return { error: 'the link has no "#state=..." part that this page wrote' };
  try {
    const saved = JSON.parse(fromBase64Url(m[1]));
    if (!saved || typeof saved !== 'object' || !saved.scenario || typeof saved.scenario !== 'object') {
      return { error: 'the link\'s state has no scenario' };
    }
    return saved;
  } catch (e) {
    return { error: `the link's state is not valid (${e && e.message ? e.message : e})` };
  }
}

// ---------- errors ----------
function describe(err) {
  if (!err || typeof err !== 'object') return String(err);
  let where = '';
  if (err.field) where += `${err.field}: `;
  if (err.span) where += `line ${err.span.line}, column ${err.span.column}: `;
  return `${where}${err.message}`;
}
function escapeHtml(s) {
  return s.replace(/[&<>"']/g, (c) => ({ '&': '&amp;', '<': '&lt;', '>': '&gt;', '"': '&quot;', "'": '&#39;' })[c]);
}

// ---------- formula editor with the error span highlighted ----------
const formulaEl = $('formula');
const backdrop = $('formula-backdrop');
function highlight(text, span) {
  if (!span) {
    backdrop.innerHTML = escapeHtml(text) + '\n';
    return;
  }
  const start = Math.min(span.start, text.length);
  const end = Math.max(start, Math.min(span.end, text.length));
  const marked = end > start ? text.slice(start, end) : ' ';
  backdrop.innerHTML = `${escapeHtml(text.slice(0, start))}<mark>${escapeHtml(marked)}</mark>${escapeHtml(text.slice(end))}\n`;
}
formulaEl.addEventListener('scroll', () => {
  backdrop.scrollTop = formulaEl.scrollTop;
});

function parseOptions() {
  const s = state.summary;
  return s ? { dt: s.dt, variables: s.variables } : undefined;
}

/** Live check of the formula text alone (cheap: the parser only). */
function checkFormula() {
  const text = formulaEl.value;
  try {
    const parsed = rs.parse(text, parseOptions());
    $('formula-error').textContent = '';
    formulaEl.removeAttribute('aria-invalid');
    highlight(text, null);
    $('formula-info').textContent = `len(φ) = ${parsed.horizon} steps · ${parsed.predicates.length} predicates · ${parsed.definitions.length} definitions`;
    return true;
  } catch (err) {
    $('formula-error').textContent = `Error at ${describe(err)}`;
    formulaEl.setAttribute('aria-invalid', 'true');
    highlight(text, err.span);
    $('formula-info').textContent = '';
    return false;
  }
}

// ---------- scenario JSON editor ----------
const jsonEl = $('scenario-json');
function showScenarioJson() {
  jsonEl.value = JSON.stringify(state.scenario, null, 2);
}

/** Where `field` (a serde path such as "agents[1].initial_state") is in the JSON text:
 * the key of its last object member, found by walking the path; null if not found. */
export function locateField(text, field) {
  let pos = 0;
  const parts = String(field).match(/[^.[\]]+|\[\d+\]/g) || [];
  let found = null;
  for (let i = 0; i < parts.length; i++) {
    const part = parts[i];
    if (part.startsWith('[')) continue;
    // the i-th key named `part` after pos (an array index before it skips that many)
    const idx = i + 1 < parts.length && parts[i + 1].startsWith('[') ? Number(parts[i + 1].slice(1, -1)) : 0;
    const key = `"${part}"`;
    let at = text.indexOf(key, pos);
    if (at < 0) return found;
    found = at;
    pos = at + key.length;
    if (idx > 0) {
      // skip idx elements of the array: the idx-th top-level comma at depth 1
      let depth = 0;
      let k = text.indexOf('[', pos);
      let count = 0;
      for (let j = k; j >= 0 && j < text.length; j++) {
        const c = text[j];
        if (c === '[' || c === '{') depth++;
        else if (c === ']' || c === '}') depth--;
        else if (c === ',' && depth === 1 && ++count === idx) {
          pos = j + 1;
          break;
        }
        if (depth === 0) break;
      }
    }
  }
  return found;
}
function lineColumn(text, offset) {
  const before = text.slice(0, offset).split('\n');
  return { line: before.length, column: before[before.length - 1].length + 1 };
}

/** The scenario error as shown under the JSON editor: position in the editor's text and the field. */
function describeScenarioError(err, text) {
  if (err && err.span) return describe(err);
  if (err && err.field && err.field !== 'formula') {
    const at = locateField(text, err.field);
    if (at !== null) {
      const { line, column } = lineColumn(text, at);
      return `line ${line}, column ${column}: field ${err.field}: ${err.message}`;
    }
  }
  return describe(err);
}

/** risk_bounds.definitions entries naming no definition of the formula (null when the
 * formula does not parse). */
function staleDeltaNames() {
  const defs = state.scenario?.risk_bounds?.definitions;
  if (!defs || typeof defs !== 'object') return [];
  let names;
  try {
    names = new Set(rs.parse(state.scenario.formula ?? '', parseOptions()).definitions.map((d) => d.name));
  } catch {
    return [];
  }
  return Object.keys(defs).filter((n) => !names.has(n));
}

function renderStaleDeltas() {
  const stale = staleDeltaNames();
  const box = $('stale-deltas');
  box.replaceChildren();
  if (!stale.length) return;
  box.append(`Risk bounds for definitions that are no longer in the formula: ${stale.join(', ')}. `);
  const fix = Object.assign(document.createElement('button'), { type: 'button', textContent: 'Remove them' });
  fix.dataset.testid = 'remove-stale-deltas';
  fix.addEventListener('click', () => {
    const defs = { ...(state.scenario.risk_bounds?.definitions ?? {}) };
    for (const n of stale) delete defs[n];
    state.scenario.risk_bounds = { ...(state.scenario.risk_bounds ?? {}), definitions: defs };
    showScenarioJson();
    validate();
    saveHash();
    markStale();
  });
  box.append(fix);
}

function setBlocked(reason) {
  $('run-blocked').textContent = reason ? `Run is disabled: ${reason}` : '';
  $('run').disabled = state.running || !!reason;
  $('sweep-run').disabled = state.running || !!reason;
}

/** Full validation of the scenario (the editor's text, so that positions point into it);
 * updates the tables; returns true when valid. */
function validate() {
  renderStaleDeltas();
  const text = jsonEl.value;
  try {
    state.summary = rs.validateScenario(text);
    $('scenario-error').textContent = '';
    jsonEl.removeAttribute('aria-invalid');
    renderTables();
    setBlocked(runsProblem());
    return true;
  } catch (err) {
    const msg = describeScenarioError(err, text);
    $('scenario-error').textContent = msg;
    jsonEl.setAttribute('aria-invalid', 'true');
    setBlocked(`the scenario is invalid (${msg})`);
    return false;
  }
}

function setScenario(scenario, { fromJsonEditor = false } = {}) {
  state.scenario = scenario;
  if (!fromJsonEditor) showScenarioJson();
  if (formulaEl.value !== scenario.formula) formulaEl.value = scenario.formula ?? '';
  $('runs').value = scenario.runs ?? 10;
  $('seed').value = scenario.seed ?? 1;
  $('runs-error').textContent = '';
  $('preset-description').textContent = typeof scenario.description === 'string' ? scenario.description : '';
  validate();
  checkFormula();
  saveHash();
  markStale();
}

function debounce(fn, ms) {
  let t = null;
  return (...a) => {
    clearTimeout(t);
    t = setTimeout(() => fn(...a), ms);
  };
}

const onJsonInput = debounce(() => {
  const text = jsonEl.value;
  let obj;
  try {
    obj = JSON.parse(text);
  } catch {
    // Let the library point at the JSON mistake (line and column of this text).
    try {
      rs.validateScenario(text);
    } catch (err) {
      $('scenario-error').textContent = describe(err);
    }
    jsonEl.setAttribute('aria-invalid', 'true');
    setBlocked('the scenario JSON is malformed');
    markStale();
    return;
  }
  setScenario(obj, { fromJsonEditor: true });
}, 250);
jsonEl.addEventListener('input', onJsonInput);

const onFormulaInput = debounce(() => {
  state.scenario.formula = formulaEl.value;
  showScenarioJson();
  if (checkFormula()) validate();
  else {
    renderStaleDeltas();
    setBlocked('the formula has an error (see under the formula)');
  }
  saveHash();
  markStale();
}, 120);
formulaEl.addEventListener('input', () => {
  highlight(formulaEl.value, null);
  onFormulaInput();
});

// ---------- risk bounds and predicates ----------
function renderTables() {
  const s = state.summary;
  if (!s) return;
  renderSweepDefinitions();
  const tbody = $('deltas').querySelector('tbody');
  tbody.replaceChildren();
  // A δ set on a definition applies to the predicates written in it (their origin); a
  // definition made only of other definitions has none of its own: read-only.
  const own = new Set(s.predicates.map((p) => p.origin).filter(Boolean));
  for (const d of s.definitions) {
    const tr = document.createElement('tr');
    const id = `delta-${d.name}`;
    tr.innerHTML = `<th scope="row"><label for="${escapeHtml(id)}"><code>${escapeHtml(d.name)}</code></label></th><td class="num">${d.predicates}</td><td></td>`;
    const input = document.createElement('input');
    input.id = id;
    input.dataset.testid = `delta-${d.name}`;
    if (own.has(d.name)) {
      Object.assign(input, { type: 'number', min: '0.001', max: '0.999', step: '0.01' });
      const set = state.scenario.risk_bounds?.definitions?.[d.name];
      input.value = set ?? d.delta ?? '';
      input.placeholder = 'default';
      input.setAttribute('aria-label', `risk bound δ of ${d.name}`);
      input.addEventListener('change', () => setDelta(d.name, input.value, input));
    } else {
      Object.assign(input, { type: 'text', readOnly: true });
      input.value = d.delta ?? 'mixed';
      input.dataset.readonly = 'composite';
      input.title = 'Built from other definitions: edit the δ of its parts';
      input.setAttribute('aria-label', `risk bound δ of ${d.name} (read-only: the δ of its parts)`);
    }
    tr.lastElementChild.append(input);
    if (!own.has(d.name)) tr.lastElementChild.append(Object.assign(document.createElement('span'), { className: 'info', textContent: ' from its parts' }));
    tbody.append(tr);
  }
  const pbody = $('predicates').querySelector('tbody');
  pbody.replaceChildren();
  for (const p of s.predicates) {
    const tr = document.createElement('tr');
    tr.innerHTML = `<td><code>${escapeHtml(p.text)}</code></td><td>${escapeHtml(p.origin ?? '—')}</td><td class="num">${p.delta ?? '—'}</td>`;
    pbody.append(tr);
  }
}

function setDelta(name, value, input) {
  const rb = { ...(state.scenario.risk_bounds ?? {}) };
  const defs = { ...(rb.definitions ?? {}) };
  const v = Number(value);
  if (value !== '' && !(Number.isFinite(v) && v > 0 && v < 1)) {
    input?.setCustomValidity('δ must be a number in (0, 1)');
    input?.reportValidity();
    $('scenario-error').textContent = `risk bound of ${name}: δ must be a number in (0, 1), not ${value}`;
    return;
  }
  input?.setCustomValidity('');
  if (value === '') delete defs[name];
  else defs[name] = v;
  markStale();
  state.scenario.risk_bounds = { ...rb, definitions: defs };
  showScenarioJson();
  validate();
  saveHash();
}

// ---------- run controls ----------
/** Why the Runs / Seed fields cannot be used ('' when they can). */
function runsProblem() {
  const runs = $('runs').value.trim();
  const seed = $('seed').value.trim();
  const r = Number(runs);
  if (runs === '' || !Number.isInteger(r) || r < 1 || r > 10000) return `Runs must be a whole number from 1 to 10000, not "${runs}"`;
  const sd = Number(seed);
  if (seed === '' || !Number.isInteger(sd) || sd < 0 || sd > Number.MAX_SAFE_INTEGER) return `Seed must be a whole number >= 0, not "${seed}"`;
  return '';
}
for (const [id, key] of [['runs', 'runs'], ['seed', 'seed']]) {
  $(id).addEventListener('change', () => {
    const problem = runsProblem();
    $('runs-error').textContent = problem;
    if (problem) {
      $(id).setAttribute('aria-invalid', 'true');
      setBlocked(problem);
      return;
    }
    $('runs').removeAttribute('aria-invalid');
    $('seed').removeAttribute('aria-invalid');
    state.scenario[key] = Number($(id).value);
    showScenarioJson();
    validate();
    saveHash();
    markStale();
  });
}
$('workers').addEventListener('change', () => {
  const v = Number($('workers').value);
  if (Number.isInteger(v) && v >= 1) state.workers = v;
  saveHash();
});
for (const r of document.querySelectorAll('input[name=mode]')) {
  r.addEventListener('change', () => {
    state.mode = r.value;
    saveHash();
    markStale();
  });
}

let pool = null;
let timer = null;
function setProgress(done, total, t0, note = '') {
  const p = $('progress');
  p.max = Math.max(total, 1);
  p.value = done;
  p.setAttribute('aria-valuetext', `${done} of ${total} runs`);
  const secs = ((performance.now() - t0) / 1000).toFixed(1);
  $('progress-text').textContent = `${done} / ${total} runs · ${secs} s${note}`;
}

// ---------- results: stale and partial marking ----------
const resultsEl = $('results');
function markStale() {
  if (!window.riskstl.lastResult) return;
  resultsEl.dataset.stale = 'true';
  const note = $('results-note');
  note.hidden = false;
  note.textContent = 'Out of date: the scenario, the settings or the run changed since these results. Press Run to update them.';
}
function markFresh(partial) {
  resultsEl.dataset.stale = 'false';
  resultsEl.dataset.partial = partial ? 'true' : 'false';
  const note = $('results-note');
  note.hidden = !partial;
  note.textContent = partial ? `Partial results: ${partial.done} of ${partial.total} runs (cancelled).` : '';
}

function getPool() {
  if (!pool || pool.size !== state.workers) {
    if (pool) pool.cancel();
    pool = new WorkerPool(state.workers);
  }
  return pool;
}

async function run() {
  if (state.running || !validate() || runsProblem()) return;
  state.running = true;
  setBlocked('a run is in progress');
  $('cancel').disabled = false;
  const kinds = state.mode === 'both' ? ['nominal', 'tightened'] : [state.mode];
  const runs = state.scenario.runs ?? 10;
  const scenario = structuredClone(state.scenario);
  const mode = state.mode;
  const total = runs * kinds.length;
  const t0 = performance.now();
  let done = 0;
  setProgress(0, total, t0);
  timer = setInterval(() => setProgress(done, total, t0), 250);
  try {
    const pl = getPool();
    await pl.prepare(scenario);
    const out = await pl.runAll(kinds, runs, (d) => {
      done = d;
      setProgress(done, total, t0);
    });
    const wall = (performance.now() - t0) / 1000;
    if (out.cancelled) {
      const finished = Object.values(out.results).reduce((n, rs_) => n + rs_.length, 0);
      setProgress(done, total, t0, ' · cancelled');
      if (finished > 0) {
        showResults(scenario, mode, out.results, wall, { done: finished, total });
      } else {
        markStale();
      }
      return;
    }
    const r0 = performance.now();
    showResults(scenario, mode, out.results, wall, null);
    window.riskstl.lastRenderMs = performance.now() - r0;
    setProgress(done, total, t0, ' · done');
  } catch (err) {
    setProgress(done, total, t0, ` · failed: ${describe(err)}`);
    markStale();
  } finally {
    clearInterval(timer);
    state.running = false;
    $('cancel').disabled = true;
    validate();
  }
}

// The last shown results: what the figures and the inspector draw from.
const shown = { scenario: null, mode: 'both', byKind: null, highlight: null, panels: [] };

function plotWidth(el, columns) {
  const w = el.clientWidth || resultsEl.clientWidth || 600;
  const cols = w >= 940 ? columns : 1;
  return Math.max(240, Math.floor((w - (cols - 1) * 10) / cols) - 2);
}

function drawFigures() {
  if (!shown.byKind) return;
  const exp = new rs.Experiment(shown.scenario);
  try {
    const nominal = shown.byKind.nominal ?? [];
    const tightened = shown.byKind.tightened ?? [];
    const kinds = (nominal.length ? 1 : 0) + (tightened.length ? 1 : 0);
    const width = plotWidth($('plot'), Math.max(kinds, 1));
    const panels = exp.figurePanels(nominal, tightened, { width, highlight: shown.highlight });
    shown.panels = panels;
    window.riskstl.panels = panels.map(({ kind, title, info, positions }) => ({ kind, title, info, positions }));
    $('plot').replaceChildren(
      ...panels.map((pn) => {
        const div = document.createElement('div');
        div.className = 'panel-fig';
        div.dataset.testid = `panel-${pn.kind}`;
        div.dataset.kind = pn.kind;
        div.dataset.clipped = String(pn.info.clipped);
        div.innerHTML = pn.svg;
        div.addEventListener('click', (ev) => pickAt(pn, div, ev));
        return div;
      }),
    );
    const tw = plotWidth($('time-plot'), Math.max(kinds, 1));
    const plots = [];
    for (const [kind, runs, title] of [
      ['nominal', nominal, 'Type 1 (nominal)'],
      ['tightened', tightened, 'Type 2 (risk-tightened)'],
    ]) {
      if (!runs.length) continue;
      const div = document.createElement('div');
      div.dataset.testid = `time-${kind}`;
      div.innerHTML = exp.timePlot(kind, runs, tw, `${title}: median, δ-quantile band, zero line`);
      plots.push(div);
    }
    $('time-plot').replaceChildren(...plots);
    renderInspector(exp);
  } finally {
    exp.free();
  }
}

/** Picks the run whose trajectory passes closest to the clicked point of a panel. */
function pickAt(panel, div, ev) {
  const svg = div.querySelector('svg');
  if (!svg) return;
  const rect = svg.getBoundingClientRect();
  const vb = svg.viewBox && svg.viewBox.baseVal && svg.viewBox.baseVal.width ? svg.viewBox.baseVal : { width: Number(svg.getAttribute('width')), height: Number(svg.getAttribute('height')) };
  const sx = ((ev.clientX - rect.left) * vb.width) / rect.width;
  const sy = ((ev.clientY - rect.top) * vb.height) / rect.height;
  const [l, t, r, b] = panel.info.frame;
  if (sx < l || sx > r || sy < t || sy > b) return;
  const x = panel.info.x[0] + ((sx - l) / (r - l)) * (panel.info.x[1] - panel.info.x[0]);
  const y = panel.info.y[1] - ((sy - t) / (b - t)) * (panel.info.y[1] - panel.info.y[0]);
  const runs = shown.byKind[panel.kind] ?? [];
  let best = null;
  for (const run of runs) {
    for (const s of run.fine_states) {
      for (const [i, j] of panel.positions) {
        const d = (s[i] - x) ** 2 + (s[j] - y) ** 2;
        if (!best || d < best.d) best = { d, run: run.run };
      }
    }
  }
  if (best) selectRun(panel.kind, best.run);
}

function selectRun(kind, index) {
  shown.highlight = index;
  shown.inspectKind = kind;
  $('run-select').value = `${kind}:${index}`;
  drawFigures();
}

const fmtNum = (x, d = 3) => (x === null || x === undefined ? '—' : Number.isFinite(x) ? x.toFixed(d) : String(x));

function renderInspector(exp) {
  const sel = $('run-select');
  const options = [];
  for (const kind of ['nominal', 'tightened']) {
    for (const r of shown.byKind[kind] ?? []) {
      options.push([`${kind}:${r.run}`, `${kind === 'nominal' ? 'Type 1' : 'Type 2'} run ${r.run} · ${r.satisfied ? 'satisfies' : 'violates'} φ${r.fallbacks ? ` · ${r.fallbacks} fallbacks` : ''}`]);
    }
  }
  const current = shown.highlight === null ? '' : `${shown.inspectKind}:${shown.highlight}`;
  sel.replaceChildren(new Option('— pick a run —', ''), ...options.map(([v, l]) => new Option(l, v)));
  sel.value = current;
  $('inspector').hidden = options.length === 0;
  const table = $('run-table');
  const plot = $('run-time-plot');
  if (!current) {
    table.replaceChildren();
    plot.replaceChildren();
    return;
  }
  const run = (shown.byKind[shown.inspectKind] ?? []).find((r) => r.run === shown.highlight);
  if (!run) return;
  const rows = exp.runDetails(run);
  const names = rows.length ? Object.keys(rows[0].robustness) : [];
  const head = ['t [s]', 'status', 'fallback', 'nodes', 'solve ms', 'applied input', ...names.map((n) => `ρ ${n}`)];
  const body = rows
    .map(
      (r) =>
        `<tr><td>${r.time_s.toFixed(2)}</td><td>${escapeHtml(String(r.status ?? 'none'))}</td><td>${escapeHtml(r.fallback ? String(typeof r.fallback === 'object' ? JSON.stringify(r.fallback) : r.fallback) : '—')}</td><td>${r.nodes}${r.reused ? ' (reused)' : ''}</td><td>${r.solve_ms.toFixed(1)}</td><td>${r.input.map((u) => u.toFixed(3)).join(', ')}</td>${names
          .map((n) => `<td class="${r.robustness[n] !== null && r.robustness[n] < 0 ? 'bad' : ''}">${fmtNum(r.robustness[n])}</td>`)
          .join('')}</tr>`,
    )
    .join('');
  table.innerHTML = `<table><caption>Control steps of ${shown.inspectKind} run ${run.run} (seed ${run.seed}): φ ${run.satisfied ? 'satisfied' : 'violated'}, robustness ${fmtNum(run.robustness)}</caption><thead><tr>${head.map((h) => `<th scope="col">${escapeHtml(h)}</th>`).join('')}</tr></thead><tbody>${body}</tbody></table>`;
  const div = document.createElement('div');
  div.innerHTML = exp.timePlot(shown.inspectKind, [run], plotWidth(plot, 1), `${shown.inspectKind} run ${run.run}: robustness over time`);
  plot.replaceChildren(div);
}

$('run-select').addEventListener('change', () => {
  const v = $('run-select').value;
  if (!v) {
    shown.highlight = null;
    drawFigures();
    return;
  }
  const [kind, idx] = v.split(':');
  selectRun(kind, Number(idx));
});

function renderPaperCompare(scenario, results) {
  const box = $('paper-compare');
  if (scenario.name !== 'paper') {
    box.hidden = true;
    return;
  }
  const goal = (r) => (r && r.runs ? `${r.subformulas?.goal ?? '—'}/${r.runs}` : '—');
  box.hidden = false;
  box.innerHTML = `<div class="table-scroll"><table><caption>The paper's reported numbers beside ours (runs reaching the goal, <code>goal = F[2,3] reach</code>)</caption>
<thead><tr><th scope="col"></th><th scope="col">Type 1 (nominal)</th><th scope="col">Type 2 (risk-tightened)</th></tr></thead>
<tbody><tr><th scope="row">Paper (Section VI, 100 runs)</th><td>16/100</td><td>98/100</td></tr>
<tr><th scope="row">This run</th><td>${goal(results.nominal)}</td><td>${goal(results.tightened)}</td></tr></tbody></table></div>
<p class="info">The paper leaves open the start positions, input and state bounds, the noise distribution and its scaling, the cost weights, the solver limits and how a failed solve is handled; the preset's description lists the choices made here. Numbers of the same order, not identical ones, are what to expect.</p>`;
}

function showResults(scenario, mode, byKind, wallSeconds, partial) {
  const exp = new rs.Experiment(scenario);
  try {
    const nominal = (byKind.nominal ?? []).filter(Boolean);
    const tightened = (byKind.tightened ?? []).filter(Boolean);
    const results = exp.results(nominal, tightened);
    if (partial) results.partial = partial;
    window.riskstl.lastResult = results;
    window.riskstl.lastRuns = { nominal, tightened };
    window.riskstl.lastWallSeconds = wallSeconds;
    window.riskstl.lastSvg = exp.svg(nominal, tightened);
    Object.assign(shown, { scenario, mode, byKind: { nominal, tightened }, highlight: null, inspectKind: null });
    renderSummary($('summary'), results, mode, scenario.control_period);
    renderPaperCompare(scenario, results);
    $('download-json').disabled = false;
    $('download-svg').disabled = false;
  } finally {
    exp.free();
  }
  drawFigures();
  markFresh(partial);
}

let lastWidth = 0;
window.addEventListener(
  'resize',
  debounce(() => {
    const w = resultsEl.clientWidth;
    if (w !== lastWidth) {
      lastWidth = w;
      drawFigures();
      drawSweep();
    }
  }, 200),
);

function cancel() {
  if (pool) pool.cancel();
}

// ---------- δ sweep ----------
const sweepState = { running: false, result: null };
function renderSweepDefinitions() {
  const sel = $('sweep-definition');
  const names = (state.summary?.checks ?? []).map((c) => c.name);
  const keep = sel.value;
  sel.replaceChildren(...names.map((n) => new Option(n, n)));
  if (names.includes(keep)) sel.value = keep;
}
function parseDeltas(text) {
  const parts = text.split(',').map((x) => x.trim()).filter((x) => x !== '');
  const ds = parts.map(Number);
  if (!parts.length || ds.some((d) => !(Number.isFinite(d) && d > 0 && d < 1))) return null;
  return ds;
}
function sweepProgress(done, total, note = '') {
  const p = $('sweep-progress');
  p.max = Math.max(total, 1);
  p.value = done;
  $('sweep-progress-text').textContent = `${done} / ${total} runs${note}`;
}
async function runSweep() {
  if (state.running || !validate()) return;
  const definition = $('sweep-definition').value;
  const deltas = parseDeltas($('sweep-deltas').value);
  const runs = Number($('sweep-runs').value);
  $('sweep-error').textContent = '';
  if (!definition) return void ($('sweep-error').textContent = 'The formula has no risk-bounded definition to sweep.');
  if (!deltas) return void ($('sweep-error').textContent = 'δ values: comma-separated numbers in (0, 1), e.g. 0.05,0.1,0.2');
  if (!Number.isInteger(runs) || runs < 1 || runs > 10000) return void ($('sweep-error').textContent = 'Runs per δ: a whole number from 1 to 10000');
  state.running = true;
  sweepState.running = true;
  setBlocked('a sweep is in progress');
  $('sweep-cancel').disabled = false;
  const base = structuredClone(state.scenario);
  const total = runs * (1 + deltas.length);
  let offset = 0;
  const points = [];
  let nominal = null;
  const result = () => ({ definition, runs, seed: base.seed ?? 1, nominal, points });
  try {
    const pl = getPool();
    const jobs = [[null, base], ...deltas.map((d) => {
      const s = structuredClone(base);
      s.risk_bounds = { ...(s.risk_bounds ?? {}), definitions: { ...(s.risk_bounds?.definitions ?? {}), [definition]: d } };
      return [d, s];
    })];
    for (const [delta, scenario] of jobs) {
      const kind = delta === null ? 'nominal' : 'tightened';
      await pl.prepare(scenario);
      const out = await pl.runAll([kind], runs, (d) => sweepProgress(offset + d, total));
      if (out.cancelled) {
        sweepProgress(offset, total, ' · cancelled');
        return;
      }
      offset += runs;
      const exp = new rs.Experiment(scenario);
      try {
        const point = exp.sweepPoint(kind, definition, delta, out.results[kind]);
        if (delta === null) nominal = point;
        else points.push(point);
      } finally {
        exp.free();
      }
      sweepState.result = result();
      window.riskstl.lastSweep = sweepState.result;
      drawSweep();
    }
    sweepProgress(total, total, ' · done');
  } catch (err) {
    sweepProgress(offset, total, ` · failed: ${describe(err)}`);
  } finally {
    state.running = false;
    sweepState.running = false;
    $('sweep-cancel').disabled = true;
    validate();
  }
}
function drawSweep() {
  const r = sweepState.result;
  if (!r || !r.nominal) return;
  const done = r.points.length;
  $('sweep-plot').innerHTML = done ? rs.sweepSvg(r, plotWidth($('sweep-plot'), 1)) : '';
  const ci = (c) => `[${c[0].toFixed(2)}, ${c[1].toFixed(2)}]`;
  const row = (label, p) =>
    `<tr><th scope="row">${label}</th><td>${p.violations}/${p.runs} = ${p.violation_rate.toFixed(3)} <span class="ci">${ci(p.violation_ci)}</span>${p.delta !== null ? (p.violation_rate <= p.delta ? ' <span class="good">≤ δ</span>' : ' <span class="bad">&gt; δ</span>') : ''}</td><td>${p.satisfied}/${p.runs} <span class="ci">${ci(p.satisfied_ci)}</span></td><td>${p.mean_cost.toFixed(3)}</td><td>${p.fallbacks} (${p.runs_with_fallback} runs)</td></tr>`;
  $('sweep-table').innerHTML = `<div class="table-scroll"><table><caption>δ sweep of <code>${escapeHtml(r.definition)}</code>: ${r.runs} runs per point, seed ${r.seed} (95% Wilson intervals)</caption><thead><tr><th scope="col">Controller</th><th scope="col">${escapeHtml(r.definition)} violated (worst step)</th><th scope="col">φ satisfied</th><th scope="col">mean closed-loop cost</th><th scope="col">fallback steps</th></tr></thead><tbody>${row('nominal', r.nominal)}${r.points.map((p) => row(`tightened, δ = ${p.delta}`, p)).join('')}</tbody></table></div>`;
}
$('sweep-run').addEventListener('click', runSweep);
$('sweep-cancel').addEventListener('click', cancel);

function download(name, type, text) {
  const url = URL.createObjectURL(new Blob([text], { type }));
  const a = Object.assign(document.createElement('a'), { href: url, download: name });
  document.body.append(a);
  a.click();
  a.remove();
  setTimeout(() => URL.revokeObjectURL(url), 1000);
}

$('run').addEventListener('click', run);
$('cancel').addEventListener('click', cancel);
$('download-json').addEventListener('click', () =>
  download('results.json', 'application/json', JSON.stringify(window.riskstl.lastResult, null, 2)),
);
$('download-svg').addEventListener('click', () => download('figure.svg', 'image/svg+xml', window.riskstl.lastSvg));
function loadPreset() {
  state.preset = $('preset').value;
  setScenario(rs.preset(state.preset));
}
$('load-preset').addEventListener('click', loadPreset);
$('preset').addEventListener('change', loadPreset);

// ---------- start ----------
await init();
$('version').textContent = rs.version();
const presetSelect = $('preset');
for (const name of rs.presetNames()) presetSelect.append(new Option(name, name));
const saved = loadHash();
if (saved && saved.error) {
  const box = $('hash-error');
  box.hidden = false;
  box.textContent = `Could not restore the state from the link: ${saved.error}. Showing the default preset (${state.preset}) instead.`;
}
if (saved && saved.scenario) {
  state.preset = saved.preset ?? 'paper';
  state.mode = ['both', 'nominal', 'tightened'].includes(saved.mode) ? saved.mode : 'both';
  if (Number.isInteger(saved.workers) && saved.workers >= 1) state.workers = saved.workers;
  presetSelect.value = state.preset;
  setScenario(saved.scenario);
} else {
  presetSelect.value = state.preset;
  setScenario(rs.preset(state.preset));
}
document.querySelector(`input[name=mode][value=${state.mode}]`).checked = true;
$('workers').value = state.workers;
window.riskstl.ready = true;
