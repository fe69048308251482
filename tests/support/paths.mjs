// Paths the node test tiers share: the checkout, the built wasm package, ../shared.
import { existsSync } from 'node:fs';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

export const root = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '../..');
export const wasmDir = process.env.AVHMM_WASM_DIR || path.join(root, 'build/wasm/wasm');
export const cliPath = process.env.AVHMM_CLI || path.join(root, 'build/native/tools/avhmm');
export const sharedDir = path.resolve(root, '../shared');
export const artifactsDir = path.join(root, 'test-artifacts');

/** Returns the skip reason for node:test's `skip` option, or false when ../shared/relative exists. */
export function needsShared(relative) {
  return existsSync(path.join(sharedDir, relative)) ? false : `needs ../shared/${relative} beside the checkout; not present`;
}

/** Imports the built wasm wrapper (build/wasm/wasm/avhmm.mjs). */
export async function importAvhmm() {
  return import(path.join(wasmDir, 'avhmm.mjs'));
}
