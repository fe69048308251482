// The engine worker: drains the capture ring (web/capture_worklet.js) into the lip-sync
// engine (web/engine.js) and posts the frames to the page. The engine runs here, not in the
// audio thread: a frame's EM can take longer than one 128-sample render quantum (2.7 ms at
// 48 kHz), which would glitch the audio if it ran in the worklet (see docs/performance.md).
//
// Messages in: {type: 'start', model, sampleRate, ring, lag?, tapSeconds?} · {type: 'finish', samples} (end
//              of a file of that many samples) · {type: 'tap'} (→ {type: 'tap', samples}: the first tapSeconds pushed)
//              · {type: 'stop'}.
// Messages out: {type: 'ready', latencySeconds, frameRateHz} · {type: 'frames', frames, stats}
//               · {type: 'error', message}.
import { createEngine } from './engine.js';
import { ringViews } from './app/ring.js';

let engine = null;
let views = null;
let sampleRate = 0;
let running = false;
let overruns = 0;
let pending = [];
let tap = null, tapped = 0;  // optional copy of the first samples pushed (diagnostics, ?tap=seconds)

function drain() {
  const { index, samples } = views;
  const capacity = samples.length, mask = capacity - 1;
  let read = Atomics.load(index, 1);
  const write = Atomics.load(index, 0);
  let available = (write - read) | 0;
  if (available > capacity) {  // the worker fell behind by a whole ring: drop the oldest
    overruns++;
    read = (write - capacity) | 0;
    available = capacity;
  }
  while (available > 0) {
    const n = Math.min(available, 4096);
    const input = engine.inputBuffer(n, sampleRate);
    for (let i = 0; i < n; i++) input[i] = samples[(read + i) & mask];
    if (tap && tapped < tap.length) {
      const m = Math.min(n, tap.length - tapped);
      for (let i = 0; i < m; i++) tap[tapped + i] = input[i];
      tapped += m;
    }
    read = (read + n) | 0;
    available -= n;
    const frames = engine.pushInput(n, sampleRate);
    for (let i = 0; i < frames.length; i++) pending.push(frames[i]);
  }
  Atomics.store(index, 1, read);
  if (pending.length) {
    const s = engine.stats;
    postMessage({ type: 'frames', frames: pending, stats: { ...s, overruns } });
    pending = [];
  }
}

// Sleeps until `count` samples have been written (the worklet notifies when its writes cross
// wake-at), or timeoutMs. Wake-at is published before the writer's count is read, so a
// crossing the worklet did not see is seen here (both sides use sequentially consistent
// atomics).
async function waitForWritten(count, timeoutMs) {
  Atomics.store(views.index, 3, count | 0);
  const seen = Atomics.load(views.index, 0);
  if (((seen - count) | 0) >= 0) return;
  const wait = Atomics.waitAsync(views.index, 0, seen, timeoutMs);
  if (wait.async) await wait.value;
}

async function loop() {
  while (running) {
    try {
      drain();
    } catch (error) {
      running = false;
      postMessage({ type: 'error', message: error.message });
      return;
    }
    // Nothing can come out before the engine's next MFCC frame: sleep until its samples are in.
    const read = Atomics.load(views.index, 1);
    await waitForWritten(read + engine.samplesUntilNextFrame(sampleRate), 100);
  }
}

self.onmessage = async ({ data }) => {
  try {
    if (data.type === 'start') {
      running = false;
      engine?.dispose();
      engine = await createEngine({ model: data.model, lag: data.lag });
      // Compile and warm the push path before the microphone starts, off the meter and off
      // the first frame's latency (a throwaway engine; this one starts clean).
      engine.warmUp(data.sampleRate);
      views = ringViews(data.ring);
      sampleRate = data.sampleRate;
      overruns = 0;
      pending = [];
      tap = data.tapSeconds > 0 ? new Float32Array(Math.round(data.tapSeconds * sampleRate)) : null;
      tapped = 0;
      postMessage({ type: 'ready', latencySeconds: engine.latencySeconds, frameRateHz: engine.frameRateHz });
      running = true;
      loop();
    } else if (data.type === 'finish') {
      // The file has ended: take what is left in the ring, then the engine's last frames. Its
      // last render quanta may still be on their way through the worklet, so wait on the ring
      // until all data.samples have arrived (not on a clock: a loaded machine is only slower);
      // the deadline keeps a stalled audio thread from hanging the page.
      running = false;
      drain();
      const deadline = performance.now() + 10000;
      while (data.samples > 0 && (Atomics.load(views.index, 1) >>> 0) < data.samples && performance.now() < deadline) {
        await waitForWritten(data.samples, 50);
        drain();
      }
      const frames = engine.finish();
      postMessage({ type: 'frames', frames, stats: { ...engine.stats, overruns }, finished: true });
    } else if (data.type === 'tap') {
      postMessage({ type: 'tap', samples: tap ? tap.slice(0, tapped) : new Float32Array(0) });
    } else if (data.type === 'stop') {
      running = false;
    }
  } catch (error) {
    postMessage({ type: 'error', message: error.message });
  }
};
