import init, { parse, robustness } from './pkg/riskstl.js';
await init();
const spec = parse('let reach = x >= 1; F[0,2] reach', { dt: 1 });
const r = robustness('F[0,2] x >= 1', { variables: ['x'], data: [0, 0.5, 3] }, 0, { dt: 1 });
console.log(spec.horizon, spec.predicates[0].text, r.satisfied, r.robustness); // 2 'x - 1 >= 0' true 2
