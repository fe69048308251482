// The three.js face's deformer on the real mesh (MediaPipe's canonical face, extracted from
// the npm package), run in Node: each supported FAP moves its feature point by
// value × FAPU along the standard's direction (within 5 %), regions stay on their side of
// the mouth, and the mesh's FAPUs equal the core's measurement of the same points.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import path from 'node:path';

import { root, importAvhmm } from '../support/paths.mjs';
import { ensureCanonicalFaceMesh } from '../../tools/face/extract_face_mesh.mjs';
import { FaceModel } from '../../web/face/FaceModel.js';

const { loadAvhmm } = await importAvhmm();
const avhmm = await loadAvhmm();
const table = avhmm.fapTable();
const mesh = JSON.parse(readFileSync(ensureCanonicalFaceMesh(), 'utf8'));
const annotation = JSON.parse(readFileSync(path.join(root, 'web/face/feature_points.json'), 'utf8'));
const model = new FaceModel(mesh, annotation, table);
const deformer = model.deformer;
const out = new Float32Array(model.positions.length);

const displacement = (vertex) => [0, 1, 2].map((a) => out[3 * vertex + a] - model.positions[3 * vertex + a]);

test('the mesh carries every feature point of the 26 supported FAPs', () => {
  assert.equal(model.count, 468);
  for (const fap of table) assert.ok(deformer.faps.has(fap.id), `FAP ${fap.id} ${fap.name} (FP ${fap.featurePoint})`);
});

for (const fap of table) {
  const value = fap.bidirectional ? (fap.max > 600 ? 500 : 300) : 400;
  test(`FAP ${fap.id} ${fap.name}: FP ${fap.featurePoint} moves ${value} × FAPU along its direction`, () => {
    const unit = (fap.unit === 'MW' ? model.fapu.mw0 : model.fapu.mns0) / 1024;
    for (const v of [value, fap.bidirectional ? -value : value / 2]) {
      deformer.deform({ [fap.id]: v }, out);
      const d = displacement(model.featurePoints[fap.featurePoint]);
      const along = d[fap.axis] * fap.sign;
      const want = v * unit;
      assert.ok(Math.abs(along - want) <= 0.05 * Math.abs(want), `moved ${along.toFixed(4)} cm, expected ${want.toFixed(4)} cm`);
      // Off its axis the point stays put, except the jaw's rotation, which also carries the chin back.
      const off = [0, 1, 2].filter((a) => a !== fap.axis).map((a) => Math.abs(d[a]));
      const allowed = fap.id === 3 ? 0.6 * Math.abs(want) : 0.05 * Math.abs(want);
      assert.ok(Math.max(...off) <= allowed, `off-axis motion ${off.map((x) => x.toFixed(4))} cm`);
    }
  });
}

test('the forehead and eyes never move; upper-lip FAPs leave the lower lip alone and vice versa', () => {
  const still = [10, 151, 33, 263, 1];  // forehead, brow middle, eye corners, nose tip
  for (const fap of table) {
    deformer.deform({ [fap.id]: fap.max / 2 }, out);
    for (const v of still) assert.deepEqual(displacement(v), [0, 0, 0], `FAP ${fap.id} moved vertex ${v}`);
  }
  deformer.deform({ 4: 400, 51: 400, 8: 400, 9: 400 }, out);
  for (const v of annotation.inner_lip_lower.slice(2, -2)) assert.equal(Math.hypot(...displacement(v)), 0, `upper-lip FAPs moved lower-lip vertex ${v}`);
  deformer.deform({ 5: 400, 52: 400, 10: 400, 11: 400 }, out);
  for (const v of annotation.inner_lip_upper.slice(2, -2)) assert.equal(Math.hypot(...displacement(v)), 0, `lower-lip FAPs moved upper-lip vertex ${v}`);
});

test('open_jaw drops the whole lower face with the chin and keeps the upper lip', () => {
  deformer.deform({ 3: 600 }, out);
  const drop = 600 * model.fapu.mns0 / 1024;
  assert.ok(Math.abs(-displacement(model.featurePoints['2.1'])[1] - drop) < 1e-4);
  assert.ok(-displacement(model.featurePoints['2.3'])[1] > 0.9 * drop, 'lower lip follows the jaw');
  assert.ok(Math.abs(displacement(model.featurePoints['2.2'])[1]) < 0.02 * drop, 'upper lip stays');
  assert.ok(deformer.jaw.angle > 0);
});

test("the mesh's FAPUs equal the core's measure_fapu on the same feature points", () => {
  const names = ['8.3', '8.4', '2.2', '9.15'];
  const p = names.map((n) => model.position(model.featurePoints[n]));
  // Feed them to the core as 3-D marks already in MPEG-4 axes, one mark per FP.
  const marks = ['lip_corner_left', 'lip_corner_right', 'upper_lip_inner_mid', 'nose_base'];
  const face = [0, 1, 2].flatMap((a) => p.map((q) => q[a]));
  const mapping = JSON.parse(avhmm.autoFapMapping(marks, 3, 'mpeg4', face));
  assert.equal(mapping.fapu.mns0_source, 'measured');
  assert.ok(Math.abs(mapping.fapu.mw0 - model.fapu.mw0) < 1e-6);
  assert.ok(Math.abs(mapping.fapu.mns0 - model.fapu.mns0) < 1e-6);
});
