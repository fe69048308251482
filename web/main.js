// The demo page's entry point: loads the wasm engine and reports its state on the page.
import { loadAvhmm } from '/wasm/avhmm.mjs';

const status = document.getElementById('status');

function show(state, text) {
  status.dataset.state = state;
  status.textContent = text;
}

try {
  const avhmm = await loadAvhmm();
  // A visible self-check: log(e^0 + e^0) = ln 2 computed by the core.
  const check = avhmm.logSumExp([0, 0]);
  window.avhmm = avhmm;
  show('ready', `avhmm ${avhmm.version} ready (self-check ln 2 = ${check.toFixed(6)})`);
} catch (error) {
  show('error', `The engine failed to load: ${error.message}`);
  throw error;
}
