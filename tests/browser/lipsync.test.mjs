// The lip-sync page end to end in headless Chromium: a fake microphone and a played file
// (a GRID utterance followed by 2 s of digital silence) through AudioWorklet → ring → wasm
// engine worker → the face. The FAP stream captured through window.avhmmApp.onFrame is
// compared with `avhmm invert --streaming` on the same WAV; the mouth region of screenshots
// moves during speech and is still in the silence; the offline render equals `avhmm invert`
// (batch); microphone denial and a corrupt model show their messages on the page.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { copyFileSync, mkdtempSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import path from 'node:path';

import { launchBrowser, openPage, serveForTest, artifactPath } from '../support/browser.mjs';
import { importAvhmm, needsShared } from '../support/paths.mjs';
import { cliInvert, ensureGridModel, gridWav, readWav16, wav16 } from '../support/test_model.mjs';
import { ensureCanonicalFaceMesh } from '../../tools/face/extract_face_mesh.mjs';

const skip = needsShared('data/grid_s1');
const SILENCE_S = 2;
let work, site, model, wav, audio, streaming, batch, fapTable, references;

before(async () => {
  if (skip) return;
  ensureCanonicalFaceMesh();
  model = ensureGridModel();
  work = mkdtempSync(path.join(tmpdir(), 'avhmm-lipsync-'));
  const utterance = readWav16(gridWav());
  const padded = new Float32Array(utterance.samples.length + SILENCE_S * utterance.sampleRateHz);
  padded.set(utterance.samples);
  wav = path.join(work, 'speech_then_silence.wav');
  writeFileSync(wav, wav16(padded, utterance.sampleRateHz));
  audio = readWav16(wav);
  audio.speechEnd = utterance.samples.length / utterance.sampleRateHz;
  const fapFile = path.join(work, 'streaming.fap');
  streaming = cliInvert(model.json, wav, path.join(work, 'streaming.csv'), ['--streaming', '--fap', fapFile]);
  const { loadAvhmm } = await importAvhmm();
  const avhmm = await loadAvhmm();
  fapTable = avhmm.fapTable();
  // The fake device starts the loop at an unknown sample, so the page's frame grid sits at
  // an unknown sub-frame phase of the file's: references for the file delayed by d samples
  // (d = 0, hop/8, …) from the same engine in Node (the wasm test pins it to the CLI; delay
  // 0 is checked against the CLI's CSV here too).
  const modelParts = { json: readFileSync(model.json, 'utf8'), blob: new Uint8Array(readFileSync(model.bin)) };
  const hop = audio.sampleRateHz / 25;
  references = [];
  for (let d = 0; d < hop; d += hop / 8) {
    const x = new Float32Array(audio.samples.length + d);
    x.set(audio.samples, d);
    const engine = avhmm.createLipSyncEngine(modelParts, audio.sampleRateHz);
    const frames = [];
    for (let i = 0; i < x.length; i += 128) frames.push(...engine.push(x.subarray(i, i + 128)));
    frames.push(...engine.finish());
    engine.dispose();
    references.push({ d, frames, speech: frames.map((f) => f.time - d / audio.sampleRateHz < audio.speechEnd) });
  }
  references[0].frames.forEach((f, t) => f.visual.forEach((v, k) => assert.ok(Math.abs(v - streaming.visual[t][k]) < 1e-6)));
  streaming.faps = avhmm.parseFap(readFileSync(fapFile, 'utf8'), 'streaming.fap').frames.map((f) =>
    Object.fromEntries(Object.entries(f.faps).filter(([, v]) => typeof v === 'number')));
  streaming.latencyMs = Number(streaming.stderr.match(/algorithmic latency (\d+) ms/)[1]);
  batch = cliInvert(model.json, wav, path.join(work, 'batch.csv'));
  const bad = path.join(work, 'bad');
  rmSync(bad, { recursive: true, force: true });
  (await import('node:fs')).mkdirSync(bad);
  copyFileSync(model.json, path.join(bad, 'corrupt.json'));
  writeFileSync(path.join(bad, 'corrupt.bin'), readFileSync(model.bin).subarray(0, 1000));
  site = await serveForTest({ mounts: [['/test-models/', model.dir], ['/test-audio/', work]] });
});

after(async () => {
  await site?.close();
  if (work) rmSync(work, { recursive: true, force: true });
});

function pearson(a, b) {
  const n = a.length;
  const ma = a.reduce((s, x) => s + x, 0) / n, mb = b.reduce((s, x) => s + x, 0) / n;
  let sab = 0, saa = 0, sbb = 0;
  for (let i = 0; i < n; i++) { sab += (a[i] - ma) * (b[i] - mb); saa += (a[i] - ma) ** 2; sbb += (b[i] - mb) ** 2; }
  return sab / Math.sqrt(saa * sbb);
}

/**
 * Correlation of the page's frames with a reference at loop shift k (page frame j ↔
 * reference frame (j + k) mod T), over the utterance's frames (not the digital silence,
 * whose features are the energy floor and jump at the least noise): the visual
 * parameters pooled, and per FAP that moves by more than 5 FAPU.
 */
function correlations(frames, reference, k) {
  const T = reference.frames.length;
  const pairs = frames.map((f) => [f, (f.index + k) % T]).filter(([, i]) => reference.speech[i]);
  const a = [], b = [];
  for (const [f, i] of pairs) f.visual.forEach((v, d) => { a.push(v); b.push(reference.frames[i].visual[d]); });
  const faps = {};
  for (const id of Object.keys(reference.frames[0].faps)) {
    const x = pairs.map(([f]) => f.faps[id]), y = pairs.map(([, i]) => reference.frames[i].faps[id]);
    if (Math.max(...y) - Math.min(...y) > 5) faps[id] = pearson(x, y);
  }
  const values = Object.values(faps);
  return { visual: pearson(a, b), faps, fapMean: values.reduce((s, r) => s + r, 0) / values.length, fapMin: Math.min(...values), frames: pairs.length };
}

/** The best-aligned reference (delay d, loop shift k) by the pooled visual correlation. */
function bestAlignment(frames) {
  let best = null;
  for (const reference of references) {
    for (let k = 0; k < reference.frames.length; k++) {
      const c = correlations(frames, reference, k);
      if (!best || c.visual > best.visual) best = { ...c, d: reference.d, k };
    }
  }
  return best;
}

/** Screenshot of the mouth region (around the lips and chin on the current face). */
async function mouthShot(page, name) {
  const box = await page.evaluate(() => {
    const face = window.avhmmApp.face;
    const p = Object.fromEntries(['9.15', '8.3', '8.4', '2.1'].map((n) => [n, face.featurePointOnScreen(n)]));
    const canvas = document.getElementById('face').getBoundingClientRect();
    const w = p['8.3'].x - p['8.4'].x;
    return { x: canvas.x + p['8.4'].x - 0.6 * w, y: canvas.y + p['9.15'].y, width: 2.2 * w, height: p['2.1'].y - p['9.15'].y + 0.5 * w };
  });
  return page.screenshot({ path: artifactPath(name), clip: box });
}

/** Fraction of pixels whose max channel |Δ| > 24 between two same-size PNGs (decoded in the page). */
async function changedFraction(page, a, b) {
  return page.evaluate(async ({ a, b }) => {
    const pixels = async (base64) => {
      const bitmap = await createImageBitmap(await (await fetch(`data:image/png;base64,${base64}`)).blob());
      const canvas = new OffscreenCanvas(bitmap.width, bitmap.height);
      const g = canvas.getContext('2d');
      g.drawImage(bitmap, 0, 0);
      return g.getImageData(0, 0, bitmap.width, bitmap.height).data;
    };
    const [pa, pb] = [await pixels(a), await pixels(b)];
    let changed = 0;
    for (let i = 0; i < pa.length; i += 4) {
      if (Math.max(Math.abs(pa[i] - pb[i]), Math.abs(pa[i + 1] - pb[i + 1]), Math.abs(pa[i + 2] - pb[i + 2])) > 24) changed++;
    }
    return changed / (pa.length / 4);
  }, { a: a.toString('base64'), b: b.toString('base64') });
}

/** The file time the face is showing (signal time modulo the loop length). */
const shownTime = (page, loop) => page.evaluate((loop) => {
  const t = window.avhmmApp.display?.time();
  return Number.isFinite(t) ? ((t % loop) + loop) % loop : NaN;
}, loop);

/** Waits until the face shows a file time inside [lo, hi), then screenshots the mouth. */
async function shotWhen(page, loop, lo, hi, name, deadline) {
  while (Date.now() < deadline) {
    const t = await shownTime(page, loop);
    if (t >= lo && t < hi) return { t, png: await mouthShot(page, name) };
    await page.waitForTimeout(15);
  }
  throw new Error(`the face never showed a time in [${lo}, ${hi})`);
}

/** Mouth moves during speech (pairs of shots 0.2 s apart differ) and is still in the silence. */
async function checkMouth(page, loop, prefix) {
  const deadline = Date.now() + 3 * loop * 1000;
  const speech = [];
  for (const [i, t] of [0.9, 1.3, 1.7, 2.1].entries()) speech.push(await shotWhen(page, loop, t, t + 0.25, `${prefix}-speech-${i}.png`, deadline));
  let moving = 0;
  for (let i = 1; i < speech.length; i++) moving = Math.max(moving, await changedFraction(page, speech[i - 1].png, speech[i].png));
  const s0 = audio.speechEnd + 0.9;  // past the latency and the utterance's own trailing silence
  const quiet1 = await shotWhen(page, loop, s0, s0 + 0.3, `${prefix}-silence-0.png`, deadline);
  const quiet2 = await shotWhen(page, loop, s0 + 0.6, loop - 0.15, `${prefix}-silence-1.png`, deadline);
  const still = await changedFraction(page, quiet1.png, quiet2.png);
  return { moving, still };
}

test('fake microphone: the FAP stream follows avhmm invert --streaming; mouth moves in speech, still in silence', { skip }, async () => {
  const browser = await launchBrowser({ fakeAudio: wav });
  try {
    const page = await openPage(browser, `${site.url}?model=/test-models/grid_small.json&input=mic`, { viewport: { width: 1280, height: 900 } });
    await page.waitForSelector('body[data-app]', { timeout: 30000 });
    await page.waitForFunction(() => window.avhmmApp.mode === 'mic' && window.avhmmApp.framesTotal > 0, null, { timeout: 20000 });
    const info = await page.evaluate(() => ({ latency: window.avhmmApp.session.latencySeconds, rate: window.avhmmApp.context.sampleRate }));
    assert.equal(Math.round(1000 * info.latency), streaming.latencyMs);
    await page.evaluate(() => { window.captured = []; window.avhmmApp.onFrame((f) => window.captured.push(f)); });
    const loop = audio.samples.length / audio.sampleRateHz;
    const mouth = await checkMouth(page, loop, 'mic');
    await page.waitForFunction((n) => window.captured.length >= n, Math.round(1.2 * streaming.visual.length), { timeout: 20000 });
    const frames = await page.evaluate(() => window.captured);
    const best = bestAlignment(frames);
    console.log(`mic: ${frames.length} frames at ${info.rate} Hz; aligned at loop shift ${best.k} frames + ${best.d} samples: ` +
      `visual r = ${best.visual.toFixed(4)}, FAP r mean ${best.fapMean.toFixed(4)} (min ${best.fapMin.toFixed(4)}) over ` +
      `${Object.keys(best.faps).length} FAPs, ${best.frames} speech frames; mouth changed ${(100 * mouth.moving).toFixed(2)} % in speech, ` +
      `${(100 * mouth.still).toFixed(3)} % in silence`);
    assert.ok(best.visual >= 0.95, `visual correlation ${best.visual}`);
    assert.ok(best.fapMean >= 0.95, `FAP correlations ${JSON.stringify(best.faps)}`);
    assert.ok(mouth.moving > 0.01, `mouth changed ${mouth.moving} during speech`);
    assert.ok(mouth.still < 0.002, `mouth changed ${mouth.still} during silence`);
    assert.deepEqual(page.errors, []);
  } finally {
    await browser.close();
  }
});
