// Face-mesh marks in wasm (wasm/bindings_face_mesh.cc) against the CLI: faceMeshToMarks on the
// 468-vertex CSV that `avhmm corpus import video --landmarks mesh` tracked from a GRID video
// gives that corpus's marks (within 1e-9; needs ../shared, node, ffmpeg and Chromium, skipped
// otherwise); faceMeshLayout is the layout the importer writes; resampleTrackedFrames puts
// jittered, gappy tracking on a grid; and a corpus built in JS from synthetic vertices with
// faceMeshLayout + faceMeshToMarks + faceMeshNeutralFrames trains. Bad input throws naming
// the argument.
import { test, before } from 'node:test';
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import { existsSync, mkdtempSync, readFileSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import path from 'node:path';

import { cliPath, importAvhmm, needsShared } from '../support/paths.mjs';
import { readMarks } from '../support/corpus_folder.mjs';
import { gridDir } from '../support/test_model.mjs';

const { loadAvhmm } = await importAvhmm();
const avhmm = await loadAvhmm();

const VERTICES = 468;
const VIDEO_ID = 'bbaf2n';

function browserMissing() {
  const chromium = process.env.AVHMM_CHROMIUM || '/usr/bin/chromium';
  if (!existsSync(chromium)) return `needs Chromium (${chromium}) for the face-mesh tracker`;
  try {
    execFileSync('ffmpeg', ['-version'], { stdio: 'ignore' });
  } catch {
    return 'needs ffmpeg for the face-mesh tracker';
  }
  return existsSync(cliPath) ? false : 'needs the native CLI (build/native/tools/avhmm)';
}
const skipTracked = needsShared(`data/grid_s1/video/${VIDEO_ID}.mpg`) || browserMissing();

let work;
before(() => {
  work = mkdtempSync(path.join(tmpdir(), 'avhmm-face-mesh-'));
  process.on('exit', () => rmSync(work, { recursive: true, force: true }));
});

/**
 * A mesh_landmarks.mjs CSV (frame,t_s,face,x0,…; older ones without t_s) → {frames, vertices:
 * Float64Array [frames·468·3]}, NaN where face = 0.
 */
function readMeshCsv(file) {
  const lines = readFileSync(file, 'utf8').trim().split('\n').filter((l) => !l.startsWith('#'));
  const header = lines[0].split(',');
  const face = header.indexOf('face');
  assert.ok(face === 1 || (face === 2 && header[1] === 't_s'), `mesh CSV header ${header.slice(0, 3)}`);
  assert.equal(header.length, face + 1 + 3 * VERTICES);
  const rows = lines.slice(1);
  const vertices = new Float64Array(rows.length * 3 * VERTICES);
  rows.forEach((line, f) => {
    const cells = line.split(',');
    assert.equal(Number(cells[0]), f);
    for (let c = 0; c < 3 * VERTICES; c++)
      vertices[f * 3 * VERTICES + c] = cells[face] === '0' || cells[c + face + 1] === 'nan' ? NaN : Number(cells[c + face + 1]);
  });
  return { frames: rows.length, vertices };
}

test('faceMeshToMarks on a tracked GRID video gives the marks of `corpus import video --landmarks mesh`',
  { skip: skipTracked }, () => {
    const corpus = path.join(work, 'mesh'), kept = path.join(work, 'landmarks');
    execFileSync(cliPath, ['corpus', 'import', 'video', '--landmarks', 'mesh', path.join(gridDir, 'video', `${VIDEO_ID}.mpg`),
      '-o', corpus, '--keep-landmarks', kept], { stdio: 'pipe' });
    const info = JSON.parse(readFileSync(path.join(corpus, 'corpus.json'), 'utf8'));
    const layout = avhmm.faceMeshLayout(info.frame_rate_hz);
    assert.deepEqual(layout.markNames, info.marks.names);
    assert.equal(layout.markDim, info.marks.dim);
    assert.equal(layout.units, info.marks.units);
    assert.deepEqual(layout.referenceMarks, info.reference_marks);
    assert.equal(layout.headMotion, info.head_motion);
    assert.deepEqual(layout.featurePoints, info.marks.feature_points);
    assert.deepEqual(layout.neutral, info.neutral);

    const { frames, vertices } = readMeshCsv(path.join(kept, `${VIDEO_ID}.mesh.csv`));
    const faces = avhmm.faceMeshToMarks(vertices, frames);
    const expected = readMarks(path.join(corpus, `${VIDEO_ID}.marks.csv`));
    assert.equal(faces.length, expected.length);
    let worst = 0;
    for (let i = 0; i < faces.length; i++) {
      if (Number.isNaN(expected[i])) {
        assert.ok(Number.isNaN(faces[i]), `value ${i}: wasm ${faces[i]}, CLI NaN`);
        continue;
      }
      worst = Math.max(worst, Math.abs(faces[i] - expected[i]));
      assert.ok(Math.abs(faces[i] - expected[i]) <= 1e-9, `value ${i}: wasm ${faces[i]} vs CLI ${expected[i]}`);
    }
    const utterance = info.utterances[0];
    assert.deepEqual(avhmm.faceMeshNeutralFrames(faces, frames, 3), utterance.neutral_frames);
    console.log(`${VIDEO_ID}: ${frames} frames, ${faces.length} values, worst difference ${worst}`);
  });

// Vertex k of a made-up mesh at (100 + 7·(k mod 23), 80 + 5·⌊k / 23⌋) px, z = −k; in frame
// t the mouth opens by `open(t)` (the lower lip and chin move down) and the lip corners
// move sideways by `side(t)`; the head is shifted by (head, head / 2).
const markVertex = new Map();  // filled from the layout below: mark name → vertex
function syntheticVertices(frames, { open, side, head = () => 0, noFace = new Set() }) {
  const v = new Float64Array(frames * 3 * VERTICES);
  const lower = new Set(['lower_lip_outer_left', 'lower_lip_outer_left_mid', 'lower_lip_outer_mid',
    'lower_lip_outer_right_mid', 'lower_lip_outer_right', 'lower_lip_inner_left', 'lower_lip_inner_mid',
    'lower_lip_inner_right', 'chin'].map((n) => markVertex.get(n)));
  const corners = new Map([['lip_corner_right', -1], ['inner_lip_corner_right', -1], ['lip_corner_left', 1],
    ['inner_lip_corner_left', 1]].map(([n, s]) => [markVertex.get(n), s]));
  for (let t = 0; t < frames; t++) {
    for (let k = 0; k < VERTICES; k++) {
      const at = (t * VERTICES + k) * 3;
      if (noFace.has(t)) {
        v.fill(NaN, at, at + 3);
        continue;
      }
      const down = lower.has(k) ? open(t) * (k === markVertex.get('chin') ? 1.5 : 1) : 0;
      v[at] = 100 + 7 * (k % 23) + (corners.get(k) ?? 0) * side(t) + head(t);
      v[at + 1] = 80 + 5 * Math.floor(k / 23) + down + head(t) / 2;
      v[at + 2] = -k;
    }
  }
  return v;
}

test('faceMeshLayout is a layout trainModel accepts; faceMeshToMarks takes each mark from its vertex', () => {
  const layout = avhmm.faceMeshLayout(30);
  assert.equal(layout.frameRateHz, 30);
  assert.equal(layout.markNames.length, 30);
  assert.equal(layout.markDim, 2);
  assert.equal(layout.headMotion, 'similarity');
  assert.deepEqual(layout.neutral, { method: 'utterance_frames' });
  assert.equal(layout.featurePoints.upper_lip_inner_mid, '2.2');
  assert.ok(layout.referenceMarks.every((r) => layout.markNames.includes(r)));
  // Vertex k at x = k, y = 1000 + k in frame 0; frame 1 without a face (Float32Array in).
  const v = new Float32Array(2 * 3 * VERTICES).fill(NaN);
  for (let k = 0; k < VERTICES; k++) v.set([k, 1000 + k, 0], 3 * k);
  const faces = avhmm.faceMeshToMarks(v, 2);
  assert.ok(faces instanceof Float64Array);
  assert.equal(faces.length, 2 * 60);
  for (let m = 0; m < 30; m++) assert.equal(faces[30 + m], 1000 + faces[m], layout.markNames[m]);
  assert.ok(faces.subarray(60).every(Number.isNaN));
  // The vertices web/face/feature_points.json gives the inner-lip midpoints and the chin.
  const name = (n) => faces[layout.markNames.indexOf(n)];
  assert.equal(name('upper_lip_inner_mid'), 13);
  assert.equal(name('lower_lip_inner_mid'), 14);
  assert.equal(name('chin'), 152);
  assert.equal(new Set(faces.subarray(0, 30)).size, 30);
});

test('resampleTrackedFrames: exact on linear motion, NaN across a gap or outside the tracked span', () => {
  const times = [0.01, 0.05, 0.09, 0.30, 0.34];  // a 0.21 s gap between 0.09 and 0.30
  const faces = new Float64Array(times.flatMap((t) => [2 + 10 * t, -3 * t]));
  const out = avhmm.resampleTrackedFrames(times, faces, 25, 0.1);
  assert.equal(out.length, 2 * 9);  // frames 0..8: 0.34 s · 25 → 8
  for (let k = 0; k < 9; k++) {
    const t = k / 25;
    if (k === 0 || (t > 0.09 && t < 0.30)) {
      assert.ok(Number.isNaN(out[2 * k]) && Number.isNaN(out[2 * k + 1]), `frame ${k} missing`);
    } else {
      assert.ok(Math.abs(out[2 * k] - (2 + 10 * t)) < 1e-12, `frame ${k}`);
      assert.ok(Math.abs(out[2 * k + 1] + 3 * t) < 1e-12, `frame ${k}`);
    }
  }
  assert.equal(avhmm.resampleTrackedFrames(times, faces, 25, 0.1, 12).length, 24);  // later frames NaN
  assert.throws(() => avhmm.resampleTrackedFrames([0, 0.1, 0.05], new Float64Array(3), 25, 0.1),
    { message: /^resampling: times\[2\] = 0\.05 s is not after times\[1\] = 0\.1 s/ });
  assert.throws(() => avhmm.resampleTrackedFrames([0, 0.1], new Float64Array(3), 25, 0.1),
    { message: /^resampleTrackedFrames: faces has 3 values, not a positive multiple of the 2 times/ });
  assert.throws(() => avhmm.resampleTrackedFrames([0, 0.1], new Float64Array(2), 25, 0),
    { message: /max gap 0 s/ });
  assert.throws(() => avhmm.resampleTrackedFrames([0, 0.1], [1, 2], 25, 0.1),
    { message: 'resampleTrackedFrames: faces must be a Float32Array or Float64Array' });
});

test('bad vertices throw naming the frame or the size', () => {
  assert.throws(() => avhmm.faceMeshToMarks(new Float64Array(3 * VERTICES + 1), 1),
    { message: /^faceMeshToMarks: vertices has 1405 values, expected frames · 468 · 3/ });
  const v = new Float64Array(2 * 3 * VERTICES);
  v[3 * VERTICES + 3 * 13 + 1] = Infinity;
  assert.throws(() => avhmm.faceMeshToMarks(v, 2), { message: 'face-mesh vertices: frame 1 has a face but vertex 13 is not finite' });
  assert.throws(() => avhmm.faceMeshToMarks(Array.from(v), 2), { message: /must be a Float32Array or Float64Array/ });
});

test('a corpus from synthetic face-mesh vertices, tracked at jittered times, trains', () => {
  const fps = 25, rate = 11025;
  const layout = avhmm.faceMeshLayout(fps);
  // Which vertex each mark takes: faceMeshToMarks of vertex k at x = k.
  const probe = new Float64Array(3 * VERTICES).map((_, c) => (c % 3 === 0 ? c / 3 : 0));
  const probed = avhmm.faceMeshToMarks(probe, 1);
  layout.markNames.forEach((n, m) => markVertex.set(n, probed[m]));
  const utterances = Array.from({ length: 4 }, (_, u) => {
    const seconds = 1.6, tracked = Math.round(seconds * 30);
    // The webcam's frames: ~30 fps with jitter, one dropped stretch, two frames without a face.
    const times = Array.from({ length: tracked }, (_, i) => i / 30 + 0.004 * Math.sin(7 * i + u));
    times.splice(20, 3);
    const envelope = (t) => Math.sin(Math.PI * (2 + u) * t / seconds * 2) ** 2;
    const vertices = syntheticVertices(times.length, {
      open: (i) => 8 * envelope(times[i]),
      side: (i) => 0.5 * Math.sin(5 * times[i] + u),
      head: (i) => 2 * u + 0.3 * times[i],
      noFace: new Set([30, 31]),
    });
    const marks = avhmm.faceMeshToMarks(vertices, times.length);
    const frames = Math.round(seconds * fps);
    const faces = avhmm.resampleTrackedFrames(times, marks, fps, 0.1, frames);
    assert.equal(faces.length, frames * 60);
    const n = Math.round(frames * rate / fps);
    const samples = new Float32Array(n).map((_, i) => 0.2 * envelope(i / rate) * Math.sin(2 * Math.PI * (150 + 20 * u) * i / rate));
    return { id: `me${u}`, samples, sampleRateHz: rate, faces, frames, neutralFrames: avhmm.faceMeshNeutralFrames(faces, frames) };
  });
  // The frames around the missing ones are missing too; frame 0 is before the first tracked time for some.
  assert.ok(utterances.every((u) => u.faces.some(Number.isNaN)));
  const trained = avhmm.trainModel({ name: 'synthetic-mesh', layout, utterances },
    { states: 2, mixtures: 1, covariance: 'diagonal', context: 1, iterations: 3, kernel: 'portable' });
  assert.equal(trained.summary.components, 2);
  assert.ok(trained.summary.basisFramesSkipped > 0, 'missing frames are skipped');
  assert.deepEqual(JSON.parse(trained.json).visual.mark_names, layout.markNames);
  avhmm.loadModel(trained.json, trained.blob).dispose();
});
