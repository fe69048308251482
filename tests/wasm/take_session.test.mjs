// The training panel's take → corpus (web/train/take.js over wasm takeToCorpus, the core's
// take_to_corpus) and its saved session (web/train/session.js) → `avhmm corpus import
// session`, on a made-up take in the page's own form (recorder blocks with a gap, jittered
// frames with and without a face, Record/Next/Stop spans):
//   - the core gives, bit for bit, what take.js computed in JS before the rules moved into
//     the core (the old code is kept below as the oracle);
//   - the session zip is a valid stored zip (Python's zipfile checks every CRC), and the CLI
//     imports the zip and the unpacked folder alike;
//   - the CLI's corpus is the page's: the same sentences, neutral frames and frame counts,
//     and the same numbers as the corpus files store them (marks to 9 significant digits,
//     audio as 16-bit PCM: the page's values rounded so are equal to the CLI's, exactly).
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { execFileSync, spawnSync } from 'node:child_process';
import { existsSync, mkdirSync, mkdtempSync, readFileSync, readdirSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import path from 'node:path';

import { cliPath, importAvhmm, root } from '../support/paths.mjs';
import { readCorpusFolder } from '../support/corpus_folder.mjs';

const { loadAvhmm } = await importAvhmm();
const avhmm = await loadAvhmm();
const { buildCorpus, takeInput } = await import(path.join(root, 'web/train/take.js'));
const { crc32, sessionFiles, storedZip } = await import(path.join(root, 'web/train/session.js'));

const VERTICES = 468;
const RATE = 48000;

// A deterministic take: 12 sentences of ~3 s from t = 10 s on the clock, speech-like audio
// (noise bursts with pauses), the face moving its mouth; s05 without a face at all, a 0.5 s
// tracking gap in s08, and 40 ms of audio blocks missing in s03.
function madeUpTake() {
  let seed = 12345;
  const random = () => { seed = (seed * 1103515245 + 12345) % 2147483648; return seed / 2147483648; };
  const start = 10, sentences = 12, seconds = 3.04;
  const end = start + sentences * seconds + 0.2;
  const blocks = [];
  for (let frame = Math.round(start * RATE) - 1000; frame < end * RATE; frame += 128) {
    const t = frame / RATE;
    if (t > start + 2 * seconds + 1 && t < start + 2 * seconds + 1.04) continue;  // dropped blocks
    const samples = new Float32Array(128);
    for (let i = 0; i < 128; i++) {
      const u = (frame + i) / RATE;
      const syllable = Math.max(0, Math.sin(2 * Math.PI * 3.1 * u)) * (((u - start) % seconds) > 0.4 ? 1 : 0.002);
      samples[i] = 0.3 * syllable * (2 * random() - 1);
    }
    blocks.push({ frame, samples });
  }
  const frames = [];
  for (let t = start - 0.1, f = 0; t < end; t += 0.04 + 0.01 * (random() - 0.5), f++) {
    const sentence = Math.floor((t - start) / seconds);
    const noFace = sentence === 4 || (sentence === 7 && (t - start) % seconds > 1 && (t - start) % seconds < 1.5);
    if (noFace) { frames.push({ time: t, vertices: null }); continue; }
    const open = 5 * Math.max(0, Math.sin(2 * Math.PI * 3.1 * t));
    const vertices = new Float32Array(3 * VERTICES);
    for (let k = 0; k < VERTICES; k++) {
      vertices[3 * k] = 300 + 0.37 * k + 2 * Math.sin(0.3 * t) + random() * 0.1;
      vertices[3 * k + 1] = 200 + 0.21 * k + (k % 2 ? open : -open) + random() * 0.1;
      vertices[3 * k + 2] = -0.1 * k;
    }
    frames.push({ time: t, vertices });
  }
  const spans = [];
  for (let s = 0; s < sentences; s++) {
    spans.push({ id: `s${String(s + 1).padStart(2, '0')}`, text: `Sentence ${s + 1}.`, start: start + s * seconds + 0.013 * s, end: start + (s + 1) * seconds });
  }
  // The presses on the wall clock too (performance.now(), s), here from 500 s at the audio clock's rate.
  for (const span of spans) Object.assign(span, { wallStart: span.start + 490, wallEnd: span.end + 490 });
  return { sampleRate: RATE, blocks, frames, spans };
}

// ---- take.js before its rules moved into the core (commit 23c993c), the oracle ----
const OLD = { FRAME_RATE_HZ: 25, MAX_GAP_S: 0.25, MIN_FACE_FRACTION: 0.5, HELD_OUT_FRACTION: 0.2, NEUTRAL_FRAMES: 6 };
function oldAudioSpan(blocks, sampleRate, t0, t1) {
  const f0 = Math.round(t0 * sampleRate), f1 = Math.round(t1 * sampleRate);
  const out = new Float32Array(Math.max(0, f1 - f0));
  for (const b of blocks) {
    const s = Math.max(f0, b.frame), e = Math.min(f1, b.frame + b.samples.length);
    if (e > s) out.set(b.samples.subarray(s - b.frame, e - b.frame), s - f0);
  }
  return out;
}
function oldUtterance(take, span) {
  const frames = take.frames.filter((f) => f.time >= span.start - OLD.MAX_GAP_S && f.time <= span.end + OLD.MAX_GAP_S);
  const count = Math.floor((span.end - span.start) * OLD.FRAME_RATE_HZ);
  if (!frames.length || count < 2) return null;
  const vertices = new Float64Array(frames.length * 3 * VERTICES).fill(NaN);
  frames.forEach((f, i) => { if (f.vertices) vertices.set(f.vertices, i * 3 * VERTICES); });
  const marks = avhmm.faceMeshToMarks(vertices, frames.length);
  const faces = avhmm.resampleTrackedFrames(frames.map((f) => f.time - span.start), marks, OLD.FRAME_RATE_HZ, OLD.MAX_GAP_S, count);
  const width = faces.length / count;
  let withFace = 0;
  for (let t = 0; t < count; t++) withFace += Number.isFinite(faces[t * width]) ? 1 : 0;
  const u = { id: span.id, sampleRateHz: take.sampleRate, faces, frames: count,
    samples: oldAudioSpan(take.blocks, take.sampleRate, span.start, span.start + count / OLD.FRAME_RATE_HZ) };
  if (withFace) {
    const frontEnd = avhmm.createFrontEnd({ sampleRateHz: u.sampleRateHz, frameRateHz: OLD.FRAME_RATE_HZ, includeC0: true });
    const mfcc = frontEnd.push(u.samples).finish().frames();
    frontEnd.dispose();
    const candidates = [];
    for (let t = 0; t < Math.min(u.frames, mfcc.count); t++) if (Number.isFinite(u.faces[t * width])) candidates.push(t);
    candidates.sort((a, b) => mfcc.data[a * mfcc.dim] - mfcc.data[b * mfcc.dim]);
    u.neutralFrames = candidates.slice(0, OLD.NEUTRAL_FRAMES).sort((a, b) => a - b);
  }
  return { utterance: u, faceFraction: withFace / count };
}
function oldBuildCorpus(take) {
  const kept = [], left = [];
  for (const span of take.spans) {
    const u = oldUtterance(take, span);
    if (!u || u.faceFraction < OLD.MIN_FACE_FRACTION) left.push(span.id); else kept.push(u.utterance);
  }
  const held = Math.max(1, Math.round(OLD.HELD_OUT_FRACTION * kept.length));
  return { train: kept.slice(0, kept.length - held), heldOut: kept.slice(kept.length - held), left };
}
// ----

const same = (a, b) => a.length === b.length && a.every((x, i) => Object.is(x, b[i]));

function assertSameUtterances(actual, expected) {
  assert.deepEqual(actual.map((u) => u.id), expected.map((u) => u.id));
  actual.forEach((u, i) => {
    const e = expected[i];
    assert.equal(u.frames, e.frames, u.id);
    assert.equal(u.sampleRateHz, e.sampleRateHz, u.id);
    assert.deepEqual(u.neutralFrames, e.neutralFrames, `${u.id} neutral frames`);
    assert.ok(same(u.faces, e.faces), `${u.id}: faces differ`);
    assert.ok(same(u.samples, e.samples), `${u.id}: samples differ`);
  });
}

const take = madeUpTake();

test('the core builds the corpus take.js built in JS, bit for bit', () => {
  const corpus = buildCorpus(avhmm, take, 'me');
  const old = oldBuildCorpus(take);
  assert.deepEqual(corpus.left, old.left);
  assert.ok(corpus.left.includes('s05'), 's05 has no face');
  assert.ok(!corpus.left.includes('s08'), 's08 keeps most of its face');
  assertSameUtterances(corpus.train.utterances, old.train);
  assertSameUtterances(corpus.heldOut.utterances, old.heldOut);
  assert.equal(corpus.heldOut.utterances.length, 2);  // round(0.2 · 11)
  const s08 = corpus.train.utterances.find((u) => u.id === 's08');
  assert.ok(s08.faces.some(Number.isNaN), 's08 has missing frames over its tracking gap');
  assert.deepEqual(corpus.train.layout, avhmm.faceMeshLayout(25));
});

test('takeToCorpus refuses a take it cannot read, naming the field', () => {
  const input = takeInput(take);
  assert.throws(() => avhmm.takeToCorpus({ ...input, vertices: input.vertices.subarray(3) }), /vertices has \d+ values, expected frameTimes/);
  const times = Float64Array.from(input.frameTimes);
  times[5] = times[4];
  assert.throws(() => avhmm.takeToCorpus({ ...input, frameTimes: times }), /frame 5 .* is not after frame 4/);
  assert.throws(() => avhmm.takeToCorpus(input, { maxGapS: -1 }), /max gap -1 s is not a positive number/);
  assert.throws(() => avhmm.takeToCorpus(input, { maxGap: 1 }), /'maxGap' is unknown/);
  assert.throws(() => takeInput({ ...take, spans: [{ id: 's01', start: 10, end: null }] }), /still being recorded/);
  assert.throws(() => buildCorpus(avhmm, { ...take, frames: take.frames.map((f) => ({ time: f.time, vertices: null })) }), /No face was found in the recording/);
});

// The wall clock running at `rate` times the audio clock's, from the first press on.
const withWallRate = (t, rate) => ({ ...t, spans: t.spans.map((x) => ({ ...x,
  wallStart: 500 + (x.start - t.spans[0].start) * rate, wallEnd: 500 + (x.end - t.spans[0].start) * rate })) });

test('a take whose audio clock drifted is put on the camera\'s clock and says so; far beyond, it is refused', () => {
  const inStep = buildCorpus(avhmm, take);
  assert.ok(Math.abs(inStep.clockDrift) < 1e-12, 'in step');
  assert.equal(inStep.clockNote, '', 'nothing to say');
  const slow = buildCorpus(avhmm, withWallRate(take, 1 / 0.95));
  assert.equal(slow.clockDrift.toFixed(6), '-0.050000');
  // 12 sentences of 3.04 s on the audio clock, / 0.95 on the wall clock: the last press moved 1.92 s.
  assert.equal(slow.clockNote, 'The sound ran 5.0 % slower than the camera during this take (a busy computer); ' +
    'it was put back in step with the lips (moved by up to 1.92 s).');
  assert.match(buildCorpus(avhmm, withWallRate(take, 1 / 1.03)).clockNote, /^The sound ran 3\.0 % faster than the camera/);
  const core = avhmm.takeToCorpus(takeInput(withWallRate(take, 1 / 0.95)));
  assert.equal(core.inSync, true);
  assert.equal(core.clockCorrected, true);
  assert.equal(core.clockPieces, 1);
  // On the camera's clock each sentence is 1 / 0.95 as long (its wall span): more frames.
  const wall = withWallRate(take, 1 / 0.95).spans[1];
  assert.equal(core.utterances[1].frames, Math.floor((wall.wallEnd - wall.wallStart) * 25));
  assert.equal(avhmm.takeToCorpus(takeInput(take)).utterances[1].frames, Math.floor((take.spans[1].end - take.spans[1].start) * 25));
  assert.throws(() => buildCorpus(avhmm, withWallRate(take, 1 / 0.8)), /The sound ran 20\.0 % slower than the camera during this take .*up to 15 % is corrected/);
  const starved = avhmm.takeToCorpus(takeInput(withWallRate(take, 1 / 0.8)));
  assert.equal(starved.inSync, false);
  assert.equal(starved.enough, true, 'enough speech: only the clocks refuse it');
  // Not judged without the wall times (a session saved before them) or with a looser bound.
  const none = avhmm.takeToCorpus(takeInput({ ...take, spans: take.spans.map(({ wallStart, wallEnd, ...x }) => x) }));
  assert.equal(none.clockDrift, null);
  assert.equal(none.inSync, true);
  assert.equal(none.clockCorrected, false);
  assert.equal(avhmm.takeToCorpus(takeInput(withWallRate(take, 1 / 0.8)), { maxClockDrift: 0.25 }).inSync, true);
  const input = takeInput(take);
  assert.throws(() => avhmm.takeToCorpus({ ...input, sentences: input.sentences.map((x, i) => (i === 3 ? { ...x, wallEnd: 'late' } : x)) }),
    /sentences\[3\]\.wallStart and wallEnd must both be numbers/);
  assert.throws(() => avhmm.takeToCorpus({ ...input, sentences: input.sentences.map((x, i) => (i === 2 ? { id: x.id, start: x.start, end: x.end } : x)) }),
    /sentence 2 \(s03\) has no wall-clock times but sentence 0 has them/);
});

test('crc32 is zip\'s', () => {
  assert.equal(crc32(new TextEncoder().encode('123456789')), 0xCBF43926);
});

const cliSkip = !existsSync(cliPath) && `needs the native CLI at ${cliPath}`;

test('the saved session imports with the CLI into the page\'s corpus', { skip: cliSkip }, async () => {
  const work = mkdtempSync(path.join(tmpdir(), 'avhmm-take-session-'));
  try {
    const { files, manifest } = sessionFiles(take, { name: 'me', options: avhmm.takeOptions() });
    assert.equal(manifest.format, 'avhmm-session');
    assert.equal(manifest.version, 1);
    const dir = path.join(work, 'me-session');
    mkdirSync(dir);
    for (const f of files) writeFileSync(path.join(dir, f.name), f.bytes);
    const zip = path.join(work, 'me-session.zip');
    writeFileSync(zip, Buffer.from(await storedZip(files).arrayBuffer()));
    try {
      const names = execFileSync('python3', ['-c', 'import sys, zipfile; z = zipfile.ZipFile(sys.argv[1]); assert z.testzip() is None; print(",".join(z.namelist()))', zip]).toString().trim();
      assert.equal(names, 'session.json,audio.wav,frames.csv,vertices.f32');
    } catch (error) {
      if (error.code !== 'ENOENT') throw error;  // no python3: the CLI's own CRC check below still runs
    }
    const run = (...args) => execFileSync(cliPath, ['corpus', 'import', 'session', ...args], { stdio: 'pipe' });
    run(dir, '-o', path.join(work, 'train'), '--held-out', path.join(work, 'held'));
    run(zip, '-o', path.join(work, 'train-zip'));
    assert.deepEqual(Object.keys(manifest.sentences[0]), ['id', 'text', 'start_s', 'end_s', 'wall_start_s', 'wall_end_s']);
    assert.equal(manifest.options.max_clock_drift, 0.15);
    assert.equal(manifest.options.max_sentence_s, 60);
    // A take whose audio fell behind: the CLI puts it on the camera's clock as the page does, and says so.
    const drifted = path.join(work, 'drifted');
    mkdirSync(drifted);
    for (const f of sessionFiles(withWallRate(take, 1 / 0.95), { name: 'me', options: avhmm.takeOptions() }).files) {
      writeFileSync(path.join(drifted, f.name), f.bytes);
    }
    const warned = spawnSync(cliPath, ['corpus', 'import', 'session', drifted, '-o', path.join(work, 'drifted-corpus')], { encoding: 'utf8' });
    assert.equal(warned.status, 0, warned.stderr);
    assert.match(warned.stderr, /clock drift: the take's audio clock ran 5\.00 % slower than the camera's; the audio was put on the camera's clock \(1 linear piece, moved by up to 1\.920 s\)/);
    const pageDrifted = buildCorpus(avhmm, withWallRate(take, 1 / 0.95), 'me');
    const cliDrifted = JSON.parse(readFileSync(path.join(work, 'drifted-corpus', 'corpus.json'), 'utf8'));
    assert.deepEqual(cliDrifted.utterances.map((u) => [u.id, u.frames]), pageDrifted.train.utterances.map((u) => [u.id, u.frames]));
    for (const f of readdirSync(path.join(work, 'train'))) {
      assert.ok(readFileSync(path.join(work, 'train', f)).equals(readFileSync(path.join(work, 'train-zip', f))), `${f}: zip and folder give the same corpus`);
    }

    // The page's corpus, rounded as the corpus files store it, is the CLI's.
    const page = buildCorpus(avhmm, take, 'me');
    const stored = (u) => {
      const lround = (v) => Math.sign(v) * Math.floor(Math.abs(v) + 0.5);
      return {
        ...u,
        faces: u.faces.map((x) => (Number.isNaN(x) ? NaN : Number(x.toPrecision(9)))),
        samples: u.samples.map((x) => lround(Math.max(-1, Math.min(1, x)) * 32767) / 32768 + 0),  // + 0: no -0 (the WAV has none)
      };
    };
    const byPage = (corpus, utterances) => {
      const order = new Map(utterances.map((u, i) => [u.id, i]));
      return corpus.utterances.sort((a, b) => order.get(a.id) - order.get(b.id)).map((u) => ({ ...u, frames: u.faces.length / 60 }));
    };
    const cliTrain = readCorpusFolder(path.join(work, 'train'));
    const cliHeld = readCorpusFolder(path.join(work, 'held'));
    assertSameUtterances(byPage(cliTrain, page.train.utterances), page.train.utterances.map(stored));
    assertSameUtterances(byPage(cliHeld, page.heldOut.utterances), page.heldOut.utterances.map(stored));
    assert.deepEqual(cliTrain.layout.markNames, page.train.layout.markNames);
    assert.deepEqual(cliTrain.layout.referenceMarks, page.train.layout.referenceMarks);
    assert.equal(cliTrain.layout.frameRateHz, 25);
    const info = JSON.parse(readFileSync(path.join(work, 'train/corpus.json'), 'utf8'));
    assert.equal(info.name, 'me');
    assert.equal(info.utterances.find((u) => u.id === 's01').text, 'Sentence 1.');

    // A session of another version is refused, naming the file and field.
    const newer = { ...manifest, version: 2 };
    writeFileSync(path.join(dir, 'session.json'), JSON.stringify(newer));
    assert.throws(() => run(dir, '-o', path.join(work, 'v2')), (e) => /session\.json: version 2 is not supported/.test(e.stderr.toString()));
    assert.ok(!existsSync(path.join(work, 'v2')));
  } finally {
    rmSync(work, { recursive: true, force: true });
  }
});
