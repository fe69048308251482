// Camera + microphone for the training panel: the devices (the microphone with the live
// page's constraints: no echo cancellation, noise suppression or AGC, which distort MFCCs),
// the MediaPipe face mesh on every video frame it can keep up with, and the audio recorder,
// all on one clock, the AudioContext's, so a take's marks and samples line up.
//
// Clock assumption: performance.now() and the AudioContext's clock run at the same rate
// over a take (both follow the system clock; minutes of recording drift well under a
// frame), and the input sample the worklet labels with context time c was captured at the
// performance time p at which context.currentTime read c. The offset c − p is sampled at
// every video frame and its upper envelope over the last 2 s is kept: currentTime only
// advances once per audio callback (~10 ms), so lower readings are just stale. A video
// frame captured at performance time p (its captureTime, else its presentationTime) is then
// at p + offset on the audio clock. The microphone's own input latency (a few ms, the same
// for every frame) is not corrected.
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
/** The MediaPipe face mesh (served at /face-mesh/ from node_modules; runs offline, on the CPU). */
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
  return mesh;
}

/** The audio clock seen from performance.now() (see the assumption at the top). */
export function createClock(context) {
  const samples = [];  // [performance ms, offset s]
  return {
    sample() {
      const now = performance.now();
      samples.push([now, context.currentTime - now / 1000]);
      while (samples.length && samples[0][0] < now - 2000) samples.shift();
    },
    /** Context time of performance time `ms`. */
    audioTime(ms) {
      if (!samples.length) this.sample();
      return ms / 1000 + Math.max(...samples.map((s) => s[1]));
    },
  };
}

/**
 * Tracks every video frame the mesh has time for: onFrame({time (audio clock s), vertices:
 * Float32Array [468·3] in pixels (x, y, z; y down) or null when no face was found}). Frames
 * that arrive while the mesh is still busy are skipped (gaps, bridged later by
 * resampleTrackedFrames), never queued. Returns stop().
 */
export function trackVideo(video, mesh, clock, onFrame) {
  let stopped = false, busy = false, pending = null, last = -Infinity;
  mesh.onResults((results) => { const resolve = pending; pending = null; resolve?.(results); });
  const step = async (now, metadata) => {
    if (stopped) return;
    video.requestVideoFrameCallback(step);
    clock.sample();
    if (busy || !video.videoWidth) return;
    const time = clock.audioTime(metadata.captureTime ?? metadata.presentationTime ?? now);
    if (!(time > last)) return;  // the offset estimate moved by more than a frame interval: keep times increasing
    last = time;
    busy = true;
    const width = video.videoWidth, height = video.videoHeight;
    try {
      const results = new Promise((resolve) => { pending = resolve; });
      await mesh.send({ image: video });
      const face = (await results).multiFaceLandmarks?.[0];
      let vertices = null;
      if (face && face.length >= MESH_VERTICES) {
        vertices = new Float32Array(3 * MESH_VERTICES);
        for (let k = 0; k < MESH_VERTICES; k++) {
          vertices[3 * k] = face[k].x * width;
          vertices[3 * k + 1] = face[k].y * height;
          vertices[3 * k + 2] = face[k].z * width;  // MediaPipe's z is scaled like x
        }
      }
      if (!stopped) onFrame({ time, vertices });
    } finally {
      busy = false;
    }
  };
  video.requestVideoFrameCallback(step);
  return () => { stopped = true; };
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
