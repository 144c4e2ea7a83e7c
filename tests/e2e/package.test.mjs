// The npm-style package in headless Chromium: the usage example (usage-example.js, the
// five lines the README shows) runs and prints what it should, and parse errors carry
// their position. Uses a synthetic page at the server root so `./pkg/` resolves.
import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import { startServer, launchBrowser, watchErrors, makeRunner, assert, ROOT } from './harness.mjs';

const srv = await startServer();
const { browser, close } = await launchBrowser();
const t = makeRunner();
const page = await browser.newPage();
const errors = watchErrors(page);
const logs = [];
page.on('console', (m) => {
  if (m.type() === 'log') logs.push(m.text());
});
await page.route(`${srv.url}example.html`, (route) =>
  route.fulfill({ contentType: 'text/html', body: '<!doctype html><title>example</title><link rel="icon" href="data:,">' }),
);
await page.goto(`${srv.url}example.html`);

await t.run('README usage example runs in the browser', async () => {
  const example = readFileSync(join(ROOT, 'tests', 'e2e', 'usage-example.js'), 'utf8');
  // Every README that shows the example shows exactly this file (web/README.md does).
  for (const file of ['README.md', join('web', 'README.md')]) {
    let readme = '';
    try {
      readme = readFileSync(join(ROOT, file), 'utf8');
    } catch {
      continue;
    }
    if (readme.includes("from './pkg/riskstl.js'")) {
      assert(readme.includes(example.trim()), `${file} shows tests/e2e/usage-example.js verbatim`);
    }
  }
  await page.addScriptTag({ type: 'module', content: example });
  await page.waitForFunction(() => true);
  for (let i = 0; i < 100 && logs.length === 0; i++) await new Promise((r) => setTimeout(r, 50));
  // len(F[0,2] reach) = 2 steps; the predicate normalised to x - 1 >= 0; x - 1 on [0, 0.5, 3] is [-1, -0.5, 2]: F[0,2] max = 2.
  assert(logs[0] === '2 x - 1 >= 0 true 2', `example printed ${JSON.stringify(logs[0])}`);
  assert(errors.length === 0, errors.join('\n'));
});

await t.run('parse errors cross as {kind, message, span} objects', async () => {
  const e = await page.evaluate(async () => {
    const m = await import('./pkg/riskstl.js');
    await m.default();
    try {
      m.parse('G[0,1] (x >= 1 &', undefined);
      return null;
    } catch (err) {
      return err;
    }
  });
  assert(e && e.kind === 'parse' && typeof e.message === 'string', JSON.stringify(e));
  assert(e.span && e.span.line === 1 && e.span.start >= 15, `span at the end: ${JSON.stringify(e.span)}`);
});

await close();
srv.stop();
process.exit(t.summary('package') ? 1 : 0);
