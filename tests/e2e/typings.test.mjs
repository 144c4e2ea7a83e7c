// Type-checks typings.ts against the generated web/pkg/riskstl.d.ts with tsc --strict.
import { spawnSync } from 'node:child_process';
import { join } from 'node:path';
import { makeRunner, assert, ROOT } from './harness.mjs';

const t = makeRunner();
await t.run('riskstl.d.ts: real result types, misuse rejected (tsc --strict)', async () => {
  const tsc = join(ROOT, 'tests', 'e2e', 'node_modules', '.bin', 'tsc');
  const r = spawnSync(tsc, ['--noEmit', '--strict', '--target', 'es2022', '--module', 'es2022',
    '--moduleResolution', 'bundler', '--lib', 'esnext,dom', join(ROOT, 'tests', 'e2e', 'typings.ts')], { encoding: 'utf8' });
  assert(r.status === 0, `tsc failed:\n${r.stdout}${r.stderr}`);
});
process.exit(t.summary('typings') ? 1 : 0);
