// Types of avhmm-lipsync's main entry (index.js → engine.js, wasm/avhmm.mjs, wav.js).

/** MPEG-4 FAP id (3–18, 51–60: jaw and lips) → value in FAPU. */
export type Faps = Record<number, number>;

/** The 52 ARKit blendshape names, in the order of Live Link Face's CSV columns (avhmm.blendshapeNames()). */
export type BlendshapeName =
  | 'eyeBlinkLeft' | 'eyeLookDownLeft' | 'eyeLookInLeft' | 'eyeLookOutLeft' | 'eyeLookUpLeft' | 'eyeSquintLeft' | 'eyeWideLeft'
  | 'eyeBlinkRight' | 'eyeLookDownRight' | 'eyeLookInRight' | 'eyeLookOutRight' | 'eyeLookUpRight' | 'eyeSquintRight' | 'eyeWideRight'
  | 'jawForward' | 'jawRight' | 'jawLeft' | 'jawOpen'
  | 'mouthClose' | 'mouthFunnel' | 'mouthPucker' | 'mouthRight' | 'mouthLeft' | 'mouthSmileLeft' | 'mouthSmileRight'
  | 'mouthFrownLeft' | 'mouthFrownRight' | 'mouthDimpleLeft' | 'mouthDimpleRight' | 'mouthStretchLeft' | 'mouthStretchRight'
  | 'mouthRollLower' | 'mouthRollUpper' | 'mouthShrugLower' | 'mouthShrugUpper' | 'mouthPressLeft' | 'mouthPressRight'
  | 'mouthLowerDownLeft' | 'mouthLowerDownRight' | 'mouthUpperUpLeft' | 'mouthUpperUpRight'
  | 'browDownLeft' | 'browDownRight' | 'browInnerUp' | 'browOuterUpLeft' | 'browOuterUpRight'
  | 'cheekPuff' | 'cheekSquintLeft' | 'cheekSquintRight' | 'noseSneerLeft' | 'noseSneerRight' | 'tongueOut';

/** The 15 Oculus visemes, in OVRLipSync's order (avhmm.visemeNames()). */
export type VisemeName = 'sil' | 'PP' | 'FF' | 'TH' | 'DD' | 'kk' | 'CH' | 'SS' | 'nn' | 'RR' | 'aa' | 'E' | 'ih' | 'oh' | 'ou';

/** Every ARKit name → weight in [0, 1] (speech moves the jaw and mouth ones; the rest are 0). */
export type Blendshapes = Record<BlendshapeName, number>;

/** Every viseme → weight in [0, 1]; the 15 sum to 1. */
export type Visemes = Record<VisemeName, number>;

/** One video frame of the lip sync (the model's frame rate, 25 Hz for the shipped models). */
export interface Frame {
  /** Frame number from the start of the signal (0, 1, …). */
  index: number;
  /** Time of the frame in seconds from the start of the signal: index / frameRateHz. */
  time: number;
  /** The model's visual vector [visualDim] (PCA coefficients of the lip shape). */
  visual: number[];
  /** The frame's FAPs, or null when the model has no FAP mapping. */
  faps: Faps | null;
  /** The ARKit blendshape weights made from the FAPs (jawOpen, mouthClose, mouthFunnel, …); null without FAPs. */
  blendshapes: Blendshapes | null;
  /** The Oculus viseme weights made from the same mouth shape; null without FAPs. */
  visemes: Visemes | null;
}

/**
 * The audio front end's options (core MfccOptions, core/avhmm/frontend/mfcc_options.h, whose
 * field table, MfccOptions::Fields, is the one definition; tests/wasm/option_fields.test.mjs
 * holds this list to it): the model file's frontend.mfcc fields in camelCase, units in the name. ModelInfo.mfcc has them all; Avhmm.createFrontEnd takes any
 * of them (the core's defaults for the rest) and `context` (±tc).
 */
export interface MfccOptions {
  /** Rate of the input samples, Hz (8000..96000). */
  sampleRateHz: number;
  /** Frames per second = the video frame rate. */
  frameRateHz: number;
  /** Analysis window, s; 0 = two hops. */
  windowLengthS: number;
  windowType: 'hamming' | 'hann';
  /** FFT size, a power of two >= the window; 0 = the smallest. */
  fftLength: number;
  /** Pre-emphasis coefficient at referenceSampleRateHz; 0 = off. */
  preemphasis: number;
  /** Triangular mel filters. */
  numMelBins: number;
  /** Lower band edge, Hz. */
  lowFreqHz: number;
  /** Upper band edge, Hz. */
  highFreqHz: number;
  /** Cepstra c1..cN. */
  numCeps: number;
  /** Also c0, first. */
  includeC0: boolean;
  /** Cepstral lifter L; 0 = off. */
  lifter: number;
  /** Filterbank on |X|² instead of |X|. */
  usePower: boolean;
  /** Floor of the filterbank energies before the log (int16 scale). */
  energyFloor: number;
  /** Samples are multiplied by this first (32768: ±1 floats to the int16 scale). */
  inputScale: number;
  /** Rate-independent mode's reference rate, Hz; 0 = plain HTK at the input rate. */
  referenceSampleRateHz: number;
  /** Gaussian dither std (int16 units); 0 = off. */
  dither: number;
  ditherSeed: number;
}

/**
 * What a model file is: `avhmm info --json` with its keys in camelCase (states and mixtures as
 * numStates and numMixtures, visualDim the K the engine emits), and the engine's figures beside
 * it. The one model description of the JS API (docs/js-api.md, "The wasm calls beneath").
 */
export interface ModelInfo {
  formatVersion: number;
  numStates: number;
  numMixtures: number;
  covariance: 'full' | 'diagonal';
  /** The HMM's dimension: audioDim + (1 + visualDeltas) · visualDim. */
  dim: number;
  /** Context frames: tc when symmetric, else {past, future}. */
  context: number | { past: number; future: number };
  contextPast: number;
  contextFuture: number;
  /** The lag the model asks for (null: the engine's default). */
  lagFrames: number | null;
  /** Algorithmic latency of the live engine with that lag, in ms. */
  latencyMs: number;
  smoothingSigmaFrames: number;
  audioDim: number;
  /** K, the visual track the engine emits. */
  visualDim: number;
  /** 0, or 1 / 2 when the HMM also models Δo_v (and ΔΔo_v). */
  visualDeltas: number;
  /** MFCC coefficients per frame (numCeps, + 1 with includeC0). */
  cepstra: number;
  /** The front end's options as the model file stores them (FORMAT.md's frontend.mfcc), in camelCase. */
  mfcc: MfccOptions;
  normalization: 'none' | 'mfcc' | 'stacked';
  /** Present when the normalisation follows the input. */
  normalizationAdapt?: { priorS: number; timeConstantS: number; variance: boolean };
  projectionDim: number | null;
  /** K of the noisy → clean feature mapping (FORMAT.md's feature_mapping), null without one. */
  featureMappingComponents: number | null;
  basis: { marks: number; markDim: number; components: number; headMotion: string; markNames: string[] };
  fapMapping: { featurePoints: number; faps: number[]; mns0: number | null; mw0: number | null } | null;
  provenance: { corpus: string; seed: number; iterations: number; finalLogLikelihood: number; toolVersion: string;
    date: string; notice?: string };
  frameRateHz: number;
  hasFaps: boolean;
  corpus: string;
  toolVersion: string;
  date: string;
}

/** A model parsed in the wasm module (Avhmm.loadModel). */
export interface AvhmmModel {
  readonly info: ModelInfo;
  /** Frees it; engines made from it keep working. */
  dispose(): void;
}

/** A loaded, checked model file pair. */
export interface LoadedModel {
  url: string;
  /** NAME.json's text. */
  json: string;
  /** NAME.bin's bytes. */
  blob: Uint8Array;
  info: ModelInfo;
}

/**
 * Where a model comes from: the URL of NAME.json (NAME.bin beside it); under Node also a file
 * path or file: URL; or the pair itself.
 */
export type ModelSource = string | URL | { json: string | Uint8Array | ArrayBuffer; blob: Uint8Array | ArrayBuffer; url?: string };

/** An audio-visual corpus in memory, for Avhmm.trainModel (corpus.json's fields, docs/corpus.md). */
export interface TrainingCorpus {
  name?: string;
  layout: {
    frameRateHz: number; markNames: string[]; markDim: 2 | 3; units?: string; referenceMarks?: string[];
    headMotion?: 'none' | 'translation' | 'rigid' | 'similarity'; featurePoints?: Record<string, string>;
    neutral?: { method: 'first_last'; count?: number } | { method: 'utterance_frames' } | { method: 'frame'; utterance: string; frame: number };
  };
  /** faces: [frames·P·dim] row-major, a frame per row, x_1..x_P y_1..y_P (z_1..z_P); NaN rows are missing frames. */
  utterances: Array<{ id: string; samples: Float32Array; sampleRateHz: number; faces: Float64Array; frames?: number;
    neutralFrames?: number[] }>;
}

/** The instantiated wasm module (wasm/avhmm.mjs); see docs/js-api.md and docs/web.md. */
export interface Avhmm {
  version: string;
  /** The supported jaw/lip FAPs (what MpegFace's options.fapTable wants). */
  fapTable(): Array<{ id: number; name: string; unit: string; bidirectional: boolean; axis: string; sign: number;
    featurePoint: string; jawRelative: boolean; min: number; max: number }>;
  /** The 52 ARKit names, in the order of Blendshapes. */
  blendshapeNames(): readonly BlendshapeName[];
  /** The 15 viseme names. */
  visemeNames(): readonly VisemeName[];
  /** FAPs (e.g. of a .fap file) → blendshape weights, as frames carry them. */
  fapsToBlendshapes(faps: Faps): Blendshapes;
  /** FAPs → viseme weights, as frames carry them. */
  fapsToVisemes(faps: Faps): Visemes;
  /** Parses .fap text → {name, frameRateHz, frames, warnings}: out-of-range values are kept and counted; a structure error throws naming the line. */
  parseFap(text: string, source?: string): { name: string; frameRateHz: number; frames: Array<{ number: number; faps: Faps }>;
    warnings: Array<{ fap: number; count: number; message: string; [field: string]: unknown }> };
  /**
   * `avhmm train` on a corpus in memory (docs/js-api.md, "Training in the page"): options are the
   * CLI's train flags in camelCase; onProgress returning false cancels (throws 'training cancelled').
   */
  trainModel(corpus: TrainingCorpus, options?: Record<string, unknown>,
    onProgress?: (progress: { stage: 'features' | 'basis' | 'baum-welch'; done: number; total: number }) => boolean | void):
    { json: string; blob: Uint8Array; summary: Record<string, unknown> };
  /** A model file parsed once (the core's loader); the engine, invertBatch and lipOpeningScore take it. Throws naming the field. */
  loadModel(json: string, blob: Uint8Array | ArrayBuffer): AvhmmModel;
  /** A live engine of a loaded model at an input rate (the lower level of createEngine); options: the model's own when absent. */
  createLipSyncEngine(model: AvhmmModel | { json: string; blob: Uint8Array }, sampleRateHz: number,
    options?: { lag?: number; history?: number; iterations?: number }): {
      readonly info: ModelInfo; readonly latencySeconds: number; readonly latencyFrames: number; readonly frameRateHz: number;
      push(samples: Float32Array | ArrayLike<number>): Frame[]; inputBuffer(n: number): Float32Array; pushInput(n: number): Frame[];
      finish(): Frame[]; samplesUntilNextFrame(): number; reset(): unknown; dispose(): void };
  /** Batch inversion of a whole signal (`avhmm invert`). */
  invertBatch(model: AvhmmModel | { json: string; blob: Uint8Array }, samples: Float32Array | ArrayLike<number>,
    sampleRateHz: number, options?: { iterations?: number; tolerance?: number }): Frame[];
  /** A streaming MFCC front end (options: MfccOptions fields and context ±tc); throws on a bad option. */
  createFrontEnd(options?: Partial<MfccOptions> & { context?: number }): unknown;
  /** The other lower-level calls (computeMfcc, lipOpeningScore, takeToCorpus, …): docs/js-api.md. */
  [call: string]: unknown;
}

export interface EngineStats {
  /** Seconds of audio pushed since creation. */
  audioSeconds: number;
  /** Seconds spent in push since creation. */
  engineSeconds: number;
  /** Engine ms per second of audio over the last 10 s of audio (the load now). */
  msPerSecond: number;
  /** 1000 · engineSeconds / audioSeconds. */
  totalMsPerSecond: number;
  /** Frames given out since creation. */
  frames: number;
  /** The longest single push, in ms. */
  maxPushMs: number;
}

export interface EngineOptions {
  /** A model, or where to load it from; default: the bundled default model. */
  model?: LoadedModel | ModelSource;
  /** Lag L in frames (default: the model's own, else the core's). */
  lag?: number;
  /** History H in frames (default: the core's). */
  history?: number;
  /** EM iterations per window (default: the core's). */
  iterations?: number;
  /** An already instantiated module (default: one per realm, getAvhmm()). */
  avhmm?: Avhmm;
}

/** The live lip-sync engine: push audio, receive frames after a fixed latency. */
export interface Engine {
  readonly model: LoadedModel;
  readonly info: ModelInfo;
  /** Algorithmic latency: lag + context + half the MFCC window, in seconds. */
  readonly latencySeconds: number;
  readonly latencyFrames: number;
  readonly frameRateHz: number;
  readonly stats: EngineStats;
  /** Calls cb for every frame from now on; returns a function that unsubscribes. */
  onFrame(cb: (frame: Frame) => void): () => void;
  /** Mono samples (full scale ±1, any block size) at sampleRate → the frames that became ready. A new rate starts a new signal. */
  push(samples: Float32Array | ArrayLike<number>, sampleRate: number): Frame[];
  /** Zero-copy path: a heap view to fill with n samples (valid until the next call), then pushInput(n, sampleRate). */
  inputBuffer(n: number, sampleRate: number): Float32Array;
  pushInput(n: number, sampleRate: number): Frame[];
  /** The fewest further samples at sampleRate after which a push can return a frame (>= 1): a ring reader can sleep until then. */
  samplesUntilNextFrame(sampleRate: number): number;
  /** End of the signal: the remaining frames. The next push starts a new signal. */
  finish(): Frame[];
  /** Starts a new signal (frame 0 again). */
  reset(): void;
  /** Compiles the push path on a throwaway engine (seconds of a synthetic voice); returns the ms it took. */
  warmUp(sampleRate: number, seconds?: number): number;
  /** Batch inversion of a whole signal (better accuracy, not live). */
  invertOffline(samples: Float32Array | ArrayLike<number>, sampleRate: number, options?: { iterations?: number; tolerance?: number }): Frame[];
  /** Frees the wasm-side engine. */
  dispose(): void;
}

/** URL of the bundled default model's NAME.json. */
export const defaultModelUrl: string;

/** Loads and checks a model (default: the bundled one). Throws an Error naming the file and problem. */
export function loadModel(source?: LoadedModel | ModelSource, options?: { avhmm?: Avhmm }): Promise<LoadedModel>;

/** A live engine (default model: the bundled one). Throws an Error with the core's message on a bad model or option. */
export function createEngine(options?: EngineOptions): Promise<Engine>;

/** The wasm module, instantiated once per realm. */
export function getAvhmm(): Promise<Avhmm>;

/** WAV bytes (16/24/32-bit PCM or 32-bit float) → mono samples; throws naming the problem. */
export function decodeWav(bytes: Uint8Array | ArrayBuffer): { samples: Float32Array; sampleRate: number };

// ---- createLipSync (engine.js → lipsync.js): lip sync of what a page plays, as one Web Audio node ----

/** What createLipSync listens to; absent: PCM chunks given to pushPcm. */
export type LipSyncSource = MediaStream | HTMLMediaElement | AudioNode;

export interface LipSyncOptions {
  /** A MediaStream, an <audio>/<video> element, any AudioNode of the context; absent: sync.pushPcm. */
  source?: LipSyncSource;
  /**
   * 'play': the sound is heard through sync.output (the default model, look-ahead); 'live': a
   * microphone not played back (the live model, 80 ms). Default: 'live' for a MediaStream from a
   * local capture device, else 'play'.
   */
  use?: 'play' | 'live';
  /** A model or its URL (default: by use, playModelUrl or liveModelUrl). */
  model?: LoadedModel | string | URL;
  /** Lag L in frames (default: the model's own). */
  lag?: number;
  /** Delay beyond the engine's latency (default: 1 frame + 0.04 s for 'play', 0.01 s for 'live'). */
  headroomSeconds?: number;
  /** Seconds of digital silence before a 'stalled' event (default 2). */
  stallSeconds?: number;
  /** After an underrun, how far ahead of the context clock the next pushed chunk starts (default 0.05). */
  pcmLeadSeconds?: number;
  /** Seconds of frames kept for frameAt (default 60). */
  keepSeconds?: number;
}

/** A frame as the engine made it (onFrame), with the context time at which sync.output plays its sound. */
export interface LipSyncFrame extends Frame {
  contextTime: number;
}

/** The frame of the sound at a context time (frameAt, frameNow), interpolated between two frames. */
export interface InterpolatedFrame {
  /** Fractional frame number. */
  index: number;
  /** Signal time in seconds (index / frameRateHz). */
  time: number;
  /** The context time asked for. */
  contextTime: number;
  /** Seconds the newest frame is behind contextTime (0 normally; > 0 on a busy machine, the newest then shown). */
  late: number;
  visual: number[];
  faps: Faps | null;
  blendshapes: Blendshapes | null;
  visemes: Visemes | null;
}

export type LipSyncEventType = 'error' | 'ended' | 'stalled' | 'resumed' | 'underrun' | 'notice';

/** An event of a LipSync: message says what happened; detail carries figures (underrun: gapSeconds). */
export class LipSyncEvent extends Event {
  readonly message: string;
  readonly detail: Record<string, number>;
}

/** Something sync.drive can animate: a GltfAvatar (setWeights), an MpegFace (setFaps), or a function of the frame. */
export type LipSyncAvatar =
  | { setWeights(blendshapes: Partial<Blendshapes>, visemes: Partial<Visemes>): void }
  | { setFaps(faps: Faps): void; options?: { fapTable?: unknown[] } }
  | ((frame: InterpolatedFrame) => void);

export class LipSync extends EventTarget {
  readonly context: BaseAudioContext;
  /** The source's sound delayed by exactly latencySeconds: connect it to the destination. */
  readonly output: AudioNode;
  /** Where the source enters (the delay and the capture read it). */
  readonly input: AudioNode;
  /** The delay of output: the engine's latency, one frame ('play') and headroom. */
  readonly latencySeconds: number;
  /** The engine's algorithmic latency alone. */
  readonly engineLatencySeconds: number;
  readonly frameRateHz: number;
  readonly use: 'play' | 'live';
  readonly modelUrl: string;
  readonly sourceKind: 'stream' | 'element' | 'node' | 'pcm';
  readonly state: 'starting' | 'running' | 'stopped' | 'disposed';
  /** True between a 'stalled' event and the next 'resumed'. */
  readonly stalled: boolean;
  /** The context time of capture sample 0 (signal time 0); NaN before the first render quantum. */
  readonly startTime: number;
  /** Seconds of pushed PCM not yet played. */
  readonly bufferedSeconds: number;
  /** The engine worker's stats (as Engine.stats, plus overruns); null before the first frames. */
  readonly stats: (EngineStats & { overruns: number }) | null;
  /** Calls cb for every frame as made, ahead of its sound; returns a function that unsubscribes. */
  onFrame(cb: (frame: LipSyncFrame) => void): () => void;
  /** The frame of the sound sync.output plays at context time t; null before the first frame or once stopped. */
  frameAt(t: number): InterpolatedFrame | null;
  /** frameAt(currentTime − baseLatency − outputLatency): the sound reaching the speakers now. */
  frameNow(): InterpolatedFrame | null;
  /** Streamed mono PCM at rate Hz, played after the previous chunk (or after an underrun, pcmLeadSeconds from now). False once stopped. */
  pushPcm(samples: Int16Array | Float32Array, rate: number): boolean;
  /** Animates an avatar from frameNow() on every animation frame; returns a function that stops it. */
  drive(avatar: LipSyncAvatar): () => void;
  /** Lets the source go (its tracks stay the page's); output falls silent; frameAt gives null. */
  stop(): void;
  /** stop(), and frees the engine worker, its wasm memory and the nodes. */
  dispose(): void;
  addEventListener(type: LipSyncEventType, listener: (event: LipSyncEvent) => void, options?: boolean | AddEventListenerOptions): void;
  addEventListener(type: string, listener: EventListenerOrEventListenerObject | null, options?: boolean | AddEventListenerOptions): void;
}

/** Lip sync of a MediaStream, a media element, an AudioNode or pushed PCM on an AudioContext (docs/js-api.md). Rejects naming the bad input. */
export function createLipSync(context: AudioContext, options?: LipSyncOptions): Promise<LipSync>;

/** The bundled models createLipSync picks: for a played source (default) and a microphone (live). */
export const playModelUrl: string;
export const liveModelUrl: string;
