// The demo page's faults (issue 31, item 4), each made to happen in headless Chromium: the
// message in the status line, the recovery without a reload, and the engine's frames after it.
//  - the microphone's track ends (unplugged): Restart microphone opens it again;
//  - the AudioContext is suspended (background tab, phone call): resumed at the next click,
//    and the file's frames equal the engine fed the whole file at once (none lost or repeated);
//  - a model download fails or is cut short (Playwright's route): the status names the file,
//    Retry loads it and the page starts its ?input;
//  - the engine worker dies (its code throws; the worker terminated with an error): a new one
//    with the same model replays the file, whose frames again equal the engine's;
//  - the face's WebGL context is lost (WEBGL_lose_context): the 2-D mouth stands in, and the
//    3-D face is back when the context is restored.
// Every wait is on a condition the page reports (its mode, its frames, its status), never on a
// clock, and each fault is made from a frame listener in the page (atFrame), so a slow machine
// cannot make it land after the file has ended; the test's own timeout only bounds a page that
// never gets there.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { mkdtempSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import path from 'node:path';

import { launchBrowser, openPage, serveForTest } from '../support/browser.mjs';
import { root } from '../support/paths.mjs';
import { wav16 } from '../support/test_model.mjs';

const RATE = 16000;
const FILE_S = 10;
const WAIT = { timeout: 180000 };  // a bound for a page that never gets there, not a speed
let work, site, browser, micBrowser;

/** A voiced buzz in syllables (3 per second) with short pauses: speech-like enough to move the face. */
function buzz(seconds, rate) {
  const x = new Float32Array(Math.round(seconds * rate));
  for (let i = 0; i < x.length; i++) {
    const t = i / rate, syllable = Math.sin(2 * Math.PI * 1.5 * t) ** 2;
    x[i] = 0.2 * syllable * (Math.sin(2 * Math.PI * 130 * t) + 0.5 * Math.sin(2 * Math.PI * 700 * t) + 0.3 * Math.sin(2 * Math.PI * 1900 * t));
  }
  return x;
}

before(async () => {
  work = mkdtempSync(path.join(tmpdir(), 'avhmm-faults-'));
  writeFileSync(path.join(work, 'buzz.wav'), wav16(buzz(FILE_S, RATE), RATE));
  site = await serveForTest({ mounts: [['/fault-audio/', work]] });
  browser = await launchBrowser();
  micBrowser = await launchBrowser({ fakeAudio: path.join(work, 'buzz.wav') });
});

after(async () => {
  await browser?.close();
  await micBrowser?.close();
  await site?.close();
  if (work) rmSync(work, { recursive: true, force: true });
});

const FILE_URL = () => `${site.url}?input=file&src=/fault-audio/buzz.wav`;

async function pageReady(page) {
  await page.waitForSelector('body[data-app]', WAIT);
  assert.equal(await page.getAttribute('body', 'data-app'), 'ready', `the page did not start: ${await page.textContent('#status')}`);
}

const until = (page, fn, arg) => page.waitForFunction(fn, arg, WAIT);
const status = (page) => page.evaluate(() => ({ state: document.getElementById('status').dataset.state,
  text: document.getElementById('status').textContent, action: document.getElementById('fault-action').hidden ? null : document.getElementById('fault-action').textContent }));

/** Frame indices consecutive and frame times one frame period apart, from `first`. */
function assertContinuous(frames, rate, first, what) {
  assert.ok(frames.length > 0, `${what}: no frames`);
  assert.equal(frames[0].index, first, `${what}: the first frame`);
  for (let i = 1; i < frames.length; i++) {
    assert.equal(frames[i].index, frames[i - 1].index + 1, `${what}: frame ${i} follows ${frames[i - 1].index} with ${frames[i].index}`);
    assert.ok(Math.abs(frames[i].time - frames[i - 1].time - 1 / rate) < 1e-9, `${what}: frame ${frames[i].index} at ${frames[i].time} s after ${frames[i - 1].time} s`);
  }
}

/**
 * The file's frames as the page got them, beside the same engine fed the whole file in one
 * push in the page: {frames: [{index, time}], rate, expected (count), worst |Δ visual|}.
 */
function fileAgainstEngine(page) {
  return page.evaluate(async () => {
    const app = window.avhmmApp;
    const { createEngine } = await import('/engine.js');
    const engine = await createEngine({ model: app.sessionModel, avhmm: app.avhmm });
    const { buffer } = app.file;
    const reference = [...engine.push(buffer.getChannelData(0), buffer.sampleRate), ...engine.finish()];
    engine.dispose();
    let worst = 0;
    app.frames.forEach((f, t) => f.visual.forEach((v, k) => { worst = Math.max(worst, Math.abs(v - (reference[t]?.visual[k] ?? Infinity))); }));
    return { frames: app.frames.map((f) => ({ index: f.index, time: f.time })), rate: app.sessionModel.info.frameRateHz,
      expected: reference.length, worst };
  });
}

/**
 * Runs `action` in the page from the frame listener, at the first frame of index >= n (of the
 * session running then); resolves to {index, ended (the session had ended then)}.
 */
function atFrame(page, n, action) {
  return page.evaluate(({ n, source }) => new Promise((resolve) => {
    const app = window.avhmmApp;
    const off = app.onFrame((frame) => {
      if (frame.index < n) return;
      off();
      const ended = app.session?.ended ?? true;
      new Function(source)();
      resolve({ index: frame.index, ended });
    });
  }), { n, source: `(${action})();` });
}

async function assertWholeFile(page, what) {
  await until(page, () => window.avhmmApp.mode === 'idle' && window.avhmmApp.session?.ended === true);
  const got = await fileAgainstEngine(page);
  assert.equal(got.frames.length, got.expected, `${what}: ${got.frames.length} frames, the engine on the file gives ${got.expected}`);
  assertContinuous(got.frames, got.rate, 0, what);
  assert.ok(got.worst < 1e-6, `${what}: the frames differ from the engine on the whole file by ${got.worst}`);
}

test('the microphone\'s track ends: the status says so, Restart microphone opens it again, frames continue', async () => {
  const page = await openPage(micBrowser, `${site.url}?input=mic`);
  await pageReady(page);
  await until(page, () => window.avhmmApp.mode === 'mic' && window.avhmmApp.frames.length >= 10);
  // What the browser does when the device goes: the track stops and fires 'ended'.
  await page.evaluate(() => {
    const track = window.avhmmApp.session.source.getAudioTracks()[0];
    track.stop();
    track.dispatchEvent(new Event('ended'));
  });
  const fault = await status(page);
  assert.equal(fault.state, 'fault');
  assert.match(fault.text, /^The microphone stopped \(.*unplugged, or taken by the system or another app\): plug it in again if need be, then Restart microphone\.$/);
  assert.equal(fault.action, 'Restart microphone');
  assert.equal(await page.evaluate(() => window.avhmmApp.mode), 'idle');

  await page.click('#fault-action');
  await until(page, () => window.avhmmApp.mode === 'mic' && window.avhmmApp.frames.length >= 20);
  const after = await status(page);
  assert.equal(after.state, 'ready');
  assert.match(after.text, /listening: speak, then Stop\.$/);
  assert.equal(after.action, null);
  const { frames, rate } = await page.evaluate(() => ({ frames: window.avhmmApp.frames.map((f) => ({ index: f.index, time: f.time })),
    rate: window.avhmmApp.sessionModel.info.frameRateHz }));
  assertContinuous(frames, rate, 0, 'the restarted microphone');
  assert.deepEqual(page.errors, []);
  await page.close();
});

test('the AudioContext is suspended: the status says so, the next click resumes it, no frame lost or repeated', async () => {
  const page = await openPage(browser, FILE_URL());
  await pageReady(page);
  // What a background tab or a call does, at frame 20 of the file's 250.
  const at = await atFrame(page, 20, () => window.avhmmApp.context.suspend());
  assert.equal(at.ended, false);
  await until(page, () => window.avhmmApp.fault?.id === 'suspended');
  const fault = await status(page);
  assert.equal(fault.state, 'fault');
  assert.equal(fault.text, 'The browser paused the audio (the tab went to the background, or a call took the sound): click or press a key on the page to resume.');
  assert.equal(await page.evaluate(() => window.avhmmApp.context.state), 'suspended', 'nothing resumed it before the click');

  await page.click('h1');  // a click anywhere
  await until(page, () => window.avhmmApp.context.state === 'running' && window.avhmmApp.fault === null);
  assert.equal((await status(page)).state, 'ready');
  await assertWholeFile(page, 'the file paused and resumed');
  assert.deepEqual(page.errors, []);
  await page.close();
});

for (const [what, file, respond, expected] of [
  ['the blob download fails', 'default.bin', (route) => route.abort('failed'),
    /^Loading the model failed: model \/models\/default\.bin: cannot fetch the blob: .+\. Retry downloads it again \(or Load model… takes a NAME\.json and NAME\.bin pair\)\.$/],
  ['the blob is cut short', 'default.bin', (route) => route.fulfill({ status: 200, contentType: 'application/octet-stream', body: half('models/default.bin') }),
    /^Loading the model failed: model \/models\/default\.bin: blob is \d+ bytes, blob\.byte_length says \d+ \(truncated or wrong blob file\?\)\. Retry/],
  ['the document is cut short', 'default.json', (route) => route.fulfill({ status: 200, contentType: 'application/json', body: half('models/default.json') }),
    /^Loading the model failed: model \/models\/default\.json: .+\. Retry/],
]) {
  test(`a model download fails (${what}): the status names ${file}, Retry loads it and the file plays`, async () => {
    let failures = 0;
    const page = await openPage(browser, FILE_URL(), {
      beforeGoto: (p) => p.route(`**/models/${file}`, (route) => { failures++; return respond(route); }),
    });
    await page.waitForSelector('body[data-app="error"]', WAIT);
    assert.equal(failures, 1);
    const fault = await status(page);
    assert.equal(fault.state, 'fault');
    assert.match(fault.text, expected);
    assert.equal(fault.action, 'Retry');
    assert.match(await page.textContent('#message'), new RegExp(`^The model failed to load: model /models/${file.replace('.', '\\.')}: `));

    await page.unroute(`**/models/${file}`);
    await page.click('#fault-action');
    await page.waitForSelector('body[data-app="ready"]', WAIT);
    assert.equal(await page.evaluate(() => window.avhmmApp.model.url), '/models/default.json');
    assert.equal(await page.isVisible('#message'), false, 'the message went with the fault');
    await until(page, () => window.avhmmApp.mode === 'file');  // the page's ?input, started after the retry
    await assertWholeFile(page, 'the file after the retry');
    assert.equal((await status(page)).action, null);
    // The browser logs the failed request itself; nothing else may.
    assert.deepEqual(page.errors.filter((e) => !/Failed to load resource/.test(e)), []);
    await page.close();
  });
}

function half(file) {
  const bytes = readFileSync(path.join(root, file));
  return bytes.subarray(0, Math.floor(bytes.length / 2));
}

test('the engine worker dies (it throws; it is terminated): restarted with the same model, the file replayed whole', async () => {
  const page = await openPage(browser, FILE_URL());
  await pageReady(page);
  const kills = [
    ['its code throws', () => window.avhmmApp.session.worker.postMessage({ type: 'start', model: null, sampleRate: 0, ring: null })],
    ['it is terminated with an error', () => {
      const worker = window.avhmmApp.session.worker;
      worker.terminate();
      worker.dispatchEvent(new ErrorEvent('error', { message: 'Uncaught RuntimeError: unreachable' }));
    }],
  ];
  const model = await page.evaluate(() => window.avhmmApp.model.url);
  for (const [how, kill] of kills) {
    await until(page, () => window.avhmmApp.mode === 'file');
    const session = await page.evaluateHandle(() => window.avhmmApp.session);
    const at = await atFrame(page, 20, kill);
    assert.equal(at.ended, false, how);
    await until(page, (old) => window.avhmmApp.fault?.id === 'engine' && window.avhmmApp.session && window.avhmmApp.session !== old && window.avhmmApp.mode === 'file', session);
    const notice = await status(page);
    assert.equal(notice.state, 'notice', how);
    assert.match(notice.text, /^The engine stopped \(.+\) and was restarted with the same model “default”, the file from its start\. Model “default”/, how);
    assert.equal(await page.evaluate(() => window.avhmmApp.sessionModel.url), model, `${how}: the same model`);
  }
  assert.match((await status(page)).text, /Uncaught RuntimeError: unreachable/);
  await assertWholeFile(page, 'the file after two restarts');
  assert.deepEqual(page.errors, []);
  await page.close();
});

test('the face\'s WebGL context is lost: the 2-D mouth stands in, the 3-D face is back on restore, frames continue', async () => {
  const page = await openPage(browser, FILE_URL());
  await pageReady(page);
  assert.ok(await page.evaluate(() => Boolean(window.avhmmApp.face?.renderer)), 'the 3-D face runs');
  await atFrame(page, 10, () => {
    window.loseContext = window.avhmmApp.face.renderer.getContext().getExtension('WEBGL_lose_context');
    window.loseContext.loseContext();
  });
  await until(page, () => window.avhmmApp.fault?.id === 'webgl');
  const fault = await status(page);
  assert.equal(fault.state, 'fault');
  assert.match(fault.text, /^The browser took the 3-D face's graphics \(WebGL\) context away .*: the 2-D mouth stands in until it is back\./);
  assert.ok(await page.isVisible('#face-2d'));
  assert.equal(await page.isVisible('#face'), false);
  // The stand-in draws the mouth (its lip colour where the mouth is) as frames come.
  await until(page, () => {
    const c = document.getElementById('face-2d'), [r, g, b] = c.getContext('2d').getImageData(c.width / 2, Math.round(c.height * 0.62), 1, 1).data;
    return r === 0xc0 && g === 0x70 && b === 0x6a;
  });
  const framesLost = await page.evaluate(() => window.avhmmApp.frames.length);

  await page.evaluate(() => window.loseContext.restoreContext());
  await until(page, () => window.avhmmApp.fault === null);
  assert.ok(await page.isVisible('#face'));
  assert.equal(await page.$('#face-2d'), null);
  assert.ok(await page.evaluate(() => Boolean(window.avhmmApp.face.renderer)), 'the 3-D face drives again');
  // It renders again: most of the canvas is not the background (the face fills it).
  const share = await page.evaluate(() => {
    const face = window.avhmmApp.face, canvas = document.getElementById('face');
    face.renderNow();
    const c = new OffscreenCanvas(canvas.width, canvas.height), g = c.getContext('2d');
    g.drawImage(canvas, 0, 0);
    const d = g.getImageData(0, 0, c.width, c.height).data;
    let other = 0;
    for (let i = 0; i < d.length; i += 4) if (Math.abs(d[i] - 0x1d) + Math.abs(d[i + 1] - 0x23) + Math.abs(d[i + 2] - 0x2b) > 30) other++;
    return other / (d.length / 4);
  });
  assert.ok(share > 0.1, `only ${(100 * share).toFixed(1)} % of the restored canvas shows anything`);
  await until(page, (n) => window.avhmmApp.frames.length > n, framesLost);
  await assertWholeFile(page, 'the file through the lost context');
  assert.deepEqual(page.errors, []);
  await page.close();
});
