// The summary table of a results JSON ({ nominal, tightened } MonteCarloReports, the
// layout of the CLI's results.json): counts with 95% Wilson intervals, each named
// sub-specification, the violation frequency of each risk-bounded part against its δ,
// fallbacks, solve-time and node statistics.

const fmt = (x, d = 2) => (Number.isFinite(x) ? x.toFixed(d) : '—');
const ci = (c) => (Array.isArray(c) ? `[${fmt(c[0])}, ${fmt(c[1])}]` : '');
function esc(s) {
  return String(s).replace(/[&<>"']/g, (c) => ({ '&': '&amp;', '<': '&lt;', '>': '&gt;', '"': '&quot;', "'": '&#39;' })[c]);
}

function rows(reports, dt) {
  const first = reports[0];
  const out = [];
  out.push(['Specification satisfied', (r) => `${r.satisfied}/${r.runs} <span class="ci">${ci(r.satisfied_ci)}</span>`]);
  for (const name of Object.keys(first.subformulas ?? {})) {
    out.push([`<code>${esc(name)}</code> satisfied`, (r) => `${r.subformulas[name]}/${r.runs} <span class="ci">${ci(r.subformulas_ci?.[name])}</span>`]);
  }
  for (const [name, v0] of Object.entries(first.violation_rate ?? {})) {
    out.push([
      `<code>${esc(name)}</code> violated (δ = ${v0.delta}; ${v0.kind === 'per-run' ? 'per run: once per run' : 'per step: worst checked step'})`,
      (r) => {
        const v = r.violation_rate[name];
        if (!v) return '—';
        const cls = v.within_delta ? 'good' : 'bad';
        const mark = v.within_delta ? '≤ δ' : '> δ';
        const when = Number.isFinite(dt) ? `at t = ${fmt(v.step * dt, 2)} s` : `at step ${v.step}`;
        return `<span class="${cls}">${fmt(v.rate, 3)} ${mark}</span> <span class="ci">${ci(v.ci)}</span> ${when}`;
      },
    ]);
  }
  // Fallbacks by kind, in the order the controller tries them (docs/scenario.md, "MPC").
  const order = ['relaxed-past', 'recovery', 'previous-plan', 'zero-input'];
  const kinds = (r) => {
    const k = r.fallback_kinds ?? {};
    const names = [...order.filter((n) => n in k), ...Object.keys(k).filter((n) => !order.includes(n))];
    return names.length ? `: ${names.map((n) => `${esc(n)} ${k[n]}`).join(', ')}` : '';
  };
  out.push(['Fallback steps (runs) and kinds', (r) => `${r.fallbacks} (${r.runs_with_fallback} runs)${kinds(r)}`]);
  out.push(['Solve time ms: median / p95 / max', (r) => `${fmt(r.solve_ms.median, 1)} / ${fmt(r.solve_ms.p95, 1)} / ${fmt(r.solve_ms.max, 1)} (${r.solve_ms.count} solves)`]);
  out.push(['B&amp;B nodes: median / p95 / max', (r) => `${fmt(r.nodes.median, 0)} / ${fmt(r.nodes.p95, 0)} / ${fmt(r.nodes.max, 0)}`]);
  out.push(['Robustness of φ: median over runs', (r) => fmt(r.robustness.median, 3)]);
  return out;
}

/** Renders the summary of `results` into `el`; `mode` is both | nominal | tightened;
 * `dt` (the control period, s) turns steps into times. */
export function renderSummary(el, results, mode, dt) {
  const cols = [];
  if (mode !== 'tightened') cols.push(['Type 1 (nominal)', results.nominal]);
  if (mode !== 'nominal') cols.push(['Type 2 (risk-tightened)', results.tightened]);
  const head = cols.map(([t]) => `<th scope="col">${t}</th>`).join('');
  const body = rows(cols.map(([, r]) => r), dt)
    .map(([label, cell]) => `<tr><th scope="row">${label}</th>${cols.map(([, r]) => `<td>${cell(r)}</td>`).join('')}</tr>`)
    .join('');
  el.innerHTML = `<div class="table-scroll"><table><caption>Monte Carlo summary${results.partial ? ` — partial: ${results.partial.done} of ${results.partial.total} runs` : ''} (95% Wilson intervals in brackets)</caption><thead><tr><th scope="col"></th>${head}</tr></thead><tbody>${body}</tbody></table></div>`;
}
