// A take of the training panel → trainModel's corpus. The take holds what was recorded,
// on the audio clock (capture.js): the recorder's sample blocks, every tracked video frame
// {time, vertices | null}, and the sentences as spans {id, text, start, end, wallStart,
// wallEnd} (Record/Next/Stop boundaries, on the audio clock and on performance.now()'s,
// s). The rules that turn it into utterances (marks from the vertices, 25 fps
// from each sentence's start with NaN over gaps and where no face was found, the audio cut
// to the same span, the quietest frames as the neutral face, sentences with too few face
// frames left out, the held-out split) are the core's take_to_corpus
// (core/avhmm/training/take_corpus.h, wasm takeToCorpus), which `avhmm corpus import
// session` runs on a saved take (session.js), so the page and the CLI build one corpus.

/** The take's audio as one run of samples from its first block's frame (zeros where a block is missing). */
export function takeAudio(take) {
  if (!take.blocks.length) return { startFrame: 0, samples: new Float32Array(0) };
  let start = Infinity, end = -Infinity;  // a loop: minutes of 128-sample blocks are too many arguments for Math.min(...)
  for (const b of take.blocks) { start = Math.min(start, b.frame); end = Math.max(end, b.frame + b.samples.length); }
  const samples = new Float32Array(end - start);
  for (const b of take.blocks) samples.set(b.samples, b.frame - start);
  return { startFrame: start, samples };
}

/** The take's tracked frames: times (s) and vertices Float32Array [T·468·3], NaN for a frame without a face. */
export function takeTracking(take) {
  const width = 468 * 3;
  const times = new Float64Array(take.frames.length);
  const vertices = new Float32Array(take.frames.length * width).fill(NaN);
  take.frames.forEach((f, i) => {
    times[i] = f.time;
    if (f.vertices) vertices.set(f.vertices, i * width);
  });
  return { times, vertices };
}

/** The take as takeToCorpus reads it (a sentence still being recorded has no end yet: throws). */
export function takeInput(take) {
  const audio = takeAudio(take);
  const tracking = takeTracking(take);
  for (const s of take.spans) if (typeof s.end !== 'number') throw new Error(`Sentence ${s.id} is still being recorded: press Stop first.`);
  return {
    sampleRateHz: take.sampleRate, audioStartFrame: audio.startFrame, samples: audio.samples,
    frameTimes: tracking.times, vertices: tracking.vertices,
    sentences: take.spans.map((s) => ({
      id: s.id, text: s.text, start: s.start, end: s.end,
      ...(s.wallStart !== undefined ? { wallStart: s.wallStart, wallEnd: s.wallEnd } : {}),  // checked by the core
    })),
  };
}

/**
 * What the clock-drift correction did, for the panel ('' when the clocks agreed to 0.05 % or
 * were not compared): the audio put on the camera's clock (take_corpus.h) from c, takeToCorpus's result.
 */
export function clockNote(c) {
  if (!c.clockCorrected || !(Math.abs(c.clockDrift) >= 0.0005)) return '';
  return `The sound ran ${Math.abs(100 * c.clockDrift).toFixed(1)} % ${c.clockDrift < 0 ? 'slower' : 'faster'} than the camera ` +
    `during this take (a busy computer); it was put back in step with the lips (moved by up to ${c.clockShiftS.toFixed(2)} s).`;
}

/**
 * The take → {train: corpus, heldOut: corpus, seconds, used, left: [ids without a face],
 * clockDrift, clockNote (clockNote above)}. Throws a message for the panel when there is no
 * face, too little speech to train, or the audio clock drifted against the camera's beyond
 * what correction handles (take_corpus.h: sound and lips would not line up).
 */
export function buildCorpus(avhmm, take, name = 'my-voice') {
  const c = avhmm.takeToCorpus(takeInput(take));
  const kept = c.utterances;
  if (!kept.length) {
    throw new Error(take.spans.length
      ? 'No face was found in the recording: face the camera in good light, check the preview says "face found", and record again.'
      : 'Nothing was recorded yet: press Record and read the sentences aloud.');
  }
  const { minSeconds, minUtterances } = c.options;
  if (!c.enough) {
    throw new Error(`Too little speech to train: ${c.seconds.toFixed(0)} s in ${kept.length} sentence${kept.length === 1 ? '' : 's'} with a face; ` +
      `training needs at least ${minSeconds} s in ${minUtterances} sentences (a full take of all sentences is about 2 minutes). ` +
      'Discard and record a longer take.');
  }
  if (!c.inSync) {
    const percent = Math.abs(100 * c.clockDrift).toFixed(1);
    throw new Error(`The sound ran ${percent} % ${c.clockDrift < 0 ? 'slower' : 'faster'} than the camera during this take ` +
      `(the computer was too busy to keep up; up to ${(100 * c.options.maxClockDrift).toFixed(0)} % is corrected), so sound and lips ` +
      'would not line up and the model would follow your voice poorly. Close other programs and tabs, then Discard and record again ' +
      '(Save recording keeps this take).');
  }
  return {
    train: { name, layout: c.layout, utterances: kept.slice(0, kept.length - c.heldOut) },
    heldOut: { name: `${name}-held-out`, layout: c.layout, utterances: kept.slice(kept.length - c.heldOut) },
    seconds: c.seconds, used: kept.length, left: c.left, clockDrift: c.clockDrift, clockNote: clockNote(c),
  };
}
