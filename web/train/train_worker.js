// The training panel's worker: trains a model on a take's corpus (trainModel, the core's
// `avhmm train`) off the main thread, then scores it on the held-out sentences
// (lipOpeningScore, the measure of `avhmm eval --opening`).
//
// In:  {train, heldOut, options, cancel: SharedArrayBuffer (Int32 [0] = 1: cancel)}
// Out: {type: 'progress', stage, done, total} · {type: 'done', json, blob, summary, score,
//      seconds} · {type: 'cancelled'} · {type: 'error', message}
import { getAvhmm } from '../engine.js';

self.onmessage = async ({ data }) => {
  const { train, heldOut, options, cancel } = data;
  const flag = new Int32Array(cancel);
  try {
    const avhmm = await getAvhmm();
    const start = performance.now();
    let cancelled = false;
    const model = avhmm.trainModel(train, options, (event) => {
      if (Atomics.load(flag, 0) === 1) { cancelled = true; return false; }
      self.postMessage({ type: 'progress', ...event });
      return true;
    });
    const seconds = (performance.now() - start) / 1000;
    if (cancelled) return self.postMessage({ type: 'cancelled' });
    const trained = avhmm.loadModel(model.json, model.blob);
    let score;
    try {
      score = avhmm.lipOpeningScore(trained, heldOut);
    } finally {
      trained.dispose();
    }
    self.postMessage({ type: 'done', json: model.json, blob: model.blob, summary: model.summary, score, seconds }, [model.blob.buffer]);
  } catch (error) {
    // A cancel the core noticed comes back as its error; report it as the cancel it is.
    if (Atomics.load(flag, 0) === 1) return self.postMessage({ type: 'cancelled' });
    self.postMessage({ type: 'error', message: error.message });
  }
};
