// Soak helpers shared by tests/browser/soak.test.mjs (bounded, asserted) and
// tests/bench/engine_page.mjs (long, reported): the lip-sync engine driven through the
// page's JS API (createEngine, push of 128-sample blocks at 48 kHz) faster than real time,
// and the live page (microphone → worklet → ring → worker) sampled while it runs.

/** Chromium switches for heap figures worth comparing: gc() in the page, unrounded performance.memory. */
export const soakBrowserArgs = ['--js-flags=--expose-gc', '--enable-precise-memory-info'];

/**
 * Frames the engine has given after `samples` input samples, by its latency contract
 * (core/avhmm/engine/lip_sync_engine.h): frame t is out once the audio reaches t + latency
 * frame periods, i.e. the t ≥ 0 with t·hop + latency·hop ≤ samples.
 */
export function framesDue(samples, hop, latencyFrames) {
  return Math.max(0, Math.floor(samples / hop - latencyFrames + 1e-9) + 1);
}

/**
 * In `page` (any page of the site), pushes `minutes` of audio at `rate` Hz in 128-sample
 * blocks through createEngine/push at full speed; `audioUrl`: a file the browser decodes,
 * looped (default: a synthetic vowel-like signal with pauses). Calls onMinute(row) and
 * returns the rows, one per minute: {minute, samples, frames, hop, latencyFrames,
 * wasmHeapBytes, jsHeapBytes (after gc() when the page has it), seconds (wall)}.
 */
export async function acceleratedSoak(page, { modelUrl, audioUrl = null, minutes, rate = 48000, onMinute = () => {} }) {
  await page.evaluate(async ({ modelUrl, audioUrl, rate }) => {
    const { createEngine, getAvhmm } = await import('/engine.js');
    const avhmm = await getAvhmm();
    const engine = await createEngine({ model: modelUrl });
    let one;
    if (audioUrl) {
      const context = new OfflineAudioContext(1, rate, rate);
      one = (await context.decodeAudioData(await (await fetch(audioUrl)).arrayBuffer())).getChannelData(0);
    } else {
      // 7 s: syllables of a harmonic series (pitch 100–160 Hz, two moving resonances) and pauses.
      one = new Float32Array(7 * rate);
      let phase = 0;
      for (let i = 0; i < one.length; i++) {
        const t = i / rate, syllable = Math.max(0, Math.sin(2 * Math.PI * 2.3 * t)) * (t % 3.5 < 2.8 ? 1 : 0);
        phase += (2 * Math.PI * (130 + 30 * Math.sin(2 * Math.PI * 0.7 * t))) / rate;
        let v = 0;
        for (let h = 1; h <= 30; h++) {
          const f = h * 130, gain = 1 / (1 + ((f - 700 - 300 * Math.sin(2 * Math.PI * 1.1 * t)) / 150) ** 2) + 0.5 / (1 + ((f - 1800) / 200) ** 2);
          v += gain * Math.sin(h * phase);
        }
        one[i] = 0.1 * syllable * v + 0.001 * Math.sin(i * 0.7331) * Math.sin(i * 0.0137);
      }
    }
    globalThis.avhmmSoak = { avhmm, engine, one, block: new Float32Array(128), pos: 0, frames: 0, rate };
  }, { modelUrl, audioUrl, rate });
  const rows = [];
  for (let minute = 1; minute <= minutes; minute++) {
    const row = await page.evaluate((minute) => {
      const s = globalThis.avhmmSoak, { engine, one, block } = s;
      const start = performance.now();
      for (let i = 0; i < (60 * s.rate) / 128; i++) {
        for (let j = 0; j < 128; j++) block[j] = one[(s.pos + j) % one.length];
        s.pos += 128;
        s.frames += engine.push(block, s.rate).length;
      }
      const seconds = (performance.now() - start) / 1000;
      globalThis.gc?.();
      return { minute, samples: s.pos, frames: s.frames, hop: s.rate / engine.frameRateHz, latencyFrames: engine.latencyFrames,
        wasmHeapBytes: s.avhmm.raw.HEAP8.buffer.byteLength, jsHeapBytes: performance.memory?.usedJSHeapSize ?? 0, seconds };
    }, minute);
    rows.push(row);
    onMinute(row);
  }
  await page.evaluate(() => { globalThis.avhmmSoak.engine.dispose(); globalThis.avhmmSoak = null; });
  return rows;
}

/**
 * The live page's state (window.avhmmApp while it listens): audio seconds on the context's
 * clock since the first captured sample, frames so far, the frames due by then (framesDue),
 * engine stats (with the ring's overruns), end-to-end latency over the last 100 frames, heap.
 */
export async function liveState(page) {
  const r = await page.evaluate(() => {
    const app = window.avhmmApp, s = app.session;
    const e2e = app.endToEnd.slice();
    return { audioS: app.context.currentTime - s.startTime, frames: app.framesTotal, stats: s.stats,
      e2eMeanMs: 1000 * e2e.reduce((a, b) => a + b, 0) / e2e.length, e2eMaxMs: 1000 * Math.max(...e2e),
      latencyMs: 1000 * s.latencySeconds, latencyFrames: s.latencySeconds * s.frameRateHz, frameRateHz: s.frameRateHz,
      rate: app.context.sampleRate, jsHeapMB: (performance.memory?.usedJSHeapSize ?? 0) / 2 ** 20 };
  });
  r.due = framesDue(r.audioS * r.frameRateHz, 1, r.latencyFrames);
  return r;
}
