// The page's audio graph: a source (microphone or a decoded file) → the capture worklet →
// SharedArrayBuffer ring → the engine worker → frames back here. In file mode the sound is
// also played, delayed by the engine's algorithmic latency, so face and sound line up.
import { createRing, ringViews } from './ring.js';
import { addCaptureWorklet } from './worklet.js';

/** Throws an Error naming what this browser lacks for live lip sync, or returns nothing. */
export function checkSupport() {
  if (typeof AudioContext === 'undefined') throw new Error('This browser has no Web Audio (AudioContext).');
  if (typeof AudioWorkletNode === 'undefined' || !('audioWorklet' in AudioContext.prototype)) {
    throw new Error('AudioWorklet is not supported by this browser (or the page is not served over https/localhost).');
  }
  if (typeof SharedArrayBuffer === 'undefined' || !globalThis.crossOriginIsolated) {
    throw new Error('SharedArrayBuffer is unavailable: the page must be cross-origin isolated (COOP/COEP headers, as tools/serve.mjs sends).');
  }
  if (typeof Atomics.waitAsync !== 'function') throw new Error('Atomics.waitAsync is not supported by this browser.');
}

/** The microphone's constraints: the processing that distorts MFCCs turned off (also the training panel's). */
export const MICROPHONE_CONSTRAINTS = Object.freeze({ echoCancellation: false, noiseSuppression: false, autoGainControl: false, channelCount: 1 });

/** getUserMedia with the processing that distorts MFCCs turned off; errors become readable. */
export async function openMicrophone() {
  if (!navigator.mediaDevices?.getUserMedia) throw new Error('This browser cannot capture audio (no mediaDevices.getUserMedia).');
  try {
    return await navigator.mediaDevices.getUserMedia({ audio: MICROPHONE_CONSTRAINTS });
  } catch (error) {
    if (error.name === 'NotAllowedError' || error.name === 'SecurityError') {
      throw new Error('Microphone access was denied. Allow the microphone for this site (the address bar\'s permission icon) and press Start again.');
    }
    if (error.name === 'NotFoundError' || error.name === 'OverconstrainedError') {
      throw new Error('No microphone was found. Connect one and press Start again.');
    }
    throw new Error(`The microphone could not be opened: ${error.message}`);
  }
}

/**
 * Starts capture → engine. `source`: a MediaStream or an AudioBuffer (played from its start).
 * Returns a session: {latencySeconds, onFrame(cb), onEnd(cb), stats, startTime (context s of
 * sample 0, NaN until known), takePeak(), source, worker, stop({keepSource})}. `onError(error)`:
 * the engine worker failed after it started (its code threw, or the worker itself died); once
 * per session. stop({keepSource: true}) leaves a MediaStream's tracks running (a new session
 * takes them over).
 */
export async function startSession({ context, model, source, lag, tapSeconds = 0, onError }) {
  await addCaptureWorklet(context);
  const ring = createRing();
  const views = ringViews(ring);
  const worker = new Worker('/engine_worker.js', { type: 'module' });
  const listeners = new Set();
  const endListeners = new Set();
  let started = false, failed = false;
  const session = {
    latencySeconds: 0, frameRateHz: 0, stats: null, ended: false, source, worker,
    onFrame: (cb) => { listeners.add(cb); return () => listeners.delete(cb); },
    onEnd: (cb) => { endListeners.add(cb); return () => endListeners.delete(cb); },
    get startTime() {
      return views.index[2] === 1 && views.times[2] >= 0 ? views.times[2] / context.sampleRate : NaN;
    },
    takePeak() {
      const peak = views.times[3];
      views.times[3] = 0;
      return peak;
    },
  };
  // Before 'ready' a failure rejects the start; after it, it goes to onError, once.
  const fail = (reject, error) => {
    if (!started) return reject(error);
    if (failed) return;
    failed = true;
    onError?.(error);
  };
  const ready = new Promise((resolve, reject) => {
    worker.onerror = (event) => {
      event.preventDefault?.();
      fail(reject, new Error(`the engine worker failed: ${event.message || 'unknown error'}`));
    };
    worker.onmessageerror = () => fail(reject, new Error('the engine worker sent a message that could not be read'));
    worker.onmessage = ({ data }) => {
      if (data.type === 'ready') {
        session.latencySeconds = data.latencySeconds;
        session.frameRateHz = data.frameRateHz;
        resolve();
      } else if (data.type === 'frames') {
        session.stats = data.stats;
        for (const frame of data.frames) for (const cb of listeners) cb(frame);
        if (data.finished) {
          session.ended = true;
          for (const cb of endListeners) cb();
        }
      } else if (data.type === 'tap') {
        session.tapResolve?.(data.samples);
      } else if (data.type === 'error') {
        fail(reject, new Error(data.message));
      }
    };
  });
  worker.postMessage({ type: 'start', model, sampleRate: context.sampleRate, ring, lag, tapSeconds });
  await ready;
  started = true;

  const capture = new AudioWorkletNode(context, 'avhmm-capture', {
    numberOfInputs: 1, numberOfOutputs: 1, outputChannelCount: [1], channelCount: 1, channelCountMode: 'explicit',
    processorOptions: ring,
  });
  capture.connect(context.destination);  // silent; keeps the node pulled by the graph
  let input, delay = null, stream = null;
  if (source instanceof AudioBuffer) {
    input = new AudioBufferSourceNode(context, { buffer: source });
    delay = new DelayNode(context, { maxDelayTime: session.latencySeconds + 1, delayTime: session.latencySeconds });
    input.connect(delay).connect(context.destination);
    // The worker waits for the file's last samples to come through the ring, then flushes.
    input.onended = () => worker.postMessage({ type: 'finish', samples: source.length });
  } else {
    stream = source;
    input = new MediaStreamAudioSourceNode(context, { mediaStream: stream });
  }
  input.connect(capture);
  Atomics.store(views.index, 2, 1);
  if (source instanceof AudioBuffer) input.start();

  /** The first tapSeconds of samples the engine got (diagnostics). */
  session.tap = () => new Promise((resolve) => { session.tapResolve = resolve; worker.postMessage({ type: 'tap' }); });
  session.stop = ({ keepSource = false } = {}) => {
    Atomics.store(views.index, 2, 0);
    try { input.disconnect(); } catch { /* already disconnected */ }
    if (source instanceof AudioBuffer) { input.onended = null; try { input.stop(); } catch { /* not started */ } }
    delay?.disconnect();
    capture.disconnect();
    if (!keepSource) stream?.getTracks().forEach((track) => track.stop());
    worker.postMessage({ type: 'stop' });
    worker.terminate();
    listeners.clear();
  };
  return session;
}

/** Plays an AudioBuffer undelayed (offline-rendered mode); returns {startTime, stop(), onEnd}. */
export function playBuffer(context, buffer, onEnded) {
  const node = new AudioBufferSourceNode(context, { buffer });
  node.connect(context.destination);
  const startTime = context.currentTime + 0.05;
  node.onended = () => onEnded?.();
  node.start(startTime);
  return { startTime, stop: () => { node.onended = null; try { node.stop(); } catch { /* done */ } node.disconnect(); } };
}

/** The sample rate of a WAV file's bytes (to decode it without resampling), or 0. */
export function wavSampleRate(bytes) {
  const view = new DataView(bytes);
  if (bytes.byteLength < 28 || view.getUint32(0, false) !== 0x52494646 || view.getUint32(8, false) !== 0x57415645) return 0;
  for (let pos = 12; pos + 8 <= bytes.byteLength;) {
    const size = view.getUint32(pos + 4, true);
    if (view.getUint32(pos, false) === 0x666d7420 && pos + 16 <= bytes.byteLength) return view.getUint32(pos + 12, true);
    pos += 8 + size + (size & 1);
  }
  return 0;
}

/**
 * A 16-bit PCM WAV as an AudioBuffer at its own rate with samples x/32768, or null for
 * anything else. Chromium's decodeAudioData scales by 1/32767; libsndfile (the CLI) by
 * 1/32768, so reading PCM here gives the page exactly the CLI's input numbers.
 */
export function decodePcm16Wav(bytes) {
  const view = new DataView(bytes);
  if (bytes.byteLength < 44 || view.getUint32(0, false) !== 0x52494646 || view.getUint32(8, false) !== 0x57415645) return null;
  let format = 0, channels = 0, rate = 0, bits = 0, data = -1, size = 0;
  for (let pos = 12; pos + 8 <= bytes.byteLength;) {
    const id = view.getUint32(pos, false), length = view.getUint32(pos + 4, true);
    if (id === 0x666d7420) {
      format = view.getUint16(pos + 8, true); channels = view.getUint16(pos + 10, true);
      rate = view.getUint32(pos + 12, true); bits = view.getUint16(pos + 22, true);
    } else if (id === 0x64617461) {
      data = pos + 8; size = Math.min(length, bytes.byteLength - data);
    }
    pos += 8 + length + (length & 1);
  }
  if (format !== 1 || bits !== 16 || data < 0 || channels < 1 || rate < 3000 || rate > 768000) return null;
  const frames = Math.floor(size / (2 * channels));
  const buffer = new AudioBuffer({ length: Math.max(1, frames), numberOfChannels: channels, sampleRate: rate });
  for (let c = 0; c < channels; c++) {
    const out = buffer.getChannelData(c);
    for (let i = 0; i < frames; i++) out[i] = view.getInt16(data + 2 * (i * channels + c), true) / 32768;
  }
  return buffer;
}

/** Mono samples of an AudioBuffer (channels averaged, as the CLI reads files). */
export function monoSamples(buffer) {
  if (buffer.numberOfChannels === 1) return buffer.getChannelData(0);
  const out = new Float32Array(buffer.length);
  for (let c = 0; c < buffer.numberOfChannels; c++) {
    const data = buffer.getChannelData(c);
    for (let i = 0; i < out.length; i++) out[i] += data[i] / buffer.numberOfChannels;
  }
  return out;
}
