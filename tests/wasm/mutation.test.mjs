// Bounded random mutation of the wasm entry points and the glTF avatar loader (issue 31, item
// 5's Node part): valid inputs (the shipped live model, front-end and engine options, a GLB
// made by the project's writer) mutated by a seeded PRNG for a fixed number of cases each. Every
// case must either succeed or throw an Error with a message; a wasm trap (RuntimeError, an
// abort) or anything else thrown is a crash. Deterministic: the same cases every run (the seed
// and the case number are in each failure), bounded by count, never by time.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import path from 'node:path';

import { importAvhmm, root } from '../support/paths.mjs';
import { writeGlb } from '../../tools/face/glb_writer.mjs';

const { loadAvhmm } = await importAvhmm();
const avhmm = await loadAvhmm();

/** mulberry32: a small seeded PRNG, uniform in [0, 1). */
function prng(seed) {
  let a = seed >>> 0;
  return () => {
    a = (a + 0x6d2b79f5) >>> 0;
    let t = a;
    t = Math.imul(t ^ (t >>> 15), t | 1);
    t ^= t + Math.imul(t ^ (t >>> 7), t | 61);
    return ((t ^ (t >>> 14)) >>> 0) / 4294967296;
  };
}
const pick = (random, list) => list[Math.floor(random() * list.length)];
const intBelow = (random, n) => Math.floor(random() * n);

// Values a mutation puts where a valid one was: wrong types, edges, huge and negative sizes.
const ODD_VALUES = [0, -1, 1, 2, 3, 0.5, -0.5, 1e-300, 1e300, -1e300, 2 ** 31, 2 ** 53, -(2 ** 31), 4294967296, 65536,
  '', 'x', '1', null, true, false, [], [1], [1, 2, 3], {}, { a: 1 }];

/**
 * Runs `run()` for one case: it may return, or throw an Error with a message; a wasm trap
 * (WebAssembly.RuntimeError, Emscripten's "Aborted(…)") or a non-Error is a crash.
 */
function expectRefusalOrSuccess(run, where, messages) {
  try {
    run();
    return 'ok';
  } catch (error) {
    assert.ok(!(error instanceof WebAssembly.RuntimeError), `${where}: a wasm trap: ${error?.message}`);
    assert.ok(error instanceof Error, `${where}: threw a ${typeof error} (${String(error)}), not an Error`);
    assert.ok(typeof error.message === 'string' && error.message.trim().length > 0, `${where}: an Error without a message`);
    assert.doesNotMatch(error.message, /^Aborted\(|unreachable|memory access out of bounds/, `${where}: a crash reported as an Error`);
    messages?.push(error.message);
    return 'refused';
  }
}

/** Every leaf of a JSON document: [[path…], value]. */
function leaves(value, at = [], out = []) {
  if (value !== null && typeof value === 'object') {
    for (const key of Object.keys(value)) leaves(value[key], [...at, key], out);
    if (!Object.keys(value).length) out.push([at, value]);
  } else {
    out.push([at, value]);
  }
  return out;
}

function setAt(doc, at, value) {
  let o = doc;
  for (const key of at.slice(0, -1)) o = o[key];
  if (value === undefined) {
    if (Array.isArray(o)) o.splice(Number(at.at(-1)), 1);
    else delete o[at.at(-1)];
  } else {
    o[at.at(-1)] = value;
  }
}

const live = {
  json: readFileSync(path.join(root, 'models/live.json'), 'utf8'),
  blob: new Uint8Array(readFileSync(path.join(root, 'models/live.bin'))),
};

/** One mutation of the model pair: the JSON's text or structure, or the blob's bytes. */
function mutateModel(random) {
  const kind = intBelow(random, 6);
  let json = live.json, blob = live.blob;
  if (kind === 0) {  // the document cut short
    json = json.slice(0, intBelow(random, json.length));
  } else if (kind === 1) {  // a few characters replaced
    const chars = [...json];
    for (let n = 1 + intBelow(random, 4); n > 0; n--) chars[intBelow(random, chars.length)] = pick(random, ['{', '}', '[', ']', ',', ':', '"', '0', '9', '-', 'e', ' ', 'x']);
    json = chars.join('');
  } else if (kind === 2 || kind === 3) {  // one or two fields given odd values, or removed
    const doc = JSON.parse(json);
    for (let n = kind === 2 ? 1 : 2; n > 0; n--) {
      const all = leaves(doc);
      const [at] = pick(random, all);
      if (!at.length) continue;
      setAt(doc, at, random() < 0.2 ? undefined : pick(random, ODD_VALUES));
    }
    json = JSON.stringify(doc);
  } else if (kind === 4) {  // the blob cut short or lengthened
    blob = random() < 0.5 ? blob.slice(0, intBelow(random, blob.length)) : Uint8Array.from([...blob.subarray(0, 64), ...blob]);
  } else {  // doubles in the blob made NaN, infinite, huge, negative or zero
    blob = blob.slice();
    const view = new DataView(blob.buffer);
    for (let n = 1 + intBelow(random, 8); n > 0; n--) {
      view.setFloat64(8 * intBelow(random, blob.length / 8), pick(random, [NaN, Infinity, -Infinity, 1e300, -1e300, -1, 0, 1e-320]), true);
    }
  }
  return { json, blob };
}

/** A short voiced signal (mono ±1). */
function buzz(seconds, rate) {
  return Float32Array.from({ length: Math.round(seconds * rate) }, (_, i) => 0.2 * Math.sin((2 * Math.PI * 140 * i) / rate) * Math.sin((2 * Math.PI * 2 * i) / rate));
}

test('the model loader and the engine on 400 mutated model pairs: each loads or is refused with a message, none crashes', () => {
  const random = prng(31);
  const counts = { ok: 0, refused: 0, engines: 0 };
  for (let c = 0; c < 400; c++) {
    const model = mutateModel(random);
    const where = `model case ${c} (seed 31)`;
    let info = null;
    counts[expectRefusalOrSuccess(() => { info = avhmm.engineModelInfo(model); }, `${where}: engineModelInfo`)]++;
    expectRefusalOrSuccess(() => avhmm.loadModel(model.json, model.blob).dispose?.(), `${where}: loadModel`);
    if (!info) continue;
    // Accepted: the engine must run on it (or refuse it) without a crash.
    counts.engines++;
    expectRefusalOrSuccess(() => {
      const engine = avhmm.createLipSyncEngine(model, 16000);
      try {
        engine.push(buzz(0.3, 16000));
        engine.finish();
      } finally {
        engine.dispose();
      }
    }, `${where}: the engine`);
  }
  console.log(`# models: ${counts.ok} loaded, ${counts.refused} refused; ${counts.engines} run through the engine`);
  assert.ok(counts.refused > 50 && counts.ok > 20, `the mutations should both break and spare the model: ${JSON.stringify(counts)}`);
});

test('createFrontEnd and createLipSyncEngine on 400 mutated options, rates and samples: a result or an Error with a message', () => {
  const random = prng(3131);
  const frontEndSeed = { sampleRateHz: 16000, frameRateHz: 25, windowLengthS: 0.04, numMelBins: 24, lowFreqHz: 0, highFreqHz: 5512.5,
    numCeps: 11, lifter: 0, preemphasis: 0.97, context: 5, dither: 0, ditherSeed: 1, usePower: true, windowType: 'hamming' };
  const keys = [...Object.keys(frontEndSeed), 'fftLength', 'energyFloor', 'inputScale', 'referenceSampleRateHz', 'sampleRate', 'nonsense'];
  const rates = [16000, 8000, 11025, 22050, 44100, 48000, 96000, 0, -1, 1, 100, 1e9, NaN, Infinity];
  const counts = { ok: 0, refused: 0 };
  const messages = [];
  for (let c = 0; c < 400; c++) {
    const where = `options case ${c} (seed 3131)`;
    const options = { ...frontEndSeed };
    for (let n = 1 + intBelow(random, 3); n > 0; n--) {
      const key = pick(random, keys), r = random();
      if (r < 0.15) delete options[key];
      else if (r < 0.55 && typeof frontEndSeed[key] === 'number') {  // a plausible value: the valid one scaled by 0.5–2
        const scaled = frontEndSeed[key] * 2 ** (2 * random() - 1);
        options[key] = Number.isInteger(frontEndSeed[key]) ? Math.round(scaled) : scaled;
      } else options[key] = pick(random, [...ODD_VALUES, NaN, Infinity, -Infinity, 'hann', 'povey']);
    }
    counts[expectRefusalOrSuccess(() => {
      const fe = avhmm.createFrontEnd(options);
      try {
        fe.push(buzz(1, typeof options.sampleRateHz === 'number' && options.sampleRateHz > 0 && options.sampleRateHz < 2e5 ? options.sampleRateHz : 16000));
        fe.finish();
        fe.frames();
      } finally {
        fe.dispose();
      }
    }, `${where}: createFrontEnd ${JSON.stringify(options)}`, messages)]++;
    // The engine: its options, its input rate, and samples with NaN, infinities or out of range.
    const engineOptions = {};
    for (const key of ['lag', 'history', 'iterations']) if (random() < 0.3) engineOptions[key] = pick(random, [...ODD_VALUES, NaN]);
    const rate = pick(random, rates);
    const samples = buzz(0.5, 16000);
    if (random() < 0.3) samples[intBelow(random, samples.length)] = pick(random, [NaN, Infinity, -Infinity, 1e30, -2]);
    counts[expectRefusalOrSuccess(() => {
      const engine = avhmm.createLipSyncEngine(live, rate, engineOptions);
      try {
        engine.push(samples);
        engine.finish();
      } finally {
        engine.dispose();
      }
    }, `${where}: createLipSyncEngine rate ${rate} ${JSON.stringify(engineOptions)}`, messages)]++;
  }
  console.log(`# options: ${counts.ok} ran, ${counts.refused} refused`);
  assert.ok(counts.refused > 50 && counts.ok > 30, `the mutations should both break and spare the options: ${JSON.stringify(counts)}`);
});

test('the glTF avatar loader on 300 mutated GLBs: each loads or is refused with a message, none hangs or crashes', async () => {
  // The page's loader without its renderer: the GLB check, three.js's GLTFLoader and the
  // morph-name matching (web/avatar/GltfAvatar.js), run in Node.
  const { GltfAvatar } = await import('../../web/avatar/GltfAvatar.js');
  class LoaderOnly extends GltfAvatar {
    buildScene() {}
    renderNow() {}
  }
  const positions = Float32Array.from([-1, -1, 0, 1, -1, 0, 1, 1, 0, -1, 1, 0].map((v) => v * 0.1));
  const normals = Float32Array.from([0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1]);
  const targets = ['jawOpen', 'mouthClose', 'viseme_aa'].map((name, i) => {
    const delta = new Float32Array(12);
    delta[3 * i + 1] = 0.02;
    return { name, positions: delta };
  });
  const valid = new Uint8Array(writeGlb({ meshes: [{ name: 'quad', primitives: [{ positions, normals, indices: Uint32Array.from([0, 1, 2, 0, 2, 3]), targets }] }] }));
  const good = await new LoaderOnly(null, { data: valid.slice().buffer, name: 'valid.glb' }).ready;
  assert.deepEqual(good.report.arkit.found.sort(), ['jawOpen', 'mouthClose']);

  // The JSON chunk starts at byte 20 (12-byte header, 8-byte chunk header).
  const jsonLength = new DataView(valid.buffer).getUint32(12, true);
  const random = prng(313131);
  const counts = { ok: 0, refused: 0 };
  for (let c = 0; c < 300; c++) {
    const bytes = valid.slice();
    const kind = intBelow(random, 4);
    let data = bytes;
    if (kind === 0) data = bytes.slice(0, intBelow(random, bytes.length));  // cut short
    else if (kind === 1) {  // header or chunk-header fields changed
      const view = new DataView(bytes.buffer);
      view.setUint32(pick(random, [4, 8, 12, 16, 20 + jsonLength, 24 + jsonLength]), pick(random, [0, 1, 2, 3, 0x7fffffff, 0xffffffff, bytes.length + 4, 0x4e4f534a, 0x004e4942]), true);
    } else if (kind === 2) {  // characters of the JSON chunk replaced (numbers, brackets, names)
      for (let n = 1 + intBelow(random, 3); n > 0; n--) bytes[20 + intBelow(random, jsonLength)] = pick(random, [...'{}[],:"019-e x'].map((ch) => ch.charCodeAt(0)));
    } else {  // bytes of the binary chunk flipped
      for (let n = 1 + intBelow(random, 8); n > 0; n--) bytes[28 + jsonLength + intBelow(random, bytes.length - 28 - jsonLength)] ^= 1 << intBelow(random, 8);
    }
    const where = `GLB case ${c} (seed 313131, mutation ${kind})`;
    try {
      await new LoaderOnly(null, { data: data.buffer.slice(data.byteOffset, data.byteOffset + data.byteLength), name: 'mutated.glb' }).ready;
      counts.ok++;
    } catch (error) {
      assert.ok(error instanceof Error, `${where}: threw a ${typeof error} (${String(error)}), not an Error`);
      assert.ok(error.message.trim().length > 0, `${where}: an Error without a message`);
      assert.match(error.message, /mutated\.glb/, `${where}: the message does not name the file: ${error.message}`);
      counts.refused++;
    }
  }
  console.log(`# GLBs: ${counts.ok} loaded, ${counts.refused} refused`);
  assert.ok(counts.refused > 50 && counts.ok > 20, `the mutations should both break and spare the GLB: ${JSON.stringify(counts)}`);
});
