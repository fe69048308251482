// Camera + microphone for the training panel: the devices (the microphone with the live
// page's constraints: no echo cancellation, noise suppression or AGC, which distort MFCCs),
// the MediaPipe face mesh on every video frame it can keep up with, and the audio recorder,
// all on one clock, the AudioContext's, so a take's marks and samples line up.
//
// Clock assumption: performance.now() and the AudioContext's clock run at the same rate
// over a take (both follow the system clock; minutes of recording drift well under a
// frame), and the input sample the worklet labels with context time c was captured at the
// performance time p at which context.currentTime read c. The offset c − p is sampled every
// 50 ms and at every preview frame, and its upper envelope over the last 5 s is kept:
// currentTime only advances once per audio callback (~10 ms), so lower readings are just
// stale. A video frame captured at performance time p (frame_worker.js's capture time, else
// the preview's captureTime or presentationTime) is then at p + offset on the audio clock.
// The microphone's own input latency (a few ms, the same for every frame) is not corrected.
import { MICROPHONE_CONSTRAINTS } from '../app/audio.js';

export const MESH_VERTICES = 468;

/** Camera and microphone in one stream; errors become messages saying what to do. */
export async function openCameraAndMicrophone() {
  if (!navigator.mediaDevices?.getUserMedia) throw new Error('This browser cannot capture video and audio (no mediaDevices.getUserMedia).');
  let stream;
  try {
    stream = await navigator.mediaDevices.getUserMedia({
      audio: MICROPHONE_CONSTRAINTS,
      video: { width: { ideal: 640 }, height: { ideal: 480 }, frameRate: { ideal: 25 } },
    });
  } catch (error) {
    if (error.name === 'NotAllowedError' || error.name === 'SecurityError') {
      throw new Error('Camera or microphone access was denied. Allow both for this site (the address bar\'s permission icon) and press Open camera again.');
    }
    if (error.name === 'NotFoundError' || error.name === 'OverconstrainedError') {
      throw new Error('No camera or no microphone was found: training needs both. Connect them and press Open camera again.');
    }
    if (error.name === 'NotReadableError') throw new Error('The camera or microphone is in use by another application; close it and press Open camera again.');
    throw new Error(`The camera or microphone could not be opened: ${error.message}`);
  }
  if (!stream.getVideoTracks().length || !stream.getAudioTracks().length) {
    stream.getTracks().forEach((t) => t.stop());
    throw new Error('The browser gave no camera or no microphone track: training needs both.');
  }
  return stream;
}

let meshScript = null;
/**
 * The MediaPipe face mesh (served at /face-mesh/ from node_modules; runs offline, on the
 * CPU) as a tracker: track(image, width, height) → Float32Array [468·3] of x, y, z in
 * pixels (y down) or null when no face was found. Calls are served one at a time.
 */
export async function loadFaceMesh() {
  meshScript ??= new Promise((resolve, reject) => {
    if (window.FaceMesh) return resolve();
    const script = document.createElement('script');
    script.src = '/face-mesh/face_mesh.js';
    script.onload = resolve;
    script.onerror = () => reject(new Error('the face tracker (/face-mesh/face_mesh.js) failed to load'));
    document.head.append(script);
  });
  await meshScript;
  const mesh = new window.FaceMesh({ locateFile: (file) => `/face-mesh/${file}` });
  // As tools/track/mesh_landmarks.mjs: the package's detection defaults (setting
  // minDetectionConfidence breaks this build), CPU inference (no GPU needed).
  mesh.setOptions({ maxNumFaces: 1, refineLandmarks: true, useCpuInference: true });
  await mesh.initialize();
  let pending = null, chain = Promise.resolve();
  mesh.onResults((results) => { const resolve = pending; pending = null; resolve?.(results); });
  const once = async (image, width, height) => {
    const results = new Promise((resolve) => { pending = resolve; });
    await mesh.send({ image });
    const face = (await results).multiFaceLandmarks?.[0];
    if (!face || face.length < MESH_VERTICES) return null;
    const vertices = new Float32Array(3 * MESH_VERTICES);
    for (let k = 0; k < MESH_VERTICES; k++) {
      vertices[3 * k] = face[k].x * width;
      vertices[3 * k + 1] = face[k].y * height;
      vertices[3 * k + 2] = face[k].z * width;  // MediaPipe's z is scaled like x
    }
    return vertices;
  };
  return {
    busy: false,
    track(image, width, height) {
      const run = chain.then(() => { this.busy = true; return once(image, width, height); });
      chain = run.catch(() => null).then(() => { this.busy = false; });
      return run;
    },
  };
}

/** The audio clock seen from performance.now() (see the assumption at the top). */
export function createClock(context) {
  const samples = [];  // [performance ms, offset s]
  const sample = () => {
    const now = performance.now();
    samples.push([now, context.currentTime - now / 1000]);
    while (samples.length > 1 && samples[0][0] < now - 5000) samples.shift();
  };
  const timer = setInterval(sample, 50);  // also while the mesh keeps the main thread busy, between its calls
  return {
    sample,
    /** Context time of performance time `ms`. */
    audioTime(ms) {
      if (!samples.length) sample();
      return ms / 1000 + Math.max(...samples.map((s) => s[1]));
    },
    stop: () => clearInterval(timer),
  };
}

/**
 * Live feedback: tracks the preview's frames while the tracker has nothing else to do
 * (`idle()`), onFrame({time (audio clock s), vertices | null}). Returns stop().
 */
export function trackPreview(video, tracker, clock, idle, onFrame) {
  let stopped = false;
  const step = async (now, metadata) => {
    if (stopped) return;
    video.requestVideoFrameCallback(step);
    clock.sample();
    if (tracker.busy || !idle() || !video.videoWidth) return;
    const time = clock.audioTime(metadata.captureTime ?? metadata.presentationTime ?? now);
    const vertices = await tracker.track(video, video.videoWidth, video.videoHeight);
    if (!stopped) onFrame({ time, vertices });
  };
  video.requestVideoFrameCallback(step);
  return () => { stopped = true; };
}

/**
 * Every camera frame while armed, kept raw (frame_worker.js) and tracked in order however slow
 * the tracker: onFrame({time (audio clock s), vertices | null}) per frame. start() / stop()
 * arm and disarm it; pending is the frames not yet tracked; idle() resolves when none is.
 * Null where the browser has no MediaStreamTrackProcessor (then the preview's frames,
 * those the tracker keeps up with, are the take's).
 */
export function createFrameKeeper(stream, tracker, clock, onFrame) {
  if (typeof MediaStreamTrackProcessor === 'undefined') return null;
  const processor = new MediaStreamTrackProcessor({ track: stream.getVideoTracks()[0], maxBufferSize: 60 });
  const worker = new Worker('/train/frame_worker.js');
  worker.postMessage({ readable: processor.readable }, [processor.readable]);
  const queue = [];
  const canvas = document.createElement('canvas');
  const g = canvas.getContext('2d');
  let running = false, last = -Infinity, waiters = [];
  const keeper = {
    get pending() { return queue.length + (running ? 1 : 0); },
    start: () => worker.postMessage('start'),
    stop: () => worker.postMessage('stop'),
    idle: () => (keeper.pending ? new Promise((resolve) => waiters.push(resolve)) : Promise.resolve()),
    clear: () => { queue.length = 0; },
    close: () => { worker.terminate(); queue.length = 0; },
  };
  async function run() {
    running = true;
    while (queue.length) {
      const item = queue.shift();
      let vertices = null;
      try {
        const frame = new VideoFrame(item.pixels, item.init);
        if (canvas.width !== item.width || canvas.height !== item.height) { canvas.width = item.width; canvas.height = item.height; }
        g.drawImage(frame, 0, 0, item.width, item.height);
        frame.close();
        vertices = await tracker.track(canvas, item.width, item.height);
      } catch (error) {
        console.warn(`avhmm: a recorded frame could not be tracked: ${error.message}`);  // the frame counts as one without a face
      }
      onFrame({ time: item.audioTime, vertices });
      // The mesh resolves in microtasks: without a task boundary the backlog would starve
      // clicks, rendering and the worker's messages until it is empty.
      await new Promise((resolve) => setTimeout(resolve, 0));
    }
    running = false;
    waiters.forEach((resolve) => resolve());
    waiters = [];
  }
  worker.onmessage = ({ data }) => {
    if (!data.pixels) return;
    const audioTime = clock.audioTime(data.time - performance.timeOrigin);
    if (!(audioTime > last)) return;  // keep times increasing
    last = audioTime;
    queue.push({ ...data, audioTime });
    if (!running) run();
  };
  return keeper;
}

/**
 * The recorder: audio from `stream` through the worklet. start() arms it, stop() resolves
 * once the last block is in; blocks: [{frame (context frame of sample 0), samples}].
 */
export async function createRecorder(context, stream, onPeak = () => {}) {
  await context.audioWorklet.addModule('/train/record_worklet.js');
  const input = context.createMediaStreamSource(stream);
  const node = new AudioWorkletNode(context, 'avhmm-train-record', { numberOfInputs: 1, numberOfOutputs: 1, channelCount: 1 });
  input.connect(node);
  node.connect(context.destination);  // silent; keeps the node pulled by the graph
  const recorder = { blocks: [], stopped: null };
  node.port.onmessage = ({ data }) => {
    if (data.stopped) { recorder.stopped?.(); return; }
    recorder.blocks.push({ frame: data.frame, samples: data.samples });
    onPeak(data.peak);
  };
  recorder.start = () => node.port.postMessage('start');
  recorder.stop = () => new Promise((resolve) => { recorder.stopped = resolve; node.port.postMessage('stop'); });
  recorder.close = () => { try { input.disconnect(); node.disconnect(); } catch { /* already */ } };
  return recorder;
}
