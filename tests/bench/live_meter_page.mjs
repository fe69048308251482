#!/usr/bin/env node
// Benchmark (not a test): what the page's engine CPU meter (stats.msPerSecond) counts for the
// live model, in headless Chromium. Three parts:
//   1. the page itself, ?input=mic with the fake microphone: the meter every 5 s of audio,
//      and the fit engineSeconds ≈ a + b · audioSeconds (a: a one-time cost, b: the load);
//   2. a fresh module worker running web/engine.js as web/engine_worker.js does (model
//      fetch + createEngine timed apart, then 512-sample blocks through inputBuffer/
//      pushInput), paced in real time: per push the ring copy, the wasm push and the JS
//      frame records apart; cost per second of audio over time (the warm-up) and in steady state;
//   3. the same worker unpaced (full speed) with the engine options swept (iterations,
//      history), and the MFCC front end alone (createFrontEnd with the model's options).
//
//   node tests/bench/live_meter_page.mjs [WAV] [MODEL_URL]   (WAV: 16-bit speech, default the
//   first 20 GRID s1 utterances joined by sox; MODEL_URL default /models/live.json)
//   LIVE_S (25): seconds of parts 1 and 2; RATE (48000): the worker's input rate; PAGE_RATE: part 1's
//   ?rate= (the page's AudioContext rate in microphone mode), unset for the page's default.
import { execFileSync } from 'node:child_process';
import { copyFileSync, existsSync, mkdirSync, readdirSync, writeFileSync } from 'node:fs';
import path from 'node:path';

import { root, sharedDir } from '../support/paths.mjs';
import { launchBrowser, openPage, serveForTest } from '../support/browser.mjs';

const liveS = Number(process.env.LIVE_S || 25);
const skipPage = process.env.SKIP_PAGE === '1';  // parts 2 and 3 only
const pageOnly = process.env.PAGE_ONLY === '1';  // part 1 only
const rate = Number(process.env.RATE || 48000);
const pageRate = process.env.PAGE_RATE ? Number(process.env.PAGE_RATE) : 0;  // part 1's ?rate= (0: the page's default)
const pacedBlock = Number(process.env.BLOCK || 512);  // part 2's push size (1920 = one 25 fps hop at 48 kHz)
const modelUrl = process.argv[3] || '/models/live.json';
let wav = process.argv[2];
const work = path.join(root, 'build/bench/live_meter');
mkdirSync(work, { recursive: true });
if (!wav) {
  wav = path.join(work, 'grid60.wav');
  if (!existsSync(wav)) {
    const dir = path.join(sharedDir, 'data/grid_s1/audio');
    const files = readdirSync(dir).filter((f) => f.endsWith('.wav')).sort().slice(0, 20).map((f) => path.join(dir, f));
    execFileSync('sox', [...files, wav]);
  }
} else if (path.dirname(path.resolve(wav)) !== work) {
  copyFileSync(wav, path.join(work, path.basename(wav)));  // served from the bench folder
  wav = path.join(work, path.basename(wav));
}

// The worker: the engine as web/engine_worker.js drives it, instrumented.
writeFileSync(path.join(work, 'meter_worker.js'), `
import { createEngine, loadModel, getAvhmm } from '/engine.js';
const now = () => performance.now();
const sleeper = new Int32Array(new SharedArrayBuffer(4));
function summarise(t, block, rate) {
  // t: per push {copy, wasm, records}; per second of audio: the meter's ms (wasm + records).
  const perSecond = [], pushesPerSecond = Math.round(rate / block);
  for (let i = 0; i < t.length; i += pushesPerSecond) {
    let s = 0;
    for (let j = i; j < Math.min(t.length, i + pushesPerSecond); j++) s += t[j].wasm + t[j].records;
    perSecond.push(s);
  }
  const steady = perSecond.slice(Math.min(10, perSecond.length - 3)).sort((a, b) => a - b);
  const sum = (k) => t.reduce((a, x) => a + x[k], 0);
  const seconds = (t.length * block) / rate;
  return { perSecond, steadyMedian: steady[Math.floor(steady.length / 2)], steadyMin: steady[0],
    first: t[0], firstFramePush: t.find((x) => x.frames > 0),
    copyMsPerS: sum('copy') / seconds, wasmMsPerS: sum('wasm') / seconds, recordsMsPerS: sum('records') / seconds,
    meterMsPerS: (sum('wasm') + sum('records')) / seconds, worstMs: Math.max(...t.map((x) => x.wasm + x.records)) };
}
async function run({ signal, rate, block, paced, options }) {
  const t0 = now();
  const avhmm = await getAvhmm();
  const t1 = now();
  const model = await loadModel('${modelUrl}', { avhmm });
  const t2 = now();
  const engine = await createEngine({ model, avhmm, ...options });
  const t3 = now();
  engine.inputBuffer(block, rate);  // creates the core at this rate (untimed by the meter)
  const t4 = now();
  const times = [];
  const start = now();
  for (let i = 0, k = 0; i + block <= signal.length; i += block, k++) {
    if (paced) {  // real time: wait until this block would have arrived
      const due = start + (1000 * (i + block)) / rate - now();
      if (due > 0) Atomics.wait(sleeper, 0, 0, due);
    }
    const a = now();
    const input = engine.inputBuffer(block, rate);
    for (let j = 0; j < block; j++) input[j] = signal[i + j];
    const b = now();
    const count = engine.core._handle.push(block);
    const c = now();
    const frames = engine.core._frames(count);
    if (frames.length) engine._emit(frames);
    const d = now();
    times.push({ copy: b - a, wasm: c - b, records: d - c, frames: frames.length });
  }
  const result = { moduleMs: t1 - t0, loadModelMs: t2 - t1, createEngineMs: t3 - t2, coreAtRateMs: t4 - t3,
    ...summarise(times, block, rate) };
  engine.dispose();
  return result;
}
async function frontEnd({ signal, rate, block }) {
  const avhmm = await getAvhmm();
  const model = await loadModel('${modelUrl}', { avhmm });
  const m = JSON.parse(model.json).frontend.mfcc;
  const fe = avhmm.createFrontEnd({ sampleRateHz: rate, frameRateHz: m.frame_rate_hz, numCeps: m.num_ceps,
    includeC0: m.include_c0, highFreqHz: m.high_freq_hz, lowFreqHz: m.low_freq_hz, numMelBins: m.num_mel_bins,
    preemphasis: m.preemphasis, context: 0 });
  const runs = [];
  for (let r = 0; r < 4; r++) {
    fe.reset();
    const a = now();
    for (let i = 0; i + block <= signal.length; i += block) { fe.push(signal.subarray(i, i + block)); fe.frames(); }
    runs.push(now() - a);
  }
  const info = fe.info;
  fe.dispose();
  runs.shift();
  runs.sort((x, y) => x - y);
  return { info, msPerS: runs[0] / (signal.length / rate), medianMsPerS: runs[1] / (signal.length / rate) };
}
self.onmessage = async ({ data }) => {
  try {
    postMessage(data.what === 'frontEnd' ? await frontEnd(data) : await run(data));
  } catch (error) { postMessage({ error: String(error.stack || error) }); }
};
`);

const site = await serveForTest({ mounts: [['/bench-live/', work]] });
const browser = await launchBrowser({ fakeAudio: wav, extraArgs: ['--enable-precise-memory-info'] });
const fmt = (x) => (x === undefined ? '-' : x.toFixed(2));
try {
  // 1. The page's own meter.
  if (!skipPage) {
    const page = await openPage(browser, `${site.url}?input=mic${pageRate ? `&rate=${pageRate}` : ''}`);
    await page.waitForFunction(() => window.avhmmApp?.mode === 'mic' && window.avhmmApp.session?.stats, null, { timeout: 60000 });
    const rows = [];
    for (let s = 5; s <= liveS; s += 5) {
      await page.waitForFunction((s) => window.avhmmApp.session.stats.audioSeconds >= s, s, { timeout: 120000, polling: 100 });
      rows.push(await page.evaluate(() => ({ ...window.avhmmApp.session.stats, rate: window.avhmmApp.context.sampleRate })));
    }
    const n = rows.length, mx = rows.reduce((a, r) => a + r.audioSeconds, 0) / n, my = rows.reduce((a, r) => a + r.engineSeconds, 0) / n;
    const b = rows.reduce((a, r) => a + (r.audioSeconds - mx) * (r.engineSeconds - my), 0) / rows.reduce((a, r) => a + (r.audioSeconds - mx) ** 2, 0);
    console.log(`1. the page (?input=mic, context ${rows[0].rate} Hz): the meter (msPerSecond) at ` +
      rows.map((r) => `${r.audioSeconds.toFixed(1)} s: ${fmt(r.msPerSecond)}` +
        (r.totalMsPerSecond === undefined ? '' : ` (total average ${fmt(r.totalMsPerSecond)})`)).join(', ') +
      `; fit engine ms = ${(1000 * (my - b * mx)).toFixed(1)} ms + ${(1000 * b).toFixed(2)} ms/s · audio s; max push ${fmt(rows[n - 1].maxPushMs)} ms`);
    await page.close();
  }
  if (pageOnly) process.exit(0);
  // Audio at the worker's rate, decoded (resampled) by the browser.
  const page = await openPage(browser, `${site.url}player.html`);
  const inWorker = (message) => page.evaluate(async ({ message, wavUrl, rate }) => {
    const context = new OfflineAudioContext(1, rate, rate);
    const buffer = await context.decodeAudioData(await (await fetch(wavUrl)).arrayBuffer());
    const one = buffer.getChannelData(0);
    const signal = new Float32Array(Math.round(rate * message.seconds));
    for (let i = 0; i < signal.length; i++) signal[i] = one[i % one.length];
    const worker = new Worker('/bench-live/meter_worker.js', { type: 'module' });
    const result = await new Promise((resolve) => { worker.onmessage = ({ data }) => resolve(data); worker.postMessage({ ...message, signal, rate }); });
    worker.terminate();
    return result;
  }, { message, wavUrl: '/bench-live/' + path.basename(wav), rate });
  const report = (label, r) => {
    if (r.error) throw new Error(r.error);
    console.log(`${label}: module ${fmt(r.moduleMs)} ms, loadModel ${fmt(r.loadModelMs)} ms, createEngine ${fmt(r.createEngineMs)} ms, ` +
      `core at ${rate} Hz ${fmt(r.coreAtRateMs)} ms (none of these on the meter); first push ${fmt(r.first.wasm + r.first.records)} ms, ` +
      `first push with a frame ${fmt(r.firstFramePush?.wasm + r.firstFramePush?.records)} ms`);
    console.log(`   meter ${fmt(r.meterMsPerS)} ms/s = wasm push ${fmt(r.wasmMsPerS)} + JS frame records ${fmt(r.recordsMsPerS)}; ` +
      `ring copy (not on the meter) ${fmt(r.copyMsPerS)} ms/s; worst push ${fmt(r.worstMs)} ms; ` +
      `steady state (s 10 on) median ${fmt(r.steadyMedian)} ms/s, min ${fmt(r.steadyMin)}`);
    console.log(`   ms per second of audio, second by second: ${r.perSecond.map((x) => x.toFixed(1)).join(' ')}`);
  };
  // 2. Fresh worker, paced.
  report(`2. fresh worker, real time, ${liveS} s at ${rate} Hz, ${pacedBlock}-sample pushes, defaults`,
    await inWorker({ seconds: liveS, block: pacedBlock, paced: true, options: {} }));
  // 3. Unpaced, options swept (each a fresh worker: each pays the warm-up again). PACED_ONLY=1 skips it.
  const sweep = process.env.PACED_ONLY === '1' ? [] : [{}, { iterations: 1 }, { history: 0 }, { iterations: 1, history: 0 }];
  for (const options of sweep) {
    report(`3. fresh worker, full speed, 60 s at ${rate} Hz, 512-sample pushes, ${JSON.stringify(options)}`,
      await inWorker({ seconds: 60, block: 512, paced: false, options }));
  }
  const fe = sweep.length ? await inWorker({ what: 'frontEnd', seconds: 60, block: 512 }) : null;
  if (fe?.error) throw new Error(fe.error);
  if (fe) console.log(`3. MFCC front end alone (createFrontEnd, ${rate} Hz, window ${fe.info.windowLength}, FFT ${fe.info.fftLength}): ` +
    `${fmt(fe.msPerS)} ms/s (median ${fmt(fe.medianMsPerS)}; JS push/frames objects included)`);
  await page.close();
} finally {
  await browser.close();
  await site.close();
}
