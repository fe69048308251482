// The FAP player: the MPEG-4 face (web/face/) driven by a .fap stream or by one slider per
// supported FAP, to check the face by eye independently of audio. .fap text is parsed by
// the core (wasm), so a bad file gets the core's message on the page while the face keeps
// showing its last good frame. Files from other tools may hold values beyond the standard's
// recommended ranges: the core keeps them and counts warnings, which the status line and
// the list under it show; the face displays such values clamped to the range (here, the
// one place that turns a stream into a face, so the stream itself stays as read). FAP 1
// (viseme) and FAP 2 (expression) entries are shown beside the frame number; they do not
// drive the face.
//
// URL parameters: ?fap=URL loads (and plays) a stream; ?faps=3:600,53:80 sets values;
// ?antialias=0|1 overrides MpegFace's choice (MSAA on a GPU, off on software WebGL);
// ?avatar=URL.glb (or Open avatar…, or a dropped .glb) shows a glTF avatar instead of the face,
// its ARKit/viseme morph targets set from each frame's FAPs by the core (avhmm.fapsToBlendshapes).
// For tests: window.avhmmPlayer = {face, setFaps(map), loadFapText(text, name), state,
//   stream (as parsed, with warnings), showFrame(index), stop(), frameIndex, displayFaps(frame),
//   avatarSlot (web/avatar/AvatarSlot.js; .avatar the GltfAvatar shown, or null)}.
import { loadAvhmm } from '/wasm/avhmm.mjs';

import { MpegFace } from './face/MpegFace.js';

const message = document.getElementById('message');
const slidersBox = document.getElementById('sliders');
const playButton = document.getElementById('play');
const frameInfo = document.getElementById('frame-info');
const warningList = document.getElementById('fap-warnings');

function show(state, text) {
  message.dataset.state = state;
  message.textContent = text;
}

const player = { face: null, stream: null, playing: false, sliders: new Map(), state: 'loading', frameIndex: -1, ranges: new Map() };
window.avhmmPlayer = player;

function currentSliderFaps() {
  const faps = {};
  for (const [id, input] of player.sliders) if (Number(input.value) !== 0) faps[id] = Number(input.value);
  return faps;
}

function setSliders(faps) {
  for (const [id, input] of player.sliders) {
    input.value = String(faps[id] ?? 0);
    input.nextElementSibling.value = input.value;
  }
}

player.setFaps = (faps) => {
  setSliders(faps);
  player.face.setFaps(faps);
  player.avatarSlot?.drive(faps);
};

function buildSliders(table) {
  for (const fap of table) {
    const row = document.createElement('label');
    row.className = 'fap-slider';
    const name = document.createElement('span');
    name.textContent = `${fap.id} ${fap.name} (${fap.unit})`;
    name.title = `feature point ${fap.featurePoint}; ${fap.bidirectional ? 'bidirectional' : 'unidirectional'}`;
    const input = document.createElement('input');
    Object.assign(input, { type: 'range', min: fap.min, max: fap.max, step: 1, value: 0 });
    input.dataset.fap = fap.id;
    const output = document.createElement('output');
    output.value = '0';
    input.addEventListener('input', () => {
      output.value = input.value;
      stop();
      player.face.setFaps(currentSliderFaps());
      player.avatarSlot?.drive(currentSliderFaps());
    });
    row.append(name, input, output);
    slidersBox.append(row);
    player.sliders.set(fap.id, input);
    player.ranges.set(fap.id, [fap.min, fap.max]);
  }
}

/** The FAPs of `frame` as the face shows them: supported FAPs clamped to the standard's range. */
player.displayFaps = (frame) => {
  const faps = {};
  for (const [id, v] of Object.entries(frame.faps)) {
    if (typeof v !== 'number') continue;  // FAP 1 and 2 are arrays of their fields
    const range = player.ranges.get(Number(id));
    faps[id] = range ? Math.min(range[1], Math.max(range[0], v)) : v;
  }
  return faps;
};

/** "viseme 3+7 blend 20", "expression 1@40 3@20": the high-level entries of a frame. */
function describeHighLevel(frame) {
  const parts = [];
  if (frame.viseme) parts.push(`viseme ${frame.viseme.select1}+${frame.viseme.select2} blend ${frame.viseme.blend}`);
  if (frame.expression) {
    const e = frame.expression;
    parts.push(`expression ${e.select1}@${e.intensity1} ${e.select2}@${e.intensity2}`);
  }
  return parts.length ? ` · ${parts.join(' · ')}` : '';
}

function stop() {
  player.playing = false;
  playButton.textContent = 'Play';
}

function showFrame(index) {
  const frames = player.stream.frames;
  player.frameIndex = Math.min(index, frames.length - 1);
  const frame = frames[player.frameIndex];
  player.setFaps(player.displayFaps(frame));
  frameInfo.textContent = `frame ${frame.number} (${player.frameIndex + 1}/${frames.length})${describeHighLevel(frame)}`;
}
player.showFrame = showFrame;
player.stop = stop;

function showWarnings(warnings) {
  warningList.replaceChildren(...warnings.map((w) => Object.assign(document.createElement('li'), { textContent: w.message })));
  warningList.hidden = warnings.length === 0;
}

function play() {
  if (!player.stream?.frames.length) return;
  player.playing = true;
  playButton.textContent = 'Pause';
  const start = performance.now();
  const { frameRateHz, frames } = player.stream;
  const tick = (now) => {
    if (!player.playing) return;
    // rAF's timestamp is the frame's start, which can precede performance.now() at play().
    const index = Math.max(0, Math.floor(((now - start) / 1000) * frameRateHz));
    if (index >= frames.length) { showFrame(frames.length - 1); stop(); return; }
    showFrame(index);
    requestAnimationFrame(tick);
  };
  requestAnimationFrame(tick);
}

/** Parses .fap text with the core; on error shows the message and keeps the current face. */
player.loadFapText = (text, name = 'stream.fap') => {
  try {
    const stream = player.avhmm.parseFap(text, name);
    stop();
    player.stream = stream;
    playButton.disabled = stream.frames.length === 0;
    const n = stream.warnings.length;
    const warned = n ? `; ${n} warning${n > 1 ? 's' : ''}: values beyond the standard's range, shown clamped` : '';
    show('ready', `${name}: ${stream.frames.length} frames at ${stream.frameRateHz} fps ("${stream.name}")${warned}`);
    message.dataset.warnings = String(n);
    showWarnings(stream.warnings);
    if (stream.frames.length) showFrame(0);
    return true;
  } catch (error) {
    show('error', `Cannot play ${name}: ${error.message}`);
    return false;
  }
};

playButton.addEventListener('click', () => (player.playing ? stop() : play()));
document.getElementById('reset').addEventListener('click', () => { stop(); player.setFaps({}); });
document.getElementById('fap-file').addEventListener('change', async (event) => {
  const file = event.target.files[0];
  if (file) player.loadFapText(await file.text(), file.name);
});
document.addEventListener('dragover', (event) => event.preventDefault());
document.addEventListener('drop', async (event) => {
  event.preventDefault();
  const file = event.dataTransfer.files[0];
  if (file && /\.(glb|gltf)$/i.test(file.name)) return loadAvatar({ data: await file.arrayBuffer(), name: file.name });
  if (file) player.loadFapText(await file.text(), file.name);
});

// ---- a glTF avatar instead of the face (web/avatar/AvatarSlot.js) ----
async function loadAvatar(source) {
  const { AvatarSlot } = await import('./avatar/AvatarSlot.js');
  player.avatarSlot ??= new AvatarSlot({ faceCanvas: document.getElementById('face'), statusLine: document.getElementById('avatar-status'), avhmm: player.avhmm });
  await player.avatarSlot.load(source);
  player.avatarSlot.drive(currentSliderFaps());
}
document.getElementById('avatar-file').addEventListener('change', async (event) => {
  const file = event.target.files[0];
  if (file) await loadAvatar({ data: await file.arrayBuffer(), name: file.name });
});

try {
  player.avhmm = await loadAvhmm();
  const table = player.avhmm.fapTable();
  const params = new URLSearchParams(location.search);
  player.face = new MpegFace(document.getElementById('face'), {
    fapTable: table, antialias: params.has('antialias') ? params.get('antialias') !== '0' : undefined,
  });
  await player.face.ready;
  buildSliders(table);
  const fu = player.face.fapu;
  show('ready', `Face ready: MW0 ${fu.mw0.toFixed(2)} cm, MNS0 ${fu.mns0.toFixed(2)} cm; move a slider or open a .fap file.`);
  if (params.get('faps')) {
    player.setFaps(Object.fromEntries(params.get('faps').split(',').map((kv) => kv.split(':').map(Number))));
  }
  if (params.get('avatar')) await loadAvatar({ url: params.get('avatar') });
  if (params.get('fap')) {
    const url = params.get('fap');
    const response = await fetch(url);
    if (!response.ok) show('error', `Cannot load ${url}: HTTP ${response.status}`);
    else if (player.loadFapText(await response.text(), url.split('/').pop())) play();
  }
  player.state = 'ready';
  document.body.dataset.player = 'ready';
} catch (error) {
  show('error', `The face could not start: ${error.message}`);
  player.state = 'error';
  document.body.dataset.player = 'error';
}
