// End-to-end tests of the playground in headless Chromium (Debian's /usr/bin/chromium
// driven by playwright-core). Run by scripts/test-web, which builds web/pkg and writes
// the native CLI's results.json for the same scenario and seed:
//   NATIVE_RESULTS=dir/results.json SEED=7 RUNS=10 node tests/e2e/playground.test.mjs
import { readFileSync, mkdirSync } from 'node:fs';
import { join } from 'node:path';
import { startServer, launchBrowser, watchErrors, makeRunner, assert, ROOT } from './harness.mjs';
import { diffResults } from './compare.mjs';

const RUNS = Number(process.env.RUNS || 10);
const SEED = Number(process.env.SEED || 7);
const NATIVE = process.env.NATIVE_RESULTS;
// The scenario JSON to run (scripts/test-web passes the paper preset with its wall-time
// solver limit replaced by a node limit, so both sides compute the same numbers);
// default: the paper preset as built in.
const SCENARIO = process.env.SCENARIO_FILE ? readFileSync(process.env.SCENARIO_FILE, 'utf8') : null;
const SHOTS = process.env.SHOTS || join(ROOT, 'target', 'e2e');
mkdirSync(SHOTS, { recursive: true });

const srv = await startServer();
const { browser, close } = await launchBrowser();
const t = makeRunner();
const context = await browser.newContext({ viewport: { width: 1280, height: 900 }, acceptDownloads: true });
const page = await context.newPage();
const errors = watchErrors(page);

async function ready(p) {
  await p.waitForFunction(() => window.riskstl && window.riskstl.ready, null, { timeout: 60000 });
}
const text = (sel) => page.textContent(`[data-testid=${sel}]`);
async function setNumber(id, value) {
  await page.fill(`[data-testid=${id}]`, String(value));
  await page.dispatchEvent(`[data-testid=${id}]`, 'change');
}

await t.run('page loads the wasm package without console errors', async () => {
  await page.goto(srv.url);
  await ready(page);
  assert(/^\d+\.\d+\.\d+/.test(await text('version')), 'version shown');
  assert((await text('formula-error')) === '', 'no formula error for the paper preset');
  assert((await page.inputValue('[data-testid=formula]')).includes('let avoid1'), 'paper formula loaded');
  assert(errors.length === 0, errors.join('\n'));
});

let original = '';
await t.run('malformed formula shows the error with its position; restoring clears it', async () => {
  original = await page.inputValue('[data-testid=formula]');
  // Insert a stray character at a known place: the start of line 5.
  const lines = original.split('\n');
  const line = 5;
  const offset = lines.slice(0, line - 1).join('\n').length + 1;
  const broken = `${original.slice(0, offset)}@${original.slice(offset)}`;
  await page.fill('[data-testid=formula]', broken);
  await page.waitForFunction(() => document.querySelector('[data-testid=formula-error]').textContent !== '', null, { timeout: 5000 });
  const msg = await text('formula-error');
  assert(msg.includes(`line ${line}, column 1`), `error names line ${line}, column 1: ${msg}`);
  const marked = await page.textContent('#formula-backdrop mark');
  assert(marked === '@', `the span highlights the offending character, got ${JSON.stringify(marked)}`);
  assert((await page.getAttribute('[data-testid=formula]', 'aria-invalid')) === 'true', 'aria-invalid set');
  assert(await page.isDisabled('[data-testid=run]'), 'Run disabled while the formula is invalid');
  await page.fill('[data-testid=formula]', original);
  await page.waitForFunction(() => document.querySelector('[data-testid=formula-error]').textContent === '', null, { timeout: 5000 });
  assert((await page.$('#formula-backdrop mark')) === null, 'highlight removed');
  await page.waitForFunction(() => !document.querySelector('[data-testid=run]').disabled, null, { timeout: 5000 });
  assert(errors.length === 0, errors.join('\n'));
});

await t.run('every control has a label; narrow window has no horizontal scroll', async () => {
  const unlabeled = await page.evaluate(() =>
    [...document.querySelectorAll('input, select, textarea, button')]
      .filter((el) => {
        const name = (el.labels && el.labels.length ? [...el.labels].map((l) => l.textContent).join('') : '') ||
          el.getAttribute('aria-label') || (el.tagName === 'BUTTON' ? el.textContent : '');
        return !name.trim();
      })
      .map((el) => el.id || el.outerHTML.slice(0, 60)),
  );
  assert(unlabeled.length === 0, `unlabeled controls: ${unlabeled.join(', ')}`);
  const narrow = await context.newPage();
  await narrow.setViewportSize({ width: 380, height: 800 });
  await narrow.goto(srv.url);
  await ready(narrow);
  const overflow = await narrow.evaluate(() => document.documentElement.scrollWidth - window.innerWidth);
  await narrow.screenshot({ path: join(SHOTS, 'narrow.png'), fullPage: true });
  await narrow.close();
  assert(overflow <= 1, `page is ${overflow}px wider than a 380px window`);
});

await t.run('keyboard: Tab walks the controls and reaches Run', async () => {
  // Focus walks through the controls in order and reaches the Run button.
  await page.focus('[data-testid=seed]');
  let reached = false;
  for (let i = 0; i < 12 && !reached; i++) {
    await page.keyboard.press('Tab');
    reached = await page.evaluate(() => document.activeElement && document.activeElement.dataset.testid === 'run');
  }
  assert(reached, 'Run is reachable with Tab from the seed field');
});

let webResult = null;
await t.run(`paper preset, ${RUNS} runs per type, seed ${SEED}: progress advances, SVG and summary appear`, async () => {
  await page.selectOption('[data-testid=preset]', 'paper');
  await page.click('#load-preset');
  if (SCENARIO) {
    await page.fill('[data-testid=scenario-json]', SCENARIO);
    // Wait until the (debounced) editor has taken the file's scenario.
    await page.waitForFunction(
      (solver) => window.riskstl.state.scenario && JSON.stringify(window.riskstl.state.scenario.solver) === solver &&
        document.querySelector('[data-testid=scenario-error]').textContent === '',
      JSON.stringify(JSON.parse(SCENARIO).solver),
      { timeout: 5000 },
    );
  }
  await setNumber('runs', RUNS);
  await setNumber('seed', SEED);
  await page.check('input[name=mode][value=both]');
  const seen = [];
  await page.click('[data-testid=run]');
  const t0 = Date.now();
  while (Date.now() - t0 < 600000) {
    const v = await page.evaluate(() => {
      const p = document.querySelector('[data-testid=progress]');
      return { value: p.value, max: p.max, text: document.querySelector('[data-testid=progress-text]').textContent };
    });
    if (!seen.length || seen[seen.length - 1].value !== v.value) seen.push(v);
    if (/done|failed|cancelled/.test(v.text)) break;
    await new Promise((r) => setTimeout(r, 50));
  }
  const last = seen[seen.length - 1];
  assert(last.text.includes('done'), `run did not finish: ${last.text}`);
  assert(last.value === 2 * RUNS && last.max === 2 * RUNS, `progress ends at ${2 * RUNS}/${2 * RUNS}: ${JSON.stringify(last)}`);
  const values = seen.map((s) => s.value);
  assert(values.every((v, i) => i === 0 || v > values[i - 1]), `progress is monotone: ${values}`);
  assert(new Set(values).size >= 3, `progress advanced in steps: ${values}`);
  const svg = await page.$('[data-testid=plot] svg');
  assert(svg, 'an SVG figure is shown');
  const lines = await page.$$eval('[data-testid=plot] svg polyline, [data-testid=plot] svg path', (els) => els.length);
  assert(lines >= 2 * 2 * RUNS, `at least one line per agent and run (${lines})`);
  const summary = await text('summary');
  assert(summary.includes('Specification satisfied') && summary.includes(`/${RUNS}`), 'summary table shown');
  const compare = await text('paper-compare');
  assert(compare.includes('16/100') && compare.includes('98/100') && compare.includes(`/${RUNS}`), `the paper's numbers beside ours: ${compare}`);
  webResult = await page.evaluate(() => window.riskstl.lastResult);
  assert(webResult && webResult.nominal.runs === RUNS && webResult.tightened.runs === RUNS, 'lastResult has both reports');
  await page.screenshot({ path: join(SHOTS, 'playground.png'), fullPage: true });
  assert(errors.length === 0, errors.join('\n'));
});

await t.run('lastResult equals the native CLI results.json (numbers, not timings)', async () => {
  assert(NATIVE, 'NATIVE_RESULTS is set (scripts/test-web runs the CLI)');
  assert(webResult, 'the browser run produced a result');
  const native = JSON.parse(readFileSync(NATIVE, 'utf8'));
  const diffs = diffResults(webResult, native);
  assert(diffs.length === 0, `differences:\n  ${diffs.join('\n  ')}`);
});

await t.run('download buttons give the results JSON and the SVG', async () => {
  const [dl] = await Promise.all([page.waitForEvent('download'), page.click('[data-testid=download-json]')]);
  const json = JSON.parse(readFileSync(await dl.path(), 'utf8'));
  assert(diffResults(json, webResult).length === 0, 'downloaded JSON equals lastResult');
  const [dl2] = await Promise.all([page.waitForEvent('download'), page.click('[data-testid=download-svg]')]);
  assert(readFileSync(await dl2.path(), 'utf8').startsWith('<svg'), 'downloaded SVG');
});

await t.run('the URL hash reproduces the state', async () => {
  const url = page.url();
  assert(url.includes('#state='), 'state in the hash');
  const other = await context.newPage();
  await other.goto(url);
  await ready(other);
  assert((await other.inputValue('[data-testid=seed]')) === String(SEED), 'seed restored');
  assert((await other.inputValue('[data-testid=runs]')) === String(RUNS), 'runs restored');
  assert((await other.inputValue('[data-testid=formula]')) === (await page.inputValue('[data-testid=formula]')), 'formula restored');
  await other.close();
});

await t.run('Cancel stops a long run', async () => {
  const before = await page.evaluate(() => window.riskstl.lastResult);
  await setNumber('runs', 200);
  await page.click('[data-testid=run]');
  await page.waitForFunction(() => document.querySelector('[data-testid=progress]').value >= 1, null, { timeout: 120000 });
  await page.click('[data-testid=cancel]');
  await page.waitForFunction(() => document.querySelector('[data-testid=progress-text]').textContent.includes('cancelled'), null, { timeout: 3000 });
  const v1 = await page.evaluate(() => document.querySelector('[data-testid=progress]').value);
  await new Promise((r) => setTimeout(r, 1500));
  const v2 = await page.evaluate(() => document.querySelector('[data-testid=progress]').value);
  assert(v1 === v2 && v2 < 1000, `progress stopped (${v1} -> ${v2})`);
  assert(!(await page.isDisabled('[data-testid=run]')), 'Run enabled again');
  assert(await page.isDisabled('[data-testid=cancel]'), 'Cancel disabled again');
  const after = await page.evaluate(() => window.riskstl.lastResult);
  // the finished runs are shown as partial results (tests/e2e/play.test.mjs checks them)
  assert(after.partial ? after.partial.total === 400 : diffResults(before, after).length === 0, 'partial results or the last result');
  assert(errors.length === 0, errors.join('\n'));
});

await close();
srv.stop();
process.exit(t.summary('e2e') ? 1 : 0);
