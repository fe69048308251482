// Baum-Welch seconds per iteration, native CLI vs wasm trainModel, on the same corpus and
// the same model (not a test): for each configuration, `avhmm train` with the portable
// kernel on one thread (the arithmetic wasm runs), with AVX2 and with the fastest kernel
// (AVX-512 where the CPU has it) on one thread, and on all cores, then trainModel in this
// node process. Means over the iterations (each is one E-step
// + one M-step; iteration 0 included). Prints one line per run and nothing is asserted.
//
//   node tests/bench/training_bench_wasm.mjs [CORPUS_DIR]   (env ITERATIONS, default 3)
// Without CORPUS_DIR, GRID s1 (../shared/data/grid_s1, all utterances) is imported once into
// build/bench/grid_s1.
import { spawnSync } from 'node:child_process';
import { existsSync, mkdirSync, mkdtempSync, rmSync } from 'node:fs';
import { cpus, tmpdir } from 'node:os';
import path from 'node:path';

import { cliPath, importAvhmm, root } from '../support/paths.mjs';
import { readCorpusFolder } from '../support/corpus_folder.mjs';
import { gridDir } from '../support/test_model.mjs';

const iterations = Number(process.env.ITERATIONS || 3);
let corpusDir = process.argv[2];
if (!corpusDir) {
  corpusDir = path.join(root, 'build/bench/grid_s1');
  if (!existsSync(path.join(corpusDir, 'corpus.json'))) {
    mkdirSync(path.dirname(corpusDir), { recursive: true });
    const run = spawnSync(cliPath, ['corpus', 'import', 'grid', gridDir, '-o', corpusDir, '--force'], { encoding: 'utf8' });
    if (run.status !== 0) throw new Error(`corpus import failed: ${run.stderr}`);
  }
}

const configurations = [
  { name: 'full N=4 M=2 tc=5', flags: [], options: {} },
  { name: 'diagonal N=19 M=3 tc=5', flags: ['--covariance', 'diagonal', '-N', '19', '-M', '3'],
    options: { covariance: 'diagonal', states: 19, mixtures: 3 } },
];

const work = mkdtempSync(path.join(tmpdir(), 'avhmm-train-bench-'));
const mean = (xs) => xs.reduce((a, b) => a + b, 0) / xs.length;

function native(flags, kernel, threads) {
  const run = spawnSync(cliPath, ['train', corpusDir, '-o', path.join(work, 'm.json'), '--iterations', String(iterations),
    '--tolerance', '0', '--kernel', kernel, '--threads', String(threads), ...flags], { encoding: 'utf8' });
  if (run.status !== 0) throw new Error(`avhmm train failed: ${run.stderr}`);
  return [...run.stderr.matchAll(/iteration +\d+ +log-likelihood \S+ +([\d.]+) s/g)].map((m) => Number(m[1]));
}

const { loadAvhmm } = await importAvhmm();
const avhmm = await loadAvhmm();
const corpus = readCorpusFolder(corpusDir);
const frames = corpus.utterances.reduce((n, u) => n + u.faces.length / (corpus.layout.markNames.length * corpus.layout.markDim), 0);
console.log(`corpus ${corpusDir}: ${corpus.utterances.length} utterances, ${frames} video frames; ` +
  `${iterations} iterations; ${cpus().length} cores (${cpus()[0].model})`);
for (const c of configurations) {
  const runs = [
    ['native portable, 1 thread', () => native(c.flags, 'portable', 1)],
    ['native avx2 kernel, 1 thread', () => native(c.flags, 'avx2', 1)],
    ['native auto kernel, 1 thread', () => native(c.flags, 'auto', 1)],
    [`native auto kernel, all threads`, () => native(c.flags, 'auto', 0)],
    ['wasm portable (node, 1 thread)', () => avhmm.trainModel(corpus, { ...c.options, iterations, tolerance: 0,
      kernel: 'portable' }).summary.iterationSeconds],
  ];
  const results = runs.map(([label, run]) => [label, mean(run())]);
  const base = results[0][1];
  for (const [label, seconds] of results) {
    console.log(`TIMING ${c.name} | ${label}: ${seconds.toFixed(3)} s/iteration (${(seconds / base).toFixed(2)}x native portable)`);
  }
}
rmSync(work, { recursive: true, force: true });
