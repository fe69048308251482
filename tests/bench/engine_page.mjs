#!/usr/bin/env node
// Benchmark (not a test): the lip-sync engine in the page (headless Chromium, wasm).
//   1. engine CPU time per second of audio, through the page's JS API (createEngine/push in
//      128-sample blocks at 48 kHz), for the shipped models (models/live: the microphone's;
//      models/default: files'), the GRID paper-configuration model and an N=19 M=3 diagonal one
//      (after a warm-up pass, the fastest of three);
//   2. algorithmic latency and measured end-to-end latency (audio clock at the moment a frame
//      reaches the page minus the frame's time) with the fake microphone, real time;
//   3. a bounded soak: SOAK_MINUTES (default 10) of audio pushed at full speed through the
//      JS API, reporting wasm/JS heap and frame-count drift every minute, then SOAK_LIVE_S
//      (default 60) seconds of real-time fake-microphone input through the whole page.
//
//   node tests/bench/engine_page.mjs        (needs ../shared/data/grid_s1; trains the models once)
import path from 'node:path';

import { launchBrowser, openPage, serveForTest } from '../support/browser.mjs';
import { acceleratedSoak, framesDue, liveState, soakBrowserArgs } from '../support/soak.mjs';
import { ensureGridModel, gridWav } from '../support/test_model.mjs';

const soakMinutes = Number(process.env.SOAK_MINUTES || 10);
const soakLiveS = Number(process.env.SOAK_LIVE_S || 60);

console.error('training the benchmark models (cached in build/test-models)…');
const grid = ensureGridModel({ name: 'bench_grid', limit: 400, flags: ['--part', 'train'] });
const big = ensureGridModel({ name: 'bench_n19_m3_diag', limit: 400,
  flags: ['--part', 'train', '-N', '19', '-M', '3', '--covariance', 'diagonal', '--iterations', '8'] });

const site = await serveForTest({ mounts: [['/bench-models/', grid.dir], ['/bench-audio/', path.dirname(gridWav())]] });
const wav = gridWav();

async function cpuPerSecond(page, name, url) {
  return page.evaluate(async ({ name, url, wavUrl }) => {
    const { createEngine } = await import('/engine.js');
    const engine = await createEngine({ model: url });
    // 20 s of speech at 48 kHz: one GRID utterance decoded by the browser, repeated.
    const context = new OfflineAudioContext(1, 48000, 48000);
    const buffer = await context.decodeAudioData(await (await fetch(wavUrl)).arrayBuffer());
    const one = buffer.getChannelData(0), seconds = 20;
    const signal = new Float32Array(48000 * seconds);
    for (let i = 0; i < signal.length; i++) signal[i] = one[i % one.length];
    const block = new Float32Array(128);
    // A warm-up pass (V8 tiers the wasm up from its baseline compiler), then `runs` timed
    // passes over the same signal: the fastest and the median count (other load only adds).
    const runs = [];
    let frames = 0, worst = 0;
    for (let run = 0; run <= 3; run++) {
      engine.reset();
      let count = 0, slowest = 0;
      const start = performance.now();
      for (let i = 0; i + 128 <= signal.length; i += 128) {
        block.set(signal.subarray(i, i + 128));
        const t = performance.now();
        count += engine.push(block, 48000).length;
        slowest = Math.max(slowest, performance.now() - t);
      }
      if (run === 0) continue;
      runs.push((performance.now() - start) / seconds);
      frames = count;
      worst = Math.max(worst, slowest);
    }
    runs.sort((a, b) => a - b);
    const result = { name, info: engine.info, msPerSecond: runs[0], medianMsPerSecond: runs[1], worstBlockMs: worst, frames,
      latencyMs: 1000 * engine.latencySeconds };
    engine.dispose();
    return result;
  }, { name, url, wavUrl: `/bench-audio/${path.basename(wav)}` });
}

const browser = await launchBrowser({ fakeAudio: wav, extraArgs: soakBrowserArgs });
try {
  const page = await openPage(browser, `${site.url}player.html`);
  for (const [name, url] of [['models/live', '/models/live.json'], ['models/default', '/models/default.json'],
    ['bench_grid', '/bench-models/bench_grid.json'], ['bench_n19_m3_diag', '/bench-models/bench_n19_m3_diag.json']]) {
    const r = await cpuPerSecond(page, name, url);
    console.log(`engine CPU, ${name} (N=${r.info.numStates} M=${r.info.numMixtures} ${r.info.covariance} context ${r.info.contextPast}:${r.info.contextFuture} K=${r.info.visualDim}): ` +
      `${r.msPerSecond.toFixed(2)} ms per s of audio (${(r.msPerSecond / 10).toFixed(2)} % of a core; fastest of 3 warm passes, median ${r.medianMsPerSecond.toFixed(2)}), ` +
      `worst 128-sample push ${r.worstBlockMs.toFixed(1)} ms, ` +
      `algorithmic latency ${r.latencyMs.toFixed(0)} ms`);
  }

  // Soak through the JS API at full speed.
  await acceleratedSoak(page, {
    modelUrl: '/bench-models/bench_grid.json', audioUrl: `/bench-audio/${path.basename(wav)}`, minutes: soakMinutes,
    onMinute: (r) => console.log(`soak (accelerated) minute ${r.minute}: ${r.frames} frames ` +
      `(drift vs the latency contract: ${r.frames - framesDue(r.samples, r.hop, r.latencyFrames)}), ` +
      `wasm heap ${(r.wasmHeapBytes / 2 ** 20).toFixed(1)} MB, JS heap ${(r.jsHeapBytes / 2 ** 20).toFixed(2)} MB (after gc), ${r.seconds.toFixed(1)} s`),
  });
  await page.close();

  // Real time through the whole page: fake microphone → worklet → ring → worker → page, on
  // the page's own microphone model (models/live).
  const live = await openPage(browser, `${site.url}?input=mic`);
  await live.waitForFunction(() => window.avhmmApp?.mode === 'mic' && window.avhmmApp.framesTotal > 0, null, { timeout: 60000 });
  const t0 = Date.now();
  while (Date.now() - t0 < 1000 * soakLiveS) {
    await live.waitForTimeout(Math.min(10000, 1000 * soakLiveS));
    const r = await liveState(live);
    console.log(`live ${r.audioS.toFixed(0)} s at ${r.rate} Hz: ${r.frames} frames (due by the latency contract ${r.due}), ` +
      `engine ${r.stats.msPerSecond.toFixed(2)} ms/s, overruns ${r.stats.overruns}, latency ${r.latencyMs.toFixed(0)} ms algorithmic, ` +
      `end to end mean ${r.e2eMeanMs.toFixed(0)} ms (max ${r.e2eMaxMs.toFixed(0)} ms over the last 100 frames), page JS heap ${r.jsHeapMB.toFixed(1)} MB`);
  }
  await live.close();
} finally {
  await browser.close();
  await site.close();
}
