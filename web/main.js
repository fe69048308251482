// The demo page: microphone or audio file → wasm lip-sync engine (in a worker, fed by an
// AudioWorklet through a SharedArrayBuffer ring) → FAPs → the MPEG-4 face, with level meter,
// scrolling plots, latency, engine CPU load and model info. Errors are shown on the page.
//
// URL parameters: ?input=mic (listen at once) · ?input=file&src=URL (play a file) ·
// ?model=URL (a model NAME.json for every mode; default /models/default.json for files and
// /models/live.json, 80 ms, for the microphone) · ?live-model=URL (the microphone's only) ·
// ?lag=L (frames; default: the model's own) ·
// ?rate=Hz (the AudioContext rate in microphone mode; default the device's) ·
// ?tap=S (keep the first S seconds the engine gets: avhmmApp.session.tap(), diagnostics) ·
// ?avatar=URL.glb (a glTF avatar driven by its ARKit or viseme morph targets instead of the
// MPEG-4 face; also Open avatar… or a dropped .glb) ·
// ?input=stream&src=URL (lip-sync a URL played by an <audio> element) · ?input=call (a WebRTC
// loopback of the microphone): "Lip-sync a stream", createLipSync with its delayed output.
// For tests and embedding: window.avhmmApp (see docs/web.md, "The page").
//
// Faults (docs/web.md, "When something fails"): each shows in the status line with what
// recovers it, without a reload: the microphone's track ended → Restart microphone; the
// AudioContext suspended by the browser → resumed on the next click or key; a model download
// failed or cut short → Retry; the engine worker died → restarted with the same model; the
// face's WebGL context lost → the 2-D mouth stands in until the context is restored.
import { getAvhmm, loadModel, createEngine } from './engine.js';
import { checkSupport, decodePcm16Wav, monoSamples, openMicrophone, playBuffer, startSession, wavSampleRate } from './app/audio.js';
import { ScrollingPlot } from './app/plot.js';
import { createTrainPanel } from './train/panel.js';
import { startStream } from './app/stream.js';

const $ = (id) => document.getElementById(id);
const params = new URLSearchParams(location.search);
const MAIN_FAPS = [3, 4, 5, 6, 7, 12, 13];  // open_jaw, lower_t_midlip, raise_b_midlip, stretch_l/r_cornerlip, raise_l/r_cornerlip
const KEEP_FRAMES = 4096;                    // frames kept for tests and the display (~2.7 min at 25 fps)
const MAX_ENGINE_RESTARTS = 3;               // per input started by the user: a worker that keeps dying is not restarted forever

const app = {
  state: 'loading', mode: 'idle', avhmm: null, model: null, liveModel: null, engine: null, session: null, sessionModel: null,
  face: null, avatar: null, fapTable: null, context: null, file: null, offlineFrames: null,
  frames: [], framesTotal: 0, listeners: new Set(), display: null, endToEnd: [],
  fault: null,  // {id, text, action?, recover?, notice?}: what went wrong, shown in the status line
  /** Calls cb(frame) for every frame the running input produces (live, file); returns unsubscribe. */
  onFrame(cb) { this.listeners.add(cb); return () => this.listeners.delete(cb); },
};
window.avhmmApp = app;

function showMessage(text, kind = 'error') {
  const box = $('message');
  box.hidden = !text;
  box.textContent = text || '';
  box.dataset.kind = kind;
  if (text && kind === 'error') console.warn(`avhmm: ${text}`);
}

function setMode(mode) {
  app.mode = mode;
  $('mode').textContent = mode;
  $('start').disabled = !app.model || mode === 'mic';
  $('stop').disabled = mode === 'idle';
  $('offline').disabled = !app.model || !app.file;
  showStatus();
}

const modelName = (model) => model.url.split('/').pop().replace(/\.json$/, '');

/**
 * Shows a fault in the status line until it is recovered or the user starts something else:
 * {id, text (what failed and what to do), action (a button's label), recover (its click),
 * notice (true: informational, the usual status follows)}; null clears it.
 */
function showFault(fault) {
  app.fault = fault;
  if (fault) console.warn(`avhmm: ${fault.text}`);
  showStatus();
}

/** Clears the fault `id` (any fault when none is given). */
function clearFault(id) {
  if (app.fault && (id === undefined || app.fault.id === id)) showFault(null);
}

/** The status line: what is loaded and what to do next (the engine's version in its tooltip), or the fault. */
function showStatus() {
  const status = $('status');
  const action = $('fault-action');
  action.hidden = !app.fault?.action;
  action.textContent = app.fault?.action ?? '';
  if (app.fault && !app.fault.notice) {
    status.dataset.state = 'fault';
    status.textContent = app.fault.text;
    return;
  }
  if (!app.avhmm || app.state === 'loading') return;
  if (!app.model) {
    status.dataset.state = 'error';
    status.textContent = 'No model is loaded (see the message below): Load model… takes a NAME.json and NAME.bin pair.';
    return;
  }
  status.dataset.state = 'ready';
  const live = app.liveModel && app.liveModel !== app.model ? `, microphone “${modelName(app.liveModel)}” (${Math.round(app.liveModel.info.latencyMs)} ms)` : '';
  const shown = app.avatar ? `avatar ${app.avatar.name}` : 'the MPEG-4 face';
  const what = `Model “${modelName(app.model)}”${live} loaded, driving ${shown}`;
  const next = {
    idle: 'press Start microphone and speak, or open or drop a WAV.',
    mic: 'listening: speak, then Stop.',
    file: `playing ${app.file?.name ?? 'the file'}; Render offline replays it with batch inversion.`,
    offline: `playing ${app.file?.name ?? 'the file'} rendered offline.`,
    stream: `lip-syncing ${app.stream?.what ?? 'a stream'}, its sound delayed by ${Math.round(1000 * (app.stream?.sync.latencySeconds ?? 0))} ms to keep step with the face.`,
  }[app.mode] ?? '';
  status.textContent = `${what} — ${next}`;
  if (app.fault) {  // a notice: what happened, then the usual line
    status.dataset.state = 'notice';
    status.textContent = `${app.fault.text} ${status.textContent}`;
  }
}

// ---- audio context (one per sample rate; files play at their own rate, unresampled) ----
async function audioContext(sampleRate) {
  if (app.context && (!sampleRate || app.context.sampleRate === sampleRate)) return resumeContext(app.context);
  if (app.context) await app.context.close();
  const context = sampleRate ? new AudioContext({ sampleRate, latencyHint: 'interactive' }) : new AudioContext({ latencyHint: 'interactive' });
  app.context = context;
  context.addEventListener('statechange', () => watchContext(context));
  return resumeContext(context);
}

/**
 * The browser suspends a running context (a background tab, a phone call; 'interrupted' in
 * newer engines): say so and resume on the next click or key, which the browser needs for
 * resume(). While it is suspended no audio reaches the capture worklet, so the engine's
 * signal simply continues after the resume: no frame is lost or repeated.
 */
function watchContext(context) {
  if (context !== app.context) return;
  if (context.state === 'running') return clearFault('suspended');
  if (context.state === 'closed' || app.mode === 'idle' || app.fault?.id === 'suspended') return;
  showFault({ id: 'suspended', text: 'The browser paused the audio (the tab went to the background, or a call took the sound): ' +
    'click or press a key on the page to resume.' });
  const resume = () => {
    if (context !== app.context || context.state === 'running' || context.state === 'closed') return disarm();
    context.resume().then(() => { if (context.state === 'running') disarm(); }, () => {});
  };
  const disarm = () => { window.removeEventListener('pointerdown', resume, true); window.removeEventListener('keydown', resume, true); };
  window.addEventListener('pointerdown', resume, true);
  window.addEventListener('keydown', resume, true);
}

async function resumeContext(context) {
  if (context.state === 'suspended') await Promise.race([context.resume(), new Promise((r) => setTimeout(r, 300))]);
  if (context.state === 'suspended') {
    showMessage('The browser has paused audio until you interact with the page: click anywhere to resume.', 'notice');
    // The resume above may only have been slow (a device that takes over 300 ms to start):
    // whenever the context does run, the notice goes, click or not.
    context.addEventListener('statechange', () => {
      if (context.state === 'running' && $('message').dataset.kind === 'notice') showMessage('');
    });
    const resume = async () => {
      await context.resume();
      if (context.state === 'running') showMessage('');
    };
    document.addEventListener('click', resume, { once: true });
  }
  return context;
}

// ---- frames ----
function resetFrames() {
  app.frames = [];
  app.framesTotal = 0;
  app.endToEnd = [];
  plots.visual.clear();
  plots.faps.clear();
}

function acceptFrame(frame) {
  app.frames.push(frame);
  if (app.frames.length > KEEP_FRAMES) app.frames.splice(0, app.frames.length - KEEP_FRAMES);
  app.framesTotal++;
  plots.visual.push(frame.time, frame.visual);
  plots.faps.push(frame.time, MAIN_FAPS.map((id) => frame.faps?.[id] ?? NaN));
  const s = app.session;
  if (s && app.context && Number.isFinite(s.startTime)) {
    // End to end: how far the audio clock has gone past this frame's centre when it arrives.
    app.endToEnd.push(app.context.currentTime - s.startTime - frame.time);
    if (app.endToEnd.length > 100) app.endToEnd.shift();
  }
  for (const cb of app.listeners) cb(frame);
}

function stopInput() {
  app.stream?.stop();
  app.stream = null;
  app.session?.stop();
  app.session = null;
  app.playback?.stop();
  app.playback = null;
  app.display = null;
  setMode('idle');
}

/** The model a mode runs: the live one (low latency) for the microphone when there is one. */
function modelFor(mode) {
  return mode === 'mic' && app.liveModel ? app.liveModel : app.model;
}

/** Starts `source` (a MediaStream or an AudioBuffer) through the engine worker; `restarts`: after how many worker deaths. */
async function startStreaming(source, mode, { restarts = 0 } = {}) {
  stopInput();
  resetFrames();
  const model = modelFor(mode);
  app.sessionModel = model;
  const session = await startSession({
    context: app.context, model, source, lag: params.has('lag') ? Number(params.get('lag')) : undefined,
    tapSeconds: Number(params.get('tap') || 0),
    onError: (error) => { if (app.session === session) restartEngine(error, { source, mode, model, restarts }); },
  });
  app.session = session;
  session.onFrame(acceptFrame);
  session.onEnd(() => { if (app.session === session) setMode('idle'); });
  if (mode === 'mic') {
    // Unplugged, or taken by the system: the track ends and the microphone is silent for good.
    const track = source.getAudioTracks()[0];
    track?.addEventListener('ended', () => { if (app.session === session) microphoneEnded(track); }, { once: true });
  }
  // The face shows the frame of the sound being heard: capture time minus the latency.
  app.display = {
    model,
    frames: () => app.frames,
    time: () => app.context.currentTime - outputDelay() - session.startTime - session.latencySeconds,
  };
  $('latency').textContent = `${Math.round(1000 * session.latencySeconds)} ms algorithmic`;
  showModelInfo(model);
  setMode(mode);
}

/**
 * The engine worker died (its code threw, or the worker itself failed): a new worker with the
 * same model takes over the same input — the open microphone, or the file from its start.
 */
async function restartEngine(error, { source, mode, model, restarts }) {
  app.session.stop({ keepSource: true });  // the microphone stays open for the new worker
  app.session = null;
  if (restarts >= MAX_ENGINE_RESTARTS) {
    if (source instanceof MediaStream) source.getTracks().forEach((track) => track.stop());
    stopInput();
    showFault({ id: 'engine', text: `The engine stopped ${restarts + 1} times (${error.message}); it was not restarted again. ` +
      'Start the microphone or open the file again to retry, or reload the page.' });
    return;
  }
  try {
    await startStreaming(source, mode, { restarts: restarts + 1 });
    if (mode === 'file') $('mode').textContent = `file ${app.file?.name ?? ''} (from its start)`;
    showFault({ id: 'engine', notice: true, text: `The engine stopped (${error.message}) and was restarted with the same model ` +
      `“${modelName(model)}”${mode === 'file' ? ', the file from its start' : ''}.` });
  } catch (again) {
    if (source instanceof MediaStream) source.getTracks().forEach((track) => track.stop());
    stopInput();
    showFault({ id: 'engine', text: `The engine stopped (${error.message}) and could not be restarted (${again.message}). Reload the page.` });
  }
}

/** The microphone's track ended (device unplugged, or taken by another app): offer to open it again. */
function microphoneEnded(track) {
  stopInput();
  showFault({ id: 'microphone', action: 'Restart microphone', recover: startMicrophone,
    text: `The microphone stopped (${track.label ? `“${track.label}” ` : ''}unplugged, or taken by the system or another app): ` +
      'plug it in again if need be, then Restart microphone.' });
}

function outputDelay() {
  return (app.context.baseLatency || 0) + (app.context.outputLatency || 0);
}

async function startMicrophone() {
  clearFault();
  try {
    checkSupport();
    if (!app.model) throw new Error('No model is loaded.');
    const stream = await openMicrophone();
    showMessage('');  // before the context: it may leave a notice (suspended audio) that must stay
    await audioContext(params.has('rate') ? Number(params.get('rate')) : undefined);
    await startStreaming(stream, 'mic');
  } catch (error) {
    showMessage(error.message);
    setMode('idle');
  }
}

/** Decodes audio bytes (WAV at its own rate, so nothing is resampled) and plays them through the engine. */
async function openAudio(bytes, name) {
  clearFault();
  try {
    checkSupport();
    if (!app.model) throw new Error('No model is loaded.');
    stopInput();
    showMessage('');  // before the context: it may leave a notice (suspended audio) that must stay
    const context = await audioContext(wavSampleRate(bytes) || undefined);
    let buffer = decodePcm16Wav(bytes);
    try {
      buffer ??= await context.decodeAudioData(bytes.slice(0));
    } catch (error) {
      throw new Error(`${name}: the browser cannot decode this audio (${error.message || error.name})`);
    }
    app.file = { name, buffer };
    app.offlineFrames = null;
    await startStreaming(buffer, 'file');
    $('mode').textContent = `file ${name} (${buffer.duration.toFixed(2)} s, ${buffer.sampleRate} Hz)`;
  } catch (error) {
    showMessage(error.message);
    setMode('idle');
  }
}

/** "Lip-sync a stream": a URL through an <audio> element, or a WebRTC loopback (kind 'url' | 'call'). */
app.startStream = async (kind, url) => {
  clearFault();
  try {
    checkSupport();
    if (!app.model) throw new Error('No model is loaded.');
    stopInput();
    resetFrames();
    showMessage('');
    const context = await audioContext();
    // The file model (the default, look-ahead) for a played stream, unless the user chose one for every mode.
    const stream = await startStream({
      context, kind, url, model: app.model,
      onEvent: (e) => showMessage(`Stream: ${e.message}`, e.type === 'error' ? 'error' : 'notice'),
    });
    app.stream = stream;
    stream.sync.onFrame(acceptFrame);
    $('latency').textContent = `${Math.round(1000 * stream.sync.latencySeconds)} ms delay applied to the sound (engine ${Math.round(1000 * stream.sync.engineLatencySeconds)} ms)`;
    showModelInfo(app.model);
    setMode('stream');
    $('mode').textContent = stream.what;
    return stream.sync;
  } catch (error) {
    showMessage(error.message);
    setMode('idle');
    return null;
  }
};

/** Batch inversion of the open file (better accuracy), then plays it with the result. */
app.renderOffline = async () => {
  if (!app.file) return null;
  stopInput();
  resetFrames();
  const samples = monoSamples(app.file.buffer);
  const start = performance.now();
  const frames = app.engine.invertOffline(samples, app.file.buffer.sampleRate);
  const ms = performance.now() - start;
  app.offlineFrames = frames;
  frames.forEach((frame) => { plots.visual.push(frame.time, frame.visual); plots.faps.push(frame.time, MAIN_FAPS.map((id) => frame.faps?.[id] ?? NaN)); });
  $('cpu').textContent = `${(ms / app.file.buffer.duration).toFixed(1)} ms per s of audio (batch)`;
  $('latency').textContent = 'offline (whole file)';
  await resumeContext(app.context);
  const playback = playBuffer(app.context, app.file.buffer, () => { if (app.playback === playback) setMode('idle'); });
  app.playback = playback;
  app.display = { frames: () => frames, time: () => app.context.currentTime - outputDelay() - playback.startTime };
  setMode('offline');
  return frames;
};

// ---- the face, updated on every animation frame between FAP frames ----
function clampForFace(faps) {
  for (const fap of app.fapTable) {
    const v = faps[fap.id];
    if (v === undefined) continue;
    faps[fap.id] = Math.min(fap.max, Math.max(fap.bidirectional ? fap.min : 0, v));
  }
  return faps;
}

/** The FAPs at signal time t, linearly between the two frames around it ({} before the first). */
function fapsAt(frames, t) {
  if (!frames.length) return null;
  const rate = (app.display?.model ?? app.model).info.frameRateHz;
  const first = frames[0].index;
  const x = Math.max(0, Math.min(t * rate - first, frames.length - 1));
  const i = Math.floor(x), w = x - i;
  const a = frames[i], b = frames[Math.min(i + 1, frames.length - 1)];
  if (!a.faps) return null;
  const out = {};
  for (const id in a.faps) out[id] = a.faps[id] + w * ((b.faps?.[id] ?? a.faps[id]) - a.faps[id]);
  app.faceTime = (first + x) / rate;  // the signal time shown: t, or the last frame's while frames lag
  if (app.avatar) app.avatarWeights = { blendshapes: lerpWeights(a.blendshapes, b.blendshapes, w), visemes: lerpWeights(a.visemes, b.visemes, w) };
  return out;
}

/** {name: weight} between two frames' weights (null when the frames carry none). */
function lerpWeights(a, b, w) {
  if (!a) return null;
  const out = {};
  for (const name in a) out[name] = a[name] + w * ((b?.[name] ?? a[name]) - a[name]);
  return out;
}

let lastFapsKey = '';
function animate() {
  requestAnimationFrame(animate);
  if (app.session) {
    const peak = app.session.takePeak();
    const db = peak > 0 ? Math.max(-60, 20 * Math.log10(peak)) : -60;
    $('level').value = db;
    $('level-db').textContent = peak > 0 ? `${db.toFixed(0)} dBFS` : '–∞ dB';
    const stats = app.session.stats;
    if (stats) $('cpu').textContent = `${stats.msPerSecond.toFixed(2)} ms per s of audio (${(stats.msPerSecond / 10).toFixed(2)} % of a core)`;
    if (app.endToEnd.length) {
      const mean = app.endToEnd.reduce((a, b) => a + b, 0) / app.endToEnd.length;
      $('latency').textContent = `${Math.round(1000 * app.session.latencySeconds)} ms algorithmic, ${Math.round(1000 * mean)} ms end to end`;
    }
  }
  $('frames').textContent = String(app.framesTotal || app.offlineFrames?.length || 0);
  const frames = app.display?.frames() ?? [];
  const now = frames.length ? frames[frames.length - 1].time : 0;
  plots.visual.draw(now);
  plots.faps.draw(now);
  let faps;
  if (app.stream && (app.face || app.avatar)) {  // createLipSync places the frame of the sound heard now
    const f = app.stream.sync.frameNow();
    if (!f?.faps) return;
    faps = f.faps;
    app.faceTime = f.time;
    if (app.avatar) app.avatarWeights = { blendshapes: f.blendshapes, visemes: f.visemes };
  } else {
    if (!app.display || !(app.face || app.avatar)) return;
    const t = app.display.time();
    faps = Number.isFinite(t) ? fapsAt(frames, t) : null;
    if (!faps) return;
  }
  const key = JSON.stringify(faps);
  if (key === lastFapsKey) return;  // a still face is not re-rendered
  lastFapsKey = key;
  if (app.avatar) return app.avatarSlot.drive(faps, app.avatarWeights ?? {});  // the frames' weights, else the core's mapping
  clampForFace(faps);
  app.face.setFaps(faps);
}

/** A stand-in when the three.js face cannot start: a 2D mouth from open_jaw and the lip corners. */
class PlaceholderFace {
  constructor(canvas) { this.g = canvas.getContext('2d'); this.canvas = canvas; this.setFaps({}); }
  setFaps(faps) {
    const { g, canvas } = this;
    g.fillStyle = '#1d232b'; g.fillRect(0, 0, canvas.width, canvas.height);
    g.fillStyle = '#c0706a';
    const open = Math.max(4, 6 + (faps[3] ?? 0) / 12), wide = 90 + ((faps[6] ?? 0) + (faps[7] ?? 0)) / 8;
    g.beginPath(); g.ellipse(canvas.width / 2, canvas.height * 0.62, wide, open, 0, 0, 2 * Math.PI); g.fill();
  }
}

async function startFace(table) {
  const canvas = $('face');
  try {
    const { MpegFace } = await import('./face/MpegFace.js');
    const face = new MpegFace(canvas, { fapTable: table });
    await face.ready;
    app.face = face;
    $('face-status').textContent = '';
    watchWebGl(canvas, face);
  } catch (error) {
    $('face-status').textContent = `The 3-D face is unavailable (${error.message}); showing a placeholder.`;
    app.face = new PlaceholderFace(canvas);
  }
}

/**
 * The browser may take the face's WebGL context away (a GPU reset, too many contexts, a
 * driver update): the 2-D mouth stands in on a canvas of its own (a canvas with a WebGL
 * context has no 2-D one) until the context comes back; three.js rebuilds its GPU state then.
 */
function watchWebGl(canvas, face) {
  canvas.addEventListener('webglcontextlost', (event) => {
    event.preventDefault();  // asks the browser to restore it
    const stand = document.createElement('canvas');
    stand.id = 'face-2d';
    stand.width = canvas.width;
    stand.height = canvas.height;
    canvas.after(stand);
    canvas.style.display = 'none';
    if (app.face === face) app.face = new PlaceholderFace(stand);
    lastFapsKey = '';
    showFault({ id: 'webgl', text: 'The browser took the 3-D face\'s graphics (WebGL) context away (a GPU reset, or too many ' +
      '3-D pages open): the 2-D mouth stands in until it is back. Closing other 3-D tabs helps.' });
  });
  canvas.addEventListener('webglcontextrestored', () => {
    $('face-2d')?.remove();
    if (!app.avatar) canvas.style.display = '';
    if (app.face instanceof PlaceholderFace) app.face = face;
    lastFapsKey = '';
    face.renderNow();
    clearFault('webgl');
  });
}

// ---- a glTF avatar instead of the MPEG-4 face ----
/** Loads a GLB ({data, name} or {url}); drives it when it has ARKit or viseme morph targets, else keeps the face. */
async function loadAvatar(source) {
  if (!app.avatarSlot) {
    const { AvatarSlot } = await import('./avatar/AvatarSlot.js');
    app.avatarSlot = new AvatarSlot({ faceCanvas: $('face'), statusLine: $('face-status'), avhmm: app.avhmm });
  }
  const outcome = await app.avatarSlot.load(source);
  if (outcome.error) showMessage(outcome.error);
  else if (outcome.state === 'fallback') showMessage(outcome.text, 'notice');
  app.avatar = app.avatarSlot.avatar;
  app.avatarWeights = null;
  lastFapsKey = '';
  $('face-back').hidden = !app.avatar;
  showStatus();
  return app.avatar;
}

/** Back from the avatar to the MPEG-4 face. */
function showFace() {
  app.avatarSlot?.remove();
  app.avatar = null;
  lastFapsKey = '';
  $('face-status').textContent = '';
  $('face-back').hidden = true;
  showStatus();
}

// ---- model ----
function showModelInfo(model) {
  const info = model.info;
  const rows = [
    ['Model', model.url.split('/').pop()],
    ['States N', info.numStates], ['Mixtures M', info.numMixtures], ['Covariance', info.covariance],
    ['Context', info.contextPast === info.contextFuture ? `±${info.contextPast} frames` : `${info.contextPast} past, ${info.contextFuture} ahead`], ['Visual K', info.visualDim], ['Frame rate', `${info.frameRateHz} fps`],
    ['Streaming latency', `${Math.round(info.latencyMs)} ms`],
    ['FAPs', info.hasFaps ? 'yes' : 'no (no lip feature points in its corpus)'], ['Corpus', info.corpus || '–'],
    ['Microphone runs', app.liveModel && app.liveModel !== model ? `${app.liveModel.url.split('/').pop()} (${Math.round(app.liveModel.info.latencyMs)} ms)` : 'this model'],
  ];
  const list = $('model-info');
  list.replaceChildren(...rows.flatMap(([k, v]) => {
    const dt = document.createElement('dt'); dt.textContent = k;
    const dd = document.createElement('dd'); dd.textContent = String(v);
    return [dt, dd];
  }));
}

async function useModel(model) {
  stopInput();
  app.engine?.dispose();
  app.model = model;
  app.engine = await createEngine({ model, avhmm: app.avhmm });
  showModelInfo(model);
  plots.visual = new ScrollingPlot($('plot-visual'), Array.from({ length: model.info.visualDim }, (_, k) => `v${k + 1}`));
  $('latency').textContent = `${Math.round(1000 * app.engine.latencySeconds)} ms algorithmic`;
  setMode('idle');
}

async function loadModelFiles(files) {
  const json = [...files].find((f) => f.name.endsWith('.json'));
  const bin = [...files].find((f) => f.name.endsWith('.bin'));
  try {
    if (!json || !bin) throw new Error('choose both files of a model: NAME.json and NAME.bin');
    const pair = { url: json.name, json: await json.text(), blob: new Uint8Array(await bin.arrayBuffer()) };
    const model = await loadModel(pair, { avhmm: app.avhmm });  // parsed once, here; throws naming the file
    app.liveModel = null;  // a model the user chose runs in every mode
    await useModel(model);
    showMessage('');
  } catch (error) {
    showMessage(`The model failed to load: ${error.message}`);
  }
}

// ---- "Train on my voice" (web/train/) ----
/** Opens the training panel (made on first use): app.train is its API. */
app.openTrainPanel = () => {
  app.train ??= createTrainPanel({ container: $('train-panel'), avhmm: app.avhmm, useModel: useTrainedModel });
  return app.train.open();
};

/** A model trained in the page ({url, json, blob}) runs in every mode, as one the user loads. */
async function useTrainedModel(pair) {
  const model = await loadModel(pair, { avhmm: app.avhmm });
  app.liveModel = null;
  await useModel(model);
  showMessage('');
}

// ---- wiring ----
const plots = {
  visual: new ScrollingPlot($('plot-visual'), ['v1', 'v2']),  // replaced per model (K series)
  faps: new ScrollingPlot($('plot-faps'), MAIN_FAPS.map((id) => `FAP ${id}`)),
};

$('start').addEventListener('click', startMicrophone);
$('stop').addEventListener('click', () => { clearFault(); stopInput(); });
$('fault-action').addEventListener('click', () => app.fault?.recover?.());
$('offline').addEventListener('click', () => app.renderOffline().catch((error) => showMessage(error.message)));
$('stream-play').addEventListener('click', () => app.startStream('url', $('stream-url').value.trim()));
$('stream-call').addEventListener('click', () => app.startStream('call'));
$('audio-file').addEventListener('change', async (event) => {
  const file = event.target.files[0];
  if (file) await openAudio(await file.arrayBuffer(), file.name);
});
$('model-file').addEventListener('change', (event) => loadModelFiles(event.target.files));
$('face-back').addEventListener('click', showFace);
$('train-open').addEventListener('click', () => app.openTrainPanel());
$('avatar-file').addEventListener('change', async (event) => {
  const file = event.target.files[0];
  if (file) await loadAvatar({ data: await file.arrayBuffer(), name: file.name });
});
document.addEventListener('dragover', (event) => { event.preventDefault(); document.body.classList.add('dragging'); });
document.addEventListener('dragleave', () => document.body.classList.remove('dragging'));
document.addEventListener('drop', async (event) => {
  event.preventDefault();
  document.body.classList.remove('dragging');
  const files = event.dataTransfer.files;
  if ([...files].some((f) => f.name.endsWith('.json'))) return loadModelFiles(files);
  if (files[0] && /\.(glb|gltf)$/i.test(files[0].name)) return loadAvatar({ data: await files[0].arrayBuffer(), name: files[0].name });
  if (files[0]) await openAudio(await files[0].arrayBuffer(), files[0].name);
});

async function main() {
  const status = $('status');
  try {
    app.avhmm = await getAvhmm();
    status.title = `avhmm ${app.avhmm.version}`;
    status.textContent = 'Engine ready; loading the models…';
  } catch (error) {
    status.dataset.state = 'error';
    status.textContent = `The engine failed to load: ${error.message}`;
    app.state = 'error';
    document.body.dataset.app = 'error';
    return;
  }
  app.fapTable = app.avhmm.fapTable();
  $('train-open').disabled = false;
  const face = startFace(app.fapTable);
  await loadStartModels();
  await face;
  if (params.get('avatar')) await loadAvatar({ url: params.get('avatar') });
  requestAnimationFrame(animate);
  app.state = app.model ? 'ready' : 'error';
  showStatus();
  document.body.dataset.app = app.state;
  if (app.model) await startInputFromUrl();
}

/**
 * The models the URL asks for (or the shipped pair). A download that fails or is cut short
 * leaves a fault naming the file, with Retry (retryStartModels).
 */
async function loadStartModels() {
  const modelUrl = params.get('model') || '/models/default.json';
  // The microphone's low-latency model; ?model= alone means that model everywhere.
  const liveUrl = params.get('live-model') || (params.has('model') ? null : '/models/live.json');
  const failed = [];
  if (liveUrl && !app.liveModel) {
    try {
      app.liveModel = await loadModel(liveUrl, { avhmm: app.avhmm });
    } catch (error) {
      failed.push(error.message);
      showMessage(`The live model failed to load (${error.message}); the microphone uses the file model, with more latency.`, 'notice');
    }
  }
  if (!app.model) {
    try {
      await useModel(await loadModel(modelUrl, { avhmm: app.avhmm }));
      app.modelError = null;
    } catch (error) {
      failed.push(error.message);
      $('model-name').textContent = 'none';
      showMessage(`The model failed to load: ${error.message}`);
      app.modelError = error.message;
    }
  }
  if (failed.length) {
    showFault({ id: 'model', action: 'Retry', recover: retryStartModels, notice: Boolean(app.model),
      text: `Loading ${failed.length > 1 ? 'the models' : 'the model'} failed: ${failed.join('; ')}. ` +
        'Retry downloads it again (or Load model… takes a NAME.json and NAME.bin pair).' });
  }
}

/** Retry after a failed model download: loads what is missing, then starts the URL's input. */
async function retryStartModels() {
  clearFault('model');
  showMessage('');
  $('status').dataset.state = 'loading';
  $('status').textContent = 'Loading the models again…';
  $('fault-action').hidden = true;
  await loadStartModels();
  app.state = app.model ? 'ready' : 'error';
  showStatus();
  document.body.dataset.app = app.state;
  if (app.model && app.mode === 'idle') await startInputFromUrl();
}

/** ?input=…: what the page starts with once a model is loaded. */
async function startInputFromUrl() {
  const input = params.get('input');
  if (input === 'mic') await startMicrophone();
  else if (input === 'stream' && params.get('src')) await app.startStream('url', params.get('src'));
  else if (input === 'call') await app.startStream('call');
  else if (input === 'file' && params.get('src')) {
    const src = params.get('src');
    try {
      const response = await fetch(src);
      if (!response.ok) throw new Error(`${src}: HTTP ${response.status}`);
      await openAudio(await response.arrayBuffer(), src.split('/').pop());
    } catch (error) {
      showMessage(`Cannot play ${src}: ${error.message}`);
    }
  }
}

main();
