// The lip-sync page end to end in headless Chromium: a fake microphone and a played file
// (a GRID utterance followed by 3 s of digital silence) through AudioWorklet → ring → wasm
// engine worker → the face. The FAP stream captured through window.avhmmApp.onFrame is
// compared with `avhmm invert --streaming` on the same WAV; the mouth region of screenshots
// moves during speech and is still in the silence; the offline render equals `avhmm invert`
// (batch); microphone denial and a corrupt model show their messages on the page.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { copyFileSync, mkdtempSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import path from 'node:path';

import { launchBrowser, openPage, serveForTest, artifactPath } from '../support/browser.mjs';
import { importAvhmm, needsShared } from '../support/paths.mjs';
import { cliInvert, ensureGridModel, gridWav, readWav16, wav16 } from '../support/test_model.mjs';
import { ensureCanonicalFaceMesh } from '../../tools/face/extract_face_mesh.mjs';

const skip = needsShared('data/grid_s1');
const SILENCE_S = 3;
let work, site, model, wav, audio, streaming, batch, fapTable, nodeReference, nodeEngineFrames;

before(async () => {
  if (skip) return;
  ensureCanonicalFaceMesh();
  model = ensureGridModel();
  work = mkdtempSync(path.join(tmpdir(), 'avhmm-lipsync-'));
  const utterance = readWav16(gridWav());
  const padded = new Float32Array(utterance.samples.length + SILENCE_S * utterance.sampleRateHz);
  padded.set(utterance.samples);
  wav = path.join(work, 'speech_then_silence.wav');
  writeFileSync(wav, wav16(padded, utterance.sampleRateHz));
  audio = readWav16(wav);
  audio.speechEnd = utterance.samples.length / utterance.sampleRateHz;
  streaming = cliInvert(model.json, wav, path.join(work, 'streaming.csv'), ['--streaming']);
  const { loadAvhmm } = await importAvhmm();
  const avhmm = await loadAvhmm();
  fapTable = avhmm.fapTable();
  // The file-mode reference FAPs: the same engine in Node on the same samples (the wasm test
  // pins its visual output to the CLI's; checked again here).
  const modelParts = { json: readFileSync(model.json, 'utf8'), blob: new Uint8Array(readFileSync(model.bin)) };
  nodeEngineFrames = (samples) => {
    const engine = avhmm.createLipSyncEngine(modelParts, audio.sampleRateHz);
    const out = [];
    for (let i = 0; i < samples.length; i += 128) out.push(...engine.push(samples.subarray(i, i + 128)));
    out.push(...engine.finish());
    engine.dispose();
    return out;
  };
  const frames = nodeEngineFrames(audio.samples);
  frames.forEach((f, t) => f.visual.forEach((v, k) => assert.ok(Math.abs(v - streaming.visual[t][k]) < 1e-6)));
  nodeReference = { frames, speech: frames.map((f) => f.time < audio.speechEnd) };
  streaming.latencyMs = Number(streaming.stderr.match(/algorithmic latency (\d+) ms/)[1]);
  batch = cliInvert(model.json, wav, path.join(work, 'batch.csv'));
  const bad = path.join(work, 'bad');
  rmSync(bad, { recursive: true, force: true });
  (await import('node:fs')).mkdirSync(bad);
  copyFileSync(model.json, path.join(bad, 'corrupt.json'));
  writeFileSync(path.join(bad, 'corrupt.bin'), readFileSync(model.bin).subarray(0, 1000));
  site = await serveForTest({ mounts: [['/test-models/', model.dir], ['/test-audio/', work]] });
});

after(async () => {
  await site?.close();
  if (work) rmSync(work, { recursive: true, force: true });
});

function pearson(a, b) {
  const n = a.length;
  const ma = a.reduce((s, x) => s + x, 0) / n, mb = b.reduce((s, x) => s + x, 0) / n;
  let sab = 0, saa = 0, sbb = 0;
  for (let i = 0; i < n; i++) { sab += (a[i] - ma) * (b[i] - mb); saa += (a[i] - ma) ** 2; sbb += (b[i] - mb) ** 2; }
  return sab / Math.sqrt(saa * sbb);
}

/**
 * Correlation of the page's frames with a reference at loop shift k (page frame j ↔
 * reference frame (j + k) mod T), over the utterance's frames (not the digital silence,
 * whose features are the energy floor and jump at the least noise): the visual
 * parameters pooled, and per FAP that moves by more than 5 FAPU.
 */
function correlations(frames, reference, k) {
  const T = reference.frames.length;
  const pairs = frames.map((f) => [f, (f.index + k) % T]).filter(([, i]) => reference.speech[i]);
  const a = [], b = [];
  for (const [f, i] of pairs) f.visual.forEach((v, d) => { a.push(v); b.push(reference.frames[i].visual[d]); });
  const faps = {};
  for (const id of Object.keys(reference.frames[0].faps)) {
    const x = pairs.map(([f]) => f.faps[id]), y = pairs.map(([, i]) => reference.frames[i].faps[id]);
    if (Math.max(...y) - Math.min(...y) > 5) faps[id] = pearson(x, y);
  }
  const values = Object.values(faps);
  return { visual: pearson(a, b), faps, fapMean: values.reduce((s, r) => s + r, 0) / values.length, fapMin: Math.min(...values), frames: pairs.length };
}

/**
 * Grabs the mouth region of the rendered face over and over (in the page: render, then copy
 * the WebGL canvas's mouth box, cheaper than a screenshot on a loaded machine), keeping the
 * grabs whose shown file time (the page's signal time + offset, modulo the loop) lies in the
 * speech or in the silence part; returns the largest change between successive speech grabs
 * and the change across the silence grabs (≥ 0.3 s apart), as fractions of pixels whose max
 * channel |Δ| > 24. The first grab of each part is kept in test-artifacts/.
 */
async function checkMouth(page, loop, prefix, seconds, offset = 0) {
  const length = audio.samples.length / audio.sampleRateHz;
  const parts = { speech: [0.6, audio.speechEnd - 0.4], silence: [audio.speechEnd + 0.9, length - 0.1] };
  const result = await page.evaluate(async ({ loop, offset, parts, seconds }) => {
    const app = window.avhmmApp, canvas = document.getElementById('face');
    const shown = () => { const t = app.display?.time() + offset; return ((t % loop) + loop) % loop; };
    const p = Object.fromEntries(['9.15', '8.3', '8.4', '2.1'].map((n) => [n, app.face.featurePointOnScreen(n)]));
    const w = p['8.3'].x - p['8.4'].x;
    const box = { x: Math.round(p['8.4'].x - 0.6 * w), y: Math.round(p['9.15'].y), w: Math.round(2.2 * w), h: Math.round(p['2.1'].y - p['9.15'].y + 0.6 * w) };
    const grab = () => {
      app.face.renderNow();
      const c = new OffscreenCanvas(box.w, box.h), g = c.getContext('2d');
      g.drawImage(canvas, box.x, box.y, box.w, box.h, 0, 0, box.w, box.h);
      return { c, data: g.getImageData(0, 0, box.w, box.h).data };
    };
    const changed = (a, b) => {
      let n = 0;
      for (let i = 0; i < a.length; i += 4) {
        if (Math.max(Math.abs(a[i] - b[i]), Math.abs(a[i + 1] - b[i + 1]), Math.abs(a[i + 2] - b[i + 2])) > 24) n++;
      }
      return n / (a.length / 4);
    };
    const inside = (t, [lo, hi]) => t >= lo && t < hi;
    const speech = [], silence = [];
    const end = performance.now() + 1000 * seconds;
    while (performance.now() < end && (speech.length < 6 || silence.length < 2 || silence.at(-1).t - silence[0].t < 0.3)) {
      const before = shown();
      const shot = grab();
      const after = shown();
      if (after >= before && inside(before, parts.speech) && inside(after, parts.speech) && speech.length < 6
          && (!speech.length || before - speech.at(-1).t > 0.2)) speech.push({ t: before, ...shot });
      else if (after >= before && inside(before, parts.silence) && inside(after, parts.silence)) silence.push({ t: before, ...shot });
      await new Promise((r) => setTimeout(r, 30));
    }
    const png = async (shot) => shot && new Uint8Array(await (await shot.c.convertToBlob()).arrayBuffer());
    let moving = 0;
    for (let i = 1; i < speech.length; i++) moving = Math.max(moving, changed(speech[i - 1].data, speech[i].data));
    const still = silence.length >= 2 ? changed(silence[0].data, silence.at(-1).data) : NaN;
    return { moving, still, counts: [speech.length, silence.length], speechPng: Array.from(await png(speech[0]) ?? []), silencePng: Array.from(await png(silence[0]) ?? []) };
  }, { loop, offset, parts, seconds });
  if (result.speechPng.length) writeFileSync(artifactPath(`${prefix}-mouth-speech.png`), Buffer.from(result.speechPng));
  if (result.silencePng.length) writeFileSync(artifactPath(`${prefix}-mouth-silence.png`), Buffer.from(result.silencePng));
  assert.ok(result.counts[0] >= 2, `only ${result.counts[0]} grabs during speech`);
  assert.ok(result.counts[1] >= 2, `only ${result.counts[1]} grabs during silence`);
  return result;
}

/**
 * Where sample 0 of `got` (at `rate` Hz) lies in the looped file `x` (at `fileRate`), in file
 * seconds: the lag of best correlation of a loud window, against the file linearly
 * interpolated to `rate` (plenty for a lag; the engine's numbers never see this).
 */
function loopOffset(got, rate, x, fileRate) {
  const W = Math.round(0.12 * rate), L = Math.floor((x.length * rate) / fileRate);
  const at = (p) => { const q = ((p * fileRate) / rate) % x.length, i = Math.floor(q), w = q - i; return x[i] * (1 - w) + x[(i + 1) % x.length] * w; };
  const y = new Float32Array(L);
  for (let p = 0; p < L; p++) y[p] = at(p);
  let start = 0, loudest = 0;
  for (let w = 0; w + W <= Math.min(got.length, L); w += 500) {
    let e = 0;
    for (let i = 0; i < W; i += 4) e += got[w + i] ** 2;
    if (e > loudest) { loudest = e; start = w; }
  }
  let best = { lag: 0, r: -1 };
  for (let lag = 0; lag < L; lag++) {
    let ab = 0, bb = 0;
    for (let i = 0; i < W; i += 2) { const b = y[(lag + start + i) % L]; ab += got[start + i] * b; bb += b * b; }
    const r = ab / Math.sqrt(bb + 1e-30);
    if (r > best.r) best = { lag, r };
  }
  return { seconds: best.lag / rate, r: best.r / Math.sqrt(got.subarray(start, start + W).reduce((a, v, i) => (i % 2 ? a : a + v * v), 0)) };
}

/**
 * The first capture time (s) where the fake device skipped or repeated audio: the lag of
 * loud 0.1 s windows, searched ±20 ms around where `offsetS` puts them, moves by > 0.5 ms.
 * Infinity when it never does within `got`.
 */
function firstCaptureGlitch(got, rate, x, fileRate, offsetS, loop) {
  const W = Math.round(0.1 * rate), step = Math.round(0.25 * rate), span = Math.round(0.02 * rate);
  const at = (p) => { const q = ((((p * fileRate) / rate) % x.length) + x.length) % x.length, i = Math.floor(q), w = q - i; return x[i] * (1 - w) + x[(i + 1) % x.length] * w; };
  for (let w = 0; w + W + span < got.length; w += step) {
    let e = 0;
    for (let i = 0; i < W; i += 4) e += got[w + i] ** 2;
    if (e / (W / 4) < 1e-4) continue;  // too quiet to place
    const expected = Math.round(offsetS * rate) + w;
    let best = { lag: 0, r: -Infinity };
    for (let d = -span; d <= span; d++) {
      let ab = 0, bb = 0;
      for (let i = 0; i < W; i += 3) { const b = at(expected + d + i); ab += got[w + i] * b; bb += b * b; }
      const r = ab / Math.sqrt(bb + 1e-30);
      if (r > best.r) best = { lag: d, r };
    }
    if (Math.abs(best.lag) > 0.0005 * rate) return w / rate;
  }
  return Infinity;
}

test('fake microphone: the FAP stream follows avhmm invert --streaming; mouth moves in speech, still in silence', { skip }, async () => {
  const browser = await launchBrowser({ fakeAudio: wav });
  try {
    const loop = audio.samples.length / audio.sampleRateHz;
    // ?tap keeps the samples the engine got, to find where in the loop the capture began.
    const page = await openPage(browser, `${site.url}?model=/test-models/grid_small.json&input=mic&rate=${audio.sampleRateHz}&tap=${loop}`,
      { viewport: { width: 1280, height: 900 } });
    await page.waitForSelector('body[data-app]', { timeout: 30000 });
    await page.waitForFunction(() => window.avhmmApp.mode === 'mic' && window.avhmmApp.framesTotal > 0, null, { timeout: 45000 })
      .catch(async (error) => {
        const state = await page.evaluate(() => ({ mode: window.avhmmApp.mode, frames: window.avhmmApp.framesTotal,
          context: window.avhmmApp.context?.state, message: document.getElementById('message').textContent }));
        throw new Error(`${error.message}: page state ${JSON.stringify(state)}`);
      });
    const info = await page.evaluate(() => ({ latency: window.avhmmApp.session.latencySeconds, rate: window.avhmmApp.context.sampleRate }));
    assert.equal(Math.round(1000 * info.latency), streaming.latencyMs);
    // Frames through the JS API: the page's log (from the session's first frame) must equal what a subscriber gets.
    await page.evaluate(() => { window.captured = []; window.avhmmApp.onFrame((f) => window.captured.push(f)); });
    const T = Math.round(loop * 25);
    await page.waitForFunction((n) => window.avhmmApp.framesTotal >= n, T + 10, { timeout: 30000 });
    const { frames, captured, overruns, tapped } = await page.evaluate(async () => ({
      frames: window.avhmmApp.frames, captured: window.captured, overruns: window.avhmmApp.session.stats.overruns,
      tapped: Array.from(await window.avhmmApp.session.tap()),
    }));
    assert.equal(overruns, 0, 'the engine worker fell a whole ring behind');
    assert.ok(captured.length > 0);
    assert.deepEqual(captured, frames.slice(captured[0].index, captured[0].index + captured.length));
    // The fake device loops the file from wherever it was when capture began (and drifts by a
    // few ms per loop): the CLI's reference is the WAV rotated to that sample, over one loop.
    // The context runs at the file's rate (?rate): at the device's 44.1 kHz the correlation
    // measured 0.94–0.9996 from run to run (the fake device's resampling; the CLI on a
    // sox-resampled 44.1 kHz copy gives 0.9993), at 16 kHz 0.989–0.9997.
    const offsetS = loopOffset(Float32Array.from(tapped), info.rate, audio.samples, audio.sampleRateHz);
    const offset = Math.round(offsetS.seconds * audio.sampleRateHz);
    console.log(`capture start found at ${offsetS.seconds.toFixed(5)} s of the file (waveform r ${offsetS.r.toFixed(4)})`);
    const rotated = new Float32Array(audio.samples.length);
    for (let i = 0; i < rotated.length; i++) rotated[i] = audio.samples[(offset + i) % rotated.length];
    const rotatedWav = path.join(work, 'rotated.wav');
    writeFileSync(rotatedWav, wav16(rotated, audio.sampleRateHz));
    const cli = cliInvert(model.json, rotatedWav, path.join(work, 'rotated.csv'), ['--streaming']);
    // FAP reference: the same engine in Node on the rotated WAV (its visual output is the CLI's, checked).
    const rotatedFrames = nodeEngineFrames(rotated);
    rotatedFrames.forEach((f, t) => f.visual.forEach((v, k) => assert.ok(Math.abs(v - cli.visual[t][k]) < 1e-6)));
    const fileTime = (t) => (t + offset / audio.sampleRateHz) % loop;
    const reference = { frames: cli.visual.map((visual, t) => ({ visual, faps: rotatedFrames[t].faps })),
      speech: cli.visual.map((_, t) => fileTime(t / 25) > 0.3 && fileTime(t / 25) < audio.speechEnd) };
    // Frames decided before any capture glitch (each needs the audio up to its time + latency).
    const glitchS = firstCaptureGlitch(Float32Array.from(tapped), info.rate, audio.samples, audio.sampleRateHz, offsetS.seconds, loop);
    const usable = frames.slice(0, T).filter((f) => f.time + info.latency + 0.1 < glitchS);
    if (glitchS < Infinity) console.log(`the fake capture skipped audio at ${glitchS.toFixed(2)} s: comparing the ${usable.length} frames before it`);
    const c = correlations(usable, reference, 0);
    assert.ok(c.frames >= 30, `only ${c.frames} speech frames before the capture glitch at ${glitchS} s`);
    const mouth = await checkMouth(page, loop, 'mic', 3 * loop, offset / audio.sampleRateHz);
    console.log(`mic: ${frames.length} frames at ${info.rate} Hz; capture began at file sample ${offset}: ` +
      `visual r = ${c.visual.toFixed(4)}, FAP r mean ${c.fapMean.toFixed(4)} (min ${c.fapMin.toFixed(4)}) over ` +
      `${Object.keys(c.faps).length} FAPs, ${c.frames} speech frames; mouth changed ${(100 * mouth.moving).toFixed(2)} % in speech, ` +
      `${(100 * mouth.still).toFixed(3)} % in silence`);
    assert.ok(c.visual >= 0.95, `visual correlation ${c.visual}`);
    assert.ok(c.fapMean >= 0.95, `FAP correlations ${JSON.stringify(c.faps)}`);
    // Speech grabs land on varied mouth shapes: 0.76–11 % of mouth pixels changed on clean checkouts.
    assert.ok(mouth.moving > 0.004, `mouth changed ${mouth.moving} during speech`);
    // Silence is not perfectly still: GRID's background noise moves the estimate a little
    // (0.000–0.38 % of mouth pixels seen on clean checkouts); speech moves it far more.
    assert.ok(mouth.still < 0.006, `mouth changed ${mouth.still} during silence`);
    assert.ok(mouth.moving > 3 * mouth.still, `mouth moved ${mouth.moving} in speech, ${mouth.still} in silence`);
    assert.deepEqual(page.errors, []);
  } finally {
    await browser.close();
  }
});

test('file mode: streamed frames equal the engine on the file; offline render equals avhmm invert (batch) within 1e-6', { skip }, async () => {
  const browser = await launchBrowser();
  try {
    const page = await openPage(browser, `${site.url}?model=/test-models/grid_small.json&input=file&src=/test-audio/speech_then_silence.wav`,
      { viewport: { width: 1280, height: 900 } });
    await page.waitForSelector('body[data-app]', { timeout: 30000 });
    await page.waitForFunction(() => window.avhmmApp.mode === 'file', null, { timeout: 45000 });
    const info = await page.evaluate(() => ({ rate: window.avhmmApp.context.sampleRate, latency: window.avhmmApp.session.latencySeconds }));
    assert.equal(info.rate, audio.sampleRateHz);  // a WAV plays at its own rate: nothing resampled
    const loop = 1e9;  // no loop: the file plays once
    const mouth = await checkMouth(page, loop, 'file', 2 * audio.samples.length / audio.sampleRateHz);
    await page.waitForFunction(() => window.avhmmApp.mode === 'idle', null, { timeout: 45000 });
    const frames = await page.evaluate(() => window.avhmmApp.frames);
    // Same samples, same 128-sample quanta, same engine: the CLI's streaming output.
    assert.equal(frames.length, streaming.visual.length);
    let worst = 0;
    frames.forEach((f, t) => f.visual.forEach((v, k) => { worst = Math.max(worst, Math.abs(v - streaming.visual[t][k])); }));
    const c = correlations(frames, nodeReference, 0);
    const offline = await page.evaluate(() => window.avhmmApp.renderOffline());
    assert.equal(offline.length, batch.visual.length);
    let worstBatch = 0;
    offline.forEach((f, t) => f.visual.forEach((v, k) => { worstBatch = Math.max(worstBatch, Math.abs(v - batch.visual[t][k])); }));
    console.log(`file: ${frames.length} frames at ${info.rate} Hz, max |page − CLI streaming| ${worst.toExponential(2)}, ` +
      `visual r ${c.visual.toFixed(6)}, FAP r mean ${c.fapMean.toFixed(6)}; offline max |page − CLI batch| ${worstBatch.toExponential(2)}; ` +
      `mouth changed ${(100 * mouth.moving).toFixed(2)} % in speech, ${(100 * mouth.still).toFixed(3)} % in silence`);
    assert.ok(c.visual >= 0.95 && c.fapMean >= 0.95);
    assert.ok(worst < 1e-6, `streamed frames differ from the CLI by ${worst}`);
    assert.ok(worstBatch <= 1e-6, `offline render differs from the CLI batch by ${worstBatch}`);
    // Speech grabs land on varied mouth shapes: 0.76–11 % of mouth pixels changed on clean checkouts.
    assert.ok(mouth.moving > 0.004, `mouth changed ${mouth.moving} during speech`);
    // Silence is not perfectly still: GRID's background noise moves the estimate a little
    // (0.000–0.38 % of mouth pixels seen on clean checkouts); speech moves it far more.
    assert.ok(mouth.still < 0.006, `mouth changed ${mouth.still} during silence`);
    assert.ok(mouth.moving > 3 * mouth.still, `mouth moved ${mouth.moving} in speech, ${mouth.still} in silence`);
    // The embeddable JS API (web/engine.js) on the page's decoded samples, pushed in odd blocks.
    const api = await page.evaluate(async () => {
      const { createEngine } = await import('/engine.js');
      const app = window.avhmmApp;
      const engine = await createEngine({ model: app.model.url });
      const heard = [];
      engine.onFrame((f) => heard.push(f));
      const samples = app.file.buffer.getChannelData(0), rate = app.file.buffer.sampleRate;
      const returned = [];
      for (let i = 0; i < samples.length; i += 1000) returned.push(...engine.push(samples.subarray(i, i + 1000), rate));
      returned.push(...engine.finish());
      const result = { heard, returned, latency: engine.latencySeconds, msPerSecond: engine.stats.msPerSecond };
      engine.dispose();
      return result;
    });
    assert.equal(api.heard.length, frames.length);
    assert.deepEqual(api.returned, api.heard);
    let worstApi = 0;
    api.heard.forEach((f, t) => f.visual.forEach((v, k) => { worstApi = Math.max(worstApi, Math.abs(v - frames[t].visual[k])); }));
    assert.ok(worstApi <= 1e-12, `the JS API differs from the page's worker engine by ${worstApi}`);
    assert.equal(api.latency, info.latency);
    await page.screenshot({ path: artifactPath('lipsync-file.png') });
    assert.deepEqual(page.errors, []);
  } finally {
    await browser.close();
  }
});

test('errors on the page: microphone denied, corrupt model (its loader message), missing default model', { skip }, async () => {
  const browser = await launchBrowser({ grantMicrophone: false, fakeAudio: wav });
  try {
    const denied = await openPage(browser, `${site.url}?model=/test-models/grid_small.json&input=mic`);
    await denied.waitForSelector('body[data-app]', { timeout: 30000 });
    await denied.waitForFunction(() => !document.getElementById('message').hidden, null, { timeout: 15000 });
    assert.match(await denied.textContent('#message'), /Microphone access was denied/);
    await denied.close();

    const corrupt = await openPage(browser, `${site.url}?model=/test-audio/bad/corrupt.json`);
    await corrupt.waitForSelector('body[data-app="error"]', { timeout: 30000 });
    const message = await corrupt.textContent('#message');
    // The core's loader message, as the native loader gives it for the same files.
    assert.match(message, /^The model failed to load: model \/test-audio\/bad\/corrupt\.json: blob is 1000 bytes/);
    await corrupt.close();

    const missing = await openPage(browser, `${site.url}?model=/test-models/absent.json`);
    await missing.waitForSelector('body[data-app="error"]', { timeout: 30000 });
    assert.match(await missing.textContent('#message'), /The model failed to load: model \/test-models\/absent\.json: HTTP 404 \(not found\)/);
    await missing.close();
  } finally {
    await browser.close();
  }
});
