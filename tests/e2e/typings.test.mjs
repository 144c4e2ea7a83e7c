// The package's .d.ts against the package itself (tsc --strict):
// 1. typings.ts: results have real types, not `any`, and misuse does not compile;
// 2. the values: every function's result and one thrown error of every kind are written,
//    as produced, into a TypeScript file typed with the declarations (an object literal
//    with a field the declarations lack, or without a required one, does not compile),
//    and RiskstlError["kind"] must be exactly the kinds thrown.
import { spawnSync } from 'node:child_process';
import { mkdirSync, readFileSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';
import { makeRunner, assert, ROOT } from './harness.mjs';

const tsc = join(ROOT, 'tests', 'e2e', 'node_modules', '.bin', 'tsc');
const tscArgs = ['--noEmit', '--strict', '--target', 'es2022', '--module', 'es2022',
  '--moduleResolution', 'bundler', '--lib', 'esnext,dom'];

const t = makeRunner();
await t.run('riskstl.d.ts: real result types, misuse rejected (tsc --strict)', async () => {
  const r = spawnSync(tsc, [...tscArgs, join(ROOT, 'tests', 'e2e', 'typings.ts')], { encoding: 'utf8' });
  assert(r.status === 0, `tsc failed:\n${r.stdout}${r.stderr}`);
});

/** TypeScript source of a value: JSON, except that non-finite numbers stay numbers. */
function literal(v) {
  if (typeof v === 'number' && !Number.isFinite(v)) return Number.isNaN(v) ? 'NaN' : v > 0 ? 'Infinity' : '-Infinity';
  if (Array.isArray(v)) return `[${v.map(literal).join(', ')}]`;
  if (v && typeof v === 'object') {
    return `{${Object.entries(v).map(([k, x]) => `${JSON.stringify(k)}: ${literal(x)}`).join(', ')}}`;
  }
  return JSON.stringify(v);
}

/** The error `f` throws (it must throw). */
function thrown(f) {
  try {
    f();
  } catch (e) {
    return e;
  }
  throw new Error(`expected ${f} to throw`);
}

await t.run('riskstl.d.ts matches the values the package produces (tsc --strict)', async () => {
  const pkg = await import(join(ROOT, 'web', 'pkg', 'riskstl.js'));
  pkg.initSync({ module: readFileSync(join(ROOT, 'web', 'pkg', 'riskstl_bg.wasm')) });
  const values = [];
  const add = (type, value) => values.push([type, value]);
  add('ParsedSpec', pkg.parse('let a [delta = 0.1] = x >= 1; F[0,2] a & G[0,1] y <= 2'));
  add('RobustnessResult', pkg.robustness('x >= 0 | true', { variables: ['x'], data: [1, 2] }));
  add('RobustnessResult', pkg.robustness('F[0,1] x >= 1', { variables: ['x'], data: [0, 2] }, 0));
  for (const name of pkg.presetNames()) {
    add('Scenario', pkg.preset(name));
    add('ScenarioSummary', pkg.validateScenario(pkg.preset(name)));
  }
  const scenario = pkg.preset('reach-avoid');
  scenario.solver.node_limit = 5;
  const exp = new pkg.Experiment(scenario);
  add('ScenarioSummary', exp.summary());
  add('Scenario', exp.scenario());
  add('Tightened', exp.tighten(0));
  const single = exp.runClosedLoop('tightened', 0);
  add('RunResult', single);
  const nominal = exp.runMonteCarlo('nominal', 0, 2, () => true);
  add('RunResult[]', nominal);
  add('MonteCarloReport', exp.aggregate('nominal', nominal));
  add('ResultsSummary', exp.results(nominal, [single]));
  const noNoise = pkg.preset('reach-avoid');
  noNoise.disturbance = null;
  const errors = [
    thrown(() => pkg.parse('(')),
    thrown(() => pkg.validateScenario('{')),
    thrown(() => pkg.validateScenario({ ...scenario, model_step: -1 })),
    thrown(() => pkg.robustness('G[0,5] x >= 0', { variables: ['x'], data: [1] })),
    thrown(() => new pkg.Experiment(noNoise).tighten(0)),
    thrown(() => exp.aggregate('tightened', nominal)),
    thrown(() => exp.runMonteCarlo('nominal', 0, 3, () => false)),
    thrown(() => exp.svg(nominal, [])),
    thrown(() => pkg.parse(5)),
  ];
  for (const e of errors) assert(!(e instanceof Error), `a plain error object, not ${e}`);
  const kinds = errors.map((e) => e.kind);
  const src = [
    "import type * as R from '../../web/pkg/riskstl.js';",
    ...values.map(([type, v], i) => `export const v${i}: R.${type.replace('[]', '')}${type.endsWith('[]') ? '[]' : ''} = ${literal(v)};`),
    `export const errors: R.RiskstlError[] = ${literal(errors)};`,
    `const kinds = ${JSON.stringify(kinds)} as const;`,
    '// every declared kind is thrown by some call above, and only declared kinds are',
    'type Unthrown = Exclude<R.RiskstlErrorKind, (typeof kinds)[number]>;',
    'export const allThrown: [Unthrown] extends [never] ? true : Unthrown = true;',
  ].join('\n');
  const dir = join(ROOT, 'target', 'e2e');
  mkdirSync(dir, { recursive: true });
  const file = join(dir, 'typings-values.ts');
  writeFileSync(file, `${src}\n`);
  const r = spawnSync(tsc, [...tscArgs, file], { encoding: 'utf8' });
  assert(r.status === 0, `tsc failed on ${file}:\n${r.stdout}${r.stderr}`);
  assert(new Set(kinds).size === kinds.length, `one error per kind: ${kinds}`);
  exp.free();
});
process.exit(t.summary('typings') ? 1 : 0);
