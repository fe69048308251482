// MFCC throughput of the wasm module in node (not a test): offline computeMfcc and the
// streaming front end fed 128-sample blocks, on the peers' settings (W = 736, c0..c12).
// Prints TIMING lines like the shared peers (best of REPEAT, default 3, and the first run).
//
//   node tests/bench/mfcc_bench_wasm.mjs IN.wav
import { performance } from 'node:perf_hooks';

import { importAvhmm } from '../support/paths.mjs';
import { readWav16 } from '../support/test_model.mjs';

const file = process.argv[2];
if (!file) {
  console.error('usage: node tests/bench/mfcc_bench_wasm.mjs IN.wav  (env REPEAT, default 3)');
  process.exit(2);
}
const repeat = Math.max(1, Number(process.env.REPEAT || 3));

// 16-bit PCM WAV, channels averaged, /32768 (as libsndfile does for the native bench).
const { sampleRateHz: rate, samples: x } = readWav16(file);
const n = x.length;
const audioS = n / rate;

const { loadAvhmm } = await importAvhmm();
const avhmm = await loadAvhmm();
const options = { sampleRateHz: rate, windowLengthS: 736 / 11025, numCeps: 12, includeC0: true };

function timed(mode, run) {
  let first = 0, best = Infinity, frames = 0;
  for (let r = 0; r < repeat; ++r) {
    const t0 = performance.now();
    frames = run();
    const d = (performance.now() - t0) / 1000;
    if (r === 0) first = d;
    best = Math.min(best, d);
  }
  console.log(`TIMING peer=avhmm-wasm mode=${mode} audio_s=${audioS.toFixed(3)} frames=${frames} ` +
    `inner_first_s=${first.toFixed(4)} inner_s=${best.toFixed(4)} rtf_inner=${(audioS / best).toFixed(1)} ` +
    `rtf_inner_first=${(audioS / first).toFixed(1)}`);
}

timed('offline', () => avhmm.computeMfcc(x, options).count);
timed('stream128', () => {
  const fe = avhmm.createFrontEnd(options);
  let frames = 0;
  for (let p = 0; p < n; p += 128) {
    fe.push(x.subarray(p, Math.min(n, p + 128)));
    frames += fe.frames().count;
  }
  fe.finish();
  frames += fe.frames().count;
  fe.dispose();
  return frames;
});
