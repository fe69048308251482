// The FAP stage from Node: the wasm module writes the same .fap text as the native CLI for
// the same marks, parses .fap text like the core, and reports bad input as Errors.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import { existsSync, mkdtempSync, readFileSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import path from 'node:path';

import { cliPath, importAvhmm, needsShared, sharedDir } from '../support/paths.mjs';

const { loadAvhmm } = await importAvhmm();
const avhmm = await loadAvhmm();
const noCli = existsSync(cliPath) ? false : 'native CLI not built';

/** Reads NAME_x / NAME_y columns of a marks CSV (leading '#' lines skipped) as the CLI does. */
function readMarks(text) {
  const lines = text.split('\n').filter((l) => l.trim() && !l.startsWith('#'));
  const header = lines[0].split(',');
  const names = header.filter((h) => h.endsWith('_x')).map((h) => h.slice(0, -2));
  const rows = lines.slice(1).map((l) => l.split(',').map(Number));
  const faces = [];
  for (const row of rows) {
    for (const axis of ['x', 'y']) for (const n of names) faces.push(row[header.indexOf(`${n}_${axis}`)]);
  }
  return { names, faces, frames: rows.length, faceSize: names.length * 2 };
}

function wasmFapText(csvText, fps) {
  const marks = readMarks(csvText);
  const mapping = avhmm.autoFapMapping(marks.names, 2, 'image', marks.faces.slice(0, marks.faceSize));
  return avhmm.fapTextFromMarks(mapping, marks.faces, marks.frames, fps, 'avhmm');
}

function nativeFapText(csvPath, fps) {
  const dir = mkdtempSync(path.join(tmpdir(), 'avhmm-fap-'));
  const out = path.join(dir, 'out.fap');
  execFileSync(cliPath, ['fap', 'from-marks', 'auto', csvPath, '-o', out, '--fps', String(fps)], { stdio: 'pipe' });
  return readFileSync(out, 'utf8');
}

test('a synthetic mouth track gives the same .fap text as the native CLI', { skip: noCli }, () => {
  // Lip corners stretch, jaw opens, in pixel coordinates (y down).
  const names = ['lcorner_R', 'lcorner_L', 'ulip_outer', 'llip_outer', 'chin'];
  const rows = [];
  for (let t = 0; t < 20; t++) {
    const open = 6 * Math.sin(t / 3) ** 2, spread = 1.5 * Math.sin(t / 5);
    const x = [100 - spread, 140 + spread, 120, 120.3, 120.5];
    const y = [200, 200.4, 194 - 0.2 * open, 206 + open, 230 + open];
    rows.push([t / 25, ...names.flatMap((_, i) => [x[i], y[i]])].join(','));
  }
  const csv = `t_s,${names.flatMap((n) => [`${n}_x`, `${n}_y`]).join(',')}\n${rows.join('\n')}\n`;
  const dir = mkdtempSync(path.join(tmpdir(), 'avhmm-fap-'));
  writeFileSync(path.join(dir, 'marks.csv'), csv);
  const native = nativeFapText(path.join(dir, 'marks.csv'), 25);
  assert.equal(wasmFapText(csv, 25), native);
  const stream = avhmm.parseFap(native);
  assert.equal(stream.frames.length, 20);
  assert.ok(Math.max(...stream.frames.map((f) => f.faps[3])) > 100, 'the jaw opens');
});

const gridClip = 'data/grid_s1/mouth/bbaf2n.csv';
test('GRID bbaf2n: wasm and native .fap text are identical', { skip: noCli || needsShared(gridClip) }, () => {
  const csvPath = path.join(sharedDir, gridClip);
  assert.equal(wasmFapText(readFileSync(csvPath, 'utf8'), 25), nativeFapText(csvPath, 25));
});

test('computeFaps gives FAPU displacements with the standard signs', () => {
  const names = ['lcorner_R', 'lcorner_L', 'ulip_inner', 'llip_inner', 'chin'];
  const neutral = [100, 140, 120, 120, 120, 200, 200, 198, 202, 230];
  const mapping = avhmm.autoFapMapping(names, 2, 'image', neutral);
  const mw0 = 40, mns0 = 0.4 * mw0;  // no nose base: MNS0 from the documented ratio
  const face = neutral.slice();
  face[9] += 4;  // chin 4 px down the image
  face[1] += 2;  // the face's left corner outward
  const faps = avhmm.computeFaps(mapping, face);
  assert.ok(Math.abs(faps[3] - 4 / (mns0 / 1024)) < 1e-9);
  assert.ok(Math.abs(faps[53] - 2 / (mw0 / 1024)) < 1e-9);
  // Jaw-relative: the inner lower lip stayed while the jaw dropped, so it is raised relative to the jaw.
  assert.ok(Math.abs(faps[5] - 4 / (mns0 / 1024)) < 1e-9);
});

test('bad .fap input and bad mappings throw the core message', () => {
  const mask = (ids, n = 68) => Array.from({ length: n }, (_, i) => (ids.includes(i + 1) ? 1 : 0)).join(' ');
  assert.throws(() => avhmm.parseFap(`2.1 x 25 1\n${mask([3], 60)}\n0 5\n`, 'bad.fap'), /bad\.fap:2: mask of frame 0 has 60 flags, expected 68/);
  assert.throws(() => avhmm.parseFap(`2.1 x 25 1\n${mask([3])}\n0 inf\n`), /:3: "inf" is not a finite number \(FAP 3 open_jaw/);
  assert.throws(() => avhmm.parseFap('hello'), /header/);
  assert.throws(() => avhmm.computeFaps('{"hmm": {}}', [0]), /has no FAP mapping/);
  assert.throws(() => avhmm.autoFapMapping(['a', 'b'], 2, 'image', [0, 1, 2, 3]), /no mark is mapped/);
  assert.equal(avhmm.fapTable().find((f) => f.id === 3).name, 'open_jaw');
});
