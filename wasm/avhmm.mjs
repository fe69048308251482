// The avhmm WebAssembly module's public ES API. Runs in browsers, workers and Node.
//
//   import { loadAvhmm } from './avhmm.mjs';
//   const avhmm = await loadAvhmm();           // Node: reads avhmm_wasm.wasm beside this file
//   avhmm.logSumExp([0, 0]);                    // → Math.log(2)
//
// Every fallible core call returns {ok, value | message}; this wrapper turns a failure into
// a thrown JS Error carrying the core's message.
import createAvhmmModule from './avhmm_wasm.mjs';

const isNode = typeof process === 'object' && typeof process.versions?.node === 'string';

/** Throws the core's message as an Error, or returns the value. */
export function unwrap(result) {
  if (!result.ok) throw new Error(result.message);
  return result.value;
}

/**
 * A streaming audio front end (core/avhmm/frontend): push() Float32 sample blocks of any
 * size, take frames() as they become ready, finish() at the end of the signal. Frames are
 * bit-identical to the offline computeMfcc() whatever the block sizes. dispose() frees it.
 */
class FrontEnd {
  constructor(handle) {
    this._handle = handle;
    /** {sampleRateHz, frameRateHz, hopSamples, windowLength, fftLength, numCoefficients, context, dim} */
    this.info = handle.info();
    this.dim = this.info.dim;
    this._view = null;   // the heap input buffer; re-fetched when too small or detached by growth
    this._ready = 0;     // frames ready in the module
    this._next = 0;      // number of the next frame frames() returns
  }

  /** Accepts samples (full scale ±1); throws on NaN/Inf (nothing of that block is used). */
  push(samples) {
    const block = samples instanceof Float32Array ? samples : Float32Array.from(samples);
    // Written straight into the module's heap buffer: no heap allocation per call.
    if (!this._view || this._view.length < block.length || this._view.byteLength === 0) {
      this._view = this._handle.inputView(Math.max(block.length, 4096));
    }
    this._view.set(block);
    this._ready = unwrap(this._handle.accept(block.length));
    return this;
  }

  /** End of the signal: the zero-padded tail frames (and context tail) become ready. */
  finish() {
    this._ready = unwrap(this._handle.finish());
    return this;
  }

  /** Takes every ready frame: {firstFrame, count, dim, data: Float64Array [count·dim], row-major}. */
  frames() {
    if (this._ready === 0) return { firstFrame: this._next, count: 0, dim: this.dim, data: new Float64Array(0) };
    const out = this._handle.takeFrames();
    this._ready = 0;
    this._next = out.firstFrame + out.count;
    return out;
  }

  /** Starts a new signal (frame 0 again) with the same options. */
  reset() {
    this._handle.reset();
    this._ready = 0;
    this._next = 0;
    return this;
  }

  dispose() {
    if (this._handle) this._handle.delete();
    this._handle = null;
  }
}

const NO_FRAMES = Object.freeze([]);

/** {name: weight} of `names.length` weights from data[start…]; null when the first is NaN (no FAPs). */
function weightsObject(data, start, names) {
  if (!(data[start] === data[start])) return null;
  const out = {};
  for (let j = 0; j < names.length; j++) out[names[j]] = data[start + j];
  return out;
}

/**
 * Frame records [index, time, visual [K], FAP [68] (NaN: absent), blendshapes [52], visemes
 * [15] (NaN: no FAPs)] → frame objects {index, time, visual, faps, blendshapes, visemes}.
 * `names`: {blendshapes, visemes}, the core's name lists.
 */
function recordsToFrames(data, offset, count, stride, dim, names) {
  const frames = new Array(count);
  const blendshapeStart = 2 + dim + 68, visemeStart = blendshapeStart + names.blendshapes.length;
  for (let i = 0; i < count; i++) {
    const base = offset + i * stride;
    const visual = new Array(dim);
    for (let k = 0; k < dim; k++) visual[k] = data[base + 2 + k];
    let faps = null;
    for (let id = 1; id <= 68; id++) {
      const v = data[base + 1 + dim + id];
      if (v === v) (faps ??= {})[id] = v;  // NaN marks an absent FAP
    }
    frames[i] = {
      index: data[base], time: data[base + 1], visual, faps,
      blendshapes: weightsObject(data, base + blendshapeStart, names.blendshapes),
      visemes: weightsObject(data, base + visemeStart, names.visemes),
    };
  }
  return frames;
}

/**
 * The live lip-sync engine (core/avhmm/engine): push() mono sample blocks (full scale ±1,
 * any size) at the rate given at creation; each call returns the video frames that became
 * ready, {index, time (s), visual [K], faps {id: value in FAPU} | null, blendshapes {ARKit
 * name: weight} | null, visemes {Oculus name: weight} | null}, after the fixed latency
 * `latencySeconds`. Samples are copied into a preallocated heap buffer, so a push that
 * yields no frame allocates nothing. dispose() frees it.
 */
class LipSyncEngine {
  constructor(raw, handle, names, info) {
    this._raw = raw;
    this._handle = handle;
    this._names = names;
    this.stride = handle.stride();
    this.dim = handle.visualDim();
    this.latencySeconds = handle.latencySeconds();
    this.latencyFrames = handle.latencyFrames();
    this.frameRateHz = handle.frameRateHz();
    /** The model's info (AvhmmModel.info). */
    this.info = info;
    this._input = null;
  }

  /**
   * The zero-copy path: a view of the engine's heap input buffer with room for at least n
   * samples, valid until the next call into the module; fill its first n, then pushInput(n).
   */
  inputBuffer(n) {
    const heap = this._raw.HEAPF32.buffer;  // replaced when the wasm memory grows
    if (!this._input || this._input.buffer !== heap || this._input.length < n) {
      const pointer = this._handle.inputPointer(n);
      this._input = new Float32Array(this._raw.HEAPF32.buffer, pointer, this._handle.inputCapacity());
    }
    return this._input;
  }

  /** The first n samples of inputBuffer() → the frames that became ready (a shared empty array when none). */
  pushInput(n) {
    return this._frames(this._handle.push(n));
  }

  _frames(count) {
    if (count < 0) throw new Error(this._handle.error());
    if (count === 0) return NO_FRAMES;
    const data = this._raw.HEAPF64;
    return recordsToFrames(data, this._handle.outputPointer() / 8, count, this.stride, this.dim, this._names);
  }

  /** Samples (Float32Array, or numbers) → the frames that became ready (a shared empty array when none). */
  push(samples) {
    const block = samples instanceof Float32Array ? samples : Float32Array.from(samples);
    this.inputBuffer(block.length).set(block);
    return this.pushInput(block.length);
  }

  /** End of the signal: every remaining frame. */
  finish() {
    return this._frames(this._handle.finish());
  }

  /**
   * The fewest further samples after which push() can return a frame (>= 1 while the signal
   * runs; 0 after finish()): a live caller may wait for that many before pushing.
   */
  samplesUntilNextFrame() {
    return this._handle.samplesUntilNextFrame();
  }

  /** Forgets the signal (frame 0 again), keeps the model. */
  reset() {
    this._handle.reset();
    return this;
  }

  dispose() {
    if (this._handle) this._handle.delete();
    this._handle = null;
  }
}

/**
 * A model file parsed once by the core's loader (load_model, the CLI's validation) and held
 * in wasm memory: createLipSyncEngine, invertBatch and lipOpeningScore take it, so a session
 * parses its model once. `info` is the one description of a model (ModelInfo in the npm
 * package's types): `avhmm info --json` in camelCase (numStates, numMixtures, covariance,
 * dim, audioDim, visualDeltas, context, contextPast, contextFuture, lagFrames,
 * smoothingSigmaFrames, cepstra, mfcc {sampleRateHz, …}, normalization, basis, fapMapping,
 * provenance, …), with visualDim the K of the track the engine emits, latencyMs (the live
 * engine at the model's lag), frameRateHz, hasFaps, corpus, toolVersion and date.
 * dispose() frees it (engines made from it keep what they need).
 */
class AvhmmModel {
  constructor(handle) {
    this._handle = handle;
    this.info = handle.info();
  }

  /** Frees the wasm-side model. */
  dispose() {
    if (this._handle) this._handle.delete();
    this._handle = null;
  }
}

/** A ModelHandle of `raw` from NAME.json's text and NAME.bin's bytes; throws the loader's message. */
function parseModel(raw, jsonText, blob) {
  if (typeof jsonText !== 'string') throw new Error('loadModel: expected the model JSON as text');
  const bytes = blob instanceof Uint8Array ? blob : new Uint8Array(blob ?? 0);
  const handle = new raw.ModelHandle(jsonText, bytes);
  const error = handle.error();
  if (error) {
    handle.delete();
    throw new Error(error);
  }
  return handle;
}

/**
 * Calls fn(handle) with the ModelHandle of `model`: an AvhmmModel's own, or, for a file pair
 * {json, blob} (trainModel's result), one parsed for this call and freed after it.
 */
function withModel(raw, model, fn) {
  if (model instanceof AvhmmModel) {
    if (!model._handle) throw new Error('model: disposed');
    return fn(model._handle);
  }
  if (!model || typeof model.json !== 'string') throw new Error('model: expected a loadModel() result or {json: text, blob: bytes}');
  const handle = parseModel(raw, model.json, model.blob);
  try {
    return fn(handle);
  } finally {
    handle.delete();
  }
}

async function nodeWasmBinary() {
  // Emscripten 3.1.6 cannot fetch a file path under Node >= 18; hand it the bytes instead.
  const { readFile } = await import('node:fs/promises');
  return readFile(new URL('./avhmm_wasm.wasm', import.meta.url));
}

/**
 * Instantiates the module.
 * @param {{wasmBinary?: ArrayBuffer|Uint8Array, locateFile?: (path: string, prefix: string) => string}} [options]
 */
export async function loadAvhmm(options = {}) {
  const moduleOptions = { ...options };
  if (!moduleOptions.wasmBinary && isNode) moduleOptions.wasmBinary = await nodeWasmBinary();
  const raw = await createAvhmmModule(moduleOptions);
  const blendshapeNames = Object.freeze(raw.blendshapeNames());
  const visemeNames = Object.freeze(raw.visemeNames());
  const names = { blendshapes: blendshapeNames, visemes: visemeNames };
  return {
    raw,
    version: raw.version(),
    /**
     * Loads a model file from its JSON text and blob (ArrayBuffer or Uint8Array), validating
     * everything, into an AvhmmModel {info, dispose()} that the engine, invertBatch and
     * lipOpeningScore take; throws an Error with the loader's message (naming the field).
     */
    loadModel: (jsonText, blob) => new AvhmmModel(parseModel(raw, jsonText, blob)),
    // The lip-sync engine (core/avhmm/engine) and batch inversion. `model` is a loadModel()
    // result; a file pair {json: text, blob: Uint8Array|ArrayBuffer} (trainModel's) is also
    // taken, and parsed for that call alone. Errors carry the loader's or the core's message.
    /** A live engine for input at `sampleRateHz`; options {lag, history, iterations}: the model's own when absent. */
    createLipSyncEngine: (model, sampleRateHz, options = {}) => withModel(raw, model, (handle) => {
      const engine = new raw.LipSyncEngine(handle, sampleRateHz, options);
      const error = engine.error();
      if (error) {
        engine.delete();
        throw new Error(error);
      }
      return new LipSyncEngine(raw, engine, names, model instanceof AvhmmModel ? model.info : handle.info());
    }),
    /** A model's info (AvhmmModel.info; for a file pair, parsed for this call). */
    engineModelInfo: (model) => (model instanceof AvhmmModel ? model.info : withModel(raw, model, (handle) => handle.info())),
    /** Batch HMM inversion of a whole signal (`avhmm invert`) → frames as the engine gives them; options {iterations, tolerance}. */
    invertBatch: (model, samples, sampleRateHz, options = {}) => {
      const r = unwrap(withModel(raw, model, (handle) => raw.invertBatch(handle,
        samples instanceof Float32Array ? samples : Float32Array.from(samples), sampleRateHz, options)));
      return recordsToFrames(r.data, 0, r.frames, r.stride, r.dim, names);
    },
    // Audio front end (core/avhmm/frontend). Options: the MfccOptions fields in camelCase
    // (sampleRateHz, frameRateHz, numCeps, includeC0, highFreqHz, …) plus `context` (±tc).
    /** A streaming front end: {push, finish, frames, reset, dispose, info, dim}; throws on bad options. */
    createFrontEnd: (options = {}) => {
      const handle = new raw.FrontEnd(options);
      const error = handle.error();
      if (error) {
        handle.delete();
        throw new Error(error);
      }
      return new FrontEnd(handle);
    },
    /**
     * The front end's field table (core MfccOptions::Fields): [{name (snake_case, as the model
     * file), js (camelCase, as createFrontEnd), type, choices?, unit, help, min?, max?, flag
     * (`avhmm mfcc`'s, or null), inFile, inJs, default}].
     */
    mfccFields: () => raw.mfccFields(),
    /** Offline MFCC of a whole signal → {count, dim, data: Float64Array [count·dim], row-major}. */
    computeMfcc: (samples, options = {}) =>
      unwrap(raw.computeMfcc(samples instanceof Float32Array ? samples : Float32Array.from(samples), options)),
    /**
     * Trains a model as `avhmm train` does (core/avhmm/training/train_corpus.h), on a corpus
     * in memory; returns {json, blob: Uint8Array, summary}: the file pair, which loadModel
     * parses. Synchronous and CPU-bound (seconds to minutes): on a page,
     * call it in a Worker.
     *
     * corpus: {name, layout, utterances}
     *   layout: {frameRateHz (of the marks), markNames: [P], markDim: 2|3, units,
     *            referenceMarks: [...], headMotion: 'none'|'translation'|'rigid'|'similarity',
     *            featurePoints: {mark: '8.3'} (empty: the mark names avhmm knows),
     *            neutral: {method: 'first_last', count: 3} | {method: 'utterance_frames'} |
     *                     {method: 'frame', utterance, frame}}  (corpus.json's fields, docs/corpus.md)
     *   utterances: [{id, samples: Float32Array (mono, ±1), sampleRateHz,
     *                 faces: Float64Array [frames·P·dim], row-major, one frame per row,
     *                 coordinate-major within it (x_1..x_P, y_1..y_P[, z_1..z_P]); NaN rows
     *                 are missing frames; frames (optional: then a wrong width is reported as
     *                 such), neutralFrames (for 'utterance_frames')}]
     * options: the CLI's train flags in camelCase, with its defaults (docs/cli.md): states 4,
     *   mixtures 2, covariance 'full'|'diagonal', context 5 or 'P:F', components 2, seed 1,
     *   iterations 20, tolerance 1e-4, ridge 1e-3, varianceFloor 1e-3, kernel 'auto'|'portable'
     *   (in wasm auto is portable too; native --kernel portable and wasm then agree to ~1e-14,
     *   not bit for bit, as their libm differ), includeC0 false, numCeps 11, windowLengthS 0, lowFreqHz 0,
     *   highFreqHz 5512.5 (the front end's, named as createFrontEnd's), frameRateHz 0 (the layout's), adaptSeconds 0, adaptPriorSeconds,
     *   adaptMeanOnly, audioDims 0, visualDeltas 0, augmentWarp [], streamingLag, streamingHistory,
     *   streamingIterations, smoothing 0, notice ''; and date (provenance, default: now).
     *   An unknown option throws.
     * onProgress({stage: 'features'|'basis'|'baum-welch', done, total}): return false to
     *   cancel; the call then throws Error('training cancelled').
     * Bad input throws the core's message naming the utterance and field.
     */
    trainModel: (corpus, options = {}, onProgress = undefined) => {
      const withDate = { ...options };
      if (withDate.date === undefined) withDate.date = new Date().toISOString().replace(/\.\d{3}Z$/, 'Z');
      // An exception thrown in the callback must not unwind through the wasm frames (the
      // core has no C++ exceptions): it cancels, and is rethrown once training has returned.
      let thrown = null;
      const progress = typeof onProgress === 'function'
        ? (event) => {
          try {
            return onProgress(event) !== false;
          } catch (error) {
            thrown = error;
            return false;
          }
        }
        : onProgress;
      const result = raw.trainModel(corpus, withDate, progress);
      if (thrown) throw thrown;
      return unwrap(result);
    },
    /**
     * The held-out score of a model on utterances with tracked marks (trainModel's corpus
     * shape, marks at the model's frame rate): per utterance Pearson r between the lip
     * opening of the batch-inverted face and that of the tracked marks, the measure of
     * `avhmm eval --opening` → {meanR, scored, utterances: [{id, r (NaN: unscored), frames}]}.
     */
    lipOpeningScore: (model, corpus) => unwrap(withModel(raw, model, (handle) => raw.lipOpeningScore(handle, corpus))),
    // Face-mesh marks for trainModel (core/avhmm/training/face_mesh_marks.h, ibug68_layout.h,
    // frame_resampling.h): the mapping `avhmm corpus import video --landmarks mesh` uses.
    /**
     * The corpus layout of face-mesh (and iBUG-68) marks, as trainModel's corpus.layout:
     * {frameRateHz, markNames [30], markDim: 2, units: 'px', referenceMarks, headMotion:
     * 'similarity', featurePoints, neutral: {method: 'utterance_frames'}} (each utterance then
     * gives neutralFrames, e.g. faceMeshNeutralFrames). frameRateHz: of the resampled marks.
     */
    faceMeshLayout: (frameRateHz = 25) => unwrap(raw.faceMeshLayout(frameRateHz)),
    /**
     * MediaPipe face-mesh vertices (Float32Array or Float64Array [frames·468·3], a frame per
     * row, x, y, z of every vertex in pixels, y down) → Float64Array faces [frames·30·2] in the
     * layout's order (x_1..x_30, y_1..y_30 per frame). A frame whose vertices are NaN (no face)
     * is a NaN row; a frame with only some non-finite throws naming the frame and vertex.
     */
    faceMeshToMarks: (vertices, frames) => unwrap(raw.faceMeshToMarks(vertices, frames)),
    /**
     * Frames tracked at `times` (seconds, increasing; Array or Float64Array [T]) with `faces`
     * (Float64Array [T·D]) → Float64Array [K·D] on the grid k / frameRateHz, k = 0..K−1, linear
     * between the neighbouring tracked frames, NaN (missing) where they are more than maxGapS
     * apart or one is absent (before the first, after the last). K = `frames`, or by default
     * floor(t_last · frameRateHz) + 1. Out-of-order times throw naming the index.
     */
    resampleTrackedFrames: (times, faces, frameRateHz, maxGapS, frames = 0) =>
      unwrap(raw.resampleTrackedFrames(times, faces, frameRateHz, maxGapS, frames)),
    /**
     * The neutral frames of faces (Float64Array [frames·D], NaN rows = no face), as the mesh
     * importer chooses them: those of the first and last `count` frames with a face (if none
     * has one, the first and last `count` with a face). For the layout's 'utterance_frames'.
     */
    faceMeshNeutralFrames: (faces, frames, count = 3) => unwrap(raw.faceMeshNeutralFrames(faces, frames, count)),
    /**
     * A take of the training panel → the utterances it trains on (core/avhmm/training/
     * take_corpus.h; the same code as `avhmm corpus import session`).
     * take: {sampleRateHz, audioStartFrame (the clock's sample frame of samples[0]), samples:
     *   Float32Array, frameTimes: [T] s (increasing), vertices: Float32Array [T·468·3] (NaN
     *   for a frame without a face; with wall times: on the camera's clock), sentences: [{id,
     *   text, start, end, wallStart?, wallEnd?}] (s; the presses on the audio clock and on
     *   performance.now()'s)}.
     * options (the defaults of TakeOptions): frameRateHz 25, maxGapS 0.25, minFaceFraction
     *   0.5, neutralFrames 6, heldOutFraction 0.2, minSeconds 30, minUtterances 5,
     *   maxClockDrift 0.15, minDriftSpanS 10, driftToleranceS 0.02, maxSentenceS 60.
     * → {layout (faceMeshLayout), utterances: [{id, text, sampleRateHz, samples, faces,
     *   frames, neutralFrames, faceFraction}] (the kept sentences in take order), left: [ids],
     *   seconds, heldOut (the last heldOut utterances score the model), enough (the page
     *   trains on it), clockDrift (null: not measured), inSync, clockCorrected, clockPieces,
     *   clockShiftS (the audio put on the camera's clock: take_corpus.h), options (those used,
     *   in full)}.
     */
    takeToCorpus: (take, options = {}) => unwrap(raw.takeToCorpus(take, options)),
    /** The take options in full: the defaults with `options` over them; throws on a bad value. */
    takeOptions: (options = {}) => unwrap(raw.takeOptions(options)),
    /** log Σ exp(x_i) of an array of numbers. */
    logSumExp: (values) => unwrap(raw.logSumExp(Array.from(values))),
    // MPEG-4 FAPs (core/avhmm/fap). Mappings travel as their JSON text (fap_mapping_json.h).
    /** The supported jaw/lip FAPs: [{id, name, unit, bidirectional, axis, sign, featurePoint, jawRelative, min, max}]. */
    fapTable: () => raw.fapTable(),
    /**
     * Parses .fap text → {name, frameRateHz, frames: [{number, faps: {id: value}, viseme?, expression?}],
     * warnings: [{fap, field, kind, count, firstAt, firstValue, min, max, message}]}: values out of range
     * are kept and counted in `warnings`; a structure error throws naming SOURCE:LINE (bindings_fap.cc).
     */
    parseFap: (text, source = 'fap') => unwrap(raw.parseFap(String(text), String(source))),
    /** The FAP mapping recognised from mark names, as JSON text; `neutral` is the face vector [P·dim]. */
    autoFapMapping: (names, dim, axes, neutral) => unwrap(raw.autoFapMapping(Array.from(names), dim, axes, Array.from(neutral))),
    /** FAP values {id: value} (FAPU) of one face vector [P·dim]; `mapping` is JSON text (a mapping or a model document). */
    computeFaps: (mapping, face) => unwrap(raw.computeFaps(mapping, Array.from(face))),
    // FAPs → avatar weights (core/avhmm/fap/blendshapes.h, visemes.h; docs/blendshapes.md).
    /** The 52 ARKit blendshape names ("eyeBlinkLeft" … "tongueOut") in ARKit's canonical order. */
    blendshapeNames: () => blendshapeNames,
    /** The 15 Oculus viseme names: sil PP FF TH DD kk CH SS nn RR aa E ih oh ou. */
    visemeNames: () => visemeNames,
    /** FAPs {id: value in FAPU} (a frame's `faps`) → {ARKit name: weight in [0, 1]} for all 52 names. */
    fapsToBlendshapes: (faps) => unwrap(raw.fapsToBlendshapes(faps)),
    /** FAPs {id: value in FAPU} → {viseme name: weight in [0, 1]}; the 15 weights sum to 1. */
    fapsToVisemes: (faps) => unwrap(raw.fapsToVisemes(faps)),
    /** .fap text of `frames` faces given row-major in `faces` [T·P·dim]. */
    fapTextFromMarks: (mapping, faces, frames, frameRateHz, name = 'avhmm') =>
      unwrap(raw.fapTextFromMarks(mapping, Array.from(faces), frames, frameRateHz, name)),
  };
}
