// The model file in wasm: avhmm.loadModel(json, blob) runs the core's loader, so a model
// written here from models/FORMAT.md alone loads, its info is `avhmm info --json` on the same
// files in camelCase, and damaged files throw the loader's message naming the field.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import { existsSync, mkdtempSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import path from 'node:path';

import { cliPath, importAvhmm } from '../support/paths.mjs';

const { loadAvhmm } = await importAvhmm();
const avhmm = await loadAvhmm();

/**
 * A small valid model, written from the spec: N = 2 states, M = 1, diagonal, 2 cepstra,
 * tc = 0, K = 1 over one 2-D mark. Returns {doc, blob: Uint8Array}.
 */
function specModel() {
  const values = [];
  const accessor = (array, shape) => {
    const a = { offset: 8 * values.length, byte_length: 8 * array.length, shape };
    values.push(...array);
    return a;
  };
  const doc = {
    format: { name: 'avhmm-model', version: 1 },
    frontend: {
      mfcc: {
        sample_rate_hz: 11025, frame_rate_hz: 30, window_length_s: 0, window_type: 'hamming', fft_length: 0,
        preemphasis: 0.97, num_mel_bins: 26, low_freq_hz: 0, high_freq_hz: 5512.5, num_ceps: 2, include_c0: false,
        lifter: 0, use_power: false, energy_floor: 1, input_scale: 32768, reference_sample_rate_hz: 11025,
        dither: 0, dither_seed: 0,
      },
      context: 0, cepstra: 2, audio_dim: 2,
    },
    visual: {
      mark_names: ['chin'], mark_dim: 2, face_size: 2, num_components: 1,
      neutral: accessor([0, -60], [2]),
      components: accessor([0.5, 2], [2, 1]),
      head: { motion: 'none', marks: [], positions: accessor([], [0, 2]) },
    },
    hmm: {
      states: 2, mixtures: 1, covariance: 'diagonal', dim: 3, audio_dim: 2, visual_dim: 1,
      initial: accessor([0.25, 0.75], [2]),
      transition: accessor([0.9, 0.1, 0.2, 0.8], [2, 2]),
      weights: accessor([1, 1], [2, 1]),
      means: accessor([0, 1, -1, 2, 0.5, 1], [2, 3]),
      covariances: accessor([1, 2, 0.5, 0.25, 1, 4], [2, 3]),
    },
    provenance: {
      corpus: 'tests/wasm/model.test.mjs', seed: 3, iterations: 0, final_log_likelihood: -1.5,
      tool_version: 'hand-written', date: '2026-12-12T23:50:00Z',
    },
  };
  const blob = new Uint8Array(new Float64Array(values).buffer);  // little-endian on every wasm host
  doc.blob = { byte_length: blob.length, dtype: '<f8' };
  return { doc, blob };
}

test('a model written from the spec loads, with its info', () => {
  const { doc, blob } = specModel();
  const model = avhmm.loadModel(JSON.stringify(doc), blob.buffer);
  const info = model.info;
  assert.equal(info.numStates, 2);
  assert.equal(info.numMixtures, 1);
  assert.equal(info.covariance, 'diagonal');
  assert.equal(info.context, 0);
  assert.equal(info.audioDim, 2);
  assert.equal(info.visualDim, 1);
  assert.equal(info.frameRateHz, 30);
  assert.equal(info.mfcc.highFreqHz, 5512.5);
  assert.equal(info.mfcc.windowLengthS, 0);
  assert.equal(info.mfcc.includeC0, false);
  assert.equal(info.normalization, 'none');
  assert.deepEqual(info.basis, { marks: 1, markDim: 2, components: 1, headMotion: 'none', markNames: ['chin'] });
  assert.equal(info.fapMapping, null);
  assert.equal(info.hasFaps, false);
  const p = doc.provenance;
  assert.deepEqual(info.provenance, { corpus: p.corpus, seed: p.seed, iterations: p.iterations,
    finalLogLikelihood: p.final_log_likelihood, toolVersion: p.tool_version, date: p.date });
  assert.equal(info.corpus, p.corpus);
  assert.equal(info.toolVersion, p.tool_version);
  assert.equal(info.date, p.date);
  model.dispose();
});

/** A JSON value with every object key in camelCase ("audio_dim" → "audioDim"). */
function camelCased(value) {
  if (Array.isArray(value)) return value.map(camelCased);
  if (value === null || typeof value !== 'object') return value;
  return Object.fromEntries(Object.entries(value).map(([k, v]) => [k.replace(/_(.)/g, (_, c) => c.toUpperCase()), camelCased(v)]));
}

test('info is avhmm info --json in camelCase, with the engine\'s figures beside it', { skip: existsSync(cliPath) ? false : 'native CLI not built' }, () => {
  const { doc, blob } = specModel();
  const dir = mkdtempSync(path.join(tmpdir(), 'avhmm-model-'));
  try {
    writeFileSync(path.join(dir, 'm.json'), JSON.stringify(doc));
    writeFileSync(path.join(dir, 'm.bin'), blob);
    const native = JSON.parse(execFileSync(cliPath, ['info', '--json', path.join(dir, 'm.json')], { encoding: 'utf8' }));
    const text = execFileSync(cliPath, ['info', path.join(dir, 'm.json')], { encoding: 'utf8' });
    const model = avhmm.loadModel(JSON.stringify(doc), blob);
    const { numStates, numMixtures, visualDim, latencyMs, frameRateHz, hasFaps, corpus, toolVersion, date, ...rest } = model.info;
    const { states, mixtures, visual_dim: hmmVisualDim, ...shared } = native;
    assert.deepEqual(rest, camelCased(shared));
    assert.equal(numStates, states);
    assert.equal(numMixtures, mixtures);
    assert.equal(visualDim * (1 + native.visual_deltas), hmmVisualDim);
    assert.equal(frameRateHz, native.mfcc.frame_rate_hz);
    assert.equal(hasFaps, native.fap_mapping !== null);
    assert.deepEqual([corpus, toolVersion, date], [native.provenance.corpus, native.provenance.tool_version, native.provenance.date]);
    // The CLI's text prints the engine's latency at the model's lag in whole ms.
    const printed = Number(text.match(/latency (\d+) ms/)[1]);
    assert.equal(Math.round(latencyMs), printed);
    model.dispose();
  } finally {
    rmSync(dir, { recursive: true, force: true });
  }
});

test('damaged models throw the loader message naming the field', () => {
  const { doc, blob } = specModel();
  const load = (d, b) => avhmm.loadModel(JSON.stringify(d), b);
  assert.throws(() => load(doc, blob.subarray(0, blob.length - 8)),
    { name: 'Error', message: `blob is ${blob.length - 8} bytes, blob.byte_length says ${blob.length} (truncated or wrong blob file?)` });
  assert.throws(() => load({ ...doc, format: { name: 'avhmm-model', version: 4 } }, blob),
    { message: 'format.version 4 is not supported (this build reads versions 1 to 3)' });
  const nan = new Float64Array(blob.slice().buffer);
  nan[doc.hmm.means.offset / 8 + 4] = NaN;
  assert.throws(() => load(doc, new Uint8Array(nan.buffer)), { message: 'hmm.means[1, 1] is NaN, expected a finite number' });
  const negative = new Float64Array(blob.slice().buffer);
  negative[doc.hmm.covariances.offset / 8 + 1] = -2;
  assert.throws(() => load(doc, new Uint8Array(negative.buffer)), { message: /^hmm\.covariance of state 0 mixture 0 .*expected > 0/ });
  const shaped = structuredClone(doc);
  shaped.hmm.means.shape = [3, 2];
  assert.throws(() => load(shaped, blob), { message: 'hmm.means has shape [3, 2], expected [2, 3] (N*M, D)' });
  assert.throws(() => avhmm.loadModel('{"format": ', blob), { message: /does not parse/ });
});
