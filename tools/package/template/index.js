// avhmm-lipsync: live lip sync from speech, in Node and in web pages. The engine API of
// web/engine.js (createEngine, loadModel, createLipSync), with the bundled default model used when no model
// is given, and a WAV reader for Node (pages decode audio with Web Audio). Loads no three.js:
// the face is in 'avhmm-lipsync/face.js'. Types: index.d.ts.
import { createEngine as createEngineWith, getAvhmm, loadModel as loadModelFrom } from './engine.js';

export { getAvhmm };
// Lip sync of what a page plays (a stream, a media element, pushed PCM): the bundled default
// model for a played source, the bundled live model for a microphone (lipsync.js).
export { createLipSync, LipSync, LipSyncEvent, playModelUrl, liveModelUrl } from './engine.js';
export { decodeWav } from './wav.js';

/** URL of the bundled default model's NAME.json (its NAME.bin beside it). */
export const defaultModelUrl = new URL('./models/default.json', import.meta.url).href;

/** loadModel(source) of engine.js; no source: the bundled default model. */
export function loadModel(source = defaultModelUrl, options) {
  return loadModelFrom(source, options);
}

/** createEngine(options) of engine.js; no options.model: the bundled default model. */
export function createEngine(options = {}) {
  return createEngineWith({ ...options, model: options.model ?? defaultModelUrl });
}
