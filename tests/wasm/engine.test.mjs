// The lip-sync engine in wasm against the native CLI on the same GRID WAV: streaming in
// 128-sample blocks equals `avhmm invert --streaming` (which runs the same engine natively
// in the same blocks) to the CSV's printed precision, batch inversion equals `avhmm invert`
// within 1e-6, the FAPs equal the CLI's .fap stream, and bad models / options throw the
// core's message.
import { test, before } from 'node:test';
import assert from 'node:assert/strict';
import { mkdtempSync, readFileSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import path from 'node:path';
import { spawnSync } from 'node:child_process';

import { cliPath, importAvhmm, needsShared, root } from '../support/paths.mjs';
import { cliInvert, ensureGridModel, gridWav, readWav16 } from '../support/test_model.mjs';

const skip = needsShared('data/grid_s1');
const { loadAvhmm } = await importAvhmm();
const avhmm = await loadAvhmm();

let model, files, work, audio;

before(() => {
  if (skip) return;
  files = ensureGridModel();
  model = { json: readFileSync(files.json, 'utf8'), blob: new Uint8Array(readFileSync(files.bin)) };
  audio = readWav16(gridWav());
  work = mkdtempSync(path.join(tmpdir(), 'avhmm-engine-'));
  process.on('exit', () => rmSync(work, { recursive: true, force: true }));
});

/** |a − b| within 9 significant digits of b (the CLI's CSV precision) or 1e-9. */
function assertClosePrinted(a, b, what) {
  const tolerance = Math.max(1e-9, 6e-9 * Math.abs(b));
  assert.ok(Math.abs(a - b) <= tolerance, `${what}: wasm ${a} vs CLI ${b}`);
}

function streamFrames(engine, samples, block) {
  const frames = [];
  for (let i = 0; i < samples.length; i += block) frames.push(...engine.push(samples.subarray(i, i + block)));
  frames.push(...engine.finish());
  return frames;
}

test('streaming in 128-sample blocks equals avhmm invert --streaming', { skip }, () => {
  const cli = cliInvert(files.json, gridWav(), path.join(work, 'stream.csv'), ['--streaming']);
  const engine = avhmm.createLipSyncEngine(model, audio.sampleRateHz);
  assert.equal(engine.dim, 2);
  assert.equal(engine.frameRateHz, 25);
  // L + tc + half a 25 ms window → the CLI prints the same latency.
  const printed = Number(cli.stderr.match(/algorithmic latency (\d+) ms/)[1]);
  assert.equal(Math.round(1000 * engine.latencySeconds), printed);
  const frames = streamFrames(engine, audio.samples, 128);
  engine.dispose();
  assert.equal(frames.length, cli.visual.length);
  frames.forEach((f, t) => {
    assert.equal(f.index, t);
    assert.ok(Math.abs(f.time - cli.times[t]) < 1e-12);
    f.visual.forEach((v, k) => assertClosePrinted(v, cli.visual[t][k], `frame ${t} v${k + 1}`));
  });
});

test('block size does not change the streamed frames (bit for bit)', { skip }, () => {
  const run = (block) => {
    const engine = avhmm.createLipSyncEngine(model, audio.sampleRateHz);
    const frames = streamFrames(engine, audio.samples, block);
    engine.dispose();
    return frames;
  };
  const a = run(128), b = run(997);
  assert.deepEqual(b, a);
});

test('batch inversion through wasm equals avhmm invert within 1e-6, FAPs equal the .fap stream', { skip }, () => {
  const fapFile = path.join(work, 'batch.fap');
  const cli = cliInvert(files.json, gridWav(), path.join(work, 'batch.csv'), ['--fap', fapFile]);
  const frames = avhmm.invertBatch(model, audio.samples, audio.sampleRateHz);
  assert.equal(frames.length, cli.visual.length);
  frames.forEach((f, t) => f.visual.forEach((v, k) => assert.ok(Math.abs(v - cli.visual[t][k]) <= 1e-6, `frame ${t}`)));
  // The .fap stream holds the same FAPs rounded to integers, in the frames where the
  // quantiser clamped nothing (a clamped jaw also re-measures the jaw-relative lip FAPs).
  const stream = avhmm.parseFap(readFileSync(fapFile, 'utf8'), 'batch.fap');
  assert.equal(stream.frames.length, frames.length);
  const range = Object.fromEntries(avhmm.fapTable().map((fap) => [fap.id, fap]));
  const inRange = (f) => Object.entries(f.faps).every(([id, v]) =>
    v >= (range[id].bidirectional ? range[id].min : 0) && v <= range[id].max);
  let compared = 0, clean = 0;
  frames.forEach((f, t) => {
    if (!inRange(f)) return;
    clean++;
    for (const [id, value] of Object.entries(stream.frames[t].faps)) {
      if (typeof value !== 'number') continue;
      assert.ok(Math.abs(f.faps[id] - value) <= 0.5 + 1e-9, `frame ${t} FAP ${id}: ${f.faps[id]} vs ${value}`);
      compared++;
    }
  });
  assert.ok(clean >= 10, `only ${clean} frames without clamping`);
  assert.ok(compared > 10 * clean);
});

test('streaming FAPs are the batch mapping applied to the streamed visual parameters', { skip }, () => {
  const engine = avhmm.createLipSyncEngine(model, audio.sampleRateHz, { lag: 200 });  // L ≥ T: equals batch
  const frames = streamFrames(engine, audio.samples, 128);
  engine.dispose();
  const batch = avhmm.invertBatch(model, audio.samples, audio.sampleRateHz);
  assert.equal(frames.length, batch.length);
  frames.forEach((f, t) => {
    f.visual.forEach((v, k) => assert.ok(Math.abs(v - batch[t].visual[k]) <= 1e-9));
    for (const id of Object.keys(batch[t].faps)) assert.ok(Math.abs(f.faps[id] - batch[t].faps[id]) <= 1e-6);
  });
});

test('model info, and errors carry the core message', { skip }, () => {
  const info = avhmm.engineModelInfo(model);
  assert.equal(info.numStates, 4);
  assert.equal(info.numMixtures, 2);
  assert.equal(info.covariance, 'full');
  assert.equal(info.context, 5);
  assert.equal(info.visualDim, 2);
  assert.equal(info.hasFaps, true);
  const truncated = { json: model.json, blob: model.blob.subarray(0, 1000) };
  assert.throws(() => avhmm.createLipSyncEngine(truncated, 16000), /blob is 1000 bytes/);
  assert.throws(() => avhmm.createLipSyncEngine({ json: '{"nope"', blob: model.blob }, 16000), /json|JSON/);
  assert.throws(() => avhmm.createLipSyncEngine(model, 16000, { lag: -1 }), /option lag/);
  const engine = avhmm.createLipSyncEngine(model, 16000);
  assert.throws(() => engine.push(new Float32Array([0, NaN, 0])), /./);
  engine.dispose();
});

// The shipped default model has the real-voice front end (c0, adaptive mean and variance
// normalisation) and smooths its output (σ = 1 frame): the live engine and batch inversion
// in wasm give the native numbers.
test('the shipped default model (adaptive normalisation): wasm streaming and batch equal the CLI', { skip }, () => {
  const json = path.join(root, 'models/default.json');
  const shipped = { json: readFileSync(json, 'utf8'), blob: new Uint8Array(readFileSync(path.join(root, 'models/default.bin'))) };
  const info = avhmm.engineModelInfo(shipped);
  assert.equal(info.context, 3);
  const streamedCli = cliInvert(json, gridWav(), path.join(work, 'default-stream.csv'), ['--streaming']);
  const engine = avhmm.createLipSyncEngine(shipped, audio.sampleRateHz);
  const frames = streamFrames(engine, audio.samples, 128);
  engine.dispose();
  assert.equal(frames.length, streamedCli.visual.length);
  frames.forEach((f, t) => f.visual.forEach((v, k) => assertClosePrinted(v, streamedCli.visual[t][k], `streamed frame ${t} v${k + 1}`)));
  const batchCli = cliInvert(json, gridWav(), path.join(work, 'default-batch.csv'));
  const batch = avhmm.invertBatch(shipped, audio.samples, audio.sampleRateHz);
  assert.equal(batch.length, batchCli.visual.length);
  batch.forEach((f, t) => f.visual.forEach((v, k) => assertClosePrinted(v, batchCli.visual[t][k], `batch frame ${t} v${k + 1}`)));
});

// 8 kHz input (a telephone recording): the shipped default's filterbank reaches 5512.5 Hz; the
// filters above 4 kHz read the floor (MfccOptions::accept_band_limited_input). The engine and
// batch inversion take it and equal `avhmm invert` on the same 8 kHz file (made by the CLI).
test('8 kHz input: the shipped default streams and inverts it in wasm as the CLI does', { skip }, () => {
  const json = path.join(root, 'models/default.json');
  const shipped = { json: readFileSync(json, 'utf8'), blob: new Uint8Array(readFileSync(path.join(root, 'models/default.bin'))) };
  const wav8k = path.join(work, 'grid-8k.wav');
  const made = spawnSync(cliPath, ['degrade', gridWav(), '-o', wav8k, '--condition', 'rate:8000'], { encoding: 'utf8' });
  assert.equal(made.status, 0, made.stderr);
  const audio8k = readWav16(wav8k);
  assert.equal(audio8k.sampleRateHz, 8000);
  const batchCli = cliInvert(json, wav8k, path.join(work, 'default-8k.csv'));
  const batch = avhmm.invertBatch(shipped, audio8k.samples, 8000);
  assert.equal(batch.length, batchCli.visual.length);
  batch.forEach((f, t) => f.visual.forEach((v, k) => assertClosePrinted(v, batchCli.visual[t][k], `8 kHz batch frame ${t} v${k + 1}`)));
  const engine = avhmm.createLipSyncEngine(shipped, 8000);
  const frames = streamFrames(engine, audio8k.samples, 128);
  engine.dispose();
  const streamedCli = cliInvert(json, wav8k, path.join(work, 'default-8k-stream.csv'), ['--streaming']);
  assert.equal(frames.length, streamedCli.visual.length);
  frames.forEach((f, t) => f.visual.forEach((v, k) => assertClosePrinted(v, streamedCli.visual[t][k], `8 kHz streamed frame ${t} v${k + 1}`)));
});

// The shipped live model (3 past + 1 future frame, lag 0 stored in the model): the engine
// takes the model's lag when none is given, reports 80 ms, and equals the CLI at that lag.
test('the shipped live model: its own lag, 80 ms of latency, wasm streaming equals the CLI', { skip }, () => {
  const json = path.join(root, 'models/live.json');
  const live = { json: readFileSync(json, 'utf8'), blob: new Uint8Array(readFileSync(path.join(root, 'models/live.bin'))) };
  const info = avhmm.engineModelInfo(live);
  assert.deepEqual(info.context, { past: 3, future: 1 });
  assert.equal(info.contextPast, 3);
  assert.equal(info.contextFuture, 1);
  assert.equal(info.lagFrames, 0);
  assert.equal(info.latencyMs, 80);  // (L 0 + F 1 + half of a two-hop window) × 40 ms
  const cli = cliInvert(json, gridWav(), path.join(work, 'live-stream.csv'), ['--streaming']);
  assert.match(cli.stderr, /streaming: lag 0 frames, algorithmic latency 80 ms/);
  const engine = avhmm.createLipSyncEngine(live, audio.sampleRateHz);
  assert.equal(engine.latencySeconds, 0.08);
  const frames = streamFrames(engine, audio.samples, 128);
  engine.dispose();
  assert.equal(frames.length, cli.visual.length);
  frames.forEach((f, t) => f.visual.forEach((v, k) => assertClosePrinted(v, cli.visual[t][k], `streamed frame ${t} v${k + 1}`)));
  // An explicit lag still wins over the model's.
  const lagged = avhmm.createLipSyncEngine(live, audio.sampleRateHz, { lag: 2 });
  assert.equal(Math.round(1000 * lagged.latencySeconds), 160);
  lagged.dispose();
  // The batch default model keeps the engine's default lag (2) and the symmetric context.
  const batchInfo = avhmm.engineModelInfo({ json: readFileSync(path.join(root, 'models/default.json'), 'utf8'),
    blob: new Uint8Array(readFileSync(path.join(root, 'models/default.bin'))) });
  assert.equal(batchInfo.context, 3);
  assert.equal(batchInfo.lagFrames, null);
  assert.equal(batchInfo.latencyMs, 240);
  assert.equal(batchInfo.smoothingSigmaFrames, 1);
  assert.equal(info.smoothingSigmaFrames, 0);
});

test('samplesUntilNextFrame: pushed in exactly those blocks, the live model gives the CLI frames, one per wait once they flow', { skip }, () => {
  const json = path.join(root, 'models/live.json');
  const live = { json: readFileSync(json, 'utf8'), blob: new Uint8Array(readFileSync(path.join(root, 'models/live.bin'))) };
  const cli = cliInvert(json, gridWav(), path.join(work, 'live-waits.csv'), ['--streaming']);
  const engine = avhmm.createLipSyncEngine(live, audio.sampleRateHz);
  const hop = audio.sampleRateHz / engine.frameRateHz;
  const frames = [], gaps = [];
  let pos = 0;
  for (;;) {
    const need = engine.samplesUntilNextFrame();
    assert.ok(Number.isInteger(need) && need >= 1, `need ${need}`);
    if (pos + need > audio.samples.length) break;
    assert.equal(engine.push(audio.samples.subarray(pos, pos + need - 1)).length, 0, 'a frame before the wait was over');
    const out = engine.push(audio.samples.subarray(pos + need - 1, pos + need));
    pos += need;
    if (out.length && frames.length) gaps.push(need);
    frames.push(...out);
  }
  frames.push(...engine.push(audio.samples.subarray(pos)), ...engine.finish());
  assert.equal(engine.samplesUntilNextFrame(), 0);
  engine.dispose();
  assert.ok(gaps.length > 20);
  for (const g of gaps) assert.ok(Math.abs(g - hop) <= 1, `gap ${g} samples, hop ${hop}`);
  assert.equal(frames.length, cli.visual.length);
  frames.forEach((f, t) => f.visual.forEach((v, k) => assertClosePrinted(v, cli.visual[t][k], `frame ${t} v${k + 1}`)));
});
