// Simulation worker: owns one wasm instance and one Experiment (a validated scenario);
// runs closed-loop Monte Carlo runs by index on request. The page hands out work one
// small run range at a time (load balancing over several workers) and cancels between
// runs by not handing out more (and terminating busy workers: a synchronous wasm call
// cannot see a message until it returns). Results go back as plain objects.
//
// Protocol (page -> worker):
//   { type: 'prepare', scenario }            -> { type: 'prepared' } | { type: 'error', error }
//   { type: 'run', job, kind, start, end }   -> { type: 'progress', job, kind, index }...
//                                               then { type: 'done', job, kind, start, runs }
import init, { Experiment } from './pkg/riskstl.js';

let experiment = null;
const ready = init();

function plainError(e) {
  if (e && typeof e === 'object' && 'kind' in e) return e;
  return { kind: 'internal', message: String(e && e.message ? e.message : e) };
}

async function onMessage(msg) {
  await ready;
  switch (msg.type) {
    case 'prepare':
      try {
        if (experiment) experiment.free();
        experiment = new Experiment(msg.scenario);
        postMessage({ type: 'prepared' });
      } catch (e) {
        experiment = null;
        postMessage({ type: 'error', error: plainError(e) });
      }
      break;
    case 'run': {
      const { job, kind, start, end } = msg;
      try {
        let index = start;
        const runs = experiment.runMonteCarlo(kind, start, end, () => {
          postMessage({ type: 'progress', job, kind, index });
          index += 1;
          return true;
        });
        postMessage({ type: 'done', job, kind, start, runs });
      } catch (e) {
        postMessage({ type: 'error', job, error: plainError(e) });
      }
      break;
    }
    default:
      postMessage({ type: 'error', error: { kind: 'internal', message: `unknown message ${msg.type}` } });
  }
}

// Messages are handled strictly in order.
let queue = Promise.resolve();
self.onmessage = (ev) => {
  queue = queue.then(() => onMessage(ev.data));
};
