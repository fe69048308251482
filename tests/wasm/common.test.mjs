// The wasm module from Node: loads, reports its version, computes like the native core
// (the same expectations as tests/unit/log_math_test.cc) and throws core errors as JS Errors.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import { existsSync, readFileSync } from 'node:fs';

import { cliPath, importAvhmm } from '../support/paths.mjs';

const { loadAvhmm } = await importAvhmm();
const avhmm = await loadAvhmm();

test('version equals the native CLI version', { skip: existsSync(cliPath) ? false : 'native CLI not built' }, () => {
  const native = execFileSync(cliPath, ['--version'], { encoding: 'utf8' }).trim();
  assert.equal(`avhmm ${avhmm.version}`, native);
});

// core/avhmm/version.h is the one place the version is written; npm's copy must follow it.
test('package.json carries the core\'s version', () => {
  const pkg = JSON.parse(readFileSync(new URL('../../package.json', import.meta.url), 'utf8'));
  assert.equal(pkg.version, avhmm.version);
});

test('logSumExp is stable where exp overflows', () => {
  assert.ok(Math.abs(avhmm.logSumExp([1000, 1000]) - (1000 + Math.log(2))) < 1e-12);
});

test('logSumExp matches the direct sum on moderate values', () => {
  const x = [-1.0, 0.5, 2.0, -3.25];
  const direct = Math.log(x.reduce((s, v) => s + Math.exp(v), 0));
  assert.ok(Math.abs(avhmm.logSumExp(x) - direct) < 1e-14);
});

test('core errors become JS Errors carrying the core message', () => {
  assert.throws(() => avhmm.logSumExp([]), { name: 'Error', message: /empty input/ });
  assert.throws(() => avhmm.logSumExp([0, NaN]), { message: /entry 1 is NaN/ });
});
