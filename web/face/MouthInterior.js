// What the open mouth shows: a dark cavity, upper teeth and gums fixed to the skull, and
// lower teeth, gums and tongue that follow the jaw (FapDeformer's jaw angle and shift).
// Sized from the face's mouth width MW0 and placed behind the inner lip contour.
import * as THREE from 'three';

import { VertexLitMaterial } from './VertexLitMaterial.js';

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
    const archRadius = 0.5 * mw0;
    const archCentreZ = lipZ - 0.2 * mw0 - archRadius;  // the arch's front sits just behind the lips

    // Cavity: the inside wall of an ellipsoid (BackSide), very dark red.
    const cavity = new THREE.Mesh(keep(new THREE.SphereGeometry(1, 32, 24)),
      material({ color: 0x1a0505, side: THREE.BackSide }));
    cavity.scale.set(0.62 * mw0, 0.5 * mw0, 0.5 * mw0);
    cavity.position.set(0, lipY - 0.2 * mw0, lipZ - 0.55 * mw0);
    this.group.add(cavity);

    const teethMaterial = material({ color: 0xf0ece2, specular: 0.2, side: THREE.DoubleSide });
    const gumMaterial = material({ color: 0xa04a4a, side: THREE.DoubleSide });
    const arch = (height, radius, y, mat, angle = 0.95) => {
      const g = keep(new THREE.CylinderGeometry(radius, radius * 0.96, height, 32, 1, true, -angle, 2 * angle));
      const m = new THREE.Mesh(g, mat);
      m.position.set(0, y, archCentreZ);
      return m;
    };
    const toothHeight = 0.16 * mw0;
    // Upper teeth: their edge a little below the lip line, as when the lips part.
    this.group.add(arch(toothHeight, archRadius, lipY + 0.03 * mw0, teethMaterial));
    this.group.add(arch(0.12 * mw0, archRadius * 1.02, lipY + 0.03 * mw0 + 0.13 * mw0, gumMaterial));
    // Lower teeth, gums and tongue ride on the jaw.
    this.jaw.add(arch(toothHeight * 0.85, archRadius * 0.94, lipY - 0.11 * mw0, teethMaterial, 0.85));
    this.jaw.add(arch(0.12 * mw0, archRadius * 0.96, lipY - 0.1 * mw0 - 0.13 * mw0, gumMaterial));
    const tongue = new THREE.Mesh(keep(new THREE.SphereGeometry(1, 24, 16)), material({ color: 0x9a3c3c }));
    tongue.scale.set(0.36 * mw0, 0.1 * mw0, 0.42 * mw0);
    tongue.position.set(0, lipY - 0.22 * mw0, archCentreZ + 0.1 * mw0);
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
