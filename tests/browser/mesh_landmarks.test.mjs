// tools/track/mesh_landmarks.mjs (the MediaPipe face mesh in headless Chromium, per decoded
// video frame) against the face-api landmarks of ../shared/data/grid_s1/landmarks68 on three
// GRID s1 clips: the mesh's inner-lip opening |v14 - v13| follows face-api's |p66 - p62|
// with r >= 0.9 in every clip (issue 21's acceptance; 0.905-0.989 measured with the lip
// refinement on the 50 clips with video, bbaf2n the lowest: the mesh closes the lips to
// 0.0-0.2 px where face-api keeps 1.6-4.8 px of jitter), the rows are the same frames (r is largest at lag 0
// of -2..2, so no frame is dropped or repeated by the decoding), and the file layout is what
// the importer reads; --frame-rate resamples to the frames shown at k / R s. lgbf8n's frames 0-11 are broken grey frames in the source (face-api
// found no face there), so only frames both trackers found count.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { execFileSync, spawnSync } from 'node:child_process';
import { mkdtempSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import path from 'node:path';

import { needsShared, root, sharedDir } from '../support/paths.mjs';
import { pearson } from '../support/stats.mjs';

const skip = needsShared('data/grid_s1/video/bbaf2n.mpg');
const CLIPS = ['bbaf2n', 'lbiq1s', 'lgbf8n'];
const script = path.join(root, 'tools/track/mesh_landmarks.mjs');
let work;

function rows(file) {
  return readFileSync(file, 'utf8').split('\n').filter((l) => l && !l.startsWith('#'));
}

/** Inner-lip opening per frame (NaN where no face): mesh vertices 13/14 or iBUG 62/66. */
function meshOpening(file) {
  const [header, ...data] = rows(file);
  const h = header.split(',');
  const col = (name) => h.indexOf(name);
  return data.map((line) => {
    const v = line.split(',').map(Number);
    return Math.hypot(v[col('x14')] - v[col('x13')], v[col('y14')] - v[col('y13')]);
  });
}
function faceApiOpening(id) {
  const [header, ...data] = rows(path.join(sharedDir, 'data/grid_s1/landmarks68', `${id}.csv`));
  const h = header.split(',');
  const col = (name) => h.indexOf(name);
  return data.map((line) => {
    const v = line.split(',').map(Number);
    return Math.hypot(v[col('x66')] - v[col('x62')], v[col('y66')] - v[col('y62')]);
  });
}
function rAtLag(mesh, faceApi, lag) {
  const a = [], b = [];
  for (let f = 2; f < faceApi.length - 2; ++f) {
    const m = mesh[f + lag], l = faceApi[f];
    if (Number.isFinite(m) && Number.isFinite(l)) { a.push(m); b.push(l); }
  }
  return pearson(a, b);
}

before(() => {
  if (skip) return;
  work = mkdtempSync(path.join(tmpdir(), 'avhmm-mesh-'));
  const args = ['--refine'];
  for (const id of CLIPS) args.push(path.join(sharedDir, 'data/grid_s1/video', `${id}.mpg`), '-o', path.join(work, `${id}.csv`));
  execFileSync(process.execPath, [script, ...args], { stdio: 'pipe' });
});
after(() => { if (work) rmSync(work, { recursive: true, force: true }); });

test('the mesh inner-lip opening agrees with face-api on every GRID clip (r >= 0.9, at lag 0)', { skip }, () => {
  for (const id of CLIPS) {
    const file = path.join(work, `${id}.csv`);
    const lines = rows(file);
    assert.equal(lines.length, 1 + 75, `${id}: header + one row per decoded frame`);
    assert.equal(lines[0].split(',').length, 3 + 3 * 468);
    assert.match(lines[0], /^frame,t_s,face,x0,/);
    assert.equal(lines[3].split(',')[1], '0.08', 'frame 2 at 2 / 25 s');
    assert.match(readFileSync(file, 'utf8').split('\n')[0], /^# mesh_landmarks width=360 height=288 fps=25 vertices=468 /);
    const mesh = meshOpening(file), faceApi = faceApiOpening(id);
    assert.equal(mesh.length, faceApi.length, id);
    const r = rAtLag(mesh, faceApi, 0);
    console.log(`${id}: inner-lip opening r = ${r.toFixed(3)}`);
    assert.ok(r >= 0.9, `${id}: r ${r.toFixed(3)} < 0.9`);
    for (const lag of [-2, -1, 1, 2]) {
      const other = rAtLag(mesh, faceApi, lag);
      assert.ok(other < r, `${id}: r at lag ${lag} (${other.toFixed(3)}) >= at lag 0 (${r.toFixed(3)}): frames shifted`);
    }
  }
});

test('--frame-rate 12.5 resamples: row k is the frame shown at k / 12.5 s (face-api frame 2k)', { skip }, () => {
  const out = path.join(work, 'half.csv');
  execFileSync(process.execPath, [script, '--refine', '--frame-rate', '12.5',
    path.join(sharedDir, 'data/grid_s1/video/bbaf2n.mpg'), '-o', out], { stdio: 'pipe' });
  assert.match(readFileSync(out, 'utf8').split('\n')[0], / fps=12\.5 .*resampled=fps_filter /);
  const mesh = meshOpening(out);
  assert.equal(mesh.length, 38);  // 3 s at 12.5 fps, the last frame at 2.96 s
  const faceApi = faceApiOpening('bbaf2n');
  const even = mesh.map((_, k) => faceApi[2 * k]);
  const r = pearson(mesh, even);
  const odd = pearson(mesh.slice(0, 37), mesh.slice(0, 37).map((_, k) => faceApi[2 * k + 1]));
  console.log(`bbaf2n at 12.5 fps: r ${r.toFixed(3)} against face-api frames 2k, ${odd.toFixed(3)} against 2k + 1`);
  assert.ok(r >= 0.9, `r ${r.toFixed(3)}`);
  assert.ok(r > odd, 'the resampled frames are the even ones');
});

test('a file that is not a video fails naming it, with exit status 3', { skip }, () => {
  const bogus = path.join(work, 'not_a_video.mp4');
  writeFileSync(bogus, 'this is text, not a video\n');
  const r = spawnSync(process.execPath, [script, bogus, '-o', path.join(work, 'x.csv')], { encoding: 'utf8' });
  assert.equal(r.status, 3, r.stderr);
  assert.match(r.stderr, /not_a_video\.mp4: not a video ffmpeg can decode/);
});
