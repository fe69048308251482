// Training in wasm (trainModel, wasm/bindings_training.cc) against `avhmm train`: the same
// GRID corpus, read here from its folder into the in-memory form, gives the same model (every
// number within 1e-9 relative, the rest identical) with the portable kernel, for the default
// full-covariance recipe and for a diagonal one with the shipped model's extras; the model loads and drives an engine; a progress
// callback can cancel; bad input throws naming the utterance and field.
import { test, before } from 'node:test';
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import { mkdtempSync, readFileSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import path from 'node:path';

import { cliPath, importAvhmm, needsShared } from '../support/paths.mjs';
import { readCorpusFolder } from '../support/corpus_folder.mjs';
import { gridDir } from '../support/test_model.mjs';

const skip = needsShared('data/grid_s1');
const { loadAvhmm } = await importAvhmm();
const avhmm = await loadAvhmm();

const DATE_EPOCH = '1765584000';  // SOURCE_DATE_EPOCH of the CLI runs …
const DATE = '2025-12-13T00:00:00Z';  // … and the same date for wasm

let work, corpusDir, gridCorpus;

function cliTrain(name, flags) {
  const json = path.join(work, `${name}.json`);
  execFileSync(cliPath, ['train', corpusDir, '-o', json, '--quiet', '--kernel', 'portable', '--threads', '1', ...flags],
    { stdio: 'pipe', env: { ...process.env, SOURCE_DATE_EPOCH: DATE_EPOCH } });
  return { json: readFileSync(json, 'utf8'), blob: new Uint8Array(readFileSync(json.replace(/\.json$/, '.bin'))) };
}

/** |a − b| ≤ 1e-9 · max(1, |b|), the closeness the models must have. */
const close = (a, b) => Math.abs(a - b) <= 1e-9 * Math.max(1, Math.abs(b));

/** Two JSON values equal, numbers within `close`; returns the worst relative difference. */
function assertSameJson(a, b, at) {
  if (typeof b === 'number') {
    assert.equal(typeof a, 'number', at);
    assert.ok(close(a, b), `${at}: wasm ${a} vs CLI ${b}`);
    return Math.abs(a - b) / Math.max(1, Math.abs(b));
  }
  if (b === null || typeof b !== 'object') {
    assert.equal(a, b, at);
    return 0;
  }
  assert.equal(Array.isArray(a), Array.isArray(b), at);
  assert.deepEqual(Object.keys(a), Object.keys(b), at);
  return Math.max(0, ...Object.keys(b).map((k) => assertSameJson(a[k], b[k], `${at}.${k}`)));
}

// The same model: every number of the document and the blob within 1e-9 (relative), the
// rest equal. Not byte-identical: the wasm module's libm (musl) rounds cos, sin, exp and log
// differently from glibc's in the last bit for some arguments (sqrt agrees), which the MFCC
// and the Gaussians carry into every parameter at ~1e-15 relative.
function assertSameModel(wasm, cli, what) {
  const a = new Float64Array(wasm.blob.buffer, wasm.blob.byteOffset, wasm.blob.byteLength / 8);
  const b = new Float64Array(cli.blob.buffer, cli.blob.byteOffset, cli.blob.byteLength / 8);
  assert.equal(a.length, b.length, `${what}: blob sizes`);
  let worst = 0;
  for (let i = 0; i < a.length; i++) {
    assert.ok(close(a[i], b[i]), `${what}: blob value ${i}: wasm ${a[i]} vs CLI ${b[i]}`);
    worst = Math.max(worst, Math.abs(a[i] - b[i]) / Math.max(1, Math.abs(b[i])));
  }
  worst = Math.max(worst, assertSameJson(JSON.parse(wasm.json), JSON.parse(cli.json), what));
  const identical = wasm.json === cli.json && Buffer.from(wasm.blob).equals(Buffer.from(cli.blob));
  console.log(`${what}: ${a.length} blob values, worst relative difference ${worst.toExponential(2)}, ` +
    `files ${identical ? 'byte-identical' : 'not byte-identical'}`);
}

before(() => {
  if (skip) return;
  work = mkdtempSync(path.join(tmpdir(), 'avhmm-training-'));
  process.on('exit', () => rmSync(work, { recursive: true, force: true }));
  corpusDir = path.join(work, 'grid');
  execFileSync(cliPath, ['corpus', 'import', 'grid', gridDir, '-o', corpusDir, '--limit', '12'], { stdio: 'pipe' });
  gridCorpus = readCorpusFolder(corpusDir);
});

test('full covariance, the CLI defaults: wasm trains the model avhmm train does', { skip }, () => {
  const cli = cliTrain('full', ['--iterations', '3']);
  const stages = new Set();
  const wasm = avhmm.trainModel(gridCorpus, { iterations: 3, kernel: 'portable', date: DATE }, (p) => {
    stages.add(p.stage);
    assert.ok(p.done >= 0 && p.done <= p.total, `${p.stage} ${p.done}/${p.total}`);
  });
  assert.deepEqual([...stages], ['features', 'basis', 'baum-welch']);
  assert.equal(wasm.summary.iterations, JSON.parse(cli.json).provenance.iterations);
  assert.equal(wasm.summary.components, 2);
  assertSameModel(wasm, cli, 'full N=4 M=2');
  // What trainModel returns is a model file: it loads and drives the engine.
  const model = avhmm.loadModel(wasm.json, wasm.blob);
  model.dispose?.();
  const engine = avhmm.createLipSyncEngine(wasm, 16000);
  const frames = [...engine.push(gridCorpus.utterances[0].samples), ...engine.finish()];
  engine.dispose();
  assert.ok(frames.length > 50);
});

test('diagonal with context 3:1, c0, adaptation, warped copies, lag and smoothing: the same model', { skip }, () => {
  const flags = ['--covariance', 'diagonal', '--states', '5', '--mixtures', '2', '--context', '3:1', '--c0',
    '--adapt-seconds', '2', '--augment-warp', '0.9,1.1', '--streaming-lag', '0', '--smoothing', '1', '--seed', '3',
    '--iterations', '4', '--notice', 'test notice'];
  const cli = cliTrain('diagonal', flags);
  const wasm = avhmm.trainModel(gridCorpus, {
    covariance: 'diagonal', states: 5, mixtures: 2, context: '3:1', includeC0: true, adaptSeconds: 2,
    augmentWarp: [0.9, 1.1], streamingLag: 0, smoothing: 1, seed: 3, iterations: 4, notice: 'test notice',
    kernel: 'portable', date: DATE,
  });
  assertSameModel(wasm, cli, 'diagonal N=5 M=2');
});

// A tiny corpus built here (no ../shared): two 2-D marks, a tone whose loudness opens them.
function toyCorpus(utterances = 3, frames = 30) {
  const rate = 11025, fps = 30, n = Math.round(frames * rate / fps);
  return {
    name: 'toy',
    layout: { frameRateHz: fps, markNames: ['upper_lip_outer_mid', 'lower_lip_outer_mid'], markDim: 2 },
    utterances: Array.from({ length: utterances }, (_, u) => {
      const envelope = (t) => Math.sin(Math.PI * (2 + u) * t) ** 2;
      const samples = new Float32Array(n).map((_, i) => 0.2 * envelope(i / rate) * Math.sin(2 * Math.PI * (150 + 20 * u) * i / rate));
      const faces = new Float64Array(frames * 4);
      for (let t = 0; t < frames; t++) {
        const open = 10 * envelope(t / fps) + 0.1 * Math.sin(t + u);
        faces.set([0, 0.2 * Math.cos(t), -5 - 0.3 * open, 5 + open], 4 * t);
      }
      return { id: `toy${u}`, samples, sampleRateHz: rate, faces };
    }),
  };
}
const toyOptions = { states: 2, mixtures: 1, covariance: 'diagonal', context: 1, iterations: 3, kernel: 'portable' };

test('a toy corpus trains without ../shared', () => {
  const trained = avhmm.trainModel(toyCorpus(), toyOptions);
  assert.equal(typeof trained.json, 'string');
  assert.ok(trained.blob instanceof Uint8Array && trained.blob.length > 0);
  assert.match(JSON.parse(trained.json).provenance.date, /^\d{4}-\d\d-\d\dT\d\d:\d\d:\d\dZ$/);
  avhmm.loadModel(trained.json, trained.blob);
});

test('visualDeltas: a model with Δo_v is format version 2 and the engine still emits the K-dimensional track', () => {
  const trained = avhmm.trainModel(toyCorpus(), { ...toyOptions, visualDeltas: 1 });
  const doc = JSON.parse(trained.json);
  assert.equal(doc.format.version, 2);
  assert.equal(doc.hmm.visual_deltas, 1);
  assert.equal(doc.hmm.visual_dim, 2 * doc.visual.num_components);
  const info = avhmm.engineModelInfo(trained);
  assert.equal(info.visualDim, doc.visual.num_components);
  assert.equal(info.visualDeltas, 1);
  const { samples, sampleRateHz } = toyCorpus(1).utterances[0];
  const batch = avhmm.invertBatch(trained, samples, sampleRateHz);
  const engine = avhmm.createLipSyncEngine(trained, sampleRateHz);
  const live = [...engine.push(samples), ...engine.finish()];
  engine.dispose();
  assert.equal(live.length, batch.length);
  for (const frame of [...batch, ...live]) {
    assert.equal(frame.visual.length, info.visualDim);
    assert.ok(frame.visual.every(Number.isFinite));
  }
  // Without the option the file is the version-1 one it always was.
  assert.equal(JSON.parse(avhmm.trainModel(toyCorpus(), toyOptions).json).format.version, 1);
});

test('a progress callback returning false cancels, and says so', () => {
  for (const stopAt of ['features', 'basis', 'baum-welch']) {
    let after = 0, stopped = false;
    assert.throws(() => avhmm.trainModel(toyCorpus(), toyOptions, (p) => {
      if (stopped) after++;
      if (p.stage === stopAt && p.done === (stopAt === 'basis' ? 0 : 1)) stopped = true;
      return !stopped;
    }), { message: 'training cancelled' }, stopAt);
    assert.ok(stopped, stopAt);
    assert.equal(after, 0, `${stopAt}: no progress after the cancel`);
  }
  // A callback that throws cancels too, and its error comes back as it was.
  assert.throws(() => avhmm.trainModel(toyCorpus(), toyOptions, () => { throw new RangeError('from the page'); }),
    { name: 'RangeError', message: 'from the page' });
});

test('bad input throws naming the utterance and field', () => {
  const bad = (edit, options = toyOptions) => {
    const corpus = toyCorpus();
    edit(corpus);
    return () => avhmm.trainModel(corpus, options);
  };
  assert.throws(bad((c) => { c.utterances[1].faces = new Float64Array(30 * 5); }),
    { message: 'utterance toy1: faces has 150 values, not a multiple of P·dim = 4' });
  assert.throws(bad((c) => { c.utterances[1].faces = new Float64Array(30 * 6); c.utterances[1].frames = 30; }),
    { message: 'utterance toy1: faces has 6 columns, expected P·dim = 2·2 = 4' });
  assert.throws(bad((c) => { c.utterances[2].samples[100] = NaN; }),
    { message: 'utterance toy2: samples[100] is not finite' });
  assert.throws(bad((c) => { c.utterances[0].faces = c.utterances[0].faces.subarray(0, 4); }),
    { message: 'utterance toy0: faces has 1 frames, expected at least 2' });
  assert.throws(bad((c) => { c.utterances[0].samples = Array.from(c.utterances[0].samples); }),
    { message: 'utterance toy0: samples must be a Float32Array' });
  assert.throws(bad((c) => { delete c.utterances[2].faces; }),
    { message: /^utterance toy2: faces is missing/ });
  assert.throws(bad((c) => { c.layout.headMotion = 'wobble'; }),
    { message: 'corpus.layout.headMotion is "wobble", expected none, translation, rigid or similarity' });
  assert.throws(bad(() => {}, { ...toyOptions, statse: 3 }), { message: 'trainModel: unknown option statse' });
  assert.throws(bad(() => {}, { ...toyOptions, states: 0 }), { message: 'training options: states 0, expected at least 1' });
  assert.throws(bad(() => {}, { ...toyOptions, context: 2.5 }), { message: /^trainModel: option context: / });
  assert.throws(bad(() => {}, { ...toyOptions, covariance: 'spherical' }),
    { message: "trainModel: option covariance: unknown covariance 'spherical', expected full or diagonal" });
});

// lipOpeningScore (the training panel's held-out figure) is `avhmm eval --opening`'s measure:
// a model trained on the GRID corpus, scored on the same corpus both ways, gives the same r.
test('lipOpeningScore gives the r of avhmm eval --opening', { skip }, () => {
  const cli = cliTrain('opening', ['--iterations', '3']);
  const json = path.join(work, 'opening.json');
  const expected = JSON.parse(execFileSync(cliPath, ['eval', json, corpusDir, '--opening', '--json']).toString());
  const score = avhmm.lipOpeningScore(cli, gridCorpus);
  assert.equal(score.scored, expected.scored);
  assert.ok(Math.abs(score.meanR - expected.opening_r) < 1e-6, `wasm r ${score.meanR} vs CLI ${expected.opening_r}`);
  score.utterances.forEach((u, i) => {
    const e = expected.utterances[i];
    assert.equal(u.id, e.id);
    if (e.opening_r === null) assert.ok(Number.isNaN(u.r), u.id);
    else assert.ok(Math.abs(u.r - e.opening_r) < 1e-6, `${u.id}: wasm r ${u.r} vs CLI ${e.opening_r}`);
  });
});

test('lipOpeningScore scores a toy model, and refuses marks at another rate than the model', () => {
  const trained = avhmm.trainModel(toyCorpus(), toyOptions);
  const score = avhmm.lipOpeningScore(trained, toyCorpus(2));
  assert.equal(score.utterances.length, 2);
  assert.ok(score.scored >= 1 && score.meanR >= -1 && score.meanR <= 1, JSON.stringify(score));
  const other = toyCorpus(2);
  other.layout.frameRateHz = 25;
  assert.throws(() => avhmm.lipOpeningScore(trained, other), { message: /^lipOpeningScore: corpus.layout.frameRateHz is 25/ });
});
