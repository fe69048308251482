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
  };
}
