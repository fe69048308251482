// Camera + microphone for the training panel: the devices (the microphone with the live
// page's constraints: no echo cancellation, noise suppression or AGC, which distort MFCCs),
// the MediaPipe face mesh on the preview (main thread) and on every recorded frame (a worker),
// and the audio recorder, all on one clock, the AudioContext's, so a take's marks and samples
// line up.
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
// While a take is recorded the offset is pinned (pin() at Record, to the Record press's own
// two readings): its frames are then on the camera's clock (performance.now() + that offset)
// even when the audio clock
// drifts (a starved audio thread), and the core puts the audio on that clock from the
// presses read on both (take_corpus.h, "Clock drift").
import { MICROPHONE_CONSTRAINTS } from '../app/audio.js';
import { MESH_OPTIONS, meshVertices } from './mesh.js';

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
 * CPU) on the page's main thread, for the preview: track(image, width, height) → vertices
 * (mesh.js) or null when no face was found. Calls are served one at a time.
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
  mesh.setOptions(MESH_OPTIONS);
  await mesh.initialize();
  let pending = null, chain = Promise.resolve();
  mesh.onResults((results) => { const resolve = pending; pending = null; resolve?.(results); });
  const once = async (image, width, height) => {
    const results = new Promise((resolve) => { pending = resolve; });
    await mesh.send({ image });
    return meshVertices(await results, width, height);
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
  let pinned = null;   // the offset while a take is recorded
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
      if (pinned !== null) return ms / 1000 + pinned;
      if (!samples.length) sample();
      return ms / 1000 + Math.max(...samples.map((s) => s[1]));
    },
    /**
     * Holds the offset at `offset` s (Record: the first press's context time − its
     * performance time, the c of take_corpus.h) until unpin() (Stop, Discard).
     */
    pin(offset) { pinned = offset; },
    unpin() { pinned = null; },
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
 * the tracker, by the face mesh in a worker (track_worker.js), so the page's main thread only
 * forwards frames: onFrame({time (audio clock s), vertices | null}) per frame, in capture
 * order. start() / stop() arm and disarm it; pending is the frames not yet tracked, tracked
 * those tracked since the last clear(); idle() resolves when none is pending; stats() the mean
 * milliseconds per frame of the I420 → RGBA conversion and of the mesh. Resolves null where the
 * browser has no MediaStreamTrackProcessor or the worker's tracker does not start (then the
 * preview's frames, those the page's tracker keeps up with, are the take's).
 */
export async function createFrameKeeper(stream, clock, onFrame) {
  if (typeof MediaStreamTrackProcessor === 'undefined') return null;
  const tracker = new Worker('/train/track_worker.js');
  const started = await new Promise((resolve) => {
    tracker.onmessage = ({ data }) => resolve(data);
    tracker.onerror = (event) => resolve({ error: `the tracking worker failed: ${event.message ?? 'it could not start'}` });
    tracker.postMessage({ options: MESH_OPTIONS });
  });
  if (started.error) {
    console.warn(`avhmm: ${started.error}; the take keeps the frames the page's tracker keeps up with`);
    tracker.terminate();
    return null;
  }
  const processor = new MediaStreamTrackProcessor({ track: stream.getVideoTracks()[0], maxBufferSize: 60 });
  const reader = new Worker('/train/frame_worker.js');
  reader.postMessage({ readable: processor.readable }, [processor.readable]);
  const times = new Map();  // frame index → audio time, for the frames sent to the tracker
  let next = 0, last = -Infinity, tracked = 0, waiters = [];
  const sums = { frames: 0, convertMs: 0, trackMs: 0 };
  const keeper = {
    get pending() { return times.size; },
    get tracked() { return tracked; },
    start: () => reader.postMessage('start'),
    stop: () => reader.postMessage('stop'),
    idle: () => (times.size ? new Promise((resolve) => waiters.push(resolve)) : Promise.resolve()),
    clear: () => { tracker.postMessage('clear'); tracked = 0; },
    stats: () => ({ frames: sums.frames, convertMs: sums.convertMs / sums.frames, trackMs: sums.trackMs / sums.frames }),
    close: () => { reader.terminate(); tracker.terminate(); times.clear(); },
  };
  reader.onmessage = ({ data }) => {
    if (!data.pixels) return;
    const audioTime = clock.audioTime(data.time - performance.timeOrigin);
    if (!(audioTime > last)) return;  // keep times increasing
    last = audioTime;
    times.set(next, audioTime);
    tracker.postMessage({ index: next++, pixels: data.pixels, init: data.init, width: data.width, height: data.height }, [data.pixels]);
  };
  // The worker answers in order, one answer per frame sent.
  tracker.onmessage = ({ data }) => {
    const time = times.get(data.index);
    times.delete(data.index);
    if (!data.dropped) {
      if (data.error) console.warn(`avhmm: a recorded frame could not be tracked: ${data.error}`);
      else {
        sums.frames++;
        sums.convertMs += data.convertMs;
        sums.trackMs += data.trackMs;
      }
      tracked++;
      onFrame({ time, vertices: data.vertices });
    }
    if (!times.size) {
      waiters.forEach((resolve) => resolve());
      waiters = [];
    }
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
