// A pool of simulation workers (worker.js). `runAll` hands out run indices one at a time
// to idle workers (runs split by index, so the result of run i does not depend on which
// worker ran it), reports progress, and returns the runs of each kind ordered by index.
// `cancel` stops handing out work and terminates busy workers immediately; the runs
// finished by then are kept (partial results).

export function defaultWorkerCount() {
  const cores = navigator.hardwareConcurrency || 1;
  // Leave one core for the page (benches/browser: with as many workers as cores, the main
  // thread is starved into >100 ms tasks).
  return Math.max(1, Math.min(8, cores - 1));
}

export class WorkerPool {
  constructor(size) {
    this.size = Math.max(1, size | 0);
    this.workers = [];
    this.cancelled = false;
  }

  spawn() {
    const w = new Worker(new URL('./worker.js', import.meta.url), { type: 'module' });
    w.busy = false;
    return w;
  }

  /** Sends the scenario to every worker; rejects with the first validation error. */
  async prepare(scenario) {
    while (this.workers.length < this.size) this.workers.push(this.spawn());
    await Promise.all(
      this.workers.map(
        (w) =>
          new Promise((resolve, reject) => {
            w.onmessage = (ev) => {
              if (ev.data.type === 'prepared') resolve();
              else if (ev.data.type === 'error') reject(ev.data.error);
            };
            w.onerror = (ev) => reject({ kind: 'internal', message: ev.message || 'worker failed to start' });
            w.postMessage({ type: 'prepare', scenario });
          }),
      ),
    );
  }

  /**
   * Runs `runs` runs of each kind in `kinds`. onProgress(done, total) after every run.
   * Resolves to { results: { kind: RunResult[] }, cancelled } (ordered by run index;
   * when cancelled, only the runs that finished, still in index order).
   */
  runAll(kinds, runs, onProgress) {
    this.cancelled = false;
    const tasks = [];
    for (let i = 0; i < runs; i++) for (const kind of kinds) tasks.push({ kind, index: i });
    const total = tasks.length;
    const results = Object.fromEntries(kinds.map((k) => [k, new Array(runs)]));
    let done = 0;
    let next = 0;
    let job = 0;
    const finished = () => Object.fromEntries(kinds.map((k) => [k, results[k].filter(Boolean)]));
    return new Promise((resolve, reject) => {
      this.finish = () => resolve({ results: finished(), cancelled: true });
      const dispatch = (w) => {
        if (this.cancelled) return;
        if (next >= total) {
          w.busy = false;
          if (this.workers.every((x) => !x.busy)) resolve({ results, cancelled: false });
          return;
        }
        const t = tasks[next++];
        w.busy = true;
        w.postMessage({ type: 'run', job: job++, kind: t.kind, start: t.index, end: t.index + 1 });
      };
      for (const w of this.workers) {
        w.onmessage = (ev) => {
          const m = ev.data;
          if (this.cancelled) return;
          if (m.type === 'done') {
            m.runs.forEach((r, k) => {
              results[m.kind][m.start + k] = r;
            });
            done += m.runs.length;
            onProgress(done, total);
            dispatch(w);
          } else if (m.type === 'error') {
            // A failed run (e.g. a wasm trap) leaves its instance unusable: drop the workers.
            this.stop(true);
            reject(m.error);
          }
        };
        w.onerror = (ev) => {
          this.stop(true);
          reject({ kind: 'internal', message: ev.message || 'worker crashed' });
        };
        dispatch(w);
      }
      if (total === 0) resolve({ results, cancelled: false });
    });
  }

  /** Stops the current runAll (it resolves with the finished runs and `cancelled`) and
   * terminates busy workers. */
  cancel() {
    this.stop(false);
    if (this.finish) this.finish();
    this.finish = null;
  }

  /** Stops handing out work; terminates busy workers (all workers when `all`). */
  stop(all) {
    this.cancelled = true;
    this.workers = this.workers.filter((w) => {
      if (all || w.busy) {
        w.terminate();
        return false;
      }
      return true;
    });
  }
}
