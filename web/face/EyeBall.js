// An eyeball seen through the face mesh's eye opening: a white sclera, a coloured iris and
// a dark pupil as spherical caps facing the viewer (+z), and a glossy cornea highlight.
import * as THREE from 'three';

export class EyeBall {
  /**
   * @param {{centre:number[], width:number}} opening the eye opening measured on the mesh
   * @param {number} [irisColor]
   */
  constructor(opening, irisColor = 0x4a6a7a) {
    const radius = 0.47 * opening.width;
    this.group = new THREE.Group();
    this.group.position.set(opening.centre[0], opening.centre[1], opening.centre[2] - 0.6 * radius);
    this.group.scale.set(1.2, 1.05, 1);  // wide enough to fill the corners of the opening
    this.materials = [
      new THREE.MeshPhongMaterial({ color: 0xf2ede6, shininess: 80, specular: 0x555555 }),
      new THREE.MeshPhongMaterial({ color: irisColor, shininess: 80, specular: 0x555555 }),
      new THREE.MeshPhongMaterial({ color: 0x050505, shininess: 100, specular: 0x666666 }),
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
