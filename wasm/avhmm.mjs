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
  return {
    raw,
    version: raw.version(),
    /** log Σ exp(x_i) of an array of numbers. */
    logSumExp: (values) => unwrap(raw.logSumExp(Array.from(values))),
    // MPEG-4 FAPs (core/avhmm/fap). Mappings travel as their JSON text (fap_mapping_json.h).
    /** The supported jaw/lip FAPs: [{id, name, unit, bidirectional, axis, sign, featurePoint, jawRelative, min, max}]. */
    fapTable: () => raw.fapTable(),
    /** Parses .fap text → {name, frameRateHz, frames: [{number, faps: {id: value}}]}; throws naming the line. */
    parseFap: (text, source = 'fap') => unwrap(raw.parseFap(String(text), String(source))),
    /** The FAP mapping recognised from mark names, as JSON text; `neutral` is the face vector [P·dim]. */
    autoFapMapping: (names, dim, axes, neutral) => unwrap(raw.autoFapMapping(Array.from(names), dim, axes, Array.from(neutral))),
    /** FAP values {id: value} (FAPU) of one face vector [P·dim]; `mapping` is JSON text (a mapping or a model document). */
    computeFaps: (mapping, face) => unwrap(raw.computeFaps(mapping, Array.from(face))),
    /** .fap text of `frames` faces given row-major in `faces` [T·P·dim]. */
    fapTextFromMarks: (mapping, faces, frames, frameRateHz, name = 'avhmm') =>
      unwrap(raw.fapTextFromMarks(mapping, Array.from(faces), frames, frameRateHz, name)),
  };
}
