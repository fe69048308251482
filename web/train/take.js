// A take of the training panel → trainModel's corpus. The take holds what was recorded,
// on the audio clock (capture.js): the recorder's sample blocks, every tracked video frame
// {time, vertices | null}, and the sentences as spans {id, text, start, end} (Record/Next/
// Stop boundaries). Each sentence becomes one utterance: its frames' face-mesh vertices →
// marks (faceMeshToMarks, the mapping of `avhmm corpus import video --landmarks mesh`),
// resampled to 25 fps from the sentence's start (resampleTrackedFrames: NaN where the
// tracker had a gap over MAX_GAP_S or found no face), and the audio cut to the same span.
export const FRAME_RATE_HZ = 25;
export const MAX_GAP_S = 0.25;        // a tracker gap up to this is bridged linearly (the mesh may lag the camera)
export const MIN_FACE_FRACTION = 0.5; // a sentence with a face in fewer of its frames is left out
export const MIN_SECONDS = 30;        // training is refused under this much speech with a face…
export const MIN_UTTERANCES = 5;      // …or fewer sentences (at least 4 to train on and 1 to score)
export const HELD_OUT_FRACTION = 0.2; // the last ~20 % of the sentences score the model
const VERTEX_VALUES = 468 * 3;

/** The samples of [t0, t1) s on the audio clock (zeros where a block is missing). */
export function audioSpan(blocks, sampleRate, t0, t1) {
  const f0 = Math.round(t0 * sampleRate), f1 = Math.round(t1 * sampleRate);
  const out = new Float32Array(Math.max(0, f1 - f0));
  for (const b of blocks) {
    const s = Math.max(f0, b.frame), e = Math.min(f1, b.frame + b.samples.length);
    if (e > s) out.set(b.samples.subarray(s - b.frame, e - b.frame), s - f0);
  }
  return out;
}

/** One sentence → a trainModel utterance with its statistics, or null when it has no frames. */
function utteranceOf(avhmm, take, span) {
  const frames = take.frames.filter((f) => f.time >= span.start - MAX_GAP_S && f.time <= span.end + MAX_GAP_S);
  const count = Math.floor((span.end - span.start) * FRAME_RATE_HZ);
  if (!frames.length || count < 2) return null;
  const vertices = new Float64Array(frames.length * VERTEX_VALUES).fill(NaN);
  frames.forEach((f, i) => { if (f.vertices) vertices.set(f.vertices, i * VERTEX_VALUES); });
  const marks = avhmm.faceMeshToMarks(vertices, frames.length);
  const faces = avhmm.resampleTrackedFrames(frames.map((f) => f.time - span.start), marks, FRAME_RATE_HZ, MAX_GAP_S, count);
  const width = faces.length / count;
  let withFace = 0;
  for (let t = 0; t < count; t++) withFace += Number.isFinite(faces[t * width]) ? 1 : 0;
  const utterance = {
    id: span.id, sampleRateHz: take.sampleRate, faces, frames: count,
    samples: audioSpan(take.blocks, take.sampleRate, span.start, span.start + count / FRAME_RATE_HZ),
  };
  if (withFace) utterance.neutralFrames = quietestFrames(avhmm, utterance, width);
  return { utterance, faceFraction: withFace / count, seconds: count / FRAME_RATE_HZ };
}

// The neutral face of a sentence: its NEUTRAL_FRAMES quietest frames with a face (lowest
// c0 of the core's front end at the marks' frame times), the mouth at rest between words.
// The importer's first and last frames suit clips that start and end in silence; a take's
// sentences are cut by button presses, which may fall mid-word.
const NEUTRAL_FRAMES = 6;
function quietestFrames(avhmm, utterance, width) {
  const frontEnd = avhmm.createFrontEnd({ sampleRateHz: utterance.sampleRateHz, frameRateHz: FRAME_RATE_HZ, includeC0: true });
  let frames;
  try {
    frames = frontEnd.push(utterance.samples).finish().frames();
  } finally {
    frontEnd.dispose();
  }
  const candidates = [];
  for (let t = 0; t < Math.min(utterance.frames, frames.count); t++) {
    if (Number.isFinite(utterance.faces[t * width])) candidates.push(t);
  }
  candidates.sort((a, b) => frames.data[a * frames.dim] - frames.data[b * frames.dim]);  // c0 comes first
  return candidates.slice(0, NEUTRAL_FRAMES).sort((a, b) => a - b);
}

/**
 * The take → {train: corpus, heldOut: corpus, seconds, used, left: [ids without a face]}.
 * Throws a message for the panel when there is no face or too little speech to train.
 */
export function buildCorpus(avhmm, take, name = 'my-voice') {
  const layout = avhmm.faceMeshLayout(FRAME_RATE_HZ);
  const kept = [], left = [];
  let seconds = 0;
  for (const span of take.spans) {
    const u = utteranceOf(avhmm, take, span);
    if (!u || u.faceFraction < MIN_FACE_FRACTION) { left.push(span.id); continue; }
    kept.push(u.utterance);
    seconds += u.seconds;
  }
  if (!kept.length) {
    throw new Error(take.spans.length
      ? 'No face was found in the recording: face the camera in good light, check the preview says "face found", and record again.'
      : 'Nothing was recorded yet: press Record and read the sentences aloud.');
  }
  if (seconds < MIN_SECONDS || kept.length < MIN_UTTERANCES) {
    throw new Error(`Too little speech to train: ${seconds.toFixed(0)} s in ${kept.length} sentence${kept.length === 1 ? '' : 's'} with a face; ` +
      `training needs at least ${MIN_SECONDS} s in ${MIN_UTTERANCES} sentences (a full take of all sentences is about 2 minutes). ` +
      'Discard and record a longer take.');
  }
  const held = Math.max(1, Math.round(HELD_OUT_FRACTION * kept.length));
  return {
    train: { name, layout, utterances: kept.slice(0, kept.length - held) },
    heldOut: { name: `${name}-held-out`, layout, utterances: kept.slice(kept.length - held) },
    seconds, used: kept.length, left,
  };
}
