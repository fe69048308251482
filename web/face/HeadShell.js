// The rest of the head around the face mask: a skull-shaped ellipsoid behind the face
// surface, hair on top and at the back, and a neck, so the face does not float as a mask.
import * as THREE from 'three';

import { VertexLitMaterial } from './VertexLitMaterial.js';

export class HeadShell {
  /** @param {{skinColor:THREE.Color, chin:number[], forehead:number[], halfWidth:number, camera:THREE.Camera}} o */
  constructor({ skinColor, chin, forehead, halfWidth, camera }) {
    this.group = new THREE.Group();
    this.disposables = [];
    const keep = (d) => { this.disposables.push(d); return d; };
    const skin = keep(new VertexLitMaterial(camera, { color: skinColor, specular: 0.03 }));
    const hair = keep(new VertexLitMaterial(camera, { color: 0x2a1a10, specular: 0.04, shininess: 8 }));
    const height = forehead[1] - chin[1];
    // A cranium behind the upper face only: its lower pole stays far behind the mouth, so
    // the mouth cavity (MouthInterior) is what shows through the open lips.
    const crown = { y: forehead[1] - 0.33 * height, z: forehead[2] - 0.48 * height };
    const skull = new THREE.Mesh(keep(new THREE.SphereGeometry(1, 48, 32)), skin);
    skull.scale.set(halfWidth * 1.08, 0.46 * height, 0.46 * height);
    skull.position.set(0, crown.y, crown.z);
    this.group.add(skull);
    const cap = new THREE.Mesh(keep(new THREE.SphereGeometry(1, 48, 24, 0, Math.PI * 2, 0, Math.PI * 0.45)), hair);
    cap.scale.set(halfWidth * 1.13, 0.49 * height, 0.5 * height);
    cap.position.set(0, crown.y + 0.01 * height, crown.z - 0.02 * height);
    cap.rotation.x = -0.5;
    this.group.add(cap);
    const neck = new THREE.Mesh(keep(new THREE.CylinderGeometry(0.55 * halfWidth, 0.62 * halfWidth, 0.7 * height, 32)), skin);
    neck.position.set(0, chin[1] - 0.1 * height, chin[2] - 0.62 * height);  // behind the mouth cavity
    this.group.add(neck);
  }

  dispose() {
    this.disposables.forEach((d) => d.dispose());
  }
}
