// The acceptance measurement of createLipSync (issue #30), in Node on what a page recorded:
// locate a sound in the recorded sync.output by cross-correlating envelopes, place the batch
// jawOpen of `avhmm invert --blendshapes` at the time that sound is heard, and cross-correlate
// it with the face's jaw (sync.frameAt(context.currentTime) sampled every 10 ms).
import { readFileSync } from 'node:fs';
import { spawnSync } from 'node:child_process';

import { cliPath } from './paths.mjs';
import { pearson } from './stats.mjs';

export const HOP_S = 0.002;  // envelope resolution

/** base64 of Float32 bytes (harness.toBase64) → Float32Array. */
export function fromBase64(text) {
  const bytes = Buffer.from(text, 'base64');
  return new Float32Array(bytes.buffer.slice(bytes.byteOffset, bytes.byteOffset + bytes.byteLength));
}

/** RMS of 20 ms windows every HOP_S of x at rate Hz: [floor((len/rate)/HOP_S)] */
export function envelope(x, rate, windowS = 0.02) {
  const n = Math.floor(x.length / rate / HOP_S), half = Math.round((windowS * rate) / 2), out = new Float64Array(n);
  for (let k = 0; k < n; k++) {
    const c = Math.round(k * HOP_S * rate);
    let e = 0, m = 0;
    for (let i = Math.max(0, c - half); i < Math.min(x.length, c + half); i++) { e += x[i] * x[i]; m++; }
    out[k] = Math.sqrt(e / Math.max(1, m));
  }
  return out;
}

/**
 * Where `part` (an envelope) lies in `whole` (an envelope): the shift d (in hops, `whole[k + d]` ↔
 * `part[k]`) in [lo, hi] with the highest Pearson r → {shift, r}.
 */
export function locate(whole, part, lo = 0, hi = whole.length - part.length) {
  let best = { shift: NaN, r: -Infinity };
  const a = Array.from(part);
  for (let d = Math.max(0, lo); d <= Math.min(hi, whole.length - part.length); d++) {
    const r = pearson(a, Array.from(whole.subarray(d, d + part.length)));
    if (r > best.r) best = { shift: d, r };
  }
  return best;
}

/** `avhmm invert MODEL WAV --blendshapes` → {times, jawOpen} (the batch figure, at the model's frame rate). */
export function batchJaw(modelJson, wav, work) {
  const out = `${work}/batch_${Math.random().toString(36).slice(2)}`;
  const run = spawnSync(cliPath, ['invert', modelJson, wav, '-o', `${out}.csv`, '--blendshapes', `${out}_bs.csv`], { encoding: 'utf8' });
  if (run.status !== 0) throw new Error(`avhmm invert --blendshapes failed: ${run.stderr}`);
  const [header, ...rows] = readFileSync(`${out}_bs.csv`, 'utf8').trim().split('\n');
  const column = header.split(',').indexOf('jawOpen');
  if (column < 0) throw new Error(`no jawOpen column in ${header.slice(0, 80)}…`);
  const table = rows.map((line) => line.split(',').map(Number));
  return { times: table.map((r) => r[0]), jawOpen: table.map((r) => r[column]) };
}

/** The batch jaw at signal time s (linear between frames; NaN outside). */
export function jawAt(batch, s, frameRateHz = 25) {
  const x = s * frameRateHz, i = Math.floor(x);
  if (i < 0 || i + 1 >= batch.jawOpen.length) return NaN;
  return batch.jawOpen[i] + (x - i) * (batch.jawOpen[i + 1] - batch.jawOpen[i]);
}

/**
 * Cross-correlation of the face's jaw track [[contextTime, jaw], …] with the batch jaw heard
 * from context time `heardAt` (its signal time 0), over lags −maxLagS…maxLagS in 10 ms steps:
 * r(lag) pairs track sample (t, j) with batch(t − heardAt − lag) (lag > 0: the face trails
 * the sound). `within(s)` picks the signal times compared. → {peakLag, peakR, r0, lags: [[lag, r]], samples}
 */
export function crossCorrelate(track, batch, heardAt, { maxLagS = 0.2, within = () => true } = {}) {
  const lags = [];
  let samples = 0;
  for (let step = -Math.round(maxLagS / 0.01); step <= Math.round(maxLagS / 0.01); step++) {
    const lag = step * 0.01, a = [], b = [];
    for (const [t, j] of track) {
      const s = t - heardAt - lag, ref = jawAt(batch, s);
      if (!Number.isFinite(ref) || !Number.isFinite(j) || !within(t - heardAt)) continue;
      a.push(j);
      b.push(ref);
    }
    if (step === 0) samples = a.length;
    lags.push([lag, a.length > 10 ? pearson(a, b) : NaN]);
  }
  const peak = lags.reduce((best, x) => (x[1] > best[1] ? x : best), [NaN, -Infinity]);
  return { peakLag: peak[0], peakR: peak[1], r0: lags.find(([lag]) => Math.abs(lag) < 1e-9)[1], lags, samples };
}

