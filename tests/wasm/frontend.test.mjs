// The audio front end in wasm: the same frames as the native CLI on the same WAV (1e-5
// relative), streaming in any block sizes equal to the offline computeMfcc exactly, and
// core errors thrown as JS Errors.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import { existsSync, mkdtempSync, readFileSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import path from 'node:path';

import { cliPath, importAvhmm, needsShared, sharedDir } from '../support/paths.mjs';
import { readWav16 } from '../support/test_model.mjs';

const { loadAvhmm } = await importAvhmm();
const avhmm = await loadAvhmm();

const wavRelative = 'peers/data/digits_es_11025.wav';


function streamAll(options, samples, nextBlock) {
  const fe = avhmm.createFrontEnd(options);
  const parts = [];
  let expectFirst = 0;
  const take = () => {
    const f = fe.frames();
    assert.equal(f.firstFrame, expectFirst);
    expectFirst += f.count;
    parts.push(f.data);
  };
  for (let pos = 0; pos < samples.length;) {
    const n = Math.min(samples.length - pos, nextBlock());
    fe.push(samples.subarray(pos, pos + n));
    pos += n;
    if (pos % 3 === 0) take();  // sometimes leave frames waiting
  }
  fe.finish();
  take();
  const dim = fe.dim;
  fe.dispose();
  const data = new Float64Array(parts.reduce((s, p) => s + p.length, 0));
  let o = 0;
  for (const p of parts) { data.set(p, o); o += p.length; }
  return { count: data.length / dim, dim, data };
}

function mulberry32(seed) {
  return () => {
    seed |= 0; seed = (seed + 0x6D2B79F5) | 0;
    let t = Math.imul(seed ^ (seed >>> 15), 1 | seed);
    t = (t + Math.imul(t ^ (t >>> 7), 61 | t)) ^ t;
    return ((t ^ (t >>> 14)) >>> 0) / 4294967296;
  };
}

test('native CLI and wasm give the same frames on the same WAV', {
  skip: needsShared(wavRelative) || (existsSync(cliPath) ? false : 'native CLI not built'),
}, (t) => {
  const wav = path.join(sharedDir, wavRelative);
  const dir = mkdtempSync(path.join(tmpdir(), 'avhmm-fe-'));
  try {
    for (const context of [0, 2]) {
      const csv = path.join(dir, `c${context}.csv`);
      execFileSync(cliPath, ['mfcc', wav, '-o', csv, '--c0', '--context', String(context)], { stdio: 'pipe' });
      const lines = readFileSync(csv, 'utf8').trim().split('\n');
      const rows = lines.slice(1).map((l) => l.split(',').slice(1).map(Number));  // drop t_s
      const { sampleRateHz, samples } = readWav16(wav);
      const rng = mulberry32(5);
      const got = streamAll({ sampleRateHz, includeC0: true, context }, samples, () => 1 + Math.floor(rng() * 5000));
      assert.equal(got.count, rows.length);
      assert.equal(got.dim, rows[0].length);
      let worst = 0;
      for (let t = 0; t < rows.length; ++t) {
        for (let c = 0; c < got.dim; ++c) {
          const a = got.data[t * got.dim + c], b = rows[t][c];
          const rel = Math.abs(a - b) / Math.max(Math.abs(a), Math.abs(b), 1e-3);
          worst = Math.max(worst, rel);
        }
      }
      t.diagnostic(`context ${context}: worst relative difference native vs wasm ${worst.toExponential(2)}`);
      assert.ok(worst <= 1e-5, `context ${context}: worst relative difference ${worst}`);
    }
  } finally {
    rmSync(dir, { recursive: true, force: true });
  }
});

test('streaming in any block sizes equals offline exactly', () => {
  for (const sampleRateHz of [11025, 48000]) {
    const rng = mulberry32(sampleRateHz);
    const samples = new Float32Array(Math.round(1.3 * sampleRateHz)).map((_, i) => 0.2 * Math.sin(i * 0.05) + 0.05 * (rng() - 0.5));
    const options = { sampleRateHz, includeC0: true, dither: 1, ditherSeed: 3 };
    const offline = avhmm.computeMfcc(samples, options);
    assert.equal(offline.count, Math.ceil(samples.length * 30 / sampleRateHz));  // frames centred inside
    for (const block of [1, 128, 367, 4096, 0]) {
      const next = block ? () => block : () => 1 + Math.floor(rng() * 5000);
      const got = streamAll(options, samples, next);
      assert.equal(got.count, offline.count);
      assert.deepEqual(got.data, offline.data, `block ${block} at ${sampleRateHz} Hz`);
    }
  }
});

test('front end reports its framing', () => {
  const fe = avhmm.createFrontEnd({ sampleRateHz: 44100, context: 5 });
  assert.deepEqual(
    { hop: fe.info.hopSamples, w: fe.info.windowLength, n: fe.info.fftLength, c: fe.info.numCoefficients, dim: fe.dim },
    { hop: 1470, w: 2940, n: 4096, c: 11, dim: 121 });
  fe.dispose();
});

test('bad options and bad samples throw Errors with the core message', () => {
  assert.throws(() => avhmm.createFrontEnd({ sampleRateHz: 8000 }), { message: /below twice high_freq_hz 5512.5/ });
  assert.throws(() => avhmm.createFrontEnd({ sampleRate: 8000 }), { message: "front end: option 'sampleRate' is unknown" });
  assert.throws(() => avhmm.createFrontEnd({ numCeps: 'x' }), { message: 'front end: option numCeps must be an integer' });
  assert.throws(() => avhmm.createFrontEnd({ windowType: 'blackman' }), { message: "front end: option windowType must be 'hamming' or 'hann'" });
  const fe = avhmm.createFrontEnd({});
  assert.throws(() => fe.push(new Float32Array([0, 0, NaN])), { message: /sample 2 is NaN/ });
  assert.throws(() => fe.finish(), { message: /empty signal/ });
  fe.push(new Float32Array(100));
  fe.finish();
  assert.throws(() => fe.push(new Float32Array(1)), { message: /after finish/ });
  fe.dispose();
  const ctx = avhmm.createFrontEnd({ context: 5 });
  ctx.push(new Float32Array(1000));  // 3 frames < 2·5 + 1
  assert.throws(() => ctx.finish(), { message: /longer than the utterance \(3 frames\)/ });
  ctx.dispose();
  assert.throws(() => avhmm.computeMfcc(new Float32Array(0)), { message: /empty signal/ });
});
