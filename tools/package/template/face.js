// The MPEG-4 face (three.js) that frame.faps drive, with the package's copy of the face mesh
// as its default: the demo serves the mesh at /face-data/, an installed package is wherever
// npm put it. Types: face.d.ts.
import { MpegFace as FaceWithMeshUrl } from './face/MpegFace.js';

/** URL of the bundled face mesh (MediaPipe canonical face model, Apache-2.0). */
export const faceMeshUrl = new URL('./face-data/canonical_face_mesh.json', import.meta.url).href;

/** web/face/MpegFace.js's MpegFace, with options.meshUrl defaulting to faceMeshUrl. */
export class MpegFace extends FaceWithMeshUrl {
  constructor(canvas, options) {
    super(canvas, { meshUrl: faceMeshUrl, ...options });
  }
}
