// Browser benchmark of the paper experiment (2 x RUNS closed-loop runs) in headless
// Chromium, driven through the playground page: wall time with 1 worker and with
// WORKERS workers, the longest main-thread task (PerformanceObserver "longtask") while
// the simulations run and while the results are rendered, and a check that the
// browser's results equal the native CLI's (numbers, not timings).
// Usage (from benches/browser): node benches/browser.mjs NATIVE_RESULTS_JSON
import { readFileSync } from 'node:fs';
import { startServer, launchBrowser } from '../tests/e2e/harness.mjs';
import { diffResults } from '../tests/e2e/compare.mjs';

const RUNS = Number(process.env.RUNS || 100);
const SEED = Number(process.env.SEED || 1);
const WORKER_COUNTS = (process.env.WORKER_COUNTS || '1,2').split(',').map(Number);
const native = process.argv[2] ? JSON.parse(readFileSync(process.argv[2], 'utf8')) : null;

const srv = await startServer();
const { browser, close } = await launchBrowser();
const out = [];
for (const workers of WORKER_COUNTS) {
  const page = await browser.newPage({ viewport: { width: 1280, height: 900 } });
  await page.addInitScript(() => {
    window.__longTasks = [];
    new PerformanceObserver((list) => {
      for (const e of list.getEntries()) window.__longTasks.push({ start: e.startTime, duration: e.duration });
    }).observe({ type: 'longtask', buffered: true });
  });
  await page.goto(srv.url);
  await page.waitForFunction(() => window.riskstl && window.riskstl.ready, null, { timeout: 60000 });
  for (const [id, v] of [['runs', RUNS], ['seed', SEED], ['workers', workers]]) {
    await page.fill(`[data-testid=${id}]`, String(v));
    await page.dispatchEvent(`[data-testid=${id}]`, 'change');
  }
  if (process.env.SCENARIO_FILE) {
    const text = readFileSync(process.env.SCENARIO_FILE, 'utf8');
    await page.fill('[data-testid=scenario-json]', text);
    await page.waitForFunction(
      (solver) => JSON.stringify(window.riskstl.state.scenario.solver) === solver,
      JSON.stringify(JSON.parse(text).solver),
    );
    for (const [id, v] of [['runs', RUNS], ['seed', SEED]]) {
      await page.fill(`[data-testid=${id}]`, String(v));
      await page.dispatchEvent(`[data-testid=${id}]`, 'change');
    }
  }
  await page.check('input[name=mode][value=both]');
  const t0 = await page.evaluate(() => performance.now());
  await page.click('[data-testid=run]');
  await page.waitForFunction(
    () => /done|failed/.test(document.querySelector('[data-testid=progress-text]').textContent),
    null,
    { timeout: 3600000, polling: 200 },
  );
  const r = await page.evaluate(() => ({
    text: document.querySelector('[data-testid=progress-text]').textContent,
    simSeconds: window.riskstl.lastWallSeconds,
    renderMs: window.riskstl.lastRenderMs,
    end: performance.now(),
    longTasks: window.__longTasks,
    result: window.riskstl.lastResult,
  }));
  const simEnd = t0 + r.simSeconds * 1000;
  const during = r.longTasks.filter((x) => x.start >= t0 && x.start < simEnd);
  const after = r.longTasks.filter((x) => x.start >= simEnd);
  const max = (xs) => xs.reduce((m, x) => Math.max(m, x.duration), 0);
  const diffs = native ? diffResults(r.result, native) : [];
  const same = native ? diffs.length === 0 : null;
  if (diffs.length > 0) console.log(`differences from native:\n  ${diffs.slice(0, 12).join('\n  ')}`);
  const row = {
    workers,
    runs: 2 * RUNS,
    sim_wall_s: Number(r.simSeconds.toFixed(2)),
    render_ms: Math.round(r.renderMs ?? 0),
    longest_task_during_runs_ms: Math.round(max(during)),
    long_tasks_during_runs: during.length,
    longest_task_rendering_ms: Math.round(max(after)),
    equals_native: same,
  };
  console.log(JSON.stringify(row));
  out.push(row);
  await page.close();
}
await close();
srv.stop();
console.log(`BROWSER_RESULTS ${JSON.stringify(out)}`);
