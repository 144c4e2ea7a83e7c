// Browser tests of issue 13 (figures, time plot, run inspector, δ sweep, the defects
// list) in headless Chromium at 1366x900 and 390x844, with screenshots in target/e2e/.
// Small scenarios and few runs keep it fast. Run by scripts/test-web, which writes the
// native CLI's sweep for the same scenario and seed:
//   NATIVE_SWEEP=dir/sweep.json SWEEP_SCENARIO=file.json node tests/e2e/play.test.mjs
import { readFileSync, mkdirSync } from 'node:fs';
import { spawn } from 'node:child_process';
import { join } from 'node:path';
import { startServer, launchBrowser, watchErrors, makeRunner, assert, ROOT, freePort } from './harness.mjs';
import { diffResults } from './compare.mjs';

const SHOTS = process.env.SHOTS || join(ROOT, 'target', 'e2e');
mkdirSync(SHOTS, { recursive: true });
const NATIVE_SWEEP = process.env.NATIVE_SWEEP;
// The sweep scenario: reach-avoid with a small node limit (scripts/test-web writes it).
const SWEEP_SCENARIO = process.env.SWEEP_SCENARIO ? JSON.parse(readFileSync(process.env.SWEEP_SCENARIO, 'utf8')) : null;
const RUNS = 4;

const srv = await startServer();
const { browser, close } = await launchBrowser();
const t = makeRunner();

async function open(width, height) {
  const context = await browser.newContext({ viewport: { width, height } });
  const page = await context.newPage();
  const errors = watchErrors(page);
  await page.goto(srv.url);
  await page.waitForFunction(() => window.riskstl && window.riskstl.ready, null, { timeout: 60000 });
  return { page, errors, context };
}
const small = () => {
  const s = SWEEP_SCENARIO ? structuredClone(SWEEP_SCENARIO) : null;
  return s;
};
async function loadScenario(page, scenario) {
  await page.fill('[data-testid=scenario-json]', JSON.stringify(scenario, null, 2));
  await page.waitForFunction(
    (want) => JSON.stringify(window.riskstl.state.scenario) === want && document.querySelector('[data-testid=scenario-error]').textContent === '',
    JSON.stringify(scenario),
    { timeout: 5000 },
  );
}
async function setNumber(page, id, value) {
  await page.fill(`[data-testid=${id}]`, String(value));
  await page.dispatchEvent(`[data-testid=${id}]`, 'change');
}
async function runAndWait(page, timeout = 300000) {
  await page.click('[data-testid=run]');
  await page.waitForFunction(() => /done|failed|cancelled/.test(document.querySelector('[data-testid=progress-text]').textContent), null, { timeout });
  const text = await page.textContent('[data-testid=progress-text]');
  assert(text.includes('done'), `run finished: ${text}`);
}
/** The smallest rendered font size (px) of the text of the SVGs under `sel`. */
function minFont(page, sel) {
  return page.$$eval(`${sel} svg`, (svgs) => {
    let min = Infinity;
    for (const svg of svgs) {
      const scale = svg.getBoundingClientRect().width / svg.width.baseVal.value;
      for (const el of svg.querySelectorAll('text')) {
        const fs = parseFloat(el.getAttribute('font-size') || getComputedStyle(el).fontSize);
        if (el.textContent.trim()) min = Math.min(min, fs * scale);
      }
    }
    return min;
  });
}

const wide = await open(1366, 900);
const scenario = small();

await t.run('figures at 1366 px: legend, titles with k/N, fonts >= 12 px, time plot with margins', async () => {
  assert(scenario, 'SWEEP_SCENARIO is set (scripts/test-web)');
  const { page } = wide;
  await loadScenario(page, { ...scenario, runs: RUNS });
  await setNumber(page, 'runs', RUNS);
  await runAndWait(page);
  const panels = await page.$$eval('[data-testid=plot] .panel-fig', (ps) => ps.map((p) => ({ kind: p.dataset.kind, text: p.textContent, rect: p.getBoundingClientRect().toJSON() })));
  assert(panels.length === 2, `two panels: ${panels.length}`);
  const res = await page.evaluate(() => window.riskstl.lastResult);
  for (const p of panels) {
    for (const word of ['agent', 'satisfies φ', 'violates φ', 'start', 'end', 'avoid', 'target', 'x [m]', 'y [m]']) {
      assert(p.text.includes(word), `${p.kind} panel legend/axes name "${word}"`);
    }
    assert(p.text.includes(`${res[p.kind].satisfied}/${RUNS} satisfied`), `${p.kind} title has k/N`);
  }
  assert(Math.abs(panels[0].rect.y - panels[1].rect.y) < 2, 'side by side at 1366 px');
  const f = await minFont(page, '[data-testid=plot]');
  assert(f >= 12, `figure text >= 12 px (smallest ${f.toFixed(1)})`);
  const tf = await minFont(page, '[data-testid=time-plot]');
  assert(tf >= 12, `time-plot text >= 12 px (smallest ${tf.toFixed(1)})`);
  const tight = await page.textContent('[data-testid=time-tightened]');
  assert(tight.includes('Lemma 1 margin') && tight.includes('median') && tight.includes('quantile band') && tight.includes('avoid'), 'tightened time plot: median, band, margin');
  const nom = await page.textContent('[data-testid=time-nominal]');
  assert(!nom.includes('Lemma 1 margin'), 'no margins for the nominal controller');
  await page.screenshot({ path: join(SHOTS, 'play-1366.png'), fullPage: true });
});

await t.run('run inspector: selector and click pick a run, highlighted in both panels, its steps and time plot', async () => {
  const { page } = wide;
  await page.selectOption('[data-testid=run-select]', 'tightened:1');
  await page.waitForFunction(() => document.querySelectorAll('[data-testid=run-table] tbody tr').length > 0);
  const runs = await page.evaluate(() => window.riskstl.lastRuns.tightened);
  const rows = await page.$$eval('[data-testid=run-table] tbody tr', (trs) => trs.map((tr) => [...tr.cells].map((c) => c.textContent)));
  assert(rows.length === runs[1].steps.length, `one row per control step (${rows.length})`);
  const dt = scenario.control_period;
  rows.forEach((r, i) => assert(r[0] === (i * dt).toFixed(2), `row ${i} time ${r[0]} s`));
  const head = await page.$$eval('[data-testid=run-table] thead th', (ths) => ths.map((th) => th.textContent));
  for (const h of ['t [s]', 'status', 'fallback', 'nodes', 'solve ms', 'applied input', 'ρ avoid', 'ρ target']) assert(head.includes(h), `column ${h}`);
  // the applied input of step 0 is the run's record
  assert(rows[0][5] === runs[1].steps[0].input.map((u) => u.toFixed(3)).join(', '), 'applied input of step 0');
  for (const kind of ['nominal', 'tightened']) {
    assert((await page.textContent(`[data-testid=panel-${kind}]`)).includes('run 1'), `run 1 highlighted in the ${kind} panel`);
  }
  assert(await page.$('[data-testid=run-time-plot] svg'), 'its own time plot');
  // click the middle point of nominal run 2's first agent
  const nominal = await page.evaluate(() => window.riskstl.lastRuns.nominal);
  const target = nominal[2].fine_states[Math.floor(nominal[2].fine_states.length / 2)];
  const clicked = await page.evaluate(([x, y]) => {
    const div = document.querySelector('[data-testid=panel-nominal]');
    div.scrollIntoView({ block: 'center' });
    const svg = div.querySelector('svg');
    const pn = window.riskstl.panels.find((p) => p.kind === 'nominal');
    const [l, t, r, b] = pn.info.frame;
    const sx = l + ((x - pn.info.x[0]) / (pn.info.x[1] - pn.info.x[0])) * (r - l);
    const sy = t + ((pn.info.y[1] - y) / (pn.info.y[1] - pn.info.y[0])) * (b - t);
    const rect = svg.getBoundingClientRect();
    const k = rect.width / svg.width.baseVal.value;
    return { x: rect.left + sx * k, y: rect.top + sy * k };
  }, [target[0], target[1]]);
  await page.mouse.click(clicked.x, clicked.y);
  await page.waitForFunction(() => document.querySelector('[data-testid=run-select]').value.startsWith('nominal:'));
  const picked = await page.inputValue('[data-testid=run-select]');
  // the picked run passes within 2 pixels of the clicked point (computed here from the runs)
  const pn = await page.evaluate(() => window.riskstl.panels.find((p) => p.kind === 'nominal').info);
  const metresPerPx = (pn.x[1] - pn.x[0]) / (pn.frame[2] - pn.frame[0]);
  const dist = (r) => Math.min(...r.fine_states.map((s) => Math.hypot(s[0] - target[0], s[1] - target[1])));
  const best = Math.min(...nominal.map(dist));
  const run = nominal.find((r) => `nominal:${r.run}` === picked);
  assert(run && dist(run) <= best + 2 * metresPerPx, `click picked ${picked} (${run && dist(run)} m away; nearest ${best} m)`);
  assert((await page.textContent('[data-testid=run-table] caption')).includes(`nominal run ${run.run}`), 'its table');
});

await t.run('summary: times in s, per step / per run, robustness median; stale after an edit', async () => {
  const { page } = wide;
  const text = await page.textContent('[data-testid=summary]');
  assert(/at t = \d+\.\d\d s/.test(text), `violation step as a time: ${text.slice(0, 300)}`);
  assert(text.includes('per step') && text.includes('per run'), 'per step and per run named');
  assert(text.includes('median') && !text.includes('/ mean'), 'robustness median, no mean');
  // fallbacks by kind (issue 11), as counted in the results
  const res = await page.evaluate(() => window.riskstl.lastResult);
  for (const kind of ['nominal', 'tightened']) {
    for (const [name, n] of Object.entries(res[kind].fallback_kinds ?? {})) {
      assert(text.includes(`${name} ${n}`), `${kind}: fallback kind ${name} ${n} shown`);
    }
  }
  assert(text.includes('Fallback steps (runs) and kinds'), 'fallback row names the kinds');
  assert((await page.getAttribute('[data-testid=results]', 'data-stale')) === 'false', 'fresh after the run');
  await setNumber(page, 'seed', 3);
  assert((await page.getAttribute('[data-testid=results]', 'data-stale')) === 'true', 'stale after an edit');
  assert((await page.textContent('[data-testid=results-note]')).includes('Out of date'), 'stale note');
});

await t.run('Runs = 0 or 2.5: a message, Run disabled; a valid value enables it', async () => {
  const { page } = wide;
  for (const bad of ['0', '2.5']) {
    await setNumber(page, 'runs', bad);
    assert((await page.textContent('[data-testid=runs-error]')).includes('whole number'), `message for ${bad}`);
    assert(await page.isDisabled('[data-testid=run]'), `Run disabled for ${bad}`);
  }
  await setNumber(page, 'runs', RUNS);
  assert((await page.textContent('[data-testid=runs-error]')) === '', 'message cleared');
  assert(!(await page.isDisabled('[data-testid=run]')), 'Run enabled');
});

await t.run('nominal only: the panel title keeps k/N satisfied', async () => {
  const { page } = wide;
  await page.check('input[name=mode][value=nominal]');
  await runAndWait(page);
  const panels = await page.$$eval('[data-testid=plot] .panel-fig', (ps) => ps.map((p) => p.textContent));
  const res = await page.evaluate(() => window.riskstl.lastResult);
  assert(panels.length === 1 && panels[0].includes(`${res.nominal.satisfied}/${RUNS} satisfied`), 'one panel with k/N');
  await page.check('input[name=mode][value=both]');
});

await t.run('Cancel keeps the finished runs as partial results', async () => {
  const { page } = wide;
  await setNumber(page, 'runs', 200);
  await page.click('[data-testid=run]');
  await page.waitForFunction(() => document.querySelector('[data-testid=progress]').value >= 3, null, { timeout: 120000 });
  await page.click('[data-testid=cancel]');
  await page.waitForFunction(() => document.querySelector('[data-testid=progress-text]').textContent.includes('cancelled'), null, { timeout: 5000 });
  await page.waitForFunction(() => document.querySelector('[data-testid=results]').dataset.partial === 'true', null, { timeout: 5000 });
  const res = await page.evaluate(() => window.riskstl.lastResult);
  const note = await page.textContent('[data-testid=results-note]');
  const done = res.nominal.runs + res.tightened.runs;
  assert(done >= 3 && note.includes(`${done} of 400 runs`), `partial note "${note}" for ${done} runs`);
  assert(res.partial && res.partial.done === done && res.partial.total === 400, 'lastResult is marked partial');
  await setNumber(page, 'runs', RUNS);
});

await t.run('δ sweep: progress, plot and table; the same numbers as the CLI', async () => {
  const { page } = wide;
  await loadScenario(page, scenario);
  await page.selectOption('[data-testid=sweep-definition]', 'avoid');
  await page.fill('[data-testid=sweep-deltas]', '0.05,0.3');
  await page.fill('[data-testid=sweep-runs]', '3');
  await page.click('[data-testid=sweep-run]');
  await page.waitForFunction(() => /done|failed|cancelled/.test(document.querySelector('[data-testid=sweep-progress-text]').textContent), null, { timeout: 300000 });
  const text = await page.textContent('[data-testid=sweep-progress-text]');
  assert(text.includes('9 / 9 runs') && text.includes('done'), `sweep done: ${text}`);
  assert(await page.$('[data-testid=sweep-plot] svg'), 'sweep plot');
  const rows = await page.$$eval('[data-testid=sweep-table] tbody tr', (trs) => trs.length);
  assert(rows === 3, `nominal + 2 δ rows: ${rows}`);
  const web = await page.evaluate(() => window.riskstl.lastSweep);
  assert(NATIVE_SWEEP, 'NATIVE_SWEEP is set (scripts/test-web runs the CLI)');
  const native = JSON.parse(readFileSync(NATIVE_SWEEP, 'utf8'));
  delete native.scenario;
  delete native.written;
  const diffs = diffResults(web, native);
  assert(diffs.length === 0, `web and CLI sweeps differ:\n  ${diffs.join('\n  ')}`);
  // the violation rate is violations / runs, as counted from the runs here
  for (const p of web.points) assert(Math.abs(p.violation_rate - p.violations / p.runs) < 1e-12, 'rate = k/N');
  const f = await minFont(page, '[data-testid=sweep-plot]');
  assert(f >= 12, `sweep text >= 12 px (smallest ${f.toFixed(1)})`);
});

await t.run('δ sweep: Cancel stops it', async () => {
  const { page } = wide;
  await page.fill('[data-testid=sweep-runs]', '200');
  await page.click('[data-testid=sweep-run]');
  await page.waitForFunction(() => document.querySelector('[data-testid=sweep-progress]').value >= 1, null, { timeout: 120000 });
  await page.click('[data-testid=sweep-cancel]');
  await page.waitForFunction(() => document.querySelector('[data-testid=sweep-progress-text]').textContent.includes('cancelled'), null, { timeout: 5000 });
  assert(!(await page.isDisabled('[data-testid=run]')), 'Run enabled again');
});

await t.run('paper preset: composite δ fields are read-only with the effective values; editing a part is kept', async () => {
  const { page } = wide;
  await page.selectOption('[data-testid=preset]', 'reach-avoid');
  await page.selectOption('[data-testid=preset]', 'paper');
  await page.waitForFunction(() => window.riskstl.state.scenario?.name === 'paper');
  for (const name of ['safety', 'goal', 'keep_formation']) {
    const ro = await page.$eval(`[data-testid=delta-${name}]`, (el) => el.readOnly);
    assert(ro, `${name} is read-only`);
  }
  assert((await page.inputValue('[data-testid=delta-safety]')) === '0.1', 'safety shows 0.1 (its parts)');
  await page.fill('[data-testid=delta-avoid1]', '0.2');
  await page.dispatchEvent('[data-testid=delta-avoid1]', 'change');
  assert((await page.inputValue('[data-testid=delta-avoid1]')) === '0.2', 'avoid1 keeps 0.2');
  assert((await page.inputValue('[data-testid=delta-safety]')) === 'mixed', 'safety shows mixed parts, not blank');
  const rb = await page.evaluate(() => window.riskstl.state.scenario.risk_bounds.definitions.avoid1);
  assert(rb === 0.2, 'avoid1 = 0.2 in the scenario');
});

await t.run('replacing the formula: stale δ entries flagged, one click fixes them, Run enabled', async () => {
  const { page } = wide;
  await page.fill('[data-testid=formula]', 'G[0,3] x1 >= -5');
  await page.waitForFunction(() => document.querySelector('[data-testid=stale-deltas]').textContent.includes('avoid1'), null, { timeout: 5000 });
  assert(await page.isDisabled('[data-testid=run]'), 'Run disabled while stale');
  assert((await page.textContent('[data-testid=run-blocked]')).includes('Run is disabled'), 'says why Run is disabled');
  await page.click('[data-testid=remove-stale-deltas]');
  await page.waitForFunction(() => !document.querySelector('[data-testid=run]').disabled, null, { timeout: 5000 });
  assert((await page.textContent('[data-testid=stale-deltas]')) === '', 'flag cleared');
});

await t.run('choosing a preset loads it; user-facing description; scenario JSON errors point into the editor text', async () => {
  const { page } = wide;
  await page.selectOption('[data-testid=preset]', 'narrow-passage');
  await page.waitForFunction(() => document.querySelector('[data-testid=formula]').value.includes('wall_top'));
  await page.selectOption('[data-testid=preset]', 'paper');
  await page.waitForFunction(() => document.querySelector('[data-testid=formula]').value.includes('avoid1'));
  const formula = await page.inputValue('[data-testid=formula]');
  const desc = await page.textContent('[data-testid=preset-description]');
  assert(!formula.includes('ex_formula') && !/\(issue \d+\)/.test(desc) && desc.length > 40, 'no internal references');
  const text = JSON.stringify({ ...(await page.evaluate(() => window.riskstl.state.scenario)), runz: 5 }, null, 2);
  await page.fill('[data-testid=scenario-json]', text);
  await page.waitForFunction(() => document.querySelector('[data-testid=scenario-error]').textContent !== '', null, { timeout: 5000 });
  const line = text.split('\n').findIndex((l) => l.includes('"runz"')) + 1;
  const msg = await page.textContent('[data-testid=scenario-error]');
  assert(msg.includes(`line ${line},`) && msg.includes('runz'), `unknown field at line ${line}: ${msg}`);
  const bad = JSON.stringify({ ...JSON.parse(text.replace('"runz": 5,', '').replace(/,\s*"runz": 5/, '')), model_step: -1 }, null, 2);
  await page.fill('[data-testid=scenario-json]', bad);
  await page.waitForFunction(() => {
    const m = document.querySelector('[data-testid=scenario-error]').textContent;
    return m.includes('model_step') && !m.includes('runz');
  }, null, { timeout: 5000 });
  const line2 = bad.split('\n').findIndex((l) => l.includes('"model_step"')) + 1;
  const msg2 = await page.textContent('[data-testid=scenario-error]');
  assert(msg2.includes(`line ${line2},`), `invalid value at line ${line2}: ${msg2}`);
  assert(wide.errors.length === 0, wide.errors.join('\n'));
});

await t.run('a malformed URL hash is reported', async () => {
  const context = await browser.newContext({ viewport: { width: 1366, height: 900 } });
  const page = await context.newPage();
  await page.goto(`${srv.url}#state=not-base64-json`);
  await page.waitForFunction(() => window.riskstl && window.riskstl.ready, null, { timeout: 60000 });
  assert(await page.isVisible('[data-testid=hash-error]'), 'message shown');
  assert((await page.textContent('[data-testid=hash-error]')).includes('default preset'), 'says what is shown instead');
  await context.close();
});

await t.run('390 px: panels stacked, not shrunk; no horizontal scroll; fonts >= 12 px', async () => {
  const narrow = await open(390, 844);
  const { page } = narrow;
  await loadScenario(page, { ...scenario, runs: 2 });
  await setNumber(page, 'runs', 2);
  await runAndWait(page);
  const rects = await page.$$eval('[data-testid=plot] .panel-fig', (ps) => ps.map((p) => p.getBoundingClientRect().toJSON()));
  assert(rects.length === 2 && rects[1].top >= rects[0].bottom - 1, 'stacked');
  assert(rects.every((r) => r.width >= 300), `full width panels: ${rects.map((r) => r.width)}`);
  const f = await minFont(page, '[data-testid=plot]');
  assert(f >= 12, `figure text >= 12 px at 390 (smallest ${f.toFixed(1)})`);
  const overflow = await page.evaluate(() => document.documentElement.scrollWidth - window.innerWidth);
  assert(overflow <= 1, `no horizontal scroll (${overflow}px)`);
  await page.screenshot({ path: join(SHOTS, 'play-390.png'), fullPage: true });
  assert(narrow.errors.length === 0, narrow.errors.join('\n'));
  await narrow.context.close();
});

await t.run('scripts/playground: a taken port moves to the next free one before printing a URL', async () => {
  const port = await freePort();
  const blocker = spawn('python3', ['-m', 'http.server', String(port), '--bind', '127.0.0.1'], { stdio: 'ignore' });
  await new Promise((r) => setTimeout(r, 800));
  const pg = spawn('bash', [join(ROOT, 'scripts', 'playground')], { env: { ...process.env, PORT: String(port), SKIP_BUILD: '1' } });
  let out = '';
  pg.stdout.on('data', (d) => (out += d));
  pg.stderr.on('data', (d) => (out += d));
  const t0 = Date.now();
  while (!out.includes('open http') && Date.now() - t0 < 20000) await new Promise((r) => setTimeout(r, 100));
  pg.kill('SIGTERM');
  blocker.kill('SIGTERM');
  assert(out.includes(`port ${port} is in use`) && !out.includes(`localhost:${port}/`) && !out.includes('Traceback'), out);
});

await close();
srv.stop();
process.exit(t.summary('e2e play') ? 1 : 0);
