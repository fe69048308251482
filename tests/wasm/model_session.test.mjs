// The model crosses into wasm once: a microphone-style session — load the model, read its
// info, make engines (the probe web/engine.js makes for the latency, the one at the input
// rate, a warm-up one), push audio, invert a whole signal, score held-out marks — parses the
// model file exactly once, counted by the module itself (raw.modelParseCount(), incremented
// by every ModelHandle, the only place wasm/ calls the core's load_model). The handle's
// results equal those of a file pair parsed for the call, and engines outlive the handle.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import { register } from 'node:module';
import path from 'node:path';
import { pathToFileURL } from 'node:url';

import { importAvhmm, root, wasmDir } from '../support/paths.mjs';

const { loadAvhmm } = await importAvhmm();
const avhmm = await loadAvhmm();

const liveJson = path.join(root, 'models/live.json');
const pair = () => ({ json: readFileSync(liveJson, 'utf8'), blob: new Uint8Array(readFileSync(liveJson.replace(/\.json$/, '.bin'))) });

/** A voiced buzz with syllable-rate amplitude, `seconds` long at `rate`. */
function voice(seconds, rate) {
  return Float32Array.from({ length: Math.round(seconds * rate) }, (_, i) => {
    const t = i / rate;
    return 0.1 * Math.sin(2 * Math.PI * 3 * t) ** 2 * (Math.sin(2 * Math.PI * 120 * t) + 0.5 * Math.sin(2 * Math.PI * 840 * t));
  });
}

/** Held-out utterances with tracked lip marks at the live model's 25 fps (lipOpeningScore's corpus). */
function heldOut(rate) {
  const fps = 25, frames = 50;
  return {
    name: 'held-out',
    layout: { frameRateHz: fps, markNames: ['upper_lip_outer_mid', 'lower_lip_outer_mid'], markDim: 2 },
    utterances: [0, 1].map((u) => {
      const samples = voice(frames / fps, rate);
      const faces = new Float64Array(frames * 4);
      for (let t = 0; t < frames; t++) {
        const open = 10 * Math.sin(Math.PI * 3 * (t / fps)) ** 2 + 0.1 * Math.sin(t + u);
        faces.set([0, 0.2 * Math.cos(t), -5 - 0.3 * open, 5 + open], 4 * t);
      }
      return { id: `u${u}`, samples, sampleRateHz: rate, faces };
    }),
  };
}

const parses = (module) => module.raw.modelParseCount();

test('a session through the wasm wrapper parses its model once', () => {
  const before = parses(avhmm);
  const { json, blob } = pair();
  const model = avhmm.loadModel(json, blob);
  assert.equal(model.info.frameRateHz, 25);
  assert.equal(avhmm.engineModelInfo(model), model.info);
  const probe = avhmm.createLipSyncEngine(model, 48000);
  probe.dispose();
  const engine = avhmm.createLipSyncEngine(model, 16000, { lag: 2 });
  const samples = voice(2, 16000);
  const live = [...engine.push(samples.subarray(0, 8000)), ...engine.push(samples.subarray(8000)), ...engine.finish()];
  engine.dispose();
  const batch = avhmm.invertBatch(model, samples, 16000);
  const score = avhmm.lipOpeningScore(model, heldOut(16000));
  assert.equal(parses(avhmm) - before, 1, 'one parse for load, info, three engines, invertBatch and lipOpeningScore');
  assert.equal(live.length, 50);
  assert.equal(batch.length, 50);
  assert.equal(score.utterances.length, 2);

  // The counter counts: a file pair is parsed for each call that takes one …
  const counted = parses(avhmm);
  const fromPair = avhmm.invertBatch(pair(), samples, 16000);
  const scoreFromPair = avhmm.lipOpeningScore(pair(), heldOut(16000));
  assert.equal(parses(avhmm) - counted, 2);
  // … and gives what the handle gives.
  assert.deepEqual(fromPair, batch);
  assert.deepEqual(scoreFromPair, score);
  model.dispose();
});

test('an engine keeps working after its model is disposed; a disposed model is refused', () => {
  const { json, blob } = pair();
  const model = avhmm.loadModel(json, blob);
  const samples = voice(1, 16000);
  const expected = avhmm.invertBatch(model, samples, 16000);
  const engine = avhmm.createLipSyncEngine(model, 16000, { lag: 100 });  // L ≥ T: the batch result
  model.dispose();
  const frames = [...engine.push(samples), ...engine.finish()];
  engine.dispose();
  assert.equal(frames.length, expected.length);
  frames.forEach((f, t) => f.visual.forEach((v, k) => assert.ok(Math.abs(v - expected[t].visual[k]) <= 1e-9, `frame ${t}`)));
  assert.throws(() => avhmm.createLipSyncEngine(model, 16000), { message: 'model: disposed' });
});

// web/engine.js imports './wasm/avhmm.mjs', which the server maps to the built module: here a
// resolve hook does the same, so the page's engine API runs under Node on this build.
register(`data:text/javascript,${encodeURIComponent(`
export async function resolve(specifier, context, next) {
  if (specifier === './wasm/avhmm.mjs' && context.parentURL?.endsWith('/web/engine.js'))
    return next(${JSON.stringify(pathToFileURL(path.join(wasmDir, 'avhmm.mjs')).href)}, context);
  return next(specifier, context);
}`)}`);

test('a microphone session through web/engine.js parses its model once', async () => {
  const { loadModel, createEngine, getAvhmm } = await import(pathToFileURL(path.join(root, 'web/engine.js')).href);
  const module = await getAvhmm();
  const before = parses(module);
  const model = await loadModel(liveJson);
  assert.equal(model.info.visualDim, 2);
  const engine = await createEngine({ model });  // makes a probe engine for latencySeconds
  assert.equal(Math.round(1000 * engine.latencySeconds), Math.round(model.info.latencyMs));
  engine.warmUp(48000, 0.5);                      // a throwaway engine
  const samples = voice(1, 48000);
  const frames = [];
  for (let i = 0; i < samples.length; i += 4800) {  // the worker's zero-copy path
    const n = Math.min(4800, samples.length - i);
    engine.inputBuffer(n, 48000).set(samples.subarray(i, i + n));
    frames.push(...engine.pushInput(n, 48000));
  }
  frames.push(...engine.finish());
  frames.push(...engine.push(voice(0.5, 16000), 16000), ...engine.finish());  // another rate: another engine
  const batch = engine.invertOffline(samples, 48000);
  const second = await createEngine({ model });   // a second engine of the same loaded model
  second.dispose();
  engine.dispose();
  assert.equal(parses(module) - before, 1, 'one parse for loadModel, two createEngine, warmUp, two rates and invertOffline');
  assert.equal(frames.length, 25 + 13);
  assert.equal(batch.length, 25);
  // A structured clone (what a worker receives) has no wasm model: it is parsed there, once.
  const clone = structuredClone(model);
  const cloned = await createEngine({ model: clone });
  cloned.invertOffline(samples, 48000);
  cloned.dispose();
  assert.equal(parses(module) - before, 2);
});
