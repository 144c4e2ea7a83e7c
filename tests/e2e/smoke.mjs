import { startServer, launchBrowser, watchErrors, makeRunner, assert } from './harness.mjs';
const srv = await startServer();
const { browser, close } = await launchBrowser();
const r = makeRunner();
await r.run('page loads wasm', async () => {
  const page = await browser.newPage();
  const errors = watchErrors(page);
  await page.goto(srv.url);
  await page.waitForFunction(() => window.riskstl && window.riskstl.ready, null, { timeout: 20000 });
  const v = await page.textContent('[data-testid=version]');
  assert(/^\d+\.\d+\.\d+$/.test(v), `version ${v}`);
  assert(errors.length === 0, errors.join('\n'));
});
await close();
srv.stop();
process.exit(r.summary('smoke') ? 1 : 0);
