// FAPs → ARKit blendshapes and Oculus visemes in wasm: the batch frames' weights equal the
// native CLI's `avhmm invert --blendshapes/--visemes` on the same GRID WAV and shipped model
// within 1e-9 (the CSV prints 9 significant digits), the names are the CSV's columns, the
// frames' weights are fapsToBlendshapes/fapsToVisemes of the frames' own FAPs, the live
// engine's frames carry them too, and bad FAPs throw naming the FAP.
import { test, before } from 'node:test';
import assert from 'node:assert/strict';
import { spawnSync } from 'node:child_process';
import { mkdtempSync, readFileSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import path from 'node:path';

import { cliPath, importAvhmm, needsShared, root } from '../support/paths.mjs';
import { gridWav, readWav16 } from '../support/test_model.mjs';

const skip = needsShared('data/grid_s1');
const { loadAvhmm } = await importAvhmm();
const avhmm = await loadAvhmm();
const modelJson = path.join(root, 'models/default.json');
const model = { json: readFileSync(modelJson, 'utf8'), blob: new Uint8Array(readFileSync(path.join(root, 'models/default.bin'))) };

let work;
before(() => {
  work = mkdtempSync(path.join(tmpdir(), 'avhmm-blendshapes-'));
  process.on('exit', () => rmSync(work, { recursive: true, force: true }));
});

function readCsv(file) {
  const lines = readFileSync(file, 'utf8').trim().split('\n');
  return { header: lines[0].split(','), rows: lines.slice(1).map((line) => line.split(',').map(Number)) };
}

test('names: 52 ARKit blendshapes and 15 visemes, without duplicates', () => {
  const names = avhmm.blendshapeNames();
  assert.equal(names.length, 52);
  assert.equal(new Set(names).size, 52);
  assert.equal(names[0], 'eyeBlinkLeft');
  assert.equal(names[17], 'jawOpen');
  assert.equal(names[51], 'tongueOut');
  assert.deepEqual([...avhmm.visemeNames()], ['sil', 'PP', 'FF', 'TH', 'DD', 'kk', 'CH', 'SS', 'nn', 'RR', 'aa', 'E', 'ih', 'oh', 'ou']);
});

test('fapsToBlendshapes / fapsToVisemes on hand-made FAPs', () => {
  const neutral = avhmm.fapsToBlendshapes({});
  assert.deepEqual(Object.keys(neutral), [...avhmm.blendshapeNames()]);
  assert.ok(Object.values(neutral).every((w) => w === 0));
  // open_jaw 150 FAPU over the 300 FAPU saturation (docs/blendshapes.md); string keys too.
  assert.equal(avhmm.fapsToBlendshapes({ 3: 150 }).jawOpen, 0.5);
  assert.equal(avhmm.fapsToBlendshapes({ '3': 600 }).jawOpen, 1);
  // FAP 1/2 entries of parsed .fap frames are arrays: ignored.
  assert.equal(avhmm.fapsToBlendshapes({ 1: [1, 2, 0, 0], 3: 75 }).jawOpen, 0.25);
  const visemes = avhmm.fapsToVisemes({ 3: 390 });
  const sum = Object.values(visemes).reduce((a, b) => a + b, 0);
  assert.ok(Math.abs(sum - 1) < 1e-12, `visemes sum to ${sum}`);
  assert.equal(Object.entries(visemes).sort((a, b) => b[1] - a[1])[0][0], 'aa');
  assert.throws(() => avhmm.fapsToBlendshapes({ 3: NaN }), /fapsToBlendshapes: FAP 3 is nan, expected a finite number/);
  assert.throws(() => avhmm.fapsToVisemes(null), /fapsToVisemes: expected the FAPs as an object/);
});

test('batch frames equal avhmm invert --blendshapes / --visemes within 1e-9', { skip }, (t) => {
  const bsCsv = path.join(work, 'bs.csv'), visCsv = path.join(work, 'vis.csv');
  const run = spawnSync(cliPath, ['invert', modelJson, gridWav(), '-o', path.join(work, 'v.csv'),
    '--blendshapes', bsCsv, '--visemes', visCsv], { encoding: 'utf8' });
  assert.equal(run.status, 0, run.stderr);
  const bs = readCsv(bsCsv), vis = readCsv(visCsv);
  assert.deepEqual(bs.header, ['t_s', ...avhmm.blendshapeNames()]);
  assert.deepEqual(vis.header, ['t_s', ...avhmm.visemeNames()]);

  const audio = readWav16(gridWav());
  const frames = avhmm.invertBatch(model, audio.samples, audio.sampleRateHz);
  assert.equal(frames.length, bs.rows.length);
  assert.equal(frames.length, vis.rows.length);
  let largest = 0;
  frames.forEach((frame, t) => {
    assert.ok(Math.abs(frame.time - bs.rows[t][0]) < 1e-9);
    bs.header.slice(1).forEach((name, j) => {
      const d = Math.abs(frame.blendshapes[name] - bs.rows[t][j + 1]);
      largest = Math.max(largest, d);
      assert.ok(d <= 1e-9, `frame ${t} ${name}: wasm ${frame.blendshapes[name]} vs CLI ${bs.rows[t][j + 1]}`);
    });
    vis.header.slice(1).forEach((name, j) => {
      assert.ok(Math.abs(frame.visemes[name] - vis.rows[t][j + 1]) <= 1e-9, `frame ${t} ${name}`);
    });
    // The frames' weights are the core's mapping of the frames' own FAPs, to the bit.
    assert.deepEqual(frame.blendshapes, avhmm.fapsToBlendshapes(frame.faps));
    assert.deepEqual(frame.visemes, avhmm.fapsToVisemes(frame.faps));
  });
  // The utterance opens and closes the jaw.
  const jaw = frames.map((f) => f.blendshapes.jawOpen);
  assert.ok(Math.min(...jaw) < 0.05 && Math.max(...jaw) > 0.4, `jawOpen ${Math.min(...jaw)}..${Math.max(...jaw)}`);
  t.diagnostic(`largest |wasm − CLI| ${largest}`);
});

test('live engine frames carry blendshapes and visemes of their FAPs', { skip }, () => {
  const audio = readWav16(gridWav());
  const engine = avhmm.createLipSyncEngine(model, audio.sampleRateHz);
  const frames = [];
  for (let i = 0; i < audio.samples.length; i += 128) frames.push(...engine.push(audio.samples.subarray(i, i + 128)));
  frames.push(...engine.finish());
  engine.dispose();
  assert.ok(frames.length > 50);
  for (const frame of frames) {
    assert.deepEqual(Object.keys(frame.blendshapes), [...avhmm.blendshapeNames()]);
    assert.ok(Object.values(frame.blendshapes).every((w) => w >= 0 && w <= 1));
    assert.deepEqual(frame.blendshapes, avhmm.fapsToBlendshapes(frame.faps));
    const sum = Object.values(frame.visemes).reduce((a, b) => a + b, 0);
    assert.ok(Math.abs(sum - 1) < 1e-12);
  }
});
