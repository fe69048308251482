// The lip-sync engine for web pages: a small API around the wasm module so another page can
// embed the lip sync without the demo UI. Works on the main thread and in workers.
//
//   import { loadModel, createEngine } from '/engine.js';
//   const model = await loadModel('/models/default.json');   // fetches NAME.json + NAME.bin
//   const engine = await createEngine({ model });             // or { model: '/models/x.json' }
//   engine.onFrame((frame) => face.setFaps(frame.faps));      // {index, time, visual [K], faps {id: FAPU},
//                                                             //  blendshapes {ARKit name: 0..1}, visemes {sil…ou: 0..1}}
//   engine.push(float32Block, audioContext.sampleRate);       // any block size, mono ±1
//   engine.latencySeconds;                                     // algorithmic latency (F + lag + window/2)
//   engine.stats;                                              // {audioSeconds, engineSeconds, msPerSecond (last 10 s), totalMsPerSecond}
//   const frames = engine.invertOffline(samples, sampleRate);  // batch inversion (`avhmm invert`)
//   engine.dispose();
//
// Errors (model missing or invalid, bad samples) are thrown as Error with the core's message.
// Relative, so the same file works where the demo serves it (/engine.js, /wasm/) and from the
// npm package (tools/package/), which lays the files out the same way, in a page and in Node.
import { loadAvhmm } from './wasm/avhmm.mjs';

// Lip sync of a page's audio (a stream, a media element, pushed PCM) as one Web Audio node: lipsync.js.
export { createLipSync, LipSync, LipSyncEvent, playModelUrl, liveModelUrl } from './lipsync.js';

const isNode = typeof process === 'object' && typeof process.versions?.node === 'string';

let avhmmPromise = null;
// stats.msPerSecond is over this many seconds of the most recent audio.
const METER_WINDOW_S = 10;

/** The wasm module, instantiated once per realm. */
export function getAvhmm() {
  avhmmPromise ??= loadAvhmm();
  return avhmmPromise;
}

/**
 * Reads one part of a model pair as text or bytes: fetched, or under Node read from disk when
 * `partUrl` is a file path or file: URL (Node's fetch reads no files).
 */
async function readModelPart(partUrl, what, asText) {
  if (isNode && !/^(https?|data|blob):/i.test(partUrl)) {
    const { readFile } = await import('node:fs/promises');
    let bytes;
    try {
      bytes = await readFile(partUrl.startsWith('file:') ? new URL(partUrl) : partUrl);
    } catch (error) {
      throw new Error(`model ${partUrl}: cannot read the ${what}: ${error.code === 'ENOENT' ? 'no such file' : error.message}`);
    }
    return asText ? bytes.toString('utf8') : new Uint8Array(bytes);
  }
  let response;
  try {
    response = await fetch(partUrl);
  } catch (error) {
    throw new Error(`model ${partUrl}: cannot fetch the ${what}: ${error.message}`);
  }
  if (!response.ok) throw new Error(`model ${partUrl}: HTTP ${response.status}${response.status === 404 ? ' (not found)' : ''}`);
  try {
    return asText ? await response.text() : new Uint8Array(await response.arrayBuffer());
  } catch (error) {  // the connection dropped after the headers
    throw new Error(`model ${partUrl}: the download of the ${what} stopped part-way (${error.message})`);
  }
}

// The wasm-side model of each loadModel() result, per module (a result may be used with
// another module instance, or arrive in a worker as a structured clone without one): parsed
// once, freed when the result is garbage-collected.
const wasmModels = new WeakMap();  // loadModel() result → Map(module → AvhmmModel)
const freeWasmModel = new FinalizationRegistry((model) => model.dispose());

/** The AvhmmModel of `loaded` in `module`, parsed on first use. */
function wasmModelOf(loaded, module, url = loaded.url ?? 'model') {
  let perModule = wasmModels.get(loaded);
  if (!perModule) wasmModels.set(loaded, (perModule = new Map()));
  let model = perModule.get(module);
  if (!model) {
    try {
      model = module.loadModel(loaded.json, loaded.blob);
    } catch (error) {
      // The loader's "blob is N bytes, …" is about NAME.bin (cut short, or another model's): name that file.
      const bin = /^blob is /.test(error.message) && url.replace(/\.json(\?.*)?$/, '.bin$1');
      throw new Error(`model ${bin && bin !== url ? bin : url}: ${error.message}`);
    }
    perModule.set(module, model);
    freeWasmModel.register(loaded, model);
  }
  return model;
}

/**
 * Loads a model file pair and checks it with the core's loader: {url, json, blob: Uint8Array,
 * info: {numStates, numMixtures, covariance, context, visualDim, frameRateHz, hasFaps, corpus,
 * …}}. `source`: the URL of NAME.json (NAME.bin beside it); under Node also a file path or
 * file: URL; or the pair itself, {json: text or bytes, blob: bytes}. Throws naming the file
 * and problem. The model is parsed here, once: engines made from the result reuse it.
 */
export async function loadModel(source, { avhmm } = {}) {
  const module = avhmm ?? (await getAvhmm());
  let url, json, blob;
  if (source?.json !== undefined && !(source instanceof URL)) {  // the pair, already in memory
    url = String(source.url ?? 'model');
    json = typeof source.json === 'string' ? source.json : new TextDecoder().decode(source.json);
    blob = source.blob instanceof Uint8Array ? source.blob : new Uint8Array(source.blob ?? 0);
  } else {
    url = String(source);
    const blobUrl = url.replace(/\.json(\?.*)?$/, '.bin$1');
    if (blobUrl === url) throw new Error(`model ${url}: expected a URL ending in .json (its blob NAME.bin beside it)`);
    // Both reads start at once, but failures are reported in a fixed order: the JSON first (a
    // missing NAME.json is the user's real mistake, and it names the blob), then the blob. So
    // the message never depends on which request happens to fail first.
    const jsonPart = readModelPart(url, 'document', true);
    const blobPart = readModelPart(blobUrl, 'blob', false);
    blobPart.catch(() => {});  // reported below, after the JSON, if the JSON is fine
    json = await jsonPart;
    blob = await blobPart;
  }
  const loaded = { url, json, blob };
  loaded.info = wasmModelOf(loaded, module, url).info;
  return loaded;
}

/**
 * A lip-sync engine. `model`: a loadModel() result or a model URL. Options: lag (L frames),
 * history (H), iterations (EM per window) — the core's defaults when absent.
 */
export async function createEngine({ model, lag, history, iterations, avhmm } = {}) {
  const module = avhmm ?? (await getAvhmm());
  const loaded = typeof model === 'string' || model instanceof URL ? await loadModel(model, { avhmm: module }) : model;
  if (!loaded?.json) throw new Error('createEngine: options.model must be a model URL or a loadModel() result');
  const options = {};
  if (lag !== undefined) options.lag = lag;
  if (history !== undefined) options.history = history;
  if (iterations !== undefined) options.iterations = iterations;
  return new Engine(module, loaded, wasmModelOf(loaded, module), options);
}

class Engine {
  constructor(avhmm, model, wasmModel, options) {
    this.avhmm = avhmm;
    this.model = model;
    this.wasmModel = wasmModel;  // the AvhmmModel every core engine here is made from
    this.info = wasmModel.info;
    this.options = options;
    this.sampleRate = 0;
    this.core = null;
    this.listeners = new Set();
    // audioSeconds, engineSeconds: totals since creation; msPerSecond: the load now, over the
    // last METER_WINDOW_S seconds of audio (the total average would keep a one-time start cost
    // in the figure for minutes); totalMsPerSecond: 1000 · engineSeconds / audioSeconds.
    this.stats = { audioSeconds: 0, engineSeconds: 0, msPerSecond: 0, totalMsPerSecond: 0, frames: 0, maxPushMs: 0 };
    this._meter = { bucketAudio: 0, bucketEngine: 0, buckets: [] };  // 1 s buckets [audio s, engine s]
    // The latency does not depend on the input rate (it is in frames of the model's rate).
    const probe = avhmm.createLipSyncEngine(wasmModel, 48000, options);
    this.latencySeconds = probe.latencySeconds;
    this.latencyFrames = probe.latencyFrames;
    this.frameRateHz = probe.frameRateHz;
    probe.dispose();
  }

  /** Calls cb(frame) for every frame from now on; returns a function that unsubscribes. */
  onFrame(cb) {
    this.listeners.add(cb);
    return () => this.listeners.delete(cb);
  }

  _ensure(sampleRate) {
    if (this.core && sampleRate === this.sampleRate) return;
    // A new input rate starts a new signal (frame 0 again).
    this.core?.dispose();
    this.core = this.avhmm.createLipSyncEngine(this.wasmModel, sampleRate, this.options);
    this.sampleRate = sampleRate;
  }

  _emit(frames) {
    for (const frame of frames) for (const cb of this.listeners) cb(frame);
    this.stats.frames += frames.length;
    return frames;
  }

  _account(start, samples) {
    const ms = performance.now() - start;
    const s = this.stats, m = this._meter;
    s.engineSeconds += ms / 1000;
    s.audioSeconds += samples / this.sampleRate;
    s.totalMsPerSecond = s.audioSeconds > 0 ? (1000 * s.engineSeconds) / s.audioSeconds : 0;
    if (ms > s.maxPushMs) s.maxPushMs = ms;
    m.bucketAudio += samples / this.sampleRate;
    m.bucketEngine += ms / 1000;
    if (m.bucketAudio >= 1) {  // close the bucket; keep the last METER_WINDOW_S (no allocation per push)
      if (m.buckets.length >= METER_WINDOW_S) m.buckets.shift();
      m.buckets.push([m.bucketAudio, m.bucketEngine]);
      m.bucketAudio = m.bucketEngine = 0;
    }
    let audio = m.bucketAudio, engine = m.bucketEngine;
    for (const [a, e] of m.buckets) { audio += a; engine += e; }
    s.msPerSecond = audio > 0 ? (1000 * engine) / audio : 0;
  }

  /**
   * Runs `seconds` of a synthetic voiced signal through a throwaway engine at sampleRate (this
   * one and its stats are untouched), so that the wasm code the live path runs is compiled and
   * warm before the first real push: in a fresh worker the first frame otherwise takes ~90 ms
   * (lazy compilation) and the next seconds run on the baseline tier. Returns the ms it took.
   */
  warmUp(sampleRate, seconds = 2) {
    const start = performance.now();
    const core = this.avhmm.createLipSyncEngine(this.wasmModel, sampleRate, this.options);
    try {
      const block = 4096, total = Math.round(seconds * sampleRate);
      for (let done = 0; done < total; done += block) {
        const n = Math.min(block, total - done), input = core.inputBuffer(n);
        for (let i = 0; i < n; i++) {
          const t = (done + i) / sampleRate;  // 120 Hz buzz, 3 Hz syllables
          input[i] = 0.1 * Math.sin(2 * Math.PI * 3 * t) ** 2 * (Math.sin(2 * Math.PI * 120 * t) + 0.5 * Math.sin(2 * Math.PI * 840 * t));
        }
        core.pushInput(n);
      }
      core.finish();
    } finally {
      core.dispose();
    }
    return performance.now() - start;
  }

  /** Mono samples at sampleRate → the frames that became ready (also given to onFrame listeners). */
  push(samples, sampleRate) {
    this._ensure(sampleRate);
    const start = performance.now();
    const frames = this.core.push(samples);
    this._account(start, samples.length);
    return frames.length ? this._emit(frames) : frames;
  }

  /**
   * Zero-copy path for ring buffers: fill `inputBuffer(n)` (a heap view, valid until the
   * next call) with n samples, then pushInput(n, sampleRate). Allocates nothing per block.
   */
  inputBuffer(n, sampleRate) {
    this._ensure(sampleRate);
    return this.core.inputBuffer(n);
  }

  pushInput(n, sampleRate) {
    this._ensure(sampleRate);
    const start = performance.now();
    const frames = this.core.pushInput(n);
    this._account(start, n);
    return frames.length ? this._emit(frames) : frames;
  }

  /**
   * The fewest further samples at sampleRate after which a push can return a frame (the
   * front end's next MFCC frame; >= 1). A ring reader can sleep until that many have arrived
   * instead of waking for every audio block: same latency, far fewer wake-ups.
   */
  samplesUntilNextFrame(sampleRate) {
    this._ensure(sampleRate);
    return this.core.samplesUntilNextFrame();
  }

  /** End of the signal: the remaining frames. The next push starts a new signal. */
  finish() {
    if (!this.core) return [];
    const frames = this._emit(this.core.finish());
    this.core.reset();
    return frames;
  }

  /** Starts a new signal (frame 0 again). */
  reset() {
    this.core?.reset();
  }

  /** Batch inversion of a whole signal (better accuracy, not live): frames like push gives (with blendshapes, visemes). */
  invertOffline(samples, sampleRate, options = {}) {
    return this.avhmm.invertBatch(this.wasmModel, samples, sampleRate, options);
  }

  dispose() {
    this.core?.dispose();
    this.core = null;
    this.listeners.clear();
  }
}
