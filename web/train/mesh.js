// The MediaPipe face mesh as the training panel uses it, shared by the page's tracker
// (capture.js, the preview) and the tracking worker (track_worker.js, every recorded frame):
// its options, the result → vertices conversion, and a fix for this build's worker path.
//
// Vertices: Float32Array [468·3] of x, y, z in pixels of the displayed frame (y down; z
// scaled like x, MediaPipe's convention), or null when no face was found.
export const MESH_VERTICES = 468;

// As tools/track/mesh_landmarks.mjs --refine: the package's detection defaults (setting
// minDetectionConfidence breaks this build), the lip and eye refinement (inner-lip
// opening against face-api on GRID s1: median r 0.968 with it, 0.951 without; docs/tracking.md),
// inference on the CPU (XNNPACK; SwiftShader's WebGL is slower).
export const MESH_OPTIONS = Object.freeze({ maxNumFaces: 1, refineLandmarks: true, useCpuInference: true });

/** A result's first face → vertices in pixels of a width × height frame, or null. */
export function meshVertices(results, width, height) {
  const face = results.multiFaceLandmarks?.[0];
  if (!face || face.length < MESH_VERTICES) return null;
  const vertices = new Float32Array(3 * MESH_VERTICES);
  for (let k = 0; k < MESH_VERTICES; k++) {
    vertices[3 * k] = face[k].x * width;
    vertices[3 * k + 1] = face[k].y * height;
    vertices[3 * k + 2] = face[k].z * width;  // MediaPipe's z is scaled like x
  }
  return vertices;
}

/**
 * In a worker, @mediapipe/face_mesh 0.4.1657299874 creates its WebGL context on an
 * OffscreenCanvas but never stores it where its texture code reads it (the page path does),
 * so the first send() fails on `undefined.canvas`. After initialize(): hands it the context
 * the canvas already has. A no-op where the field is set (the page, a fixed build).
 */
export function fixWorkerContext(mesh) {
  const solution = mesh.g;  // the minified solution object behind the FaceMesh wrapper
  if (solution && !solution.J && typeof OffscreenCanvas !== 'undefined' && solution.l instanceof OffscreenCanvas) {
    solution.J = solution.l.getContext('webgl2') || solution.l.getContext('webgl');
  }
}
