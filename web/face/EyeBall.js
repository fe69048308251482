// An eyeball seen through the face mesh's eye opening: a white sclera, a coloured iris and
// a dark pupil as spherical caps facing the viewer (+z), and a glossy cornea highlight.
import * as THREE from 'three';

import { VertexLitMaterial } from './VertexLitMaterial.js';

export class EyeBall {
  /**
   * @param {{centre:number[], width:number}} opening the eye opening measured on the mesh
   * @param {THREE.Camera} camera the lights are fixed to it (VertexLitMaterial)
   * @param {number} [irisColor]
   */
  constructor(opening, camera, irisColor = 0x4a6a7a) {
    const radius = 0.47 * opening.width;
    this.group = new THREE.Group();
    this.group.position.set(opening.centre[0], opening.centre[1], opening.centre[2] - 0.6 * radius);
    this.group.scale.set(1.2, 1.05, 1);  // wide enough to fill the corners of the opening
    this.materials = [
      new VertexLitMaterial(camera, { color: 0xe8e2da, specular: 0.35, shininess: 60 }),
      new VertexLitMaterial(camera, { color: irisColor, specular: 0.35, shininess: 60 }),
      new VertexLitMaterial(camera, { color: 0x050505, specular: 0.5, shininess: 80 }),
    ];
    const cap = (r, angle) => new THREE.SphereGeometry(r, 32, 8, 0, Math.PI * 2, 0, angle).rotateX(Math.PI / 2);
    this.geometries = [new THREE.SphereGeometry(radius, 32, 24), cap(radius * 1.004, 0.42), cap(radius * 1.008, 0.19)];
    this.geometries.forEach((g, i) => this.group.add(new THREE.Mesh(g, this.materials[i])));
  }

  dispose() {
    this.geometries.forEach((g) => g.dispose());
    this.materials.forEach((m) => m.dispose());
  }
}
