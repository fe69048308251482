// What the open mouth shows: a dark red-brown cavity (lighter near the lips, darker deep in
// and under the palate), upper teeth and gums fixed to the skull, and lower teeth, gums and
// tongue that follow the jaw (FapDeformer's jaw angle and shift). Sized from the face's mouth
// width MW0 (≈ 50 mm on an adult): teeth are single boxes with real widths (central incisor
// 8.5 mm, lateral 6.5, canine 7.5, premolars 7), set along a parabolic dental arch just behind
// the lips, so the gaps between them read as separate teeth; the upper incisors' edge sits
// 3.5 mm below the lip line with the lower incisors behind them (overbite), as in a relaxed face.
import * as THREE from 'three';
import { mergeGeometries } from 'three/addons/utils/BufferGeometryUtils.js';

import { VertexLitMaterial } from './VertexLitMaterial.js';

const MM = 1 / 50;  // one millimetre in MW0 units
// Per side, from the midline: [width, visible height] in mm.
const UPPER_TEETH = [[8.5, 10], [6.5, 8.5], [7.5, 9.5], [7, 7.5], [6.5, 7]];
const LOWER_TEETH = [[5.5, 8.5], [6, 8.5], [7, 9], [7, 7.5], [7, 7]];

/** The dental arch: x = a sin t, z = −b (1 − cos t); returns points spaced by arc length s (MW0 units). */
function archPoint(a, b, s) {
  let t = 0, travelled = 0;
  const dt = 0.002;
  while (travelled < s && t < Math.PI / 2) {
    const dx = a * Math.cos(t), dz = b * Math.sin(t);
    travelled += Math.hypot(dx, dz) * dt;
    t += dt;
  }
  return { x: a * Math.sin(t), z: -b * (1 - Math.cos(t)), angle: Math.atan2(b * Math.sin(t), a * Math.cos(t)) };
}

/** Colours a geometry per vertex: f(position) → [r, g, b]. */
function paint(geometry, f) {
  const p = geometry.attributes.position, colors = new Float32Array(3 * p.count);
  for (let v = 0; v < p.count; v++) colors.set(f(p.getX(v), p.getY(v), p.getZ(v)), 3 * v);
  geometry.setAttribute('color', new THREE.BufferAttribute(colors, 3));
  return geometry;
}

const mix = (a, b, t) => a.map((x, i) => x + (b[i] - x) * Math.min(1, Math.max(0, t)));
const rgb = (hex) => { const c = new THREE.Color(hex); return [c.r, c.g, c.b]; };  // linear

/**
 * One row of teeth as a single geometry: `teeth` per side ([width, height] mm), along an arch
 * with half-width a and depth b (MW0 units), the biting edge at y = 0, growing toward `up` (±1).
 */
function toothRow(teeth, a, b, up, mw0) {
  const parts = [];
  const enamel = rgb(0xddd3bc), shade = rgb(0x8a7d64);
  for (const side of [1, -1]) {
    let s = 0;
    teeth.forEach(([width, height], i) => {
      const w = width * MM, h = height * MM, gap = 0.35 * MM;
      const at = archPoint(a, b, s + w / 2);
      s += w + gap;
      const depth = (i < 3 ? 2.5 : 6) * MM;  // incisors and canines are thin at the edge; premolars broad
      const g = new THREE.BoxGeometry(w * mw0, h * mw0, depth * mw0);
      g.translate(0, (up * h * mw0) / 2, (-depth * mw0) / 2);
      // Deeper teeth and the part near the gum are in the lips' shadow.
      const back = i / (teeth.length - 1);
      paint(g, (x, y) => mix(enamel, shade, 0.55 * back + 0.35 * ((up * y) / (h * mw0))));
      g.rotateY(side * at.angle);
      g.translate(side * at.x * mw0, 0, at.z * mw0);
      parts.push(g);
    });
  }
  const row = mergeGeometries(parts);
  parts.forEach((g) => g.dispose());
  return row;
}

/** A gum band along the arch (a curved ribbon) from y0 to y1 (mesh units), facing forward. */
function gumBand(a, b, y0, y1, mw0, color) {
  const segments = 24, positions = [], indices = [];
  for (let i = 0; i <= segments; i++) {
    const t = -Math.PI / 2.2 + (i / segments) * (2 * Math.PI / 2.2);
    const x = a * Math.sin(t) * mw0, z = -b * (1 - Math.cos(t)) * mw0 + 0.5 * MM * mw0;
    positions.push(x, y0, z, x, y1, z);
    if (i < segments) indices.push(2 * i, 2 * i + 2, 2 * i + 1, 2 * i + 1, 2 * i + 2, 2 * i + 3);
  }
  const g = new THREE.BufferGeometry();
  g.setAttribute('position', new THREE.Float32BufferAttribute(positions, 3));
  g.setIndex(indices);
  g.computeVertexNormals();
  return paint(g, () => rgb(color));
}

export class MouthInterior {
  /**
   * @param {object} o
   * @param {number[]} o.upperLip inner upper-lip midpoint (FP 2.2) on the neutral face
   * @param {number} o.mw0 mouth width
   * @param {number[]} o.pivot the jaw's effective pivot
   * @param {THREE.Camera} o.camera the lights are fixed to it (VertexLitMaterial)
   */
  constructor({ upperLip, mw0, pivot, camera }) {
    this.group = new THREE.Group();
    this.jaw = new THREE.Group();  // rotated about the pivot
    this.pivot = pivot;
    this.disposables = [];
    const material = (options) => { const m = new VertexLitMaterial(camera, { specular: 0.02, ...options }); this.disposables.push(m); return m; };
    const keep = (g) => { this.disposables.push(g); return g; };
    const [, lipY, lipZ] = upperLip;
    const front = lipZ - 9 * MM * mw0;  // the incisors' labial face, behind the lips (≈ 9 mm thick)

    // Cavity: the inside wall of an ellipsoid, normals turned inward so it is lit from the
    // mouth opening; coloured lighter near the lips and dark red-brown deep in and up under the palate.
    const cavityGeometry = keep(new THREE.SphereGeometry(1, 32, 24));
    const normals = cavityGeometry.attributes.normal;
    for (let i = 0; i < normals.array.length; i++) normals.array[i] = -normals.array[i];
    const near = rgb(0x6e2a26), deep = rgb(0x1e0807);
    paint(cavityGeometry, (x, y, z) => mix(near, deep, 0.75 * (1 - z) / 2 + 0.3 * Math.max(0, y) + 0.15));
    const cavity = new THREE.Mesh(cavityGeometry, material({ side: THREE.BackSide }));
    cavity.scale.set(0.62 * mw0, 0.5 * mw0, 0.5 * mw0);
    cavity.position.set(0, lipY - 0.2 * mw0, lipZ - 0.55 * mw0);
    this.group.add(cavity);

    const enamel = material({ specular: 0.18, shininess: 24 });
    const gums = material({ specular: 0.08, side: THREE.DoubleSide });
    // Upper teeth and gums, fixed to the skull: incisal edge 3.5 mm below the lip line.
    const upper = new THREE.Mesh(keep(toothRow(UPPER_TEETH, 0.42, 0.62, 1, mw0)), enamel);
    upper.position.set(0, lipY - 3.5 * MM * mw0, front);
    this.group.add(upper);
    const upperGum = new THREE.Mesh(keep(gumBand(0.43, 0.62, 7 * MM * mw0, 14 * MM * mw0, mw0, 0xa8524e)), gums);
    upperGum.position.set(0, lipY - 3.5 * MM * mw0, front);
    this.group.add(upperGum);

    // Lower teeth, gums and tongue ride on the jaw: incisal edge 1 mm above the upper
    // incisors' and 2.5 mm behind them when the jaw is closed.
    const lowerY = lipY - 2.5 * MM * mw0, lowerZ = front - 2.5 * MM * mw0;
    const lower = new THREE.Mesh(keep(toothRow(LOWER_TEETH, 0.38, 0.58, -1, mw0)), enamel);
    lower.position.set(0, lowerY, lowerZ);
    this.jaw.add(lower);
    const lowerGum = new THREE.Mesh(keep(gumBand(0.39, 0.58, -14 * MM * mw0, -7 * MM * mw0, mw0, 0x9c4844)), gums);
    lowerGum.position.set(0, lowerY, lowerZ);
    this.jaw.add(lowerGum);
    // The tongue: its tip just behind the lower incisors, its top a few mm below their edges.
    const tongueGeometry = keep(new THREE.SphereGeometry(1, 24, 16));
    paint(tongueGeometry, (x, y) => mix(rgb(0x7a2a2c), rgb(0xb4575a), 0.5 + 0.5 * y));
    const tongue = new THREE.Mesh(tongueGeometry, material({ specular: 0.12 }));
    tongue.scale.set(0.33 * mw0, 0.1 * mw0, 0.4 * mw0);
    tongue.position.set(0, lowerY - 7 * MM * mw0, lowerZ - 0.42 * mw0);
    this.jaw.add(tongue);

    this.jawPivot = new THREE.Group();
    this.jawPivot.position.set(pivot[0], pivot[1], pivot[2]);
    this.jaw.position.set(-pivot[0], -pivot[1], -pivot[2]);
    this.jawPivot.add(this.jaw);
    this.group.add(this.jawPivot);
  }

  /** Follows the jaw: rotation `angle` (rad, about +x at the pivot) and `shift` [x, y, z]. */
  setJaw(angle, shift) {
    this.jawPivot.rotation.x = angle;
    this.jawPivot.position.set(this.pivot[0] + shift[0], this.pivot[1] + shift[1], this.pivot[2] + shift[2]);
  }

  dispose() {
    this.disposables.forEach((d) => d.dispose());
  }
}
