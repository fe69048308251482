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
import { cliInvert, ensureGridModel, gridWav, readWav16, wav16, wavFloat32 } from '../support/test_model.mjs';
import { pearson } from '../support/stats.mjs';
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
  nodeEngineFrames = (samples, rate = audio.sampleRateHz, { finish = true } = {}) => {
    const engine = avhmm.createLipSyncEngine(modelParts, rate);
    const out = [];
    for (let i = 0; i < samples.length; i += 128) out.push(...engine.push(samples.subarray(i, i + 128)));
    if (finish) out.push(...engine.finish());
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
 * grabs whose shown file time (avhmmApp.faceTime, the signal time of the FAPs on the face,
 * + offset, modulo the loop) lies in the speech or in the silence part; returns the largest
 * change between successive speech grabs and the change across the silence grabs (≥ 0.3 s
 * apart), as fractions of pixels whose max channel |Δ| > 24. The first grab of each part is kept in test-artifacts/.
 */
async function checkMouth(page, loop, prefix, seconds, offset = 0, { requireGrabs = true } = {}) {
  const length = audio.samples.length / audio.sampleRateHz;
  // The silence ends a latency before the file does: looped (mic), the last frames' look-ahead
  // already hears the next loop (the estimate moved from 0.22 s before the end, measured).
  const parts = { speech: [0.6, audio.speechEnd - 0.4], silence: [audio.speechEnd + 0.9, length - 0.1 - streaming.latencyMs / 1000] };
  const result = await page.evaluate(async ({ loop, offset, parts, seconds }) => {
    const app = window.avhmmApp, canvas = document.getElementById('face');
    // The signal time of the FAPs on the face (set on animation frames, which lag on a loaded machine).
    const shown = () => { const t = app.faceTime + offset; return ((t % loop) + loop) % loop; };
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
    const silenceDone = () => silence.length >= 2 && silence.at(-1).t - silence[0].t >= 0.3;
    while (performance.now() < end && (speech.length < 6 || !silenceDone())) {
      const before = shown();
      const shot = grab();
      const after = shown();
      if (after >= before && inside(before, parts.speech) && inside(after, parts.speech) && speech.length < 6
          && (!speech.length || before - speech.at(-1).t > 0.2)) speech.push({ t: before, ...shot });
      else if (after >= before && inside(before, parts.silence) && inside(after, parts.silence) && !silenceDone()) {
        // The still mouth is judged within one stretch of silence, the first one with enough
        // grabs: over the loops the device's inserted zeros (more of them on a busy machine)
        // move the loop's phase away from the one measured at the start.
        const at = app.faceTime;
        if (silence.length && at - silence[0].at > parts.silence[1] - parts.silence[0]) silence.length = 0;
        silence.push({ t: before, at, ...shot });
      }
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
  result.enough = result.counts[0] >= 2 && result.counts[1] >= 2;
  if (requireGrabs) {
    assert.ok(result.counts[0] >= 2, `only ${result.counts[0]} grabs during speech`);
    assert.ok(result.counts[1] >= 2, `only ${result.counts[1]} grabs during silence`);
  }
  return result;
}

/**
 * What Chromium's fake microphone delivered, as the looped file plus inserted silence: it
 * plays the file from wherever it was when capture began, gives exact zeros until its first
 * buffer arrives, pads every loop with 3.06 ms (147 samples of its 48 kHz stream), and, when
 * a 10 ms capture buffer is late, inserts 10 ms of exact zeros (measured: 441 zeros at 44.1
 * kHz, on a 128-sample boundary, in about one run in four; none of it in our code: the
 * engine's frames equal the engine in Node on the tapped samples bit for bit).
 * Tracks the lag of 50 ms windows of `got` (at `rate` Hz) every 0.1 s against the file `x`
 * (at `fileRate`, linearly interpolated: plenty for a lag; the engine's numbers never see
 * this); every lag step of more than 1 ms must be an insertion, mostly exact zeros, between
 * the two windows. Returns {offsetS (file time of got[0]), leadingZeros, gaps: [{at, length}]
 * (samples of got), windows, minR, unexplainedS (capture time of the first step that is
 * not such a run, Infinity when none)}.
 */
function fakeDeviceModel(got, rate, x, fileRate) {
  const W = Math.round(0.05 * rate), step = Math.round(0.1 * rate), span = Math.round(0.025 * rate);
  const L = Math.floor((x.length * rate) / fileRate), pad = 2 * span;
  const at = (p) => { const q = ((((p * fileRate) / rate) % x.length) + x.length) % x.length, i = Math.floor(q), w = q - i; return x[i] * (1 - w) + x[(i + 1) % x.length] * w; };
  const y = new Float32Array(2 * L + got.length + 2 * pad + W);  // y[p + pad] = the looped file at context sample p
  for (let p = 0; p < y.length; p++) y[p] = at(p - pad);
  const match = (w, centre, half, stride) => {
    let best = { d: 0, r: -Infinity }, aa = 0;
    for (let i = 0; i < W; i += stride) aa += got[w + i] ** 2;
    for (let d = -half; d <= half; d++) {
      let ab = 0, bb = 0;
      for (let i = 0; i < W; i += stride) { const b = y[pad + centre + d + i]; ab += got[w + i] * b; bb += b * b; }
      const r = ab / Math.sqrt(aa * bb + 1e-30);
      if (r > best.r) best = { d, r };
    }
    return best;
  };
  const loud = (w) => { let e = 0; for (let i = 0; i < W; i++) e += got[w + i] ** 2; return e / W > 1e-6; };
  let leadingZeros = 0;
  while (leadingZeros < got.length && got[leadingZeros] === 0) leadingZeros++;
  // Where the capture is in the loop: the first clean window after the leading zeros, searched over the whole loop.
  let first = leadingZeros, offset = -1;
  for (; first + W <= got.length; first += step) {
    if (!loud(first)) continue;
    const m = match(first, L / 2 | 0, L / 2 | 0, 2);
    if (m.r > 0.99) { offset = (((L / 2 | 0) + m.d - first) % L + L) % L; break; }  // of got[0]
  }
  assert.ok(offset >= 0, 'no window of the capture matches the file');
  let shift = 0, lastEnd = first, minR = 1, windows = 0, unexplainedS = Infinity, unexplained = null;
  const gaps = [];
  for (let w = first; w + W <= got.length; w += step) {
    if (!loud(w)) continue;
    const m = match(w, offset + w - shift, span, 1);
    if (m.r < 0.99) continue;  // straddles a gap (or too noisy to place)
    windows++;
    minR = Math.min(minR, m.r);
    if (Math.abs(m.d) > Math.max(1, 0.001 * rate)) {  // smaller steps are followed, not modelled: they can only lower the correlation
      // The longest run of exact zeros since the last clean window must hold the inserted samples.
      let run = { start: 0, length: 0 };
      for (let i = Math.max(0, lastEnd - W), z = 0; i < w + W; i++) {
        z = got[i] === 0 ? z + 1 : 0;
        if (z > run.length) run = { start: i - z + 1, length: z };
      }
      // Most of it: at 48 kHz the inserted 480 samples held 412 exact zeros, the rest the edges' ringing.
      if (m.d > 0 || run.length < -0.8 * m.d) { unexplainedS = lastEnd / rate; unexplained = { atS: w / rate, lag: -m.d, r: m.r, zeros: run.length }; break; }
      gaps.push({ at: run.start + Math.round((run.length + m.d) / 2), length: -m.d });
    }
    shift -= m.d;
    lastEnd = w + W;
  }
  return { offsetS: offset / rate, leadingZeros, gaps, windows, minR, unexplainedS, unexplained };
}

/** The fake device's output at the file's rate over `seconds`: the file looped from offsetS, with the device's zeros. */
function fakeDeviceOutput(x, fileRate, rate, device, seconds) {
  const ratio = fileRate / rate, out = new Float32Array(Math.round(seconds * fileRate));
  const lead = Math.round(device.leadingZeros * ratio);
  const gaps = device.gaps.map((g) => ({ at: Math.round(g.at * ratio), end: Math.round(g.at * ratio) + Math.round(g.length * ratio) }));
  let pos = ((Math.round(device.offsetS * fileRate) % x.length) + x.length) % x.length, g = 0;
  for (let i = 0; i < out.length; i++) {
    while (g < gaps.length && i >= gaps[g].end) g++;
    if (g < gaps.length && i >= gaps[g].at) continue;  // inserted: the file does not advance
    out[i] = i < lead ? 0 : x[pos % x.length];
    pos++;
  }
  return out;
}

test('fake microphone: the FAP stream follows avhmm invert --streaming; mouth moves in speech, still in silence', { skip }, async () => {
  const browser = await launchBrowser({ fakeAudio: wav });
  try {
    const loop = audio.samples.length / audio.sampleRateHz, tapSeconds = loop + 0.5;
    // At the context's native rate (44.1/48 kHz); ?tap keeps the samples the engine got.
    const page = await openPage(browser, `${site.url}?model=/test-models/grid_small.json&input=mic&tap=${tapSeconds}`,
      { viewport: { width: 1280, height: 900 } });
    await page.waitForSelector('body[data-app]', { timeout: 300000 });
    await page.waitForFunction(() => window.avhmmApp.mode === 'mic' && window.avhmmApp.framesTotal > 0, null, { timeout: 300000 })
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
    await page.waitForFunction((n) => window.avhmmApp.framesTotal >= n, T + 10, { timeout: 300000 });
    const { frames, captured, overruns, tapped } = await page.evaluate(async () => ({
      frames: window.avhmmApp.frames, captured: window.captured, overruns: window.avhmmApp.session.stats.overruns,
      tapped: Array.from(await window.avhmmApp.session.tap()),
    }));
    assert.equal(overruns, 0, 'the engine worker fell a whole ring behind');
    assert.ok(captured.length > 0);
    assert.deepEqual(captured, frames.slice(captured[0].index, captured[0].index + captured.length));
    // Nothing lost between the worklet and the engine: the page's frames are the engine's in
    // Node on the samples the engine got, bit for bit (any block lost, repeated or reordered in
    // the worklet → ring → worker path, or a block-size dependence, would show here).
    assert.equal(tapped.length, Math.round(tapSeconds * info.rate), 'the tap is not full');
    const fromTap = nodeEngineFrames(Float32Array.from(tapped), info.rate, { finish: false });
    assert.ok(fromTap.length >= T);
    let tapWorst = 0;
    fromTap.forEach((f, t) => {
      assert.equal(frames[t].index, f.index);
      f.visual.forEach((v, k) => { tapWorst = Math.max(tapWorst, Math.abs(v - frames[t].visual[k])); });
      for (const id in f.faps) tapWorst = Math.max(tapWorst, Math.abs(f.faps[id] - frames[t].faps[id]));
    });
    assert.equal(tapWorst, 0, 'the page\'s frames differ from the engine on the samples it got');
    // The samples the engine got, for a look when a comparison fails (Float32, info.rate Hz).
    writeFileSync(artifactPath('mic-tapped.f32'), Buffer.from(Float32Array.from(tapped).buffer));
    // The engine got the GRID utterance: the tap is the WAV looped from where capture began,
    // as Chromium's fake device plays it (its resampling and inserted zeros, fakeDeviceModel),
    // every loud 50 ms window matching the file at r ≥ 0.99 over the whole tap.
    const device = fakeDeviceModel(Float32Array.from(tapped), info.rate, audio.samples, audio.sampleRateHz);
    const offset = Math.round(device.offsetS * audio.sampleRateHz);
    console.log(`capture began at ${device.offsetS.toFixed(5)} s of the file; the device gave ${device.leadingZeros} leading zeros and inserted ` +
      `${JSON.stringify(device.gaps.map((g) => `${g.length} zeros at ${(g.at / info.rate).toFixed(3)} s`))}; ` +
      `${device.windows} windows placed, waveform r ≥ ${device.minR.toFixed(5)}`);
    assert.equal(device.unexplainedS, Infinity, `the capture is not the file after ${device.unexplainedS} s: ${JSON.stringify(device.unexplained)} (test-artifacts/mic-tapped.f32)`);
    assert.ok(device.windows >= 25, `only ${device.windows} windows of the capture placed in the file`);
    // The reference: `avhmm invert --streaming` on those samples (a float WAV at the context's
    // rate, so the CLI reads exactly what the engine got). Not the WAV as the device played it,
    // at 16 kHz or resampled by sox: the method turns −45 dB differences (Chromium's resampler
    // against sox's, or the rate) into a state change one frame earlier or later now and then,
    // e.g. v2 3.82 for −0.16 at the onset of a jump to 3.5 (native CLI, batch as well as
    // streaming); one such frame took r to 0.93 (0.93–1.0000 over 24 captures). The
    // correlation with the WAV as played, at 16 kHz, is printed for the record.
    const tappedWav = path.join(work, 'tapped.wav');
    writeFileSync(tappedWav, wavFloat32(Float32Array.from(tapped), info.rate));
    const cli = cliInvert(model.json, tappedWav, path.join(work, 'tapped.csv'), ['--streaming']);
    let cliWorst = 0;
    fromTap.forEach((f, t) => f.visual.forEach((v, k) => { cliWorst = Math.max(cliWorst, Math.abs(v - cli.visual[t][k])); }));
    assert.ok(cliWorst < 1e-6, `the page's frames differ from avhmm invert --streaming on the samples it got by ${cliWorst}`);
    const fileTime = (t) => (t + offset / audio.sampleRateHz) % loop;
    const speech = (frames) => frames.map((_, t) => fileTime(t / 25) > 0.3 && fileTime(t / 25) < audio.speechEnd);
    const reference = { frames: cli.visual.map((visual, t) => ({ visual, faps: fromTap[t]?.faps })).slice(0, fromTap.length), speech: speech(fromTap) };
    const usable = frames.slice(0, T);
    const c = correlations(usable, reference, 0);
    assert.ok(c.frames >= 30, `only ${c.frames} speech frames`);
    // For the record: against the CLI on the WAV as the device played it, at the file's rate.
    const played = fakeDeviceOutput(audio.samples, audio.sampleRateHz, info.rate, device, tapSeconds);
    const playedFrames = nodeEngineFrames(played);
    const fromFile = correlations(usable.filter((f) => f.time + info.latency < tapSeconds), { frames: playedFrames, speech: speech(playedFrames) }, 0);
    // Up to 10 loops: the grabs stop as soon as there are enough in speech and silence, and a
    // busy machine, grabbing less often, needs more loops of the microphone's signal for them.
    const mouth = await checkMouth(page, loop, 'mic', 10 * loop, offset / audio.sampleRateHz);
    console.log(`mic: ${frames.length} frames at ${info.rate} Hz; capture began at file sample ${offset}: ` +
      `visual r = ${c.visual.toFixed(4)}, FAP r mean ${c.fapMean.toFixed(4)} (min ${c.fapMin.toFixed(4)}) over ` +
      `${Object.keys(c.faps).length} FAPs, ${c.frames} speech frames (max |Δ| ${cliWorst.toExponential(1)}); against the file as played at ` +
      `${audio.sampleRateHz} Hz: visual r ${fromFile.visual.toFixed(4)}, FAP r mean ${fromFile.fapMean.toFixed(4)}; mouth changed ${(100 * mouth.moving).toFixed(2)} % in speech, ` +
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
    // The file plays once, and the mouth is grabbed while it plays: on a loaded machine the
    // grabs (each a software render) can be too slow to land twice in its speech, so the file
    // is played again in a fresh page, up to three times, rather than judged on too few grabs.
    const attempts = 3;
    let page, info, mouth;
    for (let attempt = 1; ; attempt++) {
      page = await openPage(browser, `${site.url}?model=/test-models/grid_small.json&input=file&src=/test-audio/speech_then_silence.wav`,
        { viewport: { width: 1280, height: 900 } });
      await page.waitForSelector('body[data-app]', { timeout: 300000 });
      await page.waitForFunction(() => window.avhmmApp.mode === 'file', null, { timeout: 300000 });
      info = await page.evaluate(() => ({ rate: window.avhmmApp.context.sampleRate, latency: window.avhmmApp.session.latencySeconds }));
      assert.equal(info.rate, audio.sampleRateHz);  // a WAV plays at its own rate: nothing resampled
      const loop = 1e9;  // no loop: the file plays once
      mouth = await checkMouth(page, loop, 'file', 2 * audio.samples.length / audio.sampleRateHz, 0, { requireGrabs: attempt === attempts });
      if (mouth.enough) break;
      console.log(`file: play ${attempt} grabbed the mouth ${mouth.counts[0]} times in speech, ${mouth.counts[1]} in silence; playing it again`);
      await page.close();
    }
    await page.waitForFunction(() => window.avhmmApp.mode === 'idle', null, { timeout: 300000 });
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
    await denied.waitForSelector('body[data-app]', { timeout: 300000 });
    await denied.waitForFunction(() => !document.getElementById('message').hidden, null, { timeout: 300000 });
    assert.match(await denied.textContent('#message'), /Microphone access was denied/);
    await denied.close();

    const corrupt = await openPage(browser, `${site.url}?model=/test-audio/bad/corrupt.json`);
    await corrupt.waitForSelector('body[data-app="error"]', { timeout: 300000 });
    const message = await corrupt.textContent('#message');
    // The core's loader message, as the native loader gives it for the same files, naming the blob it is about.
    assert.match(message, /^The model failed to load: model \/test-audio\/bad\/corrupt\.bin: blob is 1000 bytes/);
    await corrupt.close();

    const missing = await openPage(browser, `${site.url}?model=/test-models/absent.json`);
    await missing.waitForSelector('body[data-app="error"]', { timeout: 300000 });
    assert.match(await missing.textContent('#message'), /The model failed to load: model \/test-models\/absent\.json: HTTP 404 \(not found\)/);
    await missing.close();
  } finally {
    await browser.close();
  }
});
