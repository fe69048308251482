// A glTF avatar on the demo page, in headless Chromium: the project's test avatar (the
// canonical face with ARKit morph targets made by tools/face/make_test_avatar.mjs) loaded by
// ?avatar=, driven from a fake microphone playing a GRID utterance between stretches of
// digital silence. Its jawOpen weight and the rendered mouth region move while speech plays
// and are still in the silence; which part of the loop the face shows is read off the
// samples the engine got (?tap), not off timing. A GLB without usable morph targets falls
// back to the MPEG-4 face with a message, ReadyPlayerMe's viseme_ names are recognised, and
// corrupt GLBs (picked, dropped or fetched) give a readable error on the page. The FAP player
// drives the avatar from a .fap stream with the core's FAP → blendshape mapping.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { mkdtempSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import path from 'node:path';

import { launchBrowser, openPage, serveForTest, artifactPath } from '../support/browser.mjs';
import { importAvhmm, needsShared } from '../support/paths.mjs';
import { gridWav, readWav16, wav16 } from '../support/test_model.mjs';
import { pearson } from '../support/stats.mjs';
import { ensureCanonicalFaceMesh } from '../../tools/face/extract_face_mesh.mjs';
import { ARKIT_FAP_PATTERNS, makeTestAvatar } from '../../tools/face/make_test_avatar.mjs';
import { writeGlb } from '../../tools/face/glb_writer.mjs';

const skipSpeech = needsShared('data/grid_s1');
const LEAD_S = 1.5, TRAIL_S = 3;
let work, site, avatarBytes;

/** A GLB of one quad, with morph targets of the given names (each moving one corner). */
function quadGlb(targetNames = []) {
  const positions = Float32Array.from([-1, -1, 0, 1, -1, 0, 1, 1, 0, -1, 1, 0].map((v) => v * 0.1));
  const normals = Float32Array.from([0, 0, 1, 0, 0, 1, 0, 0, 1, 0, 0, 1]);
  const targets = targetNames.map((name, i) => {
    const delta = new Float32Array(12);
    delta[3 * (i % 4) + 1] = 0.02;
    return { name, positions: delta };
  });
  return writeGlb({ meshes: [{ name: 'quad', primitives: [{ positions, normals, indices: Uint32Array.from([0, 1, 2, 0, 2, 3]), targets }] }] });
}

before(async () => {
  ensureCanonicalFaceMesh();
  work = mkdtempSync(path.join(tmpdir(), 'avhmm-avatar-'));
  // The project's avatar, made afresh by its generator (the same as `make face` writes).
  avatarBytes = readFileSync(await makeTestAvatar(path.join(work, 'avhmm_test_avatar.glb')));
  writeFileSync(path.join(work, 'no_morphs.glb'), quadGlb());
  writeFileSync(path.join(work, 'unnamed_morphs.glb'), quadGlb(['Key 1', 'Key 2']));
  writeFileSync(path.join(work, 'rpm_visemes.glb'), quadGlb(['viseme_sil', 'viseme_PP', 'viseme_aa', 'viseme_O', 'eyeBlinkLeft']));
  // Corrupt: the JSON chunk garbled (header intact), the file cut short, and not a GLB at all.
  const garbled = Buffer.from(avatarBytes);
  garbled.write('#!', 20 + 5, 'ascii');
  writeFileSync(path.join(work, 'garbled.glb'), garbled);
  writeFileSync(path.join(work, 'truncated.glb'), avatarBytes.subarray(0, 5000));
  writeFileSync(path.join(work, 'not_a_glb.glb'), Buffer.from('<html>404 not found</html>'));
  if (!skipSpeech) {
    const utterance = readWav16(gridWav());
    const rate = utterance.sampleRateHz;
    const padded = new Float32Array(Math.round((LEAD_S + TRAIL_S) * rate) + utterance.samples.length);
    padded.set(utterance.samples, Math.round(LEAD_S * rate));
    writeFileSync(path.join(work, 'silence_speech_silence.wav'), wav16(padded, rate));
  }
  site = await serveForTest({ mounts: [['/test-avatars/', work]] });
});

after(async () => {
  await site?.close();
  if (work) rmSync(work, { recursive: true, force: true });
});

/** Waits for the demo page to finish starting (models loaded, avatar tried) and checks it did. */
async function pageReady(page) {
  await page.waitForSelector('body[data-app]', { timeout: 300000 });
  const state = await page.getAttribute('body', 'data-app');
  assert.equal(state, 'ready', `the page did not start: ${await page.textContent('#message')}`);
}

const mean = (x) => x.reduce((s, v) => s + v, 0) / x.length;
const std = (x) => Math.sqrt(mean(x.map((v) => (v - mean(x)) ** 2)));
const range = (x) => Math.max(...x) - Math.min(...x);

test('the project\'s avatar by ?avatar= follows a fake microphone: jawOpen and the mouth move in speech, still in silence', { skip: skipSpeech, timeout: 20 * 60 * 1000 }, async () => {
  const wav = path.join(work, 'silence_speech_silence.wav');
  const loop = readWav16(wav).samples.length / readWav16(wav).sampleRateHz, tapSeconds = Math.ceil(6 * loop);
  const browser = await launchBrowser({ fakeAudio: wav });
  try {
    const page = await openPage(browser, `${site.url}?avatar=/test-avatars/avhmm_test_avatar.glb&input=mic&tap=${tapSeconds}`,
      { viewport: { width: 1280, height: 900 } });
    await pageReady(page);
    const report = await page.evaluate(() => window.avhmmApp.avatar?.report);
    assert.ok(report, `no avatar: ${await page.textContent('#face-status')}`);
    assert.equal(report.drives, 'arkit');
    // Every jaw/mouth blendshape the core computes is on the avatar: the generator's list.
    assert.deepEqual(report.arkit.missing, []);
    assert.deepEqual([...report.arkit.found].sort(), Object.keys(ARKIT_FAP_PATTERNS).sort());
    assert.match(await page.textContent('#face-status'), /^Avatar avhmm_test_avatar\.glb: drives 27 of 27 ARKit blendshapes\.$/);
    assert.match(await page.textContent('#status'), /driving avatar avhmm_test_avatar\.glb/);
    await page.waitForFunction(() => window.avhmmApp.mode === 'mic' && window.avhmmApp.framesTotal > 0, null, { timeout: 300000 })
      .catch(async (error) => {
        const state = await page.evaluate(() => ({ mode: window.avhmmApp.mode, frames: window.avhmmApp.framesTotal,
          context: window.avhmmApp.context?.state, message: document.getElementById('message').textContent }));
        throw new Error(`${error.message}: page state ${JSON.stringify(state)}`);
      });

    // Samples of what the page shows: the signal time of the face, jawOpen on the model, and
    // the share of mouth-region pixels that differ from the neutral avatar, read in one go.
    // Taken in passes of one loop of the signal each (on the face's signal clock, not the wall
    // clock), at least two, until there are enough in speech and in silence or the tap (the
    // samples that tell which is which) is used up: a loaded machine grabs less often in a
    // pass, and then takes more passes.
    await page.evaluate(() => {
      const avatar = window.avhmmApp.avatar, canvas = document.getElementById('avatar');
      const r = avatar.mouthRegionOnScreen();
      const box = { x: Math.floor(r.x0) - 4, y: Math.floor(r.y0) - 4, w: Math.ceil(r.x1 - r.x0) + 8, h: Math.ceil(r.y1 - r.y0) + 8 };
      const c = new OffscreenCanvas(box.w, box.h), g = c.getContext('2d', { willReadFrequently: true });
      const grab = () => { avatar.renderNow(); g.drawImage(canvas, box.x, box.y, box.w, box.h, 0, 0, box.w, box.h); return g.getImageData(0, 0, box.w, box.h).data; };
      const influences = avatar.morphMeshes.map((m) => [...m.morphTargetInfluences]);
      avatar.morphMeshes.forEach((m) => m.morphTargetInfluences.fill(0));
      const neutral = grab();
      avatar.morphMeshes.forEach((m, i) => m.morphTargetInfluences.splice(0, Infinity, ...influences[i]));
      window.avatarProbe = { grab, neutral };
    });
    const samplePass = (seconds) => page.evaluate(async ({ seconds }) => {
      const app = window.avhmmApp, avatar = app.avatar, { grab, neutral } = window.avatarProbe;
      const out = [];
      const wait = () => new Promise((resolve) => setTimeout(resolve, 40));
      while (!Number.isFinite(app.faceTime)) await wait();
      const from = app.faceTime;
      while (!(app.faceTime - from >= seconds)) {
        const t = app.faceTime, jawOpen = avatar.influence('jawOpen');
        const all = avatar.morphMeshes.reduce((sum, m) => sum + m.morphTargetInfluences.reduce((a, w) => a + w, 0), 0);
        const data = grab();
        let changed = 0;
        for (let i = 0; i < data.length; i += 4) {
          if (Math.max(Math.abs(data[i] - neutral[i]), Math.abs(data[i + 1] - neutral[i + 1]), Math.abs(data[i + 2] - neutral[i + 2])) > 24) changed++;
        }
        if (Number.isFinite(t) && t === app.faceTime) out.push({ t, jawOpen, all, changed: changed / (data.length / 4) });
        await wait();
      }
      return out;
    }, { seconds });
    // The level of what the engine heard around each sample's time, from the tapped input (so far).
    const heard = () => page.evaluate(async () => {
      const tap = await window.avhmmApp.session.tap(), rate = window.avhmmApp.context.sampleRate, hop = Math.round(rate / 100);
      const envelope = [];
      for (let i = 0; i + hop <= tap.length; i += hop) { let peak = 0; for (let j = i; j < i + hop; j++) peak = Math.max(peak, Math.abs(tap[j])); envelope.push(peak); }
      return { rate, envelope };
    });
    const samples = [];
    let rate, speech, silence;
    for (let pass = 1; ; pass++) {
      samples.push(...await samplePass(loop));
      const { rate: r, envelope } = await heard();
      rate = r;
      const loudest = Math.max(...envelope);
      const peakAround = (t, half) => {
        const lo = Math.max(0, Math.floor((t - half) * 100)), hi = Math.min(envelope.length, Math.ceil((t + half) * 100));
        return lo >= hi ? NaN : Math.max(...envelope.slice(lo, hi));
      };
      // Speech: loud within ±50 ms; silence: exact zeros for 0.8 s either side (the model's context and smoothing).
      speech = samples.filter((s) => peakAround(s.t, 0.05) > 0.1 * loudest);
      silence = samples.filter((s) => peakAround(s.t, 0.8) === 0);
      const tapUsed = samples.length > 0 && samples.at(-1).t + 0.8 >= tapSeconds;
      if ((pass >= 2 && speech.length >= 8 && silence.length >= 4) || tapUsed) break;
    }
    const summary = (part) => ({ n: part.length, jawOpen: { mean: mean(part.map((s) => s.jawOpen)), std: std(part.map((s) => s.jawOpen)), range: range(part.map((s) => s.jawOpen)) },
      changed: { mean: mean(part.map((s) => s.changed)), std: std(part.map((s) => s.changed)), range: range(part.map((s) => s.changed)) },
      allWeights: { mean: mean(part.map((s) => s.all)), std: std(part.map((s) => s.all)) } });
    const stats = { rate, samples: samples.length, speech: summary(speech), silence: summary(silence),
      pixelsFollowJaw: pearson(samples.map((s) => s.jawOpen), samples.map((s) => s.changed)) };
    console.log(JSON.stringify(stats));
    writeFileSync(artifactPath('avatar-mic-samples.json'), JSON.stringify({ stats, samples }));
    await page.locator('#avatar').screenshot({ path: artifactPath('avatar-mic.png') });
    assert.ok(speech.length >= 8, `only ${speech.length} samples during speech`);
    assert.ok(silence.length >= 4, `only ${silence.length} samples during silence`);
    // Speech opens the jaw by varying amounts; silence leaves it where it is.
    assert.ok(stats.speech.jawOpen.range > 0.1, `jawOpen spans only ${stats.speech.jawOpen.range} during speech`);
    assert.ok(stats.speech.jawOpen.std > 5 * stats.silence.jawOpen.std, `jawOpen std ${stats.speech.jawOpen.std} in speech, ${stats.silence.jawOpen.std} in silence`);
    assert.ok(stats.silence.jawOpen.range < 0.02, `jawOpen moved by ${stats.silence.jawOpen.range} in silence`);
    // The rendered mouth moves with it: its change from neutral varies in speech, not in silence, and tracks jawOpen.
    assert.ok(stats.speech.changed.range > 0.02, `the mouth region changed by at most ${stats.speech.changed.range} during speech`);
    assert.ok(stats.speech.changed.std > 5 * stats.silence.changed.std, `mouth change std ${stats.speech.changed.std} in speech, ${stats.silence.changed.std} in silence`);
    assert.ok(stats.pixelsFollowJaw > 0.6, `the mouth pixels follow jawOpen at r = ${stats.pixelsFollowJaw}`);
    assert.deepEqual(page.errors, []);
  } finally {
    await browser.close();
  }
});

test('GLBs without ARKit or viseme morph targets fall back to the MPEG-4 face with a message; viseme_ names drive visemes', async () => {
  const browser = await launchBrowser();
  try {
    for (const [file, count] of [['no_morphs.glb', 0], ['unnamed_morphs.glb', 2]]) {
      const page = await openPage(browser, `${site.url}?avatar=/test-avatars/${file}`);
      await pageReady(page);
      assert.equal(await page.getAttribute('#face-status', 'data-avatar'), 'fallback');
      const text = `${file} has no morph targets named as ARKit blendshapes (jawOpen, mouthSmileLeft, …) ` +
        `or Oculus visemes (viseme_aa, …) (${count} morph targets in all): showing the MPEG-4 face instead.`;
      assert.equal(await page.textContent('#face-status'), text);
      assert.equal(await page.textContent('#message'), text);  // also where errors and notices show
      assert.ok(await page.isVisible('#message'));
      assert.ok(await page.evaluate(() => window.avhmmApp.avatar === null && window.avhmmApp.face?.renderer && !document.getElementById('avatar')));
      assert.ok(await page.isVisible('#face'));
      assert.match(await page.textContent('#status'), /driving the MPEG-4 face/);
      assert.deepEqual(page.errors, []);
      await page.close();
    }
    // A ReadyPlayerMe-style set: viseme_ prefixed names, no ARKit mouth names → drives visemes.
    const page = await openPage(browser, `${site.url}?avatar=/test-avatars/rpm_visemes.glb`);
    await pageReady(page);
    const report = await page.evaluate(() => window.avhmmApp.avatar.report);
    assert.equal(report.drives, 'visemes');
    assert.deepEqual(report.visemes.found, ['sil', 'PP', 'aa']);
    assert.equal(report.arkit.found.length, 0);  // eyeBlinkLeft is not a mouth name
    assert.match(await page.textContent('#face-status'), /^Avatar rpm_visemes\.glb: drives 3 of 15 visemes \(missing: FF, TH, DD, kk, CH, SS, nn, RR, E, ih, oh, ou\)\.$/);
    await page.evaluate(() => window.avhmmApp.avatar.setWeights({ jawOpen: 1 }, { aa: 0.75, PP: 2 }));
    assert.deepEqual(await page.evaluate(() => ['aa', 'PP', 'sil'].map((n) => window.avhmmApp.avatar.influence(n))), [0.75, 1, 0]);
    assert.deepEqual(page.errors, []);
    await page.close();
  } finally {
    await browser.close();
  }
});

test('a corrupt GLB (by URL, file picker or drop) gives a readable error on the page and the MPEG-4 face stays', async () => {
  const browser = await launchBrowser();
  try {
    const cases = [
      ['garbled.glb', /^The avatar garbled\.glb could not be loaded: garbled\.glb is not a readable glTF file: .+/],
      ['truncated.glb', new RegExp(`^The avatar truncated\\.glb could not be loaded: truncated\\.glb is cut short: its header says ${avatarBytes.length} bytes, the file has 5000$`)],
      ['not_a_glb.glb', /^The avatar not_a_glb\.glb could not be loaded: not_a_glb\.glb is not a glTF binary: it starts with "<htm", a \.glb starts with "glTF"$/],
      ['absent.glb', /^The avatar absent\.glb could not be loaded: cannot load the avatar \/test-avatars\/absent\.glb: HTTP 404$/],
    ];
    for (const [file, expected] of cases) {
      const page = await openPage(browser, `${site.url}?avatar=/test-avatars/${file}`);
      await pageReady(page);
      assert.match(await page.textContent('#message'), expected);
      assert.equal(await page.getAttribute('#face-status', 'data-avatar'), 'error');
      assert.ok(await page.evaluate(() => window.avhmmApp.avatar === null && Boolean(window.avhmmApp.face?.renderer)));
      // The browser logs the 404 itself; nothing else may reach the console as an error.
      assert.deepEqual(page.errors.filter((e) => !(file === 'absent.glb' && /status of 404/.test(e))), []);
      await page.close();
    }
    // The file picker and a drop on the page go the same way.
    const page = await openPage(browser, site.url);
    await pageReady(page);
    await page.setInputFiles('#avatar-file', { name: 'picked.glb', mimeType: 'model/gltf-binary', buffer: Buffer.from('glTF not really') });
    await page.waitForFunction(() => document.getElementById('face-status').dataset.avatar === 'error', null, { timeout: 300000 });
    assert.match(await page.textContent('#message'), /^The avatar picked\.glb could not be loaded: picked\.glb is not a glTF binary: only 15 bytes$/);
    await page.evaluate((bytes) => {
      const transfer = new DataTransfer();
      transfer.items.add(new File([new Uint8Array(bytes)], 'dropped.glb'));
      document.dispatchEvent(new DragEvent('drop', { dataTransfer: transfer, cancelable: true }));
    }, [...readFileSync(path.join(work, 'garbled.glb'))]);
    await page.waitForFunction(() => /dropped\.glb/.test(document.getElementById('message').textContent), null, { timeout: 300000 });
    assert.match(await page.textContent('#message'), /^The avatar dropped\.glb could not be loaded: dropped\.glb is not a readable glTF file: /);
    // A good avatar dropped afterwards replaces the face.
    await page.evaluate((bytes) => {
      const transfer = new DataTransfer();
      transfer.items.add(new File([new Uint8Array(bytes)], 'good.glb'));
      document.dispatchEvent(new DragEvent('drop', { dataTransfer: transfer, cancelable: true }));
    }, [...avatarBytes]);
    await page.waitForFunction(() => document.getElementById('face-status').dataset.avatar === 'ready', null, { timeout: 300000 });
    assert.ok(await page.isVisible('#avatar'));
    assert.ok(!(await page.isVisible('#face')));
    // And the MPEG-4 face comes back at a click.
    await page.click('#face-back');
    assert.ok(await page.isVisible('#face'));
    assert.ok(await page.evaluate(() => window.avhmmApp.avatar === null && !document.getElementById('avatar')));
    assert.match(await page.textContent('#status'), /driving the MPEG-4 face/);
    assert.deepEqual(page.errors, []);
    await page.close();
  } finally {
    await browser.close();
  }
});

test('the FAP player drives the avatar from a .fap stream with the core\'s blendshape mapping', async () => {
  const avhmm = await (await importAvhmm()).loadAvhmm();
  const browser = await launchBrowser();
  try {
    const page = await openPage(browser, `${site.url}player.html?avatar=/test-avatars/avhmm_test_avatar.glb`);
    await page.waitForSelector('body[data-player="ready"]', { timeout: 300000 });
    assert.match(await page.textContent('#avatar-status'), /^Avatar avhmm_test_avatar\.glb: drives 27 of 27 ARKit blendshapes\.$/);
    assert.ok(await page.isVisible('#avatar'));
    const weights = (faps) => page.evaluate((f) => { window.avhmmPlayer.setFaps(f); const a = window.avhmmPlayer.avatarSlot.avatar;
      return Object.fromEntries(['jawOpen', 'mouthSmileLeft', 'mouthPucker'].map((n) => [n, a.influence(n)])); }, faps);
    for (const faps of [{}, { 3: 150 }, { 3: 120, 59: 30, 12: 30 }, { 16: 200, 17: 200 }]) {
      const expected = avhmm.fapsToBlendshapes(faps);  // the same mapping run in Node
      const shown = await weights(faps);
      for (const [name, value] of Object.entries(shown)) assert.ok(Math.abs(value - expected[name]) < 1e-6, `${name} ${value} for ${JSON.stringify(faps)}, expected ${expected[name]}`);
    }
    // A stream played to its end leaves the avatar at its last frame.
    const mask = (ids) => Array.from({ length: 68 }, (_, i) => (ids.includes(i + 1) ? 1 : 0)).join(' ');
    const frames = Array.from({ length: 5 }, (_, t) => `${mask([3])}\n${t} ${t * 50}`).join('\n');
    assert.equal(await page.evaluate((t) => window.avhmmPlayer.loadFapText(t, 'jaw.fap'), `2.1 jaw 25 5\n${frames}\n`), true);
    await page.click('#play');
    await page.waitForFunction(() => document.getElementById('frame-info').textContent.startsWith('frame 4 '), null, { timeout: 300000 });
    const last = await page.evaluate(() => window.avhmmPlayer.avatarSlot.avatar.influence('jawOpen'));
    assert.ok(Math.abs(last - avhmm.fapsToBlendshapes({ 3: 200 }).jawOpen) < 1e-6, `jawOpen ${last} at the last frame`);
    assert.ok(last > 0.1);
    assert.deepEqual(page.errors, []);
  } finally {
    await browser.close();
  }
});
