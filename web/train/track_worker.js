// The training panel's tracking worker: the MediaPipe face mesh (mesh.js's options) on the
// recorded camera frames, in the order they arrive, off the main thread. A classic worker:
// the package loads its wasm with importScripts. Measured under SwiftShader (docs/web.md):
// mesh.send takes about half as long here, fed RGBA ImageData, as on the page's main thread
// fed a canvas, with the same landmarks.
//
// In:  {options} once → {ready} or {error};
//      {index, pixels, init, width, height} per frame (frame_worker.js's copy: the VideoFrame
//      init that rebuilds it, display size) → {index, vertices: Float32Array | null,
//      convertMs, trackMs, error?};
//      'clear': drops the frames not yet tracked (each answered with vertices null, dropped).
// Frames queue here, so the main thread only forwards them.
/* global FaceMesh */
let mesh = null, resolveResults = null, meshModule = null, running = false;
const queue = [];
const channel = new MessageChannel();  // yields a task between frames (setTimeout(0) clamps to 4 ms)
const yieldTask = () => new Promise((resolve) => { channel.port1.onmessage = resolve; channel.port2.postMessage(0); });

async function start(options) {
  meshModule = await import('./mesh.js');
  importScripts('/face-mesh/face_mesh.js');
  const locateFile = (file) => `/face-mesh/${file}`;
  // The package's page path hands locateFile to its asset loader through this global; its
  // worker path does not, and the loader would look beside this script.
  self.createMediapipeSolutionsPackedAssets = { locateFile };
  mesh = new FaceMesh({ locateFile });
  mesh.setOptions(options);
  mesh.onResults((results) => { const resolve = resolveResults; resolveResults = null; resolve?.(results); });
  await mesh.initialize();
  meshModule.fixWorkerContext(mesh);
}

// The frame as RGBA ImageData at its visible size (the mesh's coordinates are relative, so
// display size scaling happens on the vertices): VideoFrame.copyTo converts I420 on the CPU.
async function imageOf({ pixels, init }) {
  const frame = new VideoFrame(pixels, init);
  try {
    const { width, height } = frame.visibleRect;
    const rgba = new Uint8ClampedArray(width * height * 4);
    await frame.copyTo(rgba, { format: 'RGBA' });
    return new ImageData(rgba, width, height);
  } finally {
    frame.close();
  }
}

async function track(item) {
  const t0 = performance.now();
  const image = await imageOf(item);
  const t1 = performance.now();
  const results = new Promise((resolve) => { resolveResults = resolve; });
  await mesh.send({ image });
  const vertices = meshModule.meshVertices(await results, item.width, item.height);
  return { vertices, convertMs: t1 - t0, trackMs: performance.now() - t1 };
}

async function run() {
  running = true;
  while (queue.length) {
    const item = queue.shift();
    let answer;
    try {
      answer = { index: item.index, ...(await track(item)) };
    } catch (error) {
      answer = { index: item.index, vertices: null, error: error.message };  // the frame counts as one without a face
    }
    self.postMessage(answer, answer.vertices ? [answer.vertices.buffer] : []);
    await yieldTask();  // lets 'clear' and new frames in
  }
  running = false;
}

self.onmessage = async ({ data }) => {
  if (data === 'clear') {
    for (const item of queue.splice(0)) self.postMessage({ index: item.index, vertices: null, dropped: true });
    return;
  }
  if (data.options) {
    try {
      await start(data.options);
      self.postMessage({ ready: true });
    } catch (error) {
      self.postMessage({ error: `the face tracker did not start in a worker: ${error.message}` });
    }
    return;
  }
  queue.push(data);
  if (!running) run();
};
