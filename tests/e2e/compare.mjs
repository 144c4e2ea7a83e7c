// Deep comparison of two results JSON values, ignoring timing fields (solve_ms: wall
// times differ between runs and platforms; everything else must be identical).
export const TIMING_KEYS = new Set(['solve_ms']);

/** Returns a list of differences "path: a != b" (empty when equal). */
export function diffResults(a, b, path = '$', out = []) {
  if (out.length > 20) return out;
  if (typeof a !== typeof b || Array.isArray(a) !== Array.isArray(b) || (a === null) !== (b === null)) {
    out.push(`${path}: ${JSON.stringify(a)} != ${JSON.stringify(b)}`);
  } else if (Array.isArray(a)) {
    if (a.length !== b.length) out.push(`${path}: length ${a.length} != ${b.length}`);
    else a.forEach((x, i) => diffResults(x, b[i], `${path}[${i}]`, out));
  } else if (a !== null && typeof a === 'object') {
    const keys = new Set([...Object.keys(a), ...Object.keys(b)]);
    for (const k of keys) {
      if (TIMING_KEYS.has(k)) continue;
      if (!(k in a) || !(k in b)) out.push(`${path}.${k}: missing on one side`);
      else diffResults(a[k], b[k], `${path}.${k}`, out);
    }
  } else if (!Object.is(a, b)) {
    out.push(`${path}: ${JSON.stringify(a)} != ${JSON.stringify(b)}`);
  }
  return out;
}
