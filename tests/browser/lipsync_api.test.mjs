// createLipSync (web/lipsync.js, issue #30) in headless Chromium: an <audio> element, PCM
// pushed in jittered 160–400 ms chunks with an underrun, two instances on one context, 50
// create/dispose cycles and bad input. Each sound test records sync.output with an AudioWorklet
// tap on the context clock and samples the face's jaw, sync.frameAt(context.currentTime), every
// 10 ms; in Node the sound is located in the recording by cross-correlating envelopes, the same
// model's batch jawOpen (`avhmm invert --blendshapes`, models/default: the played-source
// default) is put at the time it is heard, and the face's track is cross-correlated with it:
// the peak must be within ±1 frame (40 ms) of 0 and r ≥ 0.8. The frames as made (onFrame,
// frame.contextTime) are checked the same way. Real-time playback on a loaded machine only
// moves where the sound lands in the recording, which the measurement finds.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { mkdtempSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import path from 'node:path';

import { artifactPath, launchBrowser, openPage, serveForTest } from '../support/browser.mjs';
import { needsShared, root } from '../support/paths.mjs';
import { gridWav, readWav16, wav16, wavFloat32 } from '../support/test_model.mjs';
import { batchJaw, crossCorrelate, envelope, fromBase64, HOP_S, locate } from '../support/lipsync_measure.mjs';

const skip = needsShared('data/grid_s1');
const MODEL = path.join(root, 'models/default.json');
const FRAME_S = 0.04;
let work, site, speech, batch, browser;

/** GRID utterances joined by `gap` s of digital silence, with 0.3 s before and 0.6 s after. */
function joined(ids, gap = 0.5) {
  const parts = ids.map((id) => readWav16(gridWav(id)));
  const rate = parts[0].sampleRateHz, pad = (s) => new Float32Array(Math.round(s * rate));
  const pieces = [pad(0.3)];
  parts.forEach((p, i) => { pieces.push(p.samples); pieces.push(pad(i === parts.length - 1 ? 0.6 : gap)); });
  const samples = new Float32Array(pieces.reduce((n, p) => n + p.length, 0));
  let at = 0;
  for (const p of pieces) { samples.set(p, at); at += p.length; }
  return { samples, sampleRateHz: rate };
}

before(async () => {
  if (skip) return;
  work = mkdtempSync(path.join(tmpdir(), 'avhmm-lipsync-api-'));
  speech = joined(['bbaf2n', 'bbaf4p', 'bbal7s']);
  writeFileSync(path.join(work, 'speech.wav'), wav16(speech.samples, speech.sampleRateHz));
  speech = readWav16(path.join(work, 'speech.wav'));  // as quantised: what the page and the CLI read
  batch = batchJaw(MODEL, path.join(work, 'speech.wav'), work);
  site = await serveForTest({ mounts: [['/harness/', path.join(root, 'tests/support/lipsync_harness')], ['/test-audio/', work]] });
  browser = await launchBrowser();
});

after(async () => {
  await browser?.close();
  await site?.close();
  if (work) rmSync(work, { recursive: true, force: true });
});

async function harnessPage() {
  const page = await openPage(browser, `${site.url}harness/`);
  await page.waitForSelector('body[data-ready]', { state: 'attached', timeout: 300000 });
  return page;
}

/** Where `source` (samples at its rate) is heard in a page's recording: context time of its sample 0, and r. */
function heardAt(recording, source, rate) {
  const whole = envelope(recording.samples, recording.rate), part = envelope(source, rate);
  const found = locate(whole, part);
  return { time: recording.startTime + found.shift * HOP_S, r: found.r };
}

/**
 * The batch jaw of what was heard: the recorded output from the context time at which the
 * engine's first captured sample is heard (startTime + latency), so that batch and engine see
 * the same signal from the same start (the adaptive normalisation follows the input from its
 * first sample); the whole recording if the recorder started later. → {batch, t0 (context time
 * of the batch's signal time 0)}
 */
function heardBatch(result, name) {
  const rec = result.recording, skip = Math.round((result.startTime + result.latency - rec.startTime) * rec.rate);
  const from = Math.max(0, skip), wav = path.join(work, `${name}.wav`);
  writeFileSync(wav, wavFloat32(rec.samples.subarray(from), rec.rate));
  if (skip < 0) console.log(`${name}: the recorder started ${(-skip / rec.rate).toFixed(3)} s after the first heard sample; batch of the whole recording`);
  return { batch: batchJaw(MODEL, wav, work), t0: rec.startTime + from / rec.rate };
}

function decode(result) {
  return { ...result, recording: { ...result.recording, samples: fromBase64(result.recording.samples) } };
}

/** The acceptance checks on one played sound: the face's 10 ms track and the frames as made against the batch jaw where heard. */
function assertInStep(what, result, reference, at, within, { minSamples = 300 } = {}) {
  const face = crossCorrelate(result.track, reference, at, { within });
  const made = crossCorrelate(result.frames.map(([, jaw, t]) => [t, jaw]), reference, at, { within });
  const late = result.track.filter(([, , l]) => l > 0).length;
  console.log(`${what}: reference time 0 heard at context ${at.toFixed(3)} s; face track (${face.samples} samples, ${late} late): peak at ${(1000 * face.peakLag).toFixed(0)} ms, ` +
    `r ${face.peakR.toFixed(3)} (r at 0: ${face.r0.toFixed(3)}); frames as made (${made.samples}): peak at ${(1000 * made.peakLag).toFixed(0)} ms, r ${made.peakR.toFixed(3)}; ` +
    `latency ${(1000 * result.latency).toFixed(0)} ms`);
  assert.ok(face.samples >= minSamples, `${what}: only ${face.samples} face samples in the compared span`);
  assert.ok(Math.abs(face.peakLag) <= FRAME_S + 1e-9, `${what}: the face's jaw peaks at ${face.peakLag} s from the heard batch jaw: ${JSON.stringify(face.lags)}`);
  assert.ok(face.peakR >= 0.8, `${what}: face jaw r ${face.peakR} against the heard batch jaw`);
  assert.ok(Math.abs(made.peakLag) <= FRAME_S + 1e-9 && made.peakR >= 0.8, `${what}: frames as made peak at ${made.peakLag} s, r ${made.peakR}`);
  return { face, made };
}

test('an <audio> element: sync.output is the sound delayed by latencySeconds, the face in step with it (batch jaw, ±1 frame, r ≥ 0.8)', { skip }, async () => {
  const page = await harnessPage();
  try {
    const result = decode(await page.evaluate(async () => {
      const h = window.harness, context = new AudioContext();
      await context.resume();
      const audio = new Audio('/test-audio/speech.wav');
      const sync = await h.createLipSync(context, { source: audio });
      const events = h.collectEvents(sync, context), frames = h.collectFrames(sync);
      const recorder = await h.record(context, sync.output);
      sync.output.connect(context.destination);
      const jaw = h.sampleJaw(context, sync);
      const ended = new Promise((resolve) => audio.addEventListener('ended', resolve, { once: true }));
      await audio.play();
      await ended;
      await h.untilContextTime(context, context.currentTime + sync.latencySeconds + 0.3);
      const track = jaw.stop(), recording = await recorder.stop();
      const out = { track, frames, events, recording, latency: sync.latencySeconds, engineLatency: sync.engineLatencySeconds, use: sync.use, model: sync.modelUrl, rate: context.sampleRate };
      sync.dispose();
      await context.close();
      return out;
    }));
    assert.equal(result.use, 'play');
    assert.match(result.model, /\/models\/default\.json$/);
    // The delay: one frame for interpolation and 40 ms headroom beyond the engine's latency.
    assert.ok(Math.abs(result.latency - (result.engineLatency + 0.04 + 0.04)) < 1e-9, `latency ${result.latency}, engine ${result.engineLatency}`);
    const at = heardAt(result.recording, speech.samples, speech.sampleRateHz);
    assert.ok(at.r > 0.95, `the sound is not found in the recorded output (envelope r ${at.r})`);
    const duration = speech.samples.length / speech.sampleRateHz;
    assertInStep('audio element', result, batch, at.time, (s) => s > 0.2 && s < duration - 0.2);
    assert.ok(result.events.some(([type]) => type === 'ended'), `no 'ended' event: ${JSON.stringify(result.events)}`);
    assert.deepEqual(result.events.filter(([type]) => type === 'error'), []);
    assert.deepEqual(page.errors, []);
  } finally {
    await page.close();
  }
});

test('pushPcm, 160–400 ms Int16 chunks at jittered times with an underrun: the face stays in step, the gap closes the mouth', { skip }, async () => {
  const page = await harnessPage();
  try {
    const result = decode(await page.evaluate(async () => {
      const h = window.harness, context = new AudioContext();
      await context.resume();
      const wav = h.decodePcm16Wav(await (await fetch('/test-audio/speech.wav')).arrayBuffer());
      const rate = wav.sampleRate, x = wav.getChannelData(0);
      const sync = await h.createLipSync(context);
      const events = h.collectEvents(sync, context), frames = h.collectFrames(sync);
      const recorder = await h.record(context, sync.output);
      sync.output.connect(context.destination);
      const jaw = h.sampleJaw(context, sync);
      // A WebSocket's delivery: chunks of 160–400 ms, sometimes two at once, waits of 0.3–1.4
      // chunk lengths (the buffer drains and refills), and once a 1.2 s stall (an underrun).
      const next = h.random(30);
      const chunks = [];
      for (let at = 0; at < x.length;) {
        const n = Math.min(x.length - at, Math.round((0.16 + 0.24 * next()) * rate));
        const int16 = new Int16Array(n);
        for (let i = 0; i < n; i++) int16[i] = Math.max(-32768, Math.min(32767, Math.round(x[at + i] * 32768)));
        chunks.push({ at, int16 });
        at += n;
      }
      const pushed = [];
      const stallAfter = Math.floor(chunks.length * 0.45);
      for (let i = 0; i < chunks.length; i++) {
        pushed.push({ at: chunks[i].at, length: chunks[i].int16.length, contextTime: context.currentTime, ok: sync.pushPcm(chunks[i].int16, rate) });
        const burst = next() < 0.25;
        const wait = i === stallAfter ? 1200 + (sync.bufferedSeconds * 1000) : burst ? 0 : (chunks[i].int16.length / rate) * 1000 * (0.3 + 1.1 * next());
        if (wait > 0) await new Promise((r) => setTimeout(r, wait));
      }
      await h.untilContextTime(context, context.currentTime + sync.bufferedSeconds + sync.latencySeconds + 0.4);
      const track = jaw.stop(), recording = await recorder.stop();
      const out = { track, frames, events, recording, pushed, rate, latency: sync.latencySeconds, startTime: sync.startTime };
      sync.dispose();
      await context.close();
      return out;
    }));
    assert.ok(result.pushed.every((p) => p.ok));
    const underruns = result.events.filter(([type]) => type === 'underrun');
    assert.ok(underruns.length >= 1, `no underrun event: ${JSON.stringify(result.events)}`);
    // What was heard is the recording itself: the chunks with silence wherever the audio ran
    // out. Each chunk is found in it, in order, never overlapping the one before.
    const rec = result.recording, whole = envelope(rec.samples, rec.rate);
    let from = 0, previousEnd = -Infinity;
    const placed = [];
    for (const p of result.pushed) {
      const part = envelope(speech.samples.subarray(p.at, p.at + p.length), speech.sampleRateHz);
      if (part.reduce((m, v) => Math.max(m, v), 0) < 0.01) continue;  // a silent chunk cannot be placed
      const found = locate(whole, part, from, from + Math.round(3 / HOP_S));
      placed.push({ ...p, start: rec.startTime + found.shift * HOP_S, r: found.r });
      assert.ok(found.r > 0.9, `chunk at sample ${p.at} not found in the recording (r ${found.r})`);
      const start = rec.startTime + found.shift * HOP_S;
      assert.ok(start >= previousEnd - 0.005, `chunk at sample ${p.at} starts at ${start}, before the previous one ends (${previousEnd})`);
      previousEnd = start + p.length / speech.sampleRateHz;
      from = found.shift + part.length - 5;
    }
    // The batch jaw of the recorded output, at the time it was heard.
    const { batch: heard, t0 } = heardBatch(result, 'pcm_heard');
    const sound = envelope(rec.samples, rec.rate), active = (s) => { const k = Math.round((t0 + s - rec.startTime) / HOP_S); return k > 100 && k < sound.length - 100; };
    const { face } = assertInStep('pushPcm', result, heard, t0, active);
    // After the underrun as well: the speech after the gap alone.
    const gapEnd = Math.max(...placed.filter((p, i) => i > 0 && p.start - (placed[i - 1].start + placed[i - 1].length / speech.sampleRateHz) > 0.3).map((p) => p.start));
    assert.ok(Number.isFinite(gapEnd), `no gap of 0.3 s in the heard sound: ${JSON.stringify(placed.map((p) => p.start))}`);
    const after = crossCorrelate(result.track, heard, t0, { within: (s) => t0 + s > gapEnd && active(s) });
    console.log(`pushPcm: after the gap ending at ${gapEnd.toFixed(3)} s: peak at ${(1000 * after.peakLag).toFixed(0)} ms, r ${after.peakR.toFixed(3)} (${after.samples} samples); ${underruns.length} underruns`);
    assert.ok(Math.abs(after.peakLag) <= FRAME_S + 1e-9 && after.peakR >= 0.8, `after the underrun: peak at ${after.peakLag} s, r ${after.peakR}`);
    // The mouth is closed in the silence of the underrun (its middle, a latency and more away
    // from the speech on either side) as the batch jaw of that silence is.
    const gap = placed.find((p) => p.start === gapEnd), before = placed[placed.indexOf(gap) - 1];
    const gapStart = before.start + before.length / speech.sampleRateHz;
    const inGap = result.track.filter(([t]) => t > gapStart + 0.15 && t < gapEnd - 0.15).map(([, j]) => j);
    assert.ok(inGap.length >= 10, `only ${inGap.length} samples in the gap`);
    const speaking = result.track.map(([, j]) => j).sort((a, b) => a - b);
    const open = speaking[Math.floor(0.9 * speaking.length)];
    console.log(`pushPcm: gap ${gapStart.toFixed(3)}–${gapEnd.toFixed(3)} s: jawOpen max ${Math.max(...inGap).toFixed(3)}; speech 90th percentile ${open.toFixed(3)}`);
    assert.ok(Math.max(...inGap) < 0.25 * open, `the mouth is not closed in the gap: jawOpen up to ${Math.max(...inGap)} (speech: ${open})`);
    assert.ok(face.peakR >= 0.8);
    assert.deepEqual(result.events.filter(([type]) => type === 'error'), []);
    assert.deepEqual(page.errors, []);
  } finally {
    await page.close();
  }
});

test('two instances on one context, two sources: each face in step with its own sound, no cross-talk', { skip }, async () => {
  // One speaks while the other is silent, then the other way round: each output and each face
  // must be still while only the other instance's source speaks.
  const a = readWav16(gridWav('bbaf2n')), b = readWav16(gridWav('bbal9a')), rate = a.sampleRateHz;
  const span = (x) => x.samples.length + Math.round(0.8 * rate);
  const sounds = [new Float32Array(Math.round(0.3 * rate) + span(a) + span(b)), new Float32Array(Math.round(0.3 * rate) + span(a) + span(b))];
  sounds[0].set(a.samples, Math.round(0.3 * rate));
  sounds[1].set(b.samples, Math.round(0.3 * rate) + span(a));
  sounds.forEach((x, i) => writeFileSync(path.join(work, `two_source_${i}.wav`), wav16(x, rate)));
  const speaking = [a, b].map((u, i) => [0.3 + (i ? span(a) / rate : 0), 0.3 + (i ? span(a) / rate : 0) + u.samples.length / rate]);  // signal time
  const page = await harnessPage();
  try {
    const result = await page.evaluate(async () => {
      const h = window.harness, context = new AudioContext();
      await context.resume();
      const load = async (url) => h.decodePcm16Wav(await (await fetch(url)).arrayBuffer());
      const sounds = [await load('/test-audio/two_source_0.wav'), await load('/test-audio/two_source_1.wav')];
      const syncs = await Promise.all(sounds.map(() => h.createLipSync(context)));
      const runs = [];
      for (const sync of syncs) {
        runs.push({ events: h.collectEvents(sync, context), frames: h.collectFrames(sync), recorder: await h.record(context, sync.output), jaw: h.sampleJaw(context, sync) });
        sync.output.connect(context.destination);
      }
      // Both fed at once in 250 ms chunks, the first as Int16, the second as Float32.
      const step = 0.25, length = sounds[0].length / sounds[0].sampleRate;
      for (let t = 0; t < length; t += step) {
        sounds.forEach((s, i) => {
          const a = Math.round(t * s.sampleRate), b = Math.min(s.length, Math.round((t + step) * s.sampleRate));
          if (a >= b) return;
          const x = s.getChannelData(0).subarray(a, b);
          syncs[i].pushPcm(i === 0 ? Int16Array.from(x, (v) => Math.round(v * 32768)) : x.slice(), s.sampleRate);
        });
        while (Math.min(...syncs.map((s) => s.bufferedSeconds)) > 0.4) await new Promise((r) => setTimeout(r, 20));
      }
      await h.untilContextTime(context, context.currentTime + Math.max(...syncs.map((s) => s.bufferedSeconds)) + syncs[0].latencySeconds + 0.4);
      const out = [];
      for (const [i, run] of runs.entries()) {
        out.push({ track: run.jaw.stop(), frames: run.frames, events: run.events, recording: await run.recorder.stop(), latency: syncs[i].latencySeconds, startTime: syncs[i].startTime });
      }
      syncs.forEach((s) => s.dispose());
      await context.close();
      return out;
    });
    const runs = result.map(decode);
    const utterances = [a, b];
    // Where each instance's utterance is heard (context time of its first sample), from its own recording.
    const heardUtterance = runs.map((r, i) => heardAt(r.recording, utterances[i].samples, rate));
    runs.forEach((r, i) => {
      assert.ok(heardUtterance[i].r > 0.95, `instance ${i + 1}: its utterance is not in its output (r ${heardUtterance[i].r})`);
      const { batch: heard, t0: zero } = heardBatch(r, `two_${i}`);
      const t0 = heardUtterance[i].time - zero, t1 = t0 + utterances[i].samples.length / rate;
      // ~3.5 s compared; two 10 ms samplers at once on a busy machine get fewer than 350 samples.
      assertInStep(`instance ${i + 1}`, r, heard, zero, (s) => s > t0 - 0.2 && s < t1 + 0.2, { minSamples: 150 });
      // While only the other instance speaks: this output is digital silence and this mouth is closed.
      const o = 1 - i, from = heardUtterance[o].time + 0.2, to = heardUtterance[o].time + utterances[o].samples.length / rate - 0.2;
      const x = r.recording.samples.subarray(Math.round((from - r.recording.startTime) * r.recording.rate), Math.round((to - r.recording.startTime) * r.recording.rate));
      const leak = Math.max(...x.map(Math.abs));
      const jaws = r.track.filter(([t]) => t > from && t < to).map(([, j]) => j);
      const own = r.track.filter(([t]) => t > heardUtterance[i].time && t < heardUtterance[i].time + utterances[i].samples.length / rate).map(([, j]) => j).sort((p, q) => p - q);
      const open = own[Math.floor(0.9 * own.length)];
      console.log(`instance ${i + 1}: while instance ${o + 1} speaks (${from.toFixed(2)}–${to.toFixed(2)} s): output peak ${leak.toExponential(1)}, jawOpen max ${Math.max(...jaws).toFixed(3)} (its own speech: 90th percentile ${open.toFixed(3)})`);
      assert.ok(x.length > rate && leak < 1e-4, `instance ${i + 1}: the other's sound leaks into its output (peak ${leak})`);
      assert.ok(jaws.length >= 100 && Math.max(...jaws) < 0.25 * open, `instance ${i + 1}: its mouth moves with the other's speech (jawOpen up to ${Math.max(...jaws)}, own ${open})`);
      assert.deepEqual(r.events.filter(([type]) => type === 'error'), []);
    });
    assert.deepEqual(page.errors, []);
  } finally {
    await page.close();
  }
});

test('50 create/dispose cycles: the workers go and the memory does not grow', { skip }, async () => {
  const measuring = await launchBrowser({ extraArgs: ['--enable-blink-features=ForceEagerMeasureMemory', '--js-flags=--expose-gc'] });
  try {
    const page = await openPage(measuring, `${site.url}harness/`);
    await page.waitForSelector('body[data-ready]', { state: 'attached', timeout: 300000 });
    const result = await page.evaluate(async () => {
      const h = window.harness, context = new AudioContext();
      await context.resume();
      const model = await h.loadModel('/models/default.json');  // loaded once, as a page would
      const measure = async () => {
        for (let i = 0; i < 3; i++) { globalThis.gc?.(); await new Promise((r) => setTimeout(r, 100)); }
        const m = await performance.measureUserAgentSpecificMemory();
        const workers = m.breakdown.filter((b) => b.bytes > 0 && b.attribution.some((a) => a.scope === 'DedicatedWorkerGlobalScope')).length;
        return { bytes: m.bytes, workers };
      };
      const cycle = async () => {
        const sync = await h.createLipSync(context, { model });
        const frame = new Promise((resolve) => sync.onFrame(resolve));
        sync.pushPcm(new Float32Array(8000).map((_, i) => 0.1 * Math.sin(i / 5)), 16000);
        await frame;  // the engine ran
        sync.dispose();
      };
      // The measure sees a live one: its worker and the wasm memory in it.
      const alive = await h.createLipSync(context, { model });
      await new Promise((resolve) => { alive.onFrame(resolve); alive.pushPcm(new Float32Array(8000).map((_, i) => 0.1 * Math.sin(i / 5)), 16000); });
      const marks = [{ cycle: 0, alive: true, ...(await measure()) }];
      alive.dispose();
      for (let i = 1; i <= 50; i++) {
        await cycle();
        if (i === 1 || i === 10 || i === 50) marks.push({ cycle: i, ...(await measure()) });
      }
      await context.close();
      return marks;
    });
    console.log(`memory (measureUserAgentSpecificMemory, after GC): ${result.map((m) => `${m.alive ? 'one alive' : `after ${m.cycle} cycles`}: ${(m.bytes / 1e6).toFixed(1)} MB, ${m.workers} workers`).join('; ')}`);
    const at10 = result.find((m) => m.cycle === 10), at50 = result.find((m) => m.cycle === 50), alive = result[0];
    assert.ok(alive.workers >= 1 && alive.bytes > at10.bytes + 2e6, `a live lip sync's worker is not measured: ${JSON.stringify(alive)}`);
    assert.equal(at50.workers, 0, 'engine workers left after dispose');
    // 40 cycles more: less than 1.5 MB more, half of what one live lip sync's worker adds (3 MB measured).
    assert.ok(at50.bytes - at10.bytes < 1.5e6, `memory grew by ${((at50.bytes - at10.bytes) / 1e6).toFixed(1)} MB from cycle 10 to 50`);
    assert.deepEqual(page.errors, []);
  } finally {
    await measuring.close();
  }
});

test('bad input: each gets a clear message or event, and no exception escapes into the page', { skip }, async () => {
  const page = await harnessPage();
  try {
    await page.evaluate(() => {
      window.escaped = [];
      addEventListener('error', (e) => window.escaped.push(`error: ${e.message}`));
      addEventListener('unhandledrejection', (e) => window.escaped.push(`rejection: ${e.reason?.message ?? e.reason}`));
    });
    const result = await page.evaluate(async () => {
      const h = window.harness, out = {};
      const rejects = async (p) => { try { await p; return 'resolved'; } catch (e) { return `${e.name}: ${e.message}`; } };
      const closed = new AudioContext();
      await closed.close();
      out.closedContext = await rejects(h.createLipSync(closed));
      out.notAContext = await rejects(h.createLipSync({}));
      const context = new AudioContext();
      await context.resume();
      out.badSource = await rejects(h.createLipSync(context, { source: 42 }));
      out.noTrack = await rejects(h.createLipSync(context, { source: new MediaStream() }));
      out.badModel = await rejects(h.createLipSync(context, { model: '/models/absent.json' }));

      // A source that ends: an AudioBufferSourceNode of 0.3 s.
      const buffer = new AudioBuffer({ length: 4800, sampleRate: 16000 });
      const node = new AudioBufferSourceNode(context, { buffer });
      const ending = await h.createLipSync(context, { source: node });
      const endingEvents = h.collectEvents(ending, context);
      node.start();
      await h.untilContextTime(context, context.currentTime + 0.6);
      out.ended = endingEvents;
      ending.dispose();

      // Pushed PCM: a chunk, then nothing for 5 s (stalled), then a chunk at another rate (resumed, notice).
      const sync = await h.createLipSync(context);
      const events = h.collectEvents(sync, context);
      const tone = (n, rate) => Float32Array.from({ length: n }, (_, i) => 0.2 * Math.sin((2 * Math.PI * 220 * i) / rate));
      sync.pushPcm(tone(3200, 16000), 16000);
      await h.untilContextTime(context, context.currentTime + 5);
      sync.pushPcm(tone(4800, 24000), 24000);
      await h.untilContextTime(context, context.currentTime + 0.5);
      out.throwsType = (() => { try { sync.pushPcm([1, 2, 3], 16000); return 'no throw'; } catch (e) { return `${e.name}: ${e.message}`; } })();
      out.throwsRate = (() => { try { sync.pushPcm(new Float32Array(10), 0); return 'no throw'; } catch (e) { return `${e.name}: ${e.message}`; } })();
      out.throwsNaN = (() => { try { sync.pushPcm(new Float32Array([0, NaN]), 16000); return 'no throw'; } catch (e) { return `${e.name}: ${e.message}`; } })();
      // The context closes under a running lip sync.
      // (Waits for the lip sync's error event rather than a fixed time: on a busy machine the
      // context's statechange can come later than any such time.)
      const stopped = new Promise((resolve) => sync.addEventListener('error', resolve, { once: true }));
      await context.close();
      if (sync.state === 'running') await stopped;
      out.state = sync.state;
      out.pushAfterClose = sync.pushPcm(tone(100, 16000), 16000);
      out.frameAfterClose = sync.frameAt(1);
      out.events = events;
      sync.dispose();
      return out;
    });
    console.log(JSON.stringify(result, null, 1));
    assert.match(result.closedContext, /^Error: createLipSync: the AudioContext is closed/);
    assert.match(result.notAContext, /^TypeError: createLipSync: the first argument must be an AudioContext \(got Object\)/);
    assert.match(result.badSource, /^TypeError: createLipSync: options\.source must be a MediaStream, an HTMLMediaElement, an AudioNode or absent.*got Number/);
    assert.match(result.noTrack, /MediaStream without an audio track/);
    assert.match(result.badModel, /^Error: createLipSync: model http:.*\/models\/absent\.json: HTTP 404/);
    assert.ok(result.ended.some(([type, message]) => type === 'ended' && /AudioBufferSourceNode ended/.test(message)), JSON.stringify(result.ended));
    const types = result.events.map(([type]) => type);
    const stalled = result.events.find(([type]) => type === 'stalled');
    assert.ok(stalled && /no sound for \d\.\d s/.test(stalled[1]), `no stall event: ${JSON.stringify(result.events)}`);
    assert.ok(types.indexOf('resumed') > types.indexOf('stalled'), `no resumed after the stall: ${types}`);
    assert.ok(result.events.some(([type, message]) => type === 'notice' && /sample rate changed from 16000 Hz to 24000 Hz/.test(message)));
    assert.ok(result.events.some(([type, message]) => type === 'underrun' && /ran out/.test(message)));
    assert.match(result.throwsType, /^TypeError: pushPcm: samples must be an Int16Array or a Float32Array.*got Array/);
    assert.match(result.throwsRate, /^RangeError: pushPcm: rate must be/);
    assert.match(result.throwsNaN, /^RangeError: pushPcm: sample 1 of the chunk is NaN/);
    assert.ok(result.events.some(([type, message]) => type === 'error' && /AudioContext was closed/.test(message)), JSON.stringify(result.events));
    assert.equal(result.state, 'stopped');
    assert.equal(result.pushAfterClose, false);
    assert.equal(result.frameAfterClose, null);
    assert.ok(result.events.some(([type, message]) => type === 'error' && /pushPcm: this lip sync is stopped/.test(message)));
    assert.deepEqual(await page.evaluate(() => window.escaped), []);
    assert.deepEqual(page.errors, []);
  } finally {
    await page.close();
  }
});

test('a WebRTC loopback track (the fake microphone sent, the remote track lip-synced): the face in step with the played output', { skip }, async () => {
  const calling = await launchBrowser({ fakeAudio: path.join(work, 'speech.wav') });
  try {
    const page = await openPage(calling, `${site.url}harness/`);
    await page.waitForSelector('body[data-ready]', { state: 'attached', timeout: 300000 });
    const result = decode(await page.evaluate(async () => {
      const h = window.harness, context = new AudioContext();
      await context.resume();
      const mic = await navigator.mediaDevices.getUserMedia({ audio: { echoCancellation: false, noiseSuppression: false, autoGainControl: false } });
      const call = await h.loopback(mic);
      const sync = await h.createLipSync(context, { source: call.remote });
      const events = h.collectEvents(sync, context), frames = h.collectFrames(sync);
      const recorder = await h.record(context, sync.output);
      sync.output.connect(context.destination);
      const jaw = h.sampleJaw(context, sync);
      await h.untilContextTime(context, context.currentTime + 9);
      const track = jaw.stop(), recording = await recorder.stop();
      const out = { track, frames, events, recording, use: sync.use, model: sync.modelUrl, latency: sync.latencySeconds, startTime: sync.startTime };
      sync.dispose();
      call.close();
      mic.getTracks().forEach((t) => t.stop());
      await context.close();
      return out;
    }));
    assert.equal(result.use, 'play', 'a remote track is a played source');
    assert.match(result.model, /\/models\/default\.json$/);
    // The heard sound is the recording (the file looped by the fake device, through Opus and the
    // jitter buffer): its batch jaw from the recording's first sample. The file is in it.
    const rec = result.recording;
    const sound = envelope(rec.samples, rec.rate);
    const loud = sound.findIndex((v) => v > 0.01);
    assert.ok(loud >= 0, 'the remote track brought no sound into sync.output');
    // The file is in it, 1 s at a time: the network's jitter buffer stretches and squeezes time
    // (a loaded machine's late packets), so the offset drifts and one offset cannot place it all.
    const looped = new Float32Array(2 * speech.samples.length);
    looped.set(speech.samples); looped.set(speech.samples, speech.samples.length);
    const file = envelope(looped, speech.sampleRateHz), windows = [];
    for (let k = loud + Math.round(0.2 / HOP_S); k + Math.round(1 / HOP_S) < sound.length; k += Math.round(1 / HOP_S)) {
      const part = sound.subarray(k, k + Math.round(1 / HOP_S));
      if (part.reduce((m, v) => Math.max(m, v), 0) < 0.02) continue;
      const found = locate(file, part);
      windows.push({ at: k * HOP_S, offset: (found.shift - k) * HOP_S, r: found.r });
    }
    writeFileSync(artifactPath('lipsync-webrtc-output.wav'), wavFloat32(rec.samples, rec.rate));
    const rs = windows.map((w) => w.r).sort((p, q) => p - q), median = rs[Math.floor(rs.length / 2)];
    console.log(`webrtc: sound from ${(loud * HOP_S).toFixed(2)} s of the recording; 1 s windows found in the file: ` +
      windows.map((w) => `${w.at.toFixed(1)} s → offset ${w.offset.toFixed(3)} (r ${w.r.toFixed(2)})`).join(', '));
    console.log(`webrtc: median window r ${median?.toFixed(3)} (for the record: the reference is the recording itself)`);
    const { batch: heard, t0 } = heardBatch(result, 'webrtc_heard');
    assertInStep('webrtc', result, heard, t0, (s) => { const k = Math.round((t0 + s - rec.startTime) / HOP_S); return k > loud + 100 && k < sound.length - 100; });
    assert.deepEqual(result.events.filter(([type]) => type === 'error'), []);
    assert.deepEqual(page.errors, []);
  } finally {
    await calling.close();
  }
});

test('the demo page\'s "Lip-sync a stream": a URL through an <audio> element and a WebRTC loopback, showing the delay applied', { skip }, async () => {
  const calling = await launchBrowser({ fakeAudio: path.join(work, 'speech.wav') });
  try {
    for (const query of ['input=stream&src=/test-audio/speech.wav', 'input=call']) {
      const page = await openPage(calling, `${site.url}?${query}`, { viewport: { width: 1280, height: 900 } });
      await page.waitForSelector('body[data-app]', { timeout: 300000 });
      await page.waitForFunction(() => window.avhmmApp.mode === 'stream' && window.avhmmApp.framesTotal > 25, null, { timeout: 300000 })
        .catch(async (error) => { throw new Error(`${query}: ${error.message}; message "${await page.textContent('#message')}"`); });
      const shown = await page.evaluate(() => ({ latency: document.getElementById('latency').textContent, mode: document.getElementById('mode').textContent,
        delay: window.avhmmApp.stream.sync.latencySeconds, faceTime: window.avhmmApp.faceTime }));
      console.log(`demo ${query}: ${shown.mode}; ${shown.latency}`);
      assert.match(shown.latency, new RegExp(`^${Math.round(1000 * shown.delay)} ms delay applied to the sound \\(engine \\d+ ms\\)$`));
      assert.ok(Number.isFinite(shown.faceTime), 'the face shows no frame');
      await page.click('#stop');
      await page.waitForFunction(() => window.avhmmApp.mode === 'idle' && !window.avhmmApp.stream, null, { timeout: 300000 });
      assert.deepEqual(page.errors, []);
      await page.close();
    }
  } finally {
    await calling.close();
  }
});

test('sync.drive: the glTF avatar (ARKit morph targets), the MPEG-4 face (FAPs clamped to its table) and a function of the frame', { skip }, async () => {
  const page = await harnessPage();
  try {
    const result = await page.evaluate(async () => {
      const h = window.harness, context = new AudioContext();
      await context.resume();
      const { GltfAvatar } = await import('/avatar/GltfAvatar.js');
      const { MpegFace } = await import('/face/MpegFace.js');
      const { getAvhmm } = await import('/engine.js');
      const fapTable = (await getAvhmm()).fapTable();
      const canvas = (id) => Object.assign(document.body.appendChild(document.createElement('canvas')), { id, width: 320, height: 320 });
      const avatar = new GltfAvatar(canvas('avatar'), { url: '/face-data/avhmm_test_avatar.glb' });
      const face = new MpegFace(canvas('face'), { fapTable });
      await Promise.all([avatar.ready, face.ready]);
      const wav = h.decodePcm16Wav(await (await fetch('/test-audio/speech.wav')).arrayBuffer());
      const sync = await h.createLipSync(context);
      sync.output.connect(context.destination);
      const seen = [];
      const undrive = [sync.drive(avatar), sync.drive(face), sync.drive((f) => seen.push(f))];
      const x = wav.getChannelData(0).subarray(0, Math.round(4.5 * wav.sampleRate));
      sync.pushPcm(x.slice(), wav.sampleRate);
      const samples = [];
      const end = context.currentTime + 4.5 + sync.latencySeconds;
      while (context.currentTime < end) {
        samples.push({ jawOpen: avatar.influence('jawOpen'), fap3: face.faps[3] ?? NaN, faps: { ...face.faps } });
        await new Promise((r) => setTimeout(r, 50));
      }
      undrive.forEach((u) => u());
      const calls = seen.length;
      await new Promise((r) => setTimeout(r, 300));
      const out = { samples, calls, callsAfter: seen.length, drives: avatar.report.drives,
        visemeSums: seen.slice(-50).map((f) => Object.values(f.visemes).reduce((a, b) => a + b, 0)), fapTable };
      sync.dispose();
      await context.close();
      return out;
    });
    const jaw = result.samples.map((s) => s.jawOpen), fap3 = result.samples.map((s) => s.fap3).filter(Number.isFinite);
    console.log(`drive: avatar drives ${result.drives}, jawOpen ${Math.min(...jaw).toFixed(2)}–${Math.max(...jaw).toFixed(2)}; face FAP 3 ${Math.min(...fap3).toFixed(0)}–${Math.max(...fap3).toFixed(0)}; function called ${result.calls} times`);
    assert.equal(result.drives, 'arkit');
    assert.ok(Math.max(...jaw) - Math.min(...jaw) > 0.2, `the avatar's jawOpen spans ${Math.min(...jaw)}–${Math.max(...jaw)}`);
    assert.ok(fap3.length > 20 && Math.max(...fap3) - Math.min(...fap3) > 50, `the face's open_jaw spans ${Math.min(...fap3)}–${Math.max(...fap3)}`);
    for (const s of result.samples) {
      for (const fap of result.fapTable) {
        const v = s.faps[fap.id];
        if (v !== undefined) assert.ok(v <= fap.max + 1e-9 && v >= (fap.bidirectional ? fap.min : 0) - 1e-9, `FAP ${fap.id} = ${v} outside the face's range`);
      }
    }
    assert.ok(result.calls > 10, `the function was called ${result.calls} times`);  // 62–118 seen: rAF slows on a busy machine
    assert.equal(result.callsAfter, result.calls, 'drive went on after its stop function was called');
    result.visemeSums.forEach((sum) => assert.ok(Math.abs(sum - 1) < 1e-6, `visemes sum to ${sum}`));
    assert.deepEqual(page.errors, []);
  } finally {
    await page.close();
  }
});
