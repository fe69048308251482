// A corpus folder (docs/corpus.md) read into the in-memory form trainModel takes
// (wasm/avhmm.mjs), as the CLI reads it: utterances in id order (train --part all), samples
// /32768 as libsndfile, marks parsed from their text, NaN for missing frames.
import { readFileSync } from 'node:fs';
import path from 'node:path';

import { readWav16 } from './test_model.mjs';

/** A marks CSV → Float64Array [frames·P·dim] in the header's order (the frame column dropped). */
export function readMarks(file) {
  const lines = readFileSync(file, 'utf8').trim().split('\n');
  const width = lines[0].split(',').length - 1;
  const faces = new Float64Array((lines.length - 1) * width);
  lines.slice(1).forEach((line, t) => {
    const cells = line.split(',');
    for (let c = 0; c < width; c++) {
      const cell = cells[c + 1];
      faces[t * width + c] = cell === '' || /^(nan|NaN|NA)$/.test(cell) ? NaN : Number(cell);
    }
  });
  return faces;
}

/** corpus.json + ID.wav + ID.marks.csv → {name, layout, utterances} for trainModel. */
export function readCorpusFolder(dir) {
  const info = JSON.parse(readFileSync(path.join(dir, 'corpus.json'), 'utf8'));
  const layout = {
    frameRateHz: info.frame_rate_hz,
    markNames: info.marks.names,
    markDim: info.marks.dim,
    units: info.marks.units,
    referenceMarks: info.reference_marks ?? [],
    headMotion: info.head_motion ?? 'none',
    featurePoints: info.marks.feature_points ?? {},
    neutral: info.neutral,
  };
  const byId = (a, b) => (a.id < b.id ? -1 : a.id > b.id ? 1 : 0);
  const utterances = [...info.utterances].sort(byId).map((u) => {
    const audio = readWav16(path.join(dir, `${u.id}.wav`));
    return {
      id: u.id,
      samples: audio.samples,
      sampleRateHz: audio.sampleRateHz,
      faces: readMarks(path.join(dir, `${u.id}.marks.csv`)),
      neutralFrames: u.neutral_frames ?? [],
    };
  });
  return { name: info.name, layout, utterances };
}
