// Batch HMM inversion in wasm (node), end to end from samples (not a test): the same
// workload as avhmm_inversion_bench's "end to end" line, through avhmm.invertBatch.
//   node tests/bench/inversion_bench_wasm.mjs MODEL.json IN.wav [REPEAT=5]
import { readFileSync } from 'node:fs';

import { importAvhmm } from '../support/paths.mjs';
import { readWav16 } from '../support/test_model.mjs';

const [modelPath, wavPath, repeat = '5'] = process.argv.slice(2);
if (!modelPath || !wavPath) {
  console.error('usage: node tests/bench/inversion_bench_wasm.mjs MODEL.json IN.wav [REPEAT]');
  process.exit(2);
}
const { loadAvhmm } = await importAvhmm();
const avhmm = await loadAvhmm();
const model = { json: readFileSync(modelPath, 'utf8'), blob: readFileSync(modelPath.replace(/\.json$/, '.bin')) };
const { samples, sampleRateHz } = readWav16(wavPath);
const audioS = samples.length / sampleRateHz;
// Warm-up first: V8 runs a new wasm module in its baseline compiler and tiers up to the
// optimising one during the first calls (measured: 173 ms for the first N=19 M=3 diagonal
// inversion, 54 ms from the fourth on); the native bench has no such phase.
for (let i = 0; i < 3; ++i) avhmm.invertBatch(model, samples, sampleRateHz, { iterations: 10, tolerance: -1 });
let best = Infinity;
for (let i = 0; i < Number(repeat); ++i) {
  const t0 = performance.now();
  avhmm.invertBatch(model, samples, sampleRateHz, { iterations: 10, tolerance: -1 });
  best = Math.min(best, (performance.now() - t0) / 1000);
}
console.log(`wasm end to end (model load + front end + inversion, best of ${repeat} after 3 warm-up runs): ${best.toFixed(4)} s  RTF ${(audioS / best).toFixed(0)}`);
console.log(`TIMING impl=wasm audio_s=${audioS.toFixed(3)} end_to_end_s=${best.toFixed(6)}`);
