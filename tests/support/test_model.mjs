// A small GRID model for the wasm/browser tests and benchmarks, trained once by the native
// CLI (40 utterances, 6 Baum-Welch iterations, ~1 s) and reused while the CLI is unchanged.
// Needs ../shared/data/grid_s1 (callers skip with needsShared('data/grid_s1') first).
import { execFileSync, spawnSync } from 'node:child_process';
import { existsSync, mkdirSync, readFileSync, renameSync, statSync } from 'node:fs';
import path from 'node:path';

import { cliPath, root, sharedDir } from './paths.mjs';

export const gridDir = path.join(sharedDir, 'data/grid_s1');

/** 16-bit PCM WAV → {sampleRateHz, samples: Float32Array} (channels averaged, /32768 as libsndfile). */
export function readWav16(file) {
  const b = readFileSync(file);
  if (b.toString('ascii', 0, 4) !== 'RIFF') throw new Error(`${file}: not a RIFF file`);
  let pos = 12, channels = 0, rate = 0, bits = 0, data = null;
  while (pos + 8 <= b.length) {
    const id = b.toString('ascii', pos, pos + 4), size = b.readUInt32LE(pos + 4);
    if (id === 'fmt ') {
      channels = b.readUInt16LE(pos + 10);
      rate = b.readUInt32LE(pos + 12);
      bits = b.readUInt16LE(pos + 22);
    } else if (id === 'data') {
      data = b.subarray(pos + 8, pos + 8 + size);
    }
    pos += 8 + size + (size & 1);
  }
  if (bits !== 16) throw new Error(`${file}: ${bits}-bit, expected 16-bit PCM`);
  const frames = data.length / (2 * channels);
  const samples = new Float32Array(frames);
  for (let i = 0; i < frames; ++i) {
    let sum = 0;
    for (let c = 0; c < channels; ++c) sum += data.readInt16LE(2 * (i * channels + c)) / 32768;
    samples[i] = sum / channels;
  }
  return { sampleRateHz: rate, samples };
}

/** Mono 16-bit PCM WAV bytes of samples (full scale ±1). */
export function wav16(samples, sampleRateHz) {
  const b = Buffer.alloc(44 + 2 * samples.length);
  b.write('RIFF', 0, 'ascii'); b.writeUInt32LE(36 + 2 * samples.length, 4); b.write('WAVE', 8, 'ascii');
  b.write('fmt ', 12, 'ascii'); b.writeUInt32LE(16, 16); b.writeUInt16LE(1, 20); b.writeUInt16LE(1, 22);
  b.writeUInt32LE(sampleRateHz, 24); b.writeUInt32LE(2 * sampleRateHz, 28); b.writeUInt16LE(2, 32); b.writeUInt16LE(16, 34);
  b.write('data', 36, 'ascii'); b.writeUInt32LE(2 * samples.length, 40);
  for (let i = 0; i < samples.length; i++) b.writeInt16LE(Math.max(-32768, Math.min(32767, Math.round(samples[i] * 32768))), 44 + 2 * i);
  return b;
}

/** Mono 32-bit float WAV bytes of samples, unquantised: the page's writer (web/train/session.js). */
export { wavFloat32 } from '../../web/train/session.js';

function fresh(file) {
  return existsSync(file) && statSync(file).mtimeMs >= statSync(cliPath).mtimeMs;
}

/**
 * Trains (once) and returns the small GRID model: {json: path, bin: path, dir}.
 * Extra training flags (e.g. ['-N', '19', '-M', '3', '--covariance', 'diagonal']) give another cached model.
 */
export function ensureGridModel({ name = 'grid_small', limit = 40, flags = ['--iterations', '6'] } = {}) {
  const dir = path.join(root, 'build/test-models');
  const json = path.join(dir, `${name}.json`);
  const bin = path.join(dir, `${name}.bin`);
  if (fresh(json) && fresh(bin)) return { json, bin, dir };
  mkdirSync(dir, { recursive: true });
  const corpus = path.join(dir, `grid_corpus_${limit}`);
  if (!existsSync(path.join(corpus, 'corpus.json'))) {
    const staging = `${corpus}.${process.pid}`;
    execFileSync(cliPath, ['corpus', 'import', 'grid', gridDir, '-o', staging, '--limit', String(limit), '--force'], { stdio: 'pipe' });
    try { renameSync(staging, corpus); } catch { /* another process won the race; use its copy */ }
  }
  execFileSync(cliPath, ['train', corpus, '-o', json, '-q', ...flags], { stdio: 'pipe' });
  return { json, bin, dir };
}

/** A GRID utterance WAV of ../shared (the first of the test split's ids used by the tests). */
export function gridWav(id = 'bbaf2n') {
  return path.join(gridDir, 'audio', `${id}.wav`);
}

/** Runs `avhmm invert` and parses its CSV → {times: number[], visual: number[][]}; extra args e.g. ['--streaming']. */
export function cliInvert(modelJson, wav, outCsv, args = []) {
  const run = spawnSync(cliPath, ['invert', modelJson, wav, '-o', outCsv, ...args], { encoding: 'utf8' });
  if (run.status !== 0) throw new Error(`avhmm invert failed: ${run.stderr}`);
  const lines = readFileSync(outCsv, 'utf8').trim().split('\n');
  const rows = lines.slice(1).map((line) => line.split(',').map(Number));
  return { times: rows.map((r) => r[0]), visual: rows.map((r) => r.slice(1)), stderr: run.stderr };
}

