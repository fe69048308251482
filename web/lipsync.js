// createLipSync: lip sync of whatever a page plays, as one Web Audio node. The source (a
// MediaStream, an <audio>/<video> element, any AudioNode, or PCM chunks pushed by the page)
// goes two ways: into the capture worklet (web/capture_worklet.js) → SharedArrayBuffer ring
// (app/ring.js) → the engine worker (engine_worker.js, the wasm engine), and through a
// DelayNode to `sync.output`, delayed by exactly `sync.latencySeconds`, the time the engine
// needs before a frame of the sound can be shown. Capture and output read the same render
// quanta, so a frame is heard at a fixed context time: capture start + frame time + latency.
// The engine's numbers are the core's; this file only routes audio and places frames in time.
//
//   const sync = await createLipSync(audioContext, { source: audioElement });
//   sync.output.connect(audioContext.destination);
//   requestAnimationFrame(function loop() { face.setFaps(sync.frameNow()?.faps ?? {}); requestAnimationFrame(loop); });
//
// The whole API is in docs/js-api.md. No exception escapes into the page from the async paths:
// the worker's errors, a source that ends or stalls, a closed context are events ('error',
// 'ended', 'stalled', 'resumed', 'underrun', 'notice') whose `message` says what happened.
import { createRing, ringViews } from './app/ring.js';
import { addCaptureWorklet } from './app/worklet.js';

/** The model for a played source (look-ahead, batch quality) and for a microphone not played back (80 ms). */
export const playModelUrl = new URL('./models/default.json', import.meta.url).href;
export const liveModelUrl = new URL('./models/live.json', import.meta.url).href;
const workerUrl = new URL('./engine_worker.js', import.meta.url);

// The delay beyond the engine's algorithmic latency: one frame, so that frameAt can interpolate
// towards the next frame (it is computed one frame period later), and headroom for the worker
// to compute and post it on a busy machine. A microphone not played back shows the newest frame.
const HEADROOM_S = { play: 0.04, live: 0.01 };
const ELEMENT_SOURCES = new WeakMap();  // HTMLMediaElement → its MediaElementAudioSourceNode (one per element, ever)

/** An event of a LipSync: `message` says what happened; `detail` carries the figures. */
export class LipSyncEvent extends Event {
  constructor(type, message, detail = {}) {
    super(type);
    this.message = message;
    this.detail = detail;
  }
}

const describe = (x) => (x === null ? 'null' : x === undefined ? 'undefined' : x?.constructor?.name ?? typeof x);

/**
 * A MediaStream whose audio comes from a local capture device (a microphone), not from the
 * network: a device's track has a groupId (its physical device); a remote WebRTC track has a
 * deviceId of its own but no groupId (Chromium).
 */
function isLocalCapture(stream) {
  const track = stream.getAudioTracks()[0];
  const settings = track?.getSettings?.() ?? {};
  return Boolean(settings.deviceId && settings.groupId);
}

function lerpObject(a, b, w) {
  if (!a) return null;
  const out = {};
  for (const key in a) out[key] = a[key] + w * ((b?.[key] ?? a[key]) - a[key]);
  return out;
}

/**
 * Starts lip sync on `context` (an AudioContext). Options:
 * - source: MediaStream | HTMLMediaElement | AudioNode | undefined (then sync.pushPcm(chunk, rate)).
 * - use: 'play' (the sound is heard through sync.output: the default, look-ahead model) or
 *   'live' (a microphone, not played back: the 80 ms live model, the newest frame shown).
 *   Default: 'live' for a MediaStream from a local capture device, else 'play'.
 * - model: a model URL or loadModel() result (default: by use, playModelUrl / liveModelUrl).
 * - lag: the engine's lag L in frames (default: the model's); headroomSeconds: the delay beyond
 *   the algorithmic latency (default 0.04 + one frame for 'play', 0.01 for 'live');
 *   stallSeconds: digital silence after which 'stalled' fires (default 2); pcmLeadSeconds: how far
 *   ahead of the context clock a pushed chunk starts after an underrun (default 0.05);
 *   keepSeconds: frames kept for frameAt (default 60).
 * Rejects with an Error naming the input and what was expected.
 */
export async function createLipSync(context, options = {}) {
  const sync = new LipSync(context, options);
  try {
    await sync._start();
  } catch (error) {
    sync.dispose();
    throw error;
  }
  return sync;
}

export class LipSync extends EventTarget {
  constructor(context, options) {
    super();
    if (!context || typeof context.createGain !== 'function' || !('audioWorklet' in context) || !('currentTime' in context)) {
      throw new TypeError(`createLipSync: the first argument must be an AudioContext (got ${describe(context)})`);
    }
    if (typeof OfflineAudioContext !== 'undefined' && context instanceof OfflineAudioContext) {
      throw new TypeError('createLipSync: an OfflineAudioContext renders faster than real time; use engine.invertOffline on the samples instead');
    }
    this.context = context;
    this.options = { ...options };
    const source = options.source ?? null;
    if (source === null) this.sourceKind = 'pcm';
    else if (typeof MediaStream !== 'undefined' && source instanceof MediaStream) this.sourceKind = 'stream';
    else if (typeof HTMLMediaElement !== 'undefined' && source instanceof HTMLMediaElement) this.sourceKind = 'element';
    else if (typeof AudioNode !== 'undefined' && source instanceof AudioNode) this.sourceKind = 'node';
    else throw new TypeError(`createLipSync: options.source must be a MediaStream, an HTMLMediaElement, an AudioNode or absent (for pushPcm); got ${describe(source)}`);
    this.source = source;
    const use = options.use ?? (this.sourceKind === 'stream' && isLocalCapture(source) ? 'live' : 'play');
    if (use !== 'play' && use !== 'live') throw new TypeError(`createLipSync: options.use must be 'play' or 'live' (got ${JSON.stringify(use)})`);
    this.use = use;
    this.state = 'starting';
    this.latencySeconds = NaN;        // the delay of sync.output: engine latency + interpolation frame + headroom
    this.engineLatencySeconds = NaN;  // the engine's algorithmic latency alone
    this.frameRateHz = NaN;
    this.stats = null;
    this.stalled = false;
    this.output = null;
    this._frames = [];
    this._listeners = new Set();
    this._cleanups = [];
    this._pcmNodes = new Set();
    this._pcmNext = 0;
    this._pcmRate = 0;
    this._overruns = 0;
    this._drives = new Set();
    this._reportedStopped = false;
  }

  async _start() {
    const context = this.context, o = this.options;
    if (context.state === 'closed') throw new Error('createLipSync: the AudioContext is closed; create a new AudioContext');
    if (typeof SharedArrayBuffer === 'undefined' || !globalThis.crossOriginIsolated) {
      throw new Error('createLipSync: SharedArrayBuffer is unavailable: the page must be cross-origin isolated (serve it with the headers Cross-Origin-Opener-Policy: same-origin and Cross-Origin-Embedder-Policy: require-corp)');
    }
    if (typeof Atomics.waitAsync !== 'function') throw new Error('createLipSync: this browser lacks Atomics.waitAsync');
    if (this.sourceKind === 'stream' && this.source.getAudioTracks().length === 0) {
      throw new Error('createLipSync: options.source is a MediaStream without an audio track');
    }
    if (this.sourceKind === 'node') {
      if (this.source.context !== context) throw new Error('createLipSync: options.source is an AudioNode of another AudioContext');
      if (this.source.numberOfOutputs < 1) throw new Error(`createLipSync: options.source (${describe(this.source)}) has no output to listen to`);
    }
    let model = o.model ?? (this.use === 'live' ? liveModelUrl : playModelUrl);
    if (typeof model === 'string' || model instanceof URL) {
      model = new URL(String(model), globalThis.document?.baseURI ?? globalThis.location?.href).href;
    } else if (!model?.json || !model?.blob) {
      throw new TypeError(`createLipSync: options.model must be a model URL or a loadModel() result (got ${describe(model)})`);
    }
    this.modelUrl = typeof model === 'string' ? model : model.url;
    await addCaptureWorklet(context);

    this._ring = createRing();
    this._views = ringViews(this._ring);
    const worker = new Worker(workerUrl, { type: 'module' });
    this._worker = worker;
    await new Promise((resolve, reject) => {
      worker.onerror = (event) => {
        event.preventDefault?.();
        const error = new Error(`createLipSync: the engine worker (${workerUrl.pathname}) failed: ${event.message ?? 'it could not be loaded'}`);
        if (this.state === 'starting') reject(error);
        else this._fail(error.message);
      };
      worker.onmessage = ({ data }) => {
        if (data.type === 'ready') {
          this.engineLatencySeconds = data.latencySeconds;
          this.frameRateHz = data.frameRateHz;
          resolve();
        } else if (data.type === 'frames') {
          this._acceptFrames(data);
        } else if (data.type === 'error') {
          if (this.state === 'starting') reject(new Error(`createLipSync: ${data.message}`));
          else this._fail(`the lip-sync engine stopped: ${data.message}`);
        }
      };
      worker.postMessage({ type: 'start', model, sampleRate: context.sampleRate, ring: this._ring, lag: o.lag });
    });
    if (this.state !== 'starting') throw new Error('createLipSync: disposed while starting');
    if (context.state === 'closed') throw new Error('createLipSync: the AudioContext was closed while the engine started');

    const headroom = o.headroomSeconds ?? HEADROOM_S[this.use];
    if (!(headroom >= 0)) throw new RangeError(`createLipSync: options.headroomSeconds must be a number >= 0 (got ${headroom})`);
    this.latencySeconds = this.engineLatencySeconds + (this.use === 'play' ? 1 / this.frameRateHz : 0) + headroom;
    this._keep = Math.max(2, Math.round((o.keepSeconds ?? 60) * this.frameRateHz));

    // The graph: source → input ─→ capture (→ ring → worker)
    //                              └→ delay (latencySeconds) → output
    // A silent constant source keeps the capture's input active, so that capture runs on every
    // render quantum from the first (sample count and context clock stay one), sound or none.
    this.input = new GainNode(context);
    this._capture = new AudioWorkletNode(context, 'avhmm-capture', {
      numberOfInputs: 1, numberOfOutputs: 1, outputChannelCount: [1], channelCount: 1, channelCountMode: 'explicit',
      processorOptions: this._ring,
    });
    this._capture.connect(context.destination);  // silent; keeps the node pulled by the graph
    this._keepAlive = new ConstantSourceNode(context, { offset: 0 });
    this._keepAlive.connect(this._capture);
    this._keepAlive.start();
    this._delay = new DelayNode(context, { maxDelayTime: this.latencySeconds + 1, delayTime: this.latencySeconds });
    this.output = new GainNode(context);
    this.input.connect(this._capture);
    this.input.connect(this._delay).connect(this.output);
    Atomics.store(this._views.index, 2, 1);  // armed: capture starts with the next render quantum
    this._attachSource();
    this._watchContext();
    this._startStallWatch();
    this.state = 'running';
  }

  _attachSource() {
    const context = this.context, source = this.source;
    const on = (target, type, handler) => {
      target.addEventListener(type, handler);
      this._cleanups.push(() => target.removeEventListener(type, handler));
    };
    if (this.sourceKind === 'stream') {
      try {
        this._sourceNode = new MediaStreamAudioSourceNode(context, { mediaStream: source });
      } catch (error) {  // e.g. a browser that cannot resample a track to the context's rate
        const rate = source.getAudioTracks()[0]?.getSettings?.().sampleRate;
        throw new Error(`createLipSync: this browser cannot take the MediaStream${rate ? ` (${rate} Hz)` : ''} into an AudioContext at ${context.sampleRate} Hz: ${error.message}` +
          (rate && rate !== context.sampleRate ? `; create the AudioContext with { sampleRate: ${rate} }` : ''));
      }
      this._sourceNode.connect(this.input);
      // Chromium pulls a remote WebRTC track into Web Audio only while a media element plays it too.
      if (this.use === 'play' && typeof Audio !== 'undefined') {
        const sink = new Audio();
        sink.muted = true;
        sink.srcObject = source;
        sink.play().catch(() => {});
        this._cleanups.push(() => { sink.pause(); sink.srcObject = null; });
      }
      for (const track of source.getAudioTracks()) {
        on(track, 'ended', () => this._event('ended', `the MediaStream's audio track "${track.label || track.id}" ended`));
        on(track, 'mute', () => this._setStalled(true, `the MediaStream's audio track "${track.label || track.id}" is muted (no data is arriving)`));
        on(track, 'unmute', () => this._setStalled(false, `the MediaStream's audio track "${track.label || track.id}" has data again`));
      }
    } else if (this.sourceKind === 'element') {
      let node = ELEMENT_SOURCES.get(source);
      if (node && node.context !== context) {
        throw new Error('createLipSync: this media element is already routed into another AudioContext (a media element can be given to createMediaElementSource once only)');
      }
      if (!node) {
        node = new MediaElementAudioSourceNode(context, { mediaElement: source });
        ELEMENT_SOURCES.set(source, node);
      }
      this._sourceNode = node;
      node.connect(this.input);
      const name = source.currentSrc || source.src || `<${source.localName}>`;
      on(source, 'ended', () => this._event('ended', `the media element ended (${name})`));
      on(source, 'waiting', () => this._setStalled(true, `the media element is waiting for data (${name})`));
      on(source, 'stalled', () => this._setStalled(true, `the media element's download stalled (${name})`));
      on(source, 'playing', () => this._setStalled(false, `the media element is playing again (${name})`));
      on(source, 'error', () => this._event('error', `the media element failed (${name}): ${source.error?.message || `error code ${source.error?.code}`}`));
    } else if (this.sourceKind === 'node') {
      source.connect(this.input);
      this._cleanups.push(() => { try { source.disconnect(this.input); } catch { /* already */ } });
      if (typeof AudioScheduledSourceNode !== 'undefined' && source instanceof AudioScheduledSourceNode) {
        on(source, 'ended', () => this._event('ended', `the source ${describe(source)} ended`));
      }
    }
  }

  _watchContext() {
    const onState = () => {
      if (this.context.state === 'closed' && this.state === 'running') {
        this._fail('the AudioContext was closed: lip sync stopped (create a new AudioContext and a new lip sync)');
      }
    };
    this.context.addEventListener('statechange', onState);
    this._cleanups.push(() => this.context.removeEventListener('statechange', onState));
  }

  // 'stalled' when the source has given nothing but digital silence for stallSeconds (the
  // capture keeps the block peak in the ring's header); 'resumed' at the next sound.
  _startStallWatch() {
    const limit = this.options.stallSeconds ?? 2;
    let lastSound = this.context.currentTime;
    const timer = setInterval(() => {
      if (this.state !== 'running') return;
      const peak = this._views.times[3];
      this._views.times[3] = 0;
      const now = this.context.currentTime;
      if (peak > 0) {
        lastSound = now;
        if (this.stalled && this._stallBySilence) this._setStalled(false, 'sound is arriving again');
      } else if (!this.stalled && this.context.state === 'running' && now - lastSound >= limit) {
        this._setStalled(true, `no sound for ${(now - lastSound).toFixed(1)} s: the source gives digital silence (the mouth is closed)`);
        this._stallBySilence = true;
      }
    }, 250);
    this._cleanups.push(() => clearInterval(timer));
  }

  _setStalled(stalled, message) {
    if (stalled === this.stalled) return;
    this.stalled = stalled;
    this._stallBySilence = false;
    this._event(stalled ? 'stalled' : 'resumed', message);
  }

  _event(type, message, detail) {
    try {
      this.dispatchEvent(new LipSyncEvent(type, message, detail));
    } catch { /* a listener's exception is the browser's to report, not ours to throw */ }
  }

  _fail(message) {
    if (this.state !== 'running') return;
    this.stop();
    this._worker?.terminate();  // nothing more will come of it: its wasm memory goes now, not at dispose()
    this._worker = null;
    this._event('error', message);
  }

  /** The context time of capture sample 0 (NaN until the first render quantum). */
  get startTime() {
    const v = this._views;
    return v && v.times[2] >= 0 ? v.times[2] / this.context.sampleRate : NaN;
  }

  _acceptFrames(data) {
    if (this.state !== 'running') return;
    this.stats = data.stats;
    if (data.stats?.overruns > this._overruns) {
      this._overruns = data.stats.overruns;
      this._event('notice', `the engine fell behind by a whole ring of audio (${this._overruns} times): frames after this are late`);
    }
    const start = this.startTime, frames = this._frames;
    for (const frame of data.frames) {
      frame.contextTime = start + frame.time + this.latencySeconds;  // when its sound leaves sync.output
      frames.push(frame);
      for (const cb of this._listeners) {
        try { cb(frame); } catch (error) { this._event('error', `an onFrame callback threw: ${error?.message ?? error}`); }
      }
    }
    if (frames.length > 2 * this._keep) frames.splice(0, frames.length - this._keep);
  }

  /**
   * Calls cb(frame) for every frame as the engine makes it, ahead of its sound:
   * frame.contextTime is the context time at which sync.output plays it. Returns unsubscribe.
   */
  onFrame(cb) {
    if (typeof cb !== 'function') throw new TypeError(`onFrame: expected a function (got ${describe(cb)})`);
    this._listeners.add(cb);
    return () => this._listeners.delete(cb);
  }

  /**
   * The frame of the sound sync.output plays at context time t, linearly between the two
   * frames around it: {index (fractional), time (signal s), contextTime, late (s the newest frame
   * is behind t; 0 normally), visual, faps, blendshapes, visemes}; null before the first frame
   * or once stopped. Before the sound starts it is the first frame; when frames lag, the newest.
   */
  frameAt(t) {
    const frames = this._frames, start = this.startTime;
    if (!frames.length || !Number.isFinite(start) || this.state !== 'running') return null;
    const x = (t - start - this.latencySeconds) * this.frameRateHz;
    const first = frames[0].index, last = frames[frames.length - 1].index;
    const at = Math.max(first, Math.min(x, last));
    const i = Math.floor(at), w = at - i;
    const a = frames[i - first], b = frames[Math.min(i + 1, last) - first];
    return {
      index: at, time: at / this.frameRateHz, contextTime: t, late: x > last ? (x - last) / this.frameRateHz : 0,
      visual: a.visual.map((v, k) => v + w * (b.visual[k] - v)),
      faps: lerpObject(a.faps, b.faps, w), blendshapes: lerpObject(a.blendshapes, b.blendshapes, w), visemes: lerpObject(a.visemes, b.visemes, w),
    };
  }

  /** frameAt of the sound reaching the speakers now: context.currentTime less the output's latency. */
  frameNow() {
    const c = this.context;
    return this.frameAt(c.currentTime - (c.baseLatency || 0) - (c.outputLatency || 0));
  }

  /**
   * Streamed PCM (a TTS chunk, a WebSocket message): mono Int16Array (±32768) or Float32Array
   * (±1) at `rate` Hz, played through sync.output right after the previous chunk, or, after an
   * underrun (the chunk came after the audio ran out), pcmLeadSeconds from now: the silence in
   * between is heard and lip-synced like any sound (the mouth closes), and what follows stays
   * in step. Returns true when scheduled; false (with an 'error' event) once stopped.
   * Throws a TypeError/RangeError naming a bad argument.
   */
  pushPcm(samples, rate) {
    if (this.state === 'running' && this.context.state === 'closed') this._fail('the AudioContext was closed: lip sync stopped (create a new AudioContext and a new lip sync)');
    if (this.state !== 'running') {
      if (!this._reportedStopped) {
        this._reportedStopped = true;
        this._event('error', `pushPcm: this lip sync is ${this.state === 'starting' ? 'not started yet' : this.state}; the chunk is dropped`);
      }
      return false;
    }
    if (this.sourceKind !== 'pcm') throw new TypeError(`pushPcm: this lip sync listens to its ${this.sourceKind} source; create one without options.source to push PCM`);
    if (!(samples instanceof Int16Array || samples instanceof Float32Array)) {
      throw new TypeError(`pushPcm: samples must be an Int16Array or a Float32Array of mono PCM (got ${describe(samples)})`);
    }
    if (typeof rate !== 'number' || !(rate >= 3000 && rate <= 768000)) {
      throw new RangeError(`pushPcm: rate must be the chunk's sample rate in Hz, 3000 to 768000 (got ${rate})`);
    }
    if (samples.length === 0) return true;
    let floats = samples;
    if (samples instanceof Int16Array) {
      floats = new Float32Array(samples.length);
      for (let i = 0; i < samples.length; i++) floats[i] = samples[i] / 32768;
    } else {
      for (let i = 0; i < samples.length; i++) {
        if (!Number.isFinite(samples[i])) throw new RangeError(`pushPcm: sample ${i} of the chunk is ${samples[i]}; expected finite values in ±1`);
      }
    }
    if (this._pcmRate && rate !== this._pcmRate) {
      this._event('notice', `pushPcm: the chunks' sample rate changed from ${this._pcmRate} Hz to ${rate} Hz; the context resamples each chunk to ${this.context.sampleRate} Hz, lip sync goes on`, { from: this._pcmRate, to: rate });
    }
    this._pcmRate = rate;
    const context = this.context;
    const buffer = new AudioBuffer({ length: floats.length, numberOfChannels: 1, sampleRate: rate });
    buffer.copyToChannel(floats, 0);
    const earliest = context.currentTime + (this.options.pcmLeadSeconds ?? 0.05);
    if (this._pcmNext < earliest) {
      if (this._pcmNext > 0) {
        const gap = earliest - this._pcmNext;
        this._event('underrun', `pushPcm: the audio ran out ${gap.toFixed(3)} s before this chunk came; that silence is played (the mouth closes) and speech goes on in step`, { gapSeconds: gap });
      }
      this._pcmNext = earliest;
    }
    const node = new AudioBufferSourceNode(context, { buffer });
    node.connect(this.input);
    node.onended = () => { node.disconnect(); this._pcmNodes.delete(node); };
    node.start(this._pcmNext);
    this._pcmNodes.add(node);
    this._pcmNext += buffer.duration;
    return true;
  }

  /** Seconds of pushed PCM not yet played (0 for other sources). */
  get bufferedSeconds() {
    return Math.max(0, this._pcmNext - this.context.currentTime);
  }

  /**
   * Drives an avatar from frameNow() on every animation frame until the returned function is
   * called (or stop/dispose): an object with setWeights(blendshapes, visemes) (the glTF
   * morph-target avatar, GltfAvatar: ARKit or Oculus viseme names), with setFaps(faps) (MpegFace;
   * FAPs clamped to its fapTable's range), or a function called with each frame (any other
   * avatar, e.g. a TalkingHead-style one from f.visemes).
   */
  drive(avatar) {
    let apply;
    if (typeof avatar === 'function') apply = avatar;
    else if (typeof avatar?.setWeights === 'function') apply = (f) => avatar.setWeights(f.blendshapes ?? {}, f.visemes ?? {});
    else if (typeof avatar?.setFaps === 'function') {
      const table = avatar.options?.fapTable ?? avatar.fapTable ?? [];
      apply = (f) => {
        const faps = { ...f.faps };
        for (const fap of table) if (faps[fap.id] !== undefined) faps[fap.id] = Math.min(fap.max, Math.max(fap.bidirectional ? fap.min : 0, faps[fap.id]));
        avatar.setFaps(faps);
      };
    } else {
      throw new TypeError(`drive: expected an avatar with setWeights (GltfAvatar) or setFaps (MpegFace), or a function of the frame (got ${describe(avatar)})`);
    }
    const raf = globalThis.requestAnimationFrame ?? ((cb) => setTimeout(() => cb(performance.now()), 16));
    const caf = globalThis.cancelAnimationFrame ?? clearTimeout;
    let request = 0, lastKey = -1;
    const tick = () => {
      request = raf(tick);
      const f = this.frameNow();
      if (!f || f.index === lastKey) return;  // a still face is not re-rendered
      lastKey = f.index;
      try { apply(f); } catch (error) { this._event('error', `drive: the avatar threw: ${error?.message ?? error}`); }
    };
    request = raf(tick);
    const undrive = () => { caf(request); this._drives.delete(undrive); };
    this._drives.add(undrive);
    return undrive;
  }

  /** Stops listening: the source is let go (its tracks are the page's), output falls silent, frameAt gives null. */
  stop() {
    if (this.state === 'stopped' || this.state === 'disposed') return;
    const wasStarting = this.state === 'starting';
    this.state = 'stopped';
    for (const undrive of [...this._drives]) undrive();
    for (const cleanup of this._cleanups.splice(0)) { try { cleanup(); } catch { /* gone already */ } }
    for (const node of this._pcmNodes) { node.onended = null; try { node.stop(); } catch { /* not started */ } node.disconnect(); }
    this._pcmNodes.clear();
    try { this._sourceNode?.disconnect(this.input); } catch { /* already */ }
    if (this._views) Atomics.store(this._views.index, 2, 2);  // the capture processor ends
    this._worker?.postMessage({ type: 'stop' });
    if (!wasStarting) this._frames = [];
  }

  /** stop(), then frees the engine worker (and its wasm memory) and the nodes. */
  dispose() {
    if (this.state === 'disposed') return;
    this.stop();
    this.state = 'disposed';
    this._worker?.terminate();
    this._worker = null;
    try { this._keepAlive?.stop(); } catch { /* not started */ }
    for (const node of [this._keepAlive, this._capture, this.input, this._delay, this.output]) node?.disconnect();
    this._capture?.port?.close?.();
    this._listeners.clear();
    this._frames = [];
    this._ring = this._views = null;
  }
}
