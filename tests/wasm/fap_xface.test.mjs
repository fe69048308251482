// The JS .fap reader on a file written by another tool (Xface's layout, values out of range,
// FAP 1/2 entries): it loads, returns the values unchanged with counted warnings and the
// viseme/expression entries as objects, the native CLI counts the same warnings, and
// structure errors still throw naming the line.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import { existsSync, mkdtempSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import path from 'node:path';

import { cliPath, importAvhmm } from '../support/paths.mjs';
import { fapMask, xfaceLikeFap } from '../support/xface_fap.mjs';

const { loadAvhmm } = await importAvhmm();
const avhmm = await loadAvhmm();
const { text, expected } = xfaceLikeFap();

test('a file with values out of range loads with counted warnings and the values unchanged', () => {
  const stream = avhmm.parseFap(text, 'joy.fap');
  assert.equal(stream.name, expected.name);
  assert.equal(stream.frameRateHz, expected.frameRateHz);
  assert.equal(stream.frames.length, expected.frames);
  assert.deepEqual(stream.frames.map((f) => f.faps[3]), expected.openJaw);
  assert.equal(stream.frames[9].faps[53], 700);
  const got = Object.fromEntries(stream.warnings.map((w) => [`${w.fap} ${w.field}`, { count: w.count, firstLine: Number(w.firstAt.split(':')[1]) }]));
  assert.deepEqual(got, expected.warnings);
  const jaw = stream.warnings.find((w) => w.fap === 3);
  assert.equal(jaw.kind, 'out-of-range');
  assert.deepEqual([jaw.min, jaw.max, jaw.firstValue], [0, 1080, '-5']);
  assert.equal(jaw.message, `FAP 3 open_jaw: 4 values outside [0, 1080], kept (first -5 at joy.fap:${expected.warnings['3 open_jaw'].firstLine})`);
});

test('FAP 1 and FAP 2 entries come back as viseme and expression objects', () => {
  const stream = avhmm.parseFap(text, 'joy.fap');
  stream.frames.forEach((frame, t) => {
    assert.deepEqual(frame.viseme, expected.visemeOfFrame(t), `frame ${t}`);
    const v = expected.visemeOfFrame(t);
    assert.deepEqual(frame.faps[1], [v.select1, v.select2, v.blend, v.def]);
    assert.equal('expression' in frame, t === expected.expressionFrame);
  });
  assert.deepEqual(stream.frames[expected.expressionFrame].expression, expected.expression);
});

test('the native CLI reports the same warnings, exit code 0', { skip: existsSync(cliPath) ? false : 'native CLI not built' }, () => {
  const dir = mkdtempSync(path.join(tmpdir(), 'avhmm-xface-'));
  const file = path.join(dir, 'joy.fap');
  writeFileSync(file, text);
  const output = execFileSync(cliPath, ['fap', 'info', file], { encoding: 'utf8', stdio: ['ignore', 'pipe', 'pipe'] });
  assert.match(output, /^warnings 3$/m);
  assert.match(output, /^viseme frames 0 select1 1 select2 4 blend 0 def 0$/m);
  const stream = avhmm.parseFap(text, file);
  // execFileSync returns stdout only; the warnings go to stderr, so run again through a shell.
  const stderr = execFileSync('sh', ['-c', `"${cliPath}" fap info "${file}" 2>&1 >/dev/null`], { encoding: 'utf8' });
  assert.deepEqual(stderr.trim().split('\n'), stream.warnings.map((w) => `warning: ${w.message}`));
});

test('structure errors still throw naming the line and the field', () => {
  const header = '2.1 x 25 1\n';
  assert.throws(() => avhmm.parseFap(`${header}${fapMask([1])}\n0 3 7 20\n`, 'x.fap'), /x\.fap:3: value line has 4 numbers, the mask on line 2 asks for 5/);
  assert.throws(() => avhmm.parseFap(`${header}${fapMask([2])}\n0 1 40 a 0 0 1\n`, 'x.fap'), /x\.fap:3: "a" is not a number \(FAP 2 expression_select2/);
  assert.throws(() => avhmm.parseFap(`2.1 x 25 2\n${fapMask([3])}\n5 1\n${fapMask([3])}\n2 1\n`, 'x.fap'), /x\.fap:5: frame number 2 does not follow 5/);
  assert.throws(() => avhmm.parseFap(`2.1 x 25 1\n${fapMask([3])}\n0 NaN\n`, 'x.fap'), /not a finite number/);
});
