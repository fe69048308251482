#!/usr/bin/env node
// Writes the project's test avatar, build/face/avhmm_test_avatar.glb: MediaPipe's canonical
// face (the neutral face web/face/FaceModel.js prepares: lips closed, mouth and eyes cut
// open) in metres, with vertex colours, eyeballs, a dark mouth cavity behind the lips, and ARKit-named
// morph targets whose shapes are the project's own FAP deformer (web/face/FapDeformer.js)
// driven by one FAP pattern per blendshape (ARKIT_FAP_PATTERNS below). So the browser tests
// and the demo have an avatar with morph targets without downloading one; `make face` runs it.
//
//   node tools/face/make_test_avatar.mjs [--out build/face/avhmm_test_avatar.glb]
//
// A pattern is the FAP values (FAPU) of the blendshape at weight 1; the morph target is the
// deformed mesh minus the neutral one (positions and normals). The patterns invert the core's
// FAP → blendshape mapping (core/avhmm/fap/blendshapes.h at MouthScales' defaults): each is
// the FAP change that brings its blendshape to 1 there, so this avatar driven by
// frame.blendshapes moves about as the MPEG-4 face driven by the frame's FAPs (jawOpen = 1 is
// open_jaw 300, the 99th percentile of the shipped model's GRID output, not the standard's
// 1080). Where the mapping reads one contour, the other follows it (inner with outer) so the
// lip moves as a whole. Left/Right are the face's own (MPEG-4 +x, the "l" FAPs), as in ARKit.
import { mkdirSync, readFileSync, renameSync, writeFileSync } from 'node:fs';
import path from 'node:path';
import { fileURLToPath, pathToFileURL } from 'node:url';

import { ensureCanonicalFaceMesh } from './extract_face_mesh.mjs';
import { writeGlb } from './glb_writer.mjs';
import { FaceModel } from '../../web/face/FaceModel.js';

const root = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '../..');
export const defaultAvatarOutput = path.join(root, 'build/face/avhmm_test_avatar.glb');

/** FAP values (FAPU) of each ARKit jaw/mouth blendshape at weight 1 (see the file header). */
export const ARKIT_FAP_PATTERNS = {
  jawOpen: { 3: 300 },                                     // jaw_open 300
  jawForward: { 14: 400 },                                 // jaw_thrust 400
  jawLeft: { 15: -200 }, jawRight: { 15: 200 },             // jaw_shift 200; shift_jaw's + is toward the face's right
  // Lips closed by the jaw's opening (ARKit pairs it with jawOpen): upper lip down, lower up, 150 each.
  mouthClose: { 4: 150, 8: 150, 9: 150, 51: 150, 55: 150, 56: 150, 5: 150, 10: 150, 11: 150, 52: 150, 57: 150, 58: 150 },
  // Funnel = rounding · opening: lips forward 300 and apart by lip_gap 430, corners in.
  mouthFunnel: { 16: 300, 17: 300, 4: -215, 8: -150, 9: -150, 5: -215, 10: -150, 11: -150, 6: -60, 7: -60, 53: -60, 54: -60 },
  // Pucker = rounding · (1 − opening): lips forward 300 and gathered, still in contact.
  mouthPucker: { 16: 300, 17: 300, 6: -120, 7: -120, 53: -120, 54: -120 },
  mouthLeft: { 6: 250, 53: 250, 7: -250, 54: -250 }, mouthRight: { 6: -250, 53: -250, 7: 250, 54: 250 },  // mouth_shift 250
  // Corner raise relative to the jaw, corner_raise 200 (~4 mm).
  mouthSmileLeft: { 12: 200, 59: 200 }, mouthSmileRight: { 13: 200, 60: 200 },
  mouthFrownLeft: { 12: -200, 59: -200 }, mouthFrownRight: { 13: -200, 60: -200 },
  // The mapping never sets dimples (no FAP moves a corner backward): a slight outward, upward corner.
  mouthDimpleLeft: { 6: 20, 53: 20, 12: 15, 59: 15 }, mouthDimpleRight: { 7: 20, 54: 20, 13: 15, 60: 15 },
  mouthStretchLeft: { 6: 20, 53: 20 }, mouthStretchRight: { 7: 20, 54: 20 },  // corner_widen 20
  // Rolls: the outer contour moves toward the inner one by lip_roll 200 (the red lip turns in;
  // the mapping reads the roll only where both contours are given, so the inner one is, at 0).
  mouthRollLower: { 52: 200, 57: 200, 58: 200, 5: 0, 10: 0, 11: 0 },
  mouthRollUpper: { 51: 200, 55: 200, 56: 200, 4: 0, 8: 0, 9: 0 },
  mouthShrugLower: { 18: 200, 52: 120 },                   // chin_raise 200, lower lip up 120 in contact
  mouthShrugUpper: { 51: -40, 4: -40, 52: 40, 5: 40 },     // upper_lip_raise 40, the lower lip following (in contact)
  mouthPressLeft: { 8: 50, 10: 50 }, mouthPressRight: { 9: 50, 11: 50 },  // the side's gap −lip_press 100
  // One side's lower lip down / upper lip up; the mapping reads a side as its mean with the
  // midline, and an upper lip up only with the lips apart (beyond contact_band 50).
  mouthLowerDownLeft: { 10: -240, 57: -240 }, mouthLowerDownRight: { 11: -240, 58: -240 },  // lower_lip_drop 120
  mouthUpperUpLeft: { 4: -50, 51: -50, 8: -60, 55: -60 }, mouthUpperUpRight: { 4: -50, 51: -50, 9: -60, 56: -60 },  // upper_lip_raise 40
};

/** Area-weighted vertex normals [3V] of a triangle mesh (as three.js computeVertexNormals). */
export function vertexNormals(positions, indices) {
  const n = new Float32Array(positions.length);
  for (let t = 0; t < indices.length; t += 3) {
    const [a, b, c] = [indices[t], indices[t + 1], indices[t + 2]].map((v) => 3 * v);
    const ux = positions[b] - positions[a], uy = positions[b + 1] - positions[a + 1], uz = positions[b + 2] - positions[a + 2];
    const vx = positions[c] - positions[a], vy = positions[c + 1] - positions[a + 1], vz = positions[c + 2] - positions[a + 2];
    const nx = uy * vz - uz * vy, ny = uz * vx - ux * vz, nz = ux * vy - uy * vx;
    for (const i of [a, b, c]) { n[i] += nx; n[i + 1] += ny; n[i + 2] += nz; }
  }
  for (let i = 0; i < n.length; i += 3) {
    const l = Math.hypot(n[i], n[i + 1], n[i + 2]) || 1;
    n[i] /= l; n[i + 1] /= l; n[i + 2] /= l;
  }
  return n;
}

/** The back half of an ellipsoid (a bowl open toward +z) centred at `c` with radii `r`. */
function cavityBowl(c, r, rings = 10, segments = 24) {
  const positions = [], indices = [];
  for (let i = 0; i <= rings; i++) {
    const polar = (Math.PI / 2) * (i / rings);  // 0 at the back pole, π/2 at the rim
    for (let j = 0; j <= segments; j++) {
      const az = (2 * Math.PI * j) / segments;
      positions.push(c[0] + r[0] * Math.sin(polar) * Math.cos(az), c[1] + r[1] * Math.sin(polar) * Math.sin(az), c[2] - r[2] * Math.cos(polar));
    }
  }
  for (let i = 0; i < rings; i++) {
    for (let j = 0; j < segments; j++) {
      const a = i * (segments + 1) + j, b = a + segments + 1;
      indices.push(a, a + 1, b, b, a + 1, b + 1);
    }
  }
  const p = Float32Array.from(positions), idx = Uint32Array.from(indices);
  return { positions: p, indices: idx, normals: vertexNormals(p, idx) };
}

/**
 * An eyeball behind an eye opening ({centre, width}), as web/face/EyeBall.js places it: a
 * sphere coloured by the angle from the viewer (+z): pupil, iris, sclera (linear RGB).
 */
function eyeBall(opening, rings = 24, segments = 32) {
  const r = 0.47 * opening.width, [cx, cy, cz] = opening.centre, c = [cx, cy, cz - 0.6 * r];
  const positions = [], colors = [], indices = [];
  for (let i = 0; i <= rings; i++) {
    const polar = (Math.PI * i) / rings;  // 0 toward the viewer
    for (let j = 0; j <= segments; j++) {
      const az = (2 * Math.PI * j) / segments;
      positions.push(c[0] + 1.2 * r * Math.sin(polar) * Math.cos(az), c[1] + 1.05 * r * Math.sin(polar) * Math.sin(az), c[2] + r * Math.cos(polar));
      colors.push(...(polar < 0.19 ? [0.01, 0.01, 0.01] : polar < 0.42 ? [0.07, 0.15, 0.2] : [0.8, 0.76, 0.72]));
    }
  }
  for (let i = 0; i < rings; i++) {
    for (let j = 0; j < segments; j++) {
      const a = i * (segments + 1) + j, b = a + segments + 1;
      indices.push(a, b, a + 1, b, b + 1, a + 1);
    }
  }
  const p = Float32Array.from(positions), idx = Uint32Array.from(indices);
  return { positions: p, colors: Float32Array.from(colors), indices: idx, normals: vertexNormals(p, idx) };
}

/** Builds the avatar's GLB bytes from the canonical mesh, the annotation and the core's FAP table. */
export function buildTestAvatar({ mesh, annotation, fapTable, patterns = ARKIT_FAP_PATTERNS, metresPerUnit = 0.01 }) {
  const model = new FaceModel(mesh, annotation, fapTable);
  const neutral = model.positions, deformed = new Float32Array(neutral.length);
  const neutralNormals = vertexNormals(neutral, model.indices);
  const scale = (array) => array.map((v) => v * metresPerUnit);
  const targets = Object.entries(patterns).map(([name, faps]) => {
    model.deformer.deform(faps, deformed);
    const positions = new Float32Array(neutral.length), normals = vertexNormals(deformed, model.indices);
    for (let i = 0; i < neutral.length; i++) { positions[i] = (deformed[i] - neutral[i]) * metresPerUnit; normals[i] -= neutralNormals[i]; }
    return { name, positions, normals };
  });
  const { mw0 } = model.fapu, [, lipY, lipZ] = model.position(model.featurePoints['2.2']);
  const bowl = cavityBowl([0, lipY - 0.2 * mw0, lipZ - 0.3 * mw0], [0.62 * mw0, 0.5 * mw0, 0.5 * mw0]);
  return writeGlb({
    meshes: [
      { name: 'avhmm_face', primitives: [{ positions: scale(neutral), normals: neutralNormals, colors: model.colors, indices: model.indices,
        targets, material: { name: 'skin', roughness: 0.6 } }] },
      { name: 'mouth_cavity', primitives: [{ positions: scale(bowl.positions), normals: bowl.normals, indices: bowl.indices,
        material: { name: 'cavity', color: [0.12, 0.02, 0.02], roughness: 0.9, doubleSided: true } }] },
      ...model.eyes.map((opening, i) => {
        const eye = eyeBall(opening);
        return { name: `eye_${i ? 'right' : 'left'}`, primitives: [{ positions: scale(eye.positions), normals: eye.normals, colors: eye.colors,
          indices: eye.indices, material: { name: 'eye', roughness: 0.3 } }] };
      }),
    ],
    generator: 'avhmm tools/face/make_test_avatar.mjs',
  });
}

/** Loads the inputs (the FAP table from the built wasm module) and writes the GLB atomically; returns its path. */
export async function makeTestAvatar(out = defaultAvatarOutput) {
  const wasmModule = path.join(root, 'build/wasm/wasm/avhmm.mjs');
  let avhmm;
  try {
    avhmm = await (await import(pathToFileURL(wasmModule).href)).loadAvhmm();
  } catch (error) {
    throw new Error(`the test avatar needs the FAP table of the built wasm module (${wasmModule}; run \`make wasm\`): ${error.message}`);
  }
  const mesh = JSON.parse(readFileSync(ensureCanonicalFaceMesh(), 'utf8'));
  const annotation = JSON.parse(readFileSync(path.join(root, 'web/face/feature_points.json'), 'utf8'));
  const glb = buildTestAvatar({ mesh, annotation, fapTable: avhmm.fapTable() });
  mkdirSync(path.dirname(out), { recursive: true });
  writeFileSync(`${out}.tmp`, glb);
  renameSync(`${out}.tmp`, out);
  return out;
}

if (process.argv[1] && path.resolve(process.argv[1]) === fileURLToPath(import.meta.url)) {
  const i = process.argv.indexOf('--out');
  const out = await makeTestAvatar(i > 0 ? path.resolve(process.argv[i + 1]) : defaultAvatarOutput);
  console.log(`test avatar: ${Object.keys(ARKIT_FAP_PATTERNS).length} ARKit morph targets → ${path.relative(root, out)}`);
}
