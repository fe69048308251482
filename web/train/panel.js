// "Train on my voice": a panel that records the user reading sentences in front of the
// camera, trains a model on the take in a worker and lets the page use or download it.
//
//   open → camera + microphone (capture.js) → live face tracking feedback → Record, read the
//   sentence shown, Next sentence, …, Stop → Train (web/train/train_worker.js: trainModel,
//   then the held-out lip-opening r) → Use this model (the page's file and microphone
//   models) · Download (NAME.json + NAME.bin, for `avhmm info` and ?model=) · Save recording
//   (NAME-session.zip, session.js: the take itself, for `avhmm corpus import session`)
//
// The take stays in memory until Discard, whatever fails (training, cancel, errors); a new
// Record asks before replacing it. Every camera frame of a take is kept and tracked in a
// worker (capture.js, createFrameKeeper), so on a slow machine Train first waits for the
// tracker, with the frames left and a progress bar.
// For tests: window.avhmmApp.train (state, take, result).
import { createClock, createFrameKeeper, createRecorder, loadFaceMesh, openCameraAndMicrophone, trackPreview } from './capture.js';
import { HARVARD_SENTENCES } from './sentences.js';
import { sessionZip } from './session.js';
import { buildCorpus } from './take.js';

// For short takes (~2 minutes, ~3000 frames): few states and mixtures so that every
// Gaussian sees enough frames, full covariance (the few audio and visual dimensions are
// correlated), the live model's asymmetric context (3 past, 1 ahead: 80 ms on the
// microphone), C0 (loudness tracks the jaw) and the shipped model's smoothing of σ = 1
// frame. Measured with the CLI on 40 GRID s1 clips tracked by the face mesh (`corpus import
// video --landmarks mesh`), lip-opening r on 10 other clips: this 0.824; without smoothing
// 0.778; 8 states 0.810; 6 states 0.799; 1 mixture 0.807; σ = 2 0.817; context ±5 without
// C0 or smoothing 0.734; diagonal 0.688 (the 10 clips are also the browser test's, so
// the figure is optimistic for other speakers).
export const TRAINING_RECIPE = Object.freeze({ states: 4, mixtures: 2, covariance: 'full', context: '3:1', includeC0: true, smoothing: 1 });

const TEMPLATE = `
  <div class="train-head"><h2>Train on my voice</h2><button type="button" data-id="close" title="Close the panel">Close</button></div>
  <p class="train-privacy">Nothing leaves this page: the camera, the microphone, the tracking and the training all run here, in your browser.</p>
  <div class="train-body">
    <div class="train-camera">
      <video data-id="video" muted playsinline></video>
      <p data-id="face" class="train-face" data-state="off">Camera off</p>
    </div>
    <div class="train-controls">
      <p class="hint" data-id="count"></p>
      <p class="train-sentence" data-id="sentence"></p>
      <div class="transport">
        <button type="button" data-id="camera">Open camera</button>
        <button type="button" data-id="record" disabled>Record</button>
        <button type="button" data-id="next" disabled>Next sentence</button>
        <button type="button" data-id="stop" disabled>Stop</button>
        <button type="button" data-id="discard" disabled>Discard</button>
        <button type="button" data-id="save" disabled title="Download the take (NAME-session.zip) for avhmm corpus import session">Save recording</button>
      </div>
      <p class="hint" data-id="take">No take yet. Read each sentence aloud, then press Next sentence; about 2 minutes for all of them.</p>
      <div class="transport">
        <button type="button" data-id="train" disabled>Train</button>
        <button type="button" data-id="cancel" disabled>Cancel</button>
        <progress data-id="progress" max="1" value="0"></progress>
      </div>
      <p data-id="result" class="train-result"></p>
      <div class="transport">
        <label>Name <input data-id="name" value="my-voice" size="12" pattern="[A-Za-z0-9_.-]+"></label>
        <button type="button" data-id="use" disabled>Use this model</button>
        <button type="button" data-id="download" disabled>Download</button>
      </div>
      <p data-id="message" class="train-message" role="alert" hidden></p>
    </div>
  </div>`;

/**
 * Builds the panel in `container`. `avhmm`: the page's wasm module; `useModel(model)`:
 * switches the page's models to a trained one ({url, json, blob}). Returns the panel API.
 */
export function createTrainPanel({ container, avhmm, useModel }) {
  container.innerHTML = TEMPLATE;
  const el = Object.fromEntries([...container.querySelectorAll('[data-id]')].map((e) => [e.dataset.id, e]));
  const panel = {
    state: 'closed', take: null, result: null, error: '', sentence: 0, faceFound: false,
    saving: false, stream: null, context: null, recorder: null, mesh: null, clock: null, keeper: null, stopTracking: null, worker: null,
  };

  const takeOptions = avhmm.takeOptions();  // the core's rules for a take (take_corpus.h), also saved with it
  const message = (text, kind = 'error') => {
    panel.error = kind === 'error' ? text || '' : '';
    el.message.hidden = !text;
    el.message.textContent = text || '';
    el.message.dataset.kind = kind;
  };
  const recording = () => panel.state === 'recording';
  const showSentence = () => {
    el.count.textContent = `Sentence ${panel.sentence + 1} of ${HARVARD_SENTENCES.length}`;
    el.sentence.textContent = HARVARD_SENTENCES[panel.sentence];
  };
  const showTake = () => {
    const take = panel.take;
    if (!take) { el.take.textContent = 'No take yet.'; return; }
    const seconds = take.spans.reduce((s, span) => s + (span.end ?? panel.context.currentTime) - span.start, 0);
    const faces = take.frames.filter((f) => f.vertices).length;
    const pending = panel.keeper?.pending ?? 0;
    el.take.textContent = `Take: ${take.spans.length} sentence${take.spans.length === 1 ? '' : 's'}, ${seconds.toFixed(0)} s, ` +
      `${take.frames.length} video frames tracked (${faces} with a face)${pending ? `, ${pending} still to track` : ''}` +
      `${recording() ? ', recording…' : ''}. ` +
      `Training needs at least ${takeOptions.minSeconds} s in ${takeOptions.minUtterances} sentences.`;
  };
  const update = () => {
    const ready = !!panel.recorder && !!panel.mesh;
    const training = panel.state === 'training' || panel.state === 'tracking';
    el.camera.disabled = ready || panel.state === 'opening';
    el.record.disabled = !ready || recording() || training;
    el.next.disabled = !recording();
    el.stop.disabled = !recording();
    el.discard.disabled = !panel.take || recording() || training;
    el.save.disabled = !panel.take || recording() || panel.state === 'tracking' || panel.saving;
    el.train.disabled = !panel.take || recording() || training;
    el.cancel.disabled = !training;
    el.use.disabled = el.download.disabled = !panel.result || training;
    showTake();
  };
  const setState = (state) => { panel.state = state; container.dataset.state = state; update(); };

  async function openDevices() {
    message('');
    const after = ['closed', 'opening', 'ready'].includes(panel.state) ? 'ready' : panel.state;  // a kept take keeps its state
    setState('opening');
    try {
      panel.stream = await openCameraAndMicrophone();
      el.video.srcObject = panel.stream;
      await el.video.play();
      panel.context = new AudioContext({ latencyHint: 'interactive' });
      if (panel.context.state === 'suspended') await panel.context.resume();
      panel.recorder = await createRecorder(panel.context, panel.stream);
      el.face.textContent = 'Starting the face tracker…';
      panel.mesh = await loadFaceMesh();
      panel.clock = createClock(panel.context);
      const feedback = (frame) => {
        panel.faceFound = !!frame.vertices;
        el.face.dataset.state = panel.faceFound ? 'found' : 'missing';
        el.face.textContent = panel.faceFound ? 'Face found' : 'No face found: face the camera, in good light';
      };
      // Every recorded frame is kept and tracked, however slow the tracker (createFrameKeeper);
      // the preview is tracked for feedback when the tracker has nothing else to do.
      panel.keeper = await createFrameKeeper(panel.stream, panel.clock, (frame) => {
        feedback(frame);
        panel.take?.frames.push(frame);
        if (panel.state !== 'recording') showTake();
      });
      const idle = () => !recording() && !panel.keeper?.pending;
      panel.stopTracking = trackPreview(el.video, panel.mesh, panel.clock, () => !panel.keeper || idle(), (frame) => {
        feedback(frame);
        if (!panel.keeper && recording()) panel.take.frames.push(frame);  // no frame keeper: the frames the tracker kept up with
      });
      setState(after);
    } catch (error) {
      closeDevices();
      message(error.message);
      setState(after);
    }
  }

  function closeDevices() {
    panel.stopTracking?.();
    panel.stopTracking = null;
    panel.recorder?.close();
    panel.recorder = null;
    panel.keeper?.close();
    panel.keeper = null;
    panel.clock?.stop();
    panel.clock = null;
    panel.stream?.getTracks().forEach((t) => t.stop());
    panel.stream = null;
    panel.context?.close();
    panel.context = null;
    panel.mesh = null;
    el.video.srcObject = null;
    el.face.dataset.state = 'off';
    el.face.textContent = 'Camera off';
  }

  const beginSpan = () => {
    panel.take.spans.push({ id: `s${String(panel.sentence + 1).padStart(2, '0')}`, text: HARVARD_SENTENCES[panel.sentence],
      start: panel.context.currentTime, end: null, wallStart: performance.now() / 1000, wallEnd: null });
  };
  const endSpan = () => {
    const span = panel.take.spans[panel.take.spans.length - 1];
    span.end = panel.context.currentTime;
    span.wallEnd = performance.now() / 1000;  // against the audio clock: take_corpus.h's drift check
  };

  function record() {
    if (panel.take && !confirm(`Discard the current take (${panel.take.spans.length} sentences) and record a new one?`)) return;
    discard();
    message('');
    panel.recorder.blocks = [];
    panel.take = { sampleRate: panel.context.sampleRate, blocks: panel.recorder.blocks, frames: [], spans: [] };
    panel.sentence = 0;
    showSentence();
    panel.recorder.start();
    panel.keeper?.start();
    beginSpan();
    const first = panel.take.spans[0];
    panel.clock.pin(first.start - first.wallStart);  // frames on the camera's clock (capture.js)
    setState('recording');
  }

  function next() {
    if (!recording()) return;
    endSpan();
    if (panel.sentence + 1 >= HARVARD_SENTENCES.length) return stop();
    panel.sentence++;
    showSentence();
    beginSpan();
    update();
  }

  async function stop() {
    if (!recording()) return;
    endSpan();
    setState('stopping');
    panel.keeper?.stop();
    await panel.recorder.stop();
    panel.clock?.unpin();
    setState('recorded');
  }

  function discard() {
    panel.clock?.unpin();
    panel.keeper?.clear();
    panel.take = null;
    panel.result = null;
    el.result.textContent = '';
    el.progress.value = 0;
    update();
  }

  async function train() {
    message('');
    if (panel.keeper?.pending) {
      // Frames the tracker has not reached yet: wait for them (the take needs every one).
      setState('tracking');
      const show = () => {
        const left = panel.keeper?.pending ?? 0, done = panel.keeper?.tracked ?? 0;
        el.progress.value = done + left > 0 ? done / (done + left) : 0;
        el.result.textContent = `Tracking the recorded frames: ${left} left…`;
      };
      show();
      const shown = setInterval(show, 250);
      await panel.keeper.idle();
      clearInterval(shown);
      el.result.textContent = '';
      el.progress.value = 0;
      setState('recorded');
    }
    let corpus;
    try {
      corpus = buildCorpus(avhmm, panel.take, modelName());
    } catch (error) {
      message(error.message);
      return null;
    }
    setState('training');
    el.result.textContent = `Training on ${corpus.train.utterances.length} sentences, scoring on ${corpus.heldOut.utterances.length}…`;
    el.progress.removeAttribute('value');
    const cancel = new SharedArrayBuffer(4);
    panel.cancelFlag = new Int32Array(cancel);
    const worker = new Worker('/train/train_worker.js', { type: 'module' });
    panel.worker = worker;
    return new Promise((resolve) => {
      const finish = (state, text) => {
        worker.terminate();
        panel.worker = null;
        el.progress.value = state === 'trained' ? 1 : 0;
        if (text) message(text);
        setState(state === 'trained' ? 'trained' : 'recorded');
        resolve(panel.result);
      };
      worker.onerror = (event) => finish('failed', `Training failed: ${event.message ?? 'the worker could not start'}`);
      worker.onmessage = ({ data }) => {
        if (data.type === 'progress') {
          el.progress.value = data.total > 0 ? data.done / data.total : 0;
          el.result.textContent = `Training: ${data.stage} ${data.done}/${data.total}…`;
        } else if (data.type === 'cancelled') {
          el.result.textContent = '';
          finish('cancelled', 'Training cancelled. The take is kept: press Train to start again, or Discard.');
        } else if (data.type === 'error') {
          el.result.textContent = '';
          finish('failed', `Training failed: ${data.message}`);
        } else if (data.type === 'done') {
          const name = modelName();
          panel.result = {
            name, json: data.json, blob: data.blob, summary: data.summary, score: data.score, seconds: data.seconds,
            trained: corpus.train.utterances.length, heldOut: corpus.heldOut.utterances.length, takeSeconds: corpus.seconds,
          };
          const r = data.score.meanR;
          el.result.textContent = `Held-out lip-opening r = ${r.toFixed(2)} on ${data.score.scored} sentence${data.score.scored === 1 ? '' : 's'} ` +
            `(trained on ${panel.result.trained} sentences, ${corpus.seconds.toFixed(0)} s of the take, in ${data.seconds.toFixed(0)} s)` +
            (corpus.left.length ? `; left out for lack of a face: ${corpus.left.join(', ')}` : '') + '.' +
            (corpus.clockNote ? ` ${corpus.clockNote}` : '');
          el.result.dataset.r = String(r);
          finish('trained');
        }
      };
      worker.postMessage({ train: corpus.train, heldOut: corpus.heldOut, options: TRAINING_RECIPE, cancel });
    });
  }

  function cancelTraining() {
    if (panel.cancelFlag) Atomics.store(panel.cancelFlag, 0, 1);
  }

  function modelName() {
    const name = el.name.value.trim().replace(/\.json$/, '');
    return /^[A-Za-z0-9_.-]+$/.test(name) ? name : 'my-voice';
  }

  async function use() {
    if (!panel.result) return;
    try {
      await useModel({ url: `${panel.result.name}.json`, json: panel.result.json, blob: panel.result.blob });
      message(`The page now uses “${panel.result.name}” for files and the microphone.`, 'notice');
    } catch (error) {
      message(`The trained model could not be used: ${error.message}`);
    }
  }

  function download() {
    if (!panel.result) return;
    const { name, json, blob } = panel.result;
    for (const [file, data, type] of [[`${name}.json`, json, 'application/json'], [`${name}.bin`, blob, 'application/octet-stream']]) {
      const a = document.createElement('a');
      a.href = URL.createObjectURL(new Blob([data], { type }));
      a.download = file;
      document.body.append(a);
      a.click();
      a.remove();
      setTimeout(() => URL.revokeObjectURL(a.href), 60000);
    }
  }

  // The take as NAME-session.zip; frames the tracker has not reached yet are waited for
  // (the file holds every recorded frame). Nothing is discarded.
  async function save() {
    if (!panel.take || recording()) return null;
    panel.saving = true;
    update();
    try {
      if (panel.keeper?.pending) {
        message('Saving: tracking the recorded frames first…', 'notice');
        await panel.keeper.idle();
      }
      const { blob, fileName } = sessionZip(panel.take, { name: modelName(), options: takeOptions });
      const a = document.createElement('a');
      a.href = URL.createObjectURL(blob);
      a.download = fileName;
      document.body.append(a);
      a.click();
      a.remove();
      setTimeout(() => URL.revokeObjectURL(a.href), 60000);
      message(`Saved the take as ${fileName} (${(blob.size / 1e6).toFixed(1)} MB): unzip it and run avhmm corpus import session on the folder.`, 'notice');
      return fileName;
    } catch (error) {
      message(`The take could not be saved: ${error.message}`);
      return null;
    } finally {
      panel.saving = false;
      update();
    }
  }

  el.camera.addEventListener('click', openDevices);
  el.record.addEventListener('click', record);
  el.next.addEventListener('click', next);
  el.stop.addEventListener('click', stop);
  el.discard.addEventListener('click', () => {
    if (!panel.take || confirm('Discard the take? Its recording and any model trained on it are lost.')) discard();
  });
  el.train.addEventListener('click', train);
  el.cancel.addEventListener('click', cancelTraining);
  el.use.addEventListener('click', use);
  el.download.addEventListener('click', download);
  el.save.addEventListener('click', save);
  el.close.addEventListener('click', () => panel.close());

  Object.assign(panel, {
    /** Shows the panel and opens the camera and microphone. */
    open() {
      container.hidden = false;
      showSentence();
      if (!panel.recorder) return openDevices();
      return Promise.resolve();
    },
    /** Hides the panel and releases the devices; the take and the model stay. */
    async close() {
      if (recording()) await stop();
      cancelTraining();
      closeDevices();
      container.hidden = true;
    },
    record, next, stop, train, cancel: cancelTraining, use, download, discard, save,
  });
  setState('closed');
  return panel;
}
