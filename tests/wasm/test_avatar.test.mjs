// The project's test avatar (tools/face/make_test_avatar.mjs) in Node: three.js's GLTFLoader
// reads the GLB the project's writer made, with one morph target per ARKit pattern; each
// pattern brings its own blendshape to 1 under the core's FAP → blendshape mapping (so the
// avatar and the MPEG-4 face agree); jawOpen drops the chin by the pattern's open_jaw in
// metres and no target moves the forehead or the eyes.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { mkdtempSync, readFileSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import path from 'node:path';

import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';

import { importAvhmm, root } from '../support/paths.mjs';
import { ensureCanonicalFaceMesh } from '../../tools/face/extract_face_mesh.mjs';
import { ARKIT_FAP_PATTERNS, makeTestAvatar } from '../../tools/face/make_test_avatar.mjs';
import { FaceModel } from '../../web/face/FaceModel.js';

const avhmm = await (await importAvhmm()).loadAvhmm();
const work = mkdtempSync(path.join(tmpdir(), 'avhmm-test-avatar-'));
const bytes = readFileSync(await makeTestAvatar(path.join(work, 'avatar.glb')));
rmSync(work, { recursive: true, force: true });
const gltf = await new GLTFLoader().parseAsync(bytes.buffer.slice(bytes.byteOffset, bytes.byteOffset + bytes.length), '');
const meshes = [];
gltf.scene.traverse((o) => { if (o.isMesh) meshes.push(o); });
const face = meshes.find((m) => m.name === 'avhmm_face');

test('the GLB holds the face with one named morph target per pattern, and a mouth cavity', () => {
  assert.equal(bytes.toString('ascii', 0, 4), 'glTF');
  assert.equal(bytes.readUInt32LE(8), bytes.length);
  assert.ok(face, `meshes: ${meshes.map((m) => m.name)}`);
  assert.equal(face.geometry.attributes.position.count, 468);
  assert.ok(face.geometry.attributes.color, 'vertex colours');
  assert.deepEqual(Object.keys(face.morphTargetDictionary), Object.keys(ARKIT_FAP_PATTERNS));
  assert.equal(face.geometry.morphAttributes.normal.length, Object.keys(ARKIT_FAP_PATTERNS).length);
  assert.ok(meshes.some((m) => m.name === 'mouth_cavity'));
});

test('each pattern brings its own blendshape to 1 under the core\'s mapping', () => {
  for (const [name, faps] of Object.entries(ARKIT_FAP_PATTERNS)) {
    if (/^mouthDimple/.test(name)) continue;  // the mapping never sets dimples (docs/blendshapes.md)
    // mouthClose seals the lips against an open jaw: the rigs' convention, measured with jawOpen.
    const applied = name === 'mouthClose' ? { ...ARKIT_FAP_PATTERNS.jawOpen, ...faps } : faps;
    const weights = avhmm.fapsToBlendshapes(applied);
    assert.ok(weights[name] > 0.99, `${name}: ${JSON.stringify(applied)} gives ${weights[name]}`);
  }
});

test('jawOpen drops the chin by open_jaw × MNS0 in metres; no target moves the forehead or the eye corners', () => {
  const mesh = JSON.parse(readFileSync(ensureCanonicalFaceMesh(), 'utf8'));
  const annotation = JSON.parse(readFileSync(path.join(root, 'web/face/feature_points.json'), 'utf8'));
  const model = new FaceModel(mesh, annotation, avhmm.fapTable());
  const chin = annotation.feature_points['2.1'];
  const jaw = face.geometry.morphAttributes.position[face.morphTargetDictionary.jawOpen];
  const want = (ARKIT_FAP_PATTERNS.jawOpen[3] / 1024) * model.fapu.mns0 * 0.01;
  assert.ok(Math.abs(-jaw.getY(chin) - want) < 0.02 * want, `chin moved ${-jaw.getY(chin)} m, expected ${want} m`);
  for (const [name, index] of Object.entries(face.morphTargetDictionary)) {
    const target = face.geometry.morphAttributes.position[index];
    for (const v of [10, 151, 33, 263]) assert.equal(Math.hypot(target.getX(v), target.getY(v), target.getZ(v)), 0, `${name} moves vertex ${v}`);
  }
});
