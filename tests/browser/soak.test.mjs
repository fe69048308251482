// The bounded soak (the hour-long one is tests/bench/engine_page.mjs): in headless Chromium,
// 20 minutes of audio pushed through the page's JS API at full speed — the frame count is
// what the engine's latency contract says at every minute, the wasm heap does not grow after
// the first minute, the JS heap hardly does — then 25 s of real-time fake-microphone input
// through the whole page: frames keep up with the audio clock and the ring never overruns,
// on the live model the page picks for the microphone (80 ms algorithmic), with a mean
// end-to-end latency within issue "Live mode"'s 130 ms.
// Needs no ../shared: the shipped default model and synthetic audio.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { mkdtempSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import path from 'node:path';

import { launchBrowser, openPage, serveForTest } from '../support/browser.mjs';
import { acceleratedSoak, framesDue, liveState, soakBrowserArgs } from '../support/soak.mjs';
import { wav16 } from '../support/test_model.mjs';

const MINUTES = 20;
const LIVE_S = 25;
let work, wav, site, browser;

before(async () => {
  work = mkdtempSync(path.join(tmpdir(), 'avhmm-soak-'));
  // The fake microphone's file: 6 s at 16 kHz, syllables of a 120 Hz harmonic series and a pause.
  const rate = 16000, samples = new Float32Array(6 * rate);
  for (let i = 0; i < samples.length; i++) {
    const t = i / rate;
    let v = 0;
    for (let h = 1; h <= 20; h++) v += Math.sin(2 * Math.PI * 120 * h * t) / h;
    samples[i] = t < 4.5 ? 0.15 * v * Math.max(0, Math.sin(2 * Math.PI * 2 * t)) : 0.0005 * Math.sin(i);
  }
  wav = path.join(work, 'syllables.wav');
  writeFileSync(wav, wav16(samples, rate));
  site = await serveForTest();
  browser = await launchBrowser({ fakeAudio: wav, extraArgs: soakBrowserArgs });
});

after(async () => {
  await browser?.close();
  await site?.close();
  if (work) rmSync(work, { recursive: true, force: true });
});

test(`accelerated: ${MINUTES} min of 48 kHz audio through createEngine/push: exact frame count every minute, no heap growth`, async () => {
  const page = await openPage(browser, `${site.url}player.html`);
  const started = Date.now();
  const rows = await acceleratedSoak(page, {
    modelUrl: '/models/default.json', minutes: MINUTES,
    onMinute: (r) => console.log(`minute ${r.minute}: ${r.frames} frames, wasm heap ${(r.wasmHeapBytes / 2 ** 20).toFixed(1)} MB, ` +
      `JS heap ${(r.jsHeapBytes / 2 ** 20).toFixed(2)} MB, ${r.seconds.toFixed(2)} s wall`),
  });
  const wall = (Date.now() - started) / 1000;
  for (const r of rows) {
    assert.equal(r.samples, r.minute * 60 * 48000);
    assert.equal(r.frames, framesDue(r.samples, r.hop, r.latencyFrames), `frame count drifted at minute ${r.minute}`);
    assert.equal(r.wasmHeapBytes, rows[0].wasmHeapBytes, `the wasm heap grew by minute ${r.minute}`);
  }
  assert.ok(rows[0].jsHeapBytes > 0, 'no JS heap figure (performance.memory)');
  // Growth from minute 2 on: the first minute's figure precedes one-time allocations (optimised
  // code, lazily made objects; one run read 6.86 MB at minute 1, 8.77 at minute 2, then 8.64-8.68
  // to minute 20). 1 MB over the 18 minutes after it still catches anything kept per frame
  // from 39 B on (27000 frames).
  const base = rows[Math.min(1, rows.length - 1)];
  const jsGrowth = Math.max(...rows.slice(rows.indexOf(base)).map((r) => r.jsHeapBytes)) - base.jsHeapBytes;
  console.log(`${MINUTES} min of audio in ${wall.toFixed(1)} s; JS heap grew at most ${(jsGrowth / 1024).toFixed(0)} kB after minute ${base.minute}`);
  assert.ok(jsGrowth < 2 ** 20, `the JS heap grew by ${jsGrowth} bytes after minute ${base.minute}`);
  assert.deepEqual(page.errors, []);
  await page.close();
});

test(`real time: ${LIVE_S} s of fake microphone through the page: every frame the engine's audio is due, none lost, no ring overrun`, async () => {
  const page = await openPage(browser, `${site.url}?input=mic`);
  await page.waitForFunction(() => window.avhmmApp?.mode === 'mic' && window.avhmmApp.framesTotal > 0, null, { timeout: 300000 });
  // Checkpoints by the audio clock, not the wall clock: a loaded machine makes the run slower,
  // never different. At each, the page's frame count and the engine's audio come from one
  // worker message, so the latency contract holds exactly whatever the scheduling.
  const samples = [];
  for (let k = 1; k <= 5; ++k) {
    await page.waitForFunction((s) => window.avhmmApp.context.currentTime - window.avhmmApp.session.startTime >= s,
      (k * LIVE_S) / 5, { timeout: 300000, polling: 250 });
    const r = await liveState(page);
    samples.push(r);
    if (k === 1) {
      const used = await page.evaluate(() => ({ model: window.avhmmApp.sessionModel.url, shown: document.getElementById('latency').textContent }));
      assert.equal(used.model, '/models/live.json', 'the microphone runs the live model');
      assert.equal(Math.round(r.latencyMs), 80);
      assert.match(used.shown, /^80 ms algorithmic/);
    }
    console.log(`live ${r.audioS.toFixed(1)} s at ${r.rate} Hz: ${r.frames} frames (${r.due} due by the clock), overruns ${r.stats.overruns}, ` +
      `end to end mean ${r.e2eMeanMs.toFixed(0)} ms (max ${r.e2eMaxMs.toFixed(0)}), engine ${r.stats.msPerSecond.toFixed(2)} ms per s of audio`);
  }
  for (const r of samples) {
    const taken = Math.round(r.stats.audioSeconds * r.rate);
    assert.equal(r.frames, r.stats.frames, 'frames lost between the worker and the page');
    assert.equal(r.frames, framesDue(taken, r.rate / r.frameRateHz, r.latencyFrames), `${r.frames} frames for ${taken} samples`);
  }
  // Keeping up: the engine took the audio as it came (a backlog beyond the ring is an
  // overrun), and what it took grew with the clock.
  assert.equal(samples.at(-1).stats.overruns, 0);
  // End to end (the audio clock when a frame reaches the page minus the frame's time): the
  // 80 ms the model waits for plus the worker's block and the message hop; the page shows it.
  const last = samples.at(-1);
  console.log(`end-to-end latency on the live model: mean ${last.e2eMeanMs.toFixed(0)} ms, max ${last.e2eMaxMs.toFixed(0)} ms (algorithmic ${last.latencyMs.toFixed(0)})`);
  assert.ok(last.e2eMeanMs >= last.latencyMs - 1, `end to end ${last.e2eMeanMs} ms is below the algorithmic latency`);
  assert.ok(last.e2eMeanMs <= 130, `end-to-end latency ${last.e2eMeanMs.toFixed(0)} ms, issue "Live mode" asks for at most 130`);
  assert.match(await page.textContent('#latency'), /^80 ms algorithmic, \d+ ms end to end$/);
  assert.ok(samples.at(-1).stats.audioSeconds > samples[0].stats.audioSeconds + (3 * LIVE_S) / 5 - 1);
  assert.deepEqual(page.errors, []);
  await page.close();
});
