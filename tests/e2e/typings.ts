// Type-level test of the package's .d.ts (tsc --noEmit --strict, run by
// typings.test.mjs): results have real types, not `any`, and misuse does not compile.
import init, { parse, robustness, preset, presetNames, validateScenario, Experiment } from '../../web/pkg/riskstl.js';
import type { ParsedSpec, ResultsSummary, RunResult, Scenario, ScenarioSummary, RiskstlError } from '../../web/pkg/riskstl.js';

type IsAny<T> = 0 extends 1 & T ? true : false;
const notAny = <T>(_: IsAny<T> extends false ? T : never) => {};

export async function usage(): Promise<number> {
  await init();
  const spec: ParsedSpec = parse('F[0,2] x >= 1');
  notAny<ReturnType<typeof parse>>(spec);
  const h: number = spec.horizon;
  const text: string = spec.predicates[0].text;
  // @ts-expect-error: no such field
  spec.nope;
  const r = robustness('x >= 0', { variables: ['x'], data: [1] });
  notAny<typeof r>(r);
  const ok: boolean = r.satisfied;
  // @ts-expect-error: data must be numbers
  robustness('x >= 0', { variables: ['x'], data: ['a'] });
  const names: string[] = presetNames();
  const s: Scenario = preset(names[0]);
  notAny<typeof s>(s);
  const summary: ScenarioSummary = validateScenario(s);
  const exp = new Experiment(s);
  const run: RunResult = exp.runClosedLoop('tightened', 0);
  // @ts-expect-error: only "nominal" | "tightened"
  exp.runClosedLoop('other', 0);
  const runs: RunResult[] = exp.runMonteCarlo('nominal', 0, 2, (done: number) => done < 2);
  const res: ResultsSummary = exp.results(runs, [run]);
  notAny<typeof res>(res);
  const rate: number = res.nominal.violation_rate['avoid1'].rate;
  const svg: string = exp.svg(runs, [run]);
  try {
    parse('(');
  } catch (e) {
    const err = e as RiskstlError;
    const line: number | undefined = err.span?.line;
    return line ?? 0;
  }
  return h + text.length + Number(ok) + summary.horizon + rate + svg.length;
}
