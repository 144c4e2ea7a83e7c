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
function loadHash() {
  const m = /^#state=([A-Za-z0-9_-]+)$/.exec(location.hash);
  if (!m) return null;
  try {
    return JSON.parse(fromBase64Url(m[1]));
  } catch {
    return null;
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

/** Full validation of the scenario; updates the tables; returns true when valid. */
function validate() {
  try {
    state.summary = rs.validateScenario(state.scenario);
    $('scenario-error').textContent = '';
    jsonEl.removeAttribute('aria-invalid');
    renderTables();
    $('run').disabled = state.running;
    return true;
  } catch (err) {
    $('scenario-error').textContent = describe(err);
    jsonEl.setAttribute('aria-invalid', 'true');
    $('run').disabled = true;
    return false;
  }
}

function setScenario(scenario, { fromJsonEditor = false } = {}) {
  state.scenario = scenario;
  if (!fromJsonEditor) showScenarioJson();
  if (formulaEl.value !== scenario.formula) formulaEl.value = scenario.formula ?? '';
  $('runs').value = scenario.runs ?? 10;
  $('seed').value = scenario.seed ?? 1;
  validate();
  checkFormula();
  saveHash();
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
    $('run').disabled = true;
    return;
  }
  setScenario(obj, { fromJsonEditor: true });
}, 250);
jsonEl.addEventListener('input', onJsonInput);

const onFormulaInput = debounce(() => {
  state.scenario.formula = formulaEl.value;
  showScenarioJson();
  if (checkFormula()) validate();
  else $('run').disabled = true;
  saveHash();
}, 120);
formulaEl.addEventListener('input', () => {
  highlight(formulaEl.value, null);
  onFormulaInput();
});

// ---------- risk bounds and predicates ----------
function renderTables() {
  const s = state.summary;
  if (!s) return;
  const tbody = $('deltas').querySelector('tbody');
  tbody.replaceChildren();
  for (const d of s.definitions) {
    const tr = document.createElement('tr');
    const id = `delta-${d.name}`;
    tr.innerHTML = `<th scope="row"><label for="${escapeHtml(id)}"><code>${escapeHtml(d.name)}</code></label></th><td class="num">${d.predicates}</td><td></td>`;
    const input = document.createElement('input');
    Object.assign(input, { type: 'number', id, min: '0.001', max: '0.999', step: '0.01' });
    input.dataset.testid = `delta-${d.name}`;
    input.value = d.delta ?? '';
    input.placeholder = 'default';
    input.setAttribute('aria-label', `risk bound δ of ${d.name}`);
    input.addEventListener('change', () => setDelta(d.name, input.value));
    tr.lastElementChild.append(input);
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

function setDelta(name, value) {
  const rb = { ...(state.scenario.risk_bounds ?? {}) };
  const defs = { ...(rb.definitions ?? {}) };
  if (value === '') delete defs[name];
  else defs[name] = Number(value);
  state.scenario.risk_bounds = { ...rb, definitions: defs };
  showScenarioJson();
  validate();
  saveHash();
}

// ---------- run controls ----------
for (const [id, key] of [['runs', 'runs'], ['seed', 'seed']]) {
  $(id).addEventListener('change', () => {
    const v = Number($(id).value);
    if (!Number.isInteger(v) || v < (key === 'runs' ? 1 : 0)) return;
    state.scenario[key] = v;
    showScenarioJson();
    validate();
    saveHash();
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

async function run() {
  if (state.running || !validate()) return;
  state.running = true;
  $('run').disabled = true;
  $('cancel').disabled = false;
  const kinds = state.mode === 'both' ? ['nominal', 'tightened'] : [state.mode];
  const runs = state.scenario.runs ?? 10;
  const total = runs * kinds.length;
  const t0 = performance.now();
  let done = 0;
  setProgress(0, total, t0);
  timer = setInterval(() => setProgress(done, total, t0), 250);
  try {
    if (!pool || pool.size !== state.workers) {
      if (pool) pool.cancel();
      pool = new WorkerPool(state.workers);
    }
    await pool.prepare(state.scenario);
    const byKind = await pool.runAll(kinds, runs, (d) => {
      done = d;
      setProgress(done, total, t0);
    });
    if (byKind === null) {
      setProgress(done, total, t0, ' · cancelled');
      return;
    }
    const wall = (performance.now() - t0) / 1000;
    const r0 = performance.now();
    showResults(byKind, wall);
    window.riskstl.lastRenderMs = performance.now() - r0;
    setProgress(done, total, t0, ' · done');
  } catch (err) {
    setProgress(done, total, t0, ` · failed: ${describe(err)}`);
  } finally {
    clearInterval(timer);
    state.running = false;
    $('run').disabled = false;
    $('cancel').disabled = true;
  }
}

function showResults(byKind, wallSeconds) {
  const exp = new rs.Experiment(state.scenario);
  try {
    const nominal = byKind.nominal ?? [];
    const tightened = byKind.tightened ?? [];
    const results = exp.results(nominal, tightened);
    window.riskstl.lastResult = results;
    window.riskstl.lastRuns = byKind;
    window.riskstl.lastWallSeconds = wallSeconds;
    const svg = exp.svg(nominal, tightened);
    window.riskstl.lastSvg = svg;
    $('plot').innerHTML = svg;
    renderSummary($('summary'), results, state.mode);
    $('download-json').disabled = false;
    $('download-svg').disabled = false;
  } finally {
    exp.free();
  }
}

function cancel() {
  if (pool) pool.cancel();
}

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
$('load-preset').addEventListener('click', () => {
  state.preset = $('preset').value;
  setScenario(rs.preset(state.preset));
});

// ---------- start ----------
await init();
$('version').textContent = rs.version();
const presetSelect = $('preset');
for (const name of rs.presetNames()) presetSelect.append(new Option(name, name));
const saved = loadHash();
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
