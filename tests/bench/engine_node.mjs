#!/usr/bin/env node
// Benchmark (not a test): the lip-sync engine's CPU per second of audio in node, without the
// page (no worklet, ring, worker or front-end resampling to 48 kHz): createLipSyncEngine +
// push of 128-sample blocks over a 16-bit WAV at its own rate. A warm-up pass, then the
// fastest and median of five. AVHMM_WASM_DIR picks another build (e.g. to compare two).
//   node tests/bench/engine_node.mjs MODEL.json IN.wav
import { readFileSync } from 'node:fs';

import { importAvhmm } from '../support/paths.mjs';
import { readWav16 } from '../support/test_model.mjs';

const [modelPath, wavPath] = process.argv.slice(2);
if (!modelPath || !wavPath) {
  console.error('usage: node tests/bench/engine_node.mjs MODEL.json IN.wav');
  process.exit(2);
}
const { loadAvhmm } = await importAvhmm();
const avhmm = await loadAvhmm();
const model = { json: readFileSync(modelPath, 'utf8'), blob: new Uint8Array(readFileSync(modelPath.replace(/\.json$/, '.bin'))) };
const audio = readWav16(wavPath);
const seconds = audio.samples.length / audio.sampleRateHz;
const runs = [];
for (let r = 0; r < 6; r++) {
  const engine = avhmm.createLipSyncEngine(model, audio.sampleRateHz);
  const t0 = performance.now();
  for (let i = 0; i < audio.samples.length; i += 128) engine.push(audio.samples.subarray(i, i + 128));
  const ms = performance.now() - t0;
  engine.dispose();
  if (r > 0) runs.push(ms / seconds);  // the first pass warms the module up
}
runs.sort((a, b) => a - b);
console.log(`engine in node, ${modelPath} on ${seconds.toFixed(1)} s at ${audio.sampleRateHz} Hz: ` +
  `${runs[0].toFixed(2)} ms per s of audio (fastest of 5, median ${runs[2].toFixed(2)})`);
