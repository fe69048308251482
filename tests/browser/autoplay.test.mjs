// The page under desktop Chromium's autoplay policy (launchBrowser autoplay: false): an
// AudioContext made before any user gesture starts suspended, so ?input=file must say so on
// the page, and one click anywhere must resume the audio and start the frames; ?input=mic is
// unlocked by the capture itself.
// Needs no ../shared: the shipped default model and a synthetic vowel-like WAV.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { mkdtempSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import path from 'node:path';

import { launchBrowser, openPage, serveForTest } from '../support/browser.mjs';
import { wav16 } from '../support/test_model.mjs';

const NOTICE = /The browser has paused audio until you interact with the page: click anywhere to resume\./;
let work, wav, site;

before(async () => {
  work = mkdtempSync(path.join(tmpdir(), 'avhmm-autoplay-'));
  // 4 s at 16 kHz: a 120 Hz harmonic series, amplitude-modulated at 3 Hz like syllables.
  const rate = 16000, samples = new Float32Array(4 * rate);
  for (let i = 0; i < samples.length; i++) {
    const t = i / rate;
    let v = 0;
    for (let h = 1; h <= 20; h++) v += Math.sin(2 * Math.PI * 120 * h * t) / h;
    samples[i] = 0.15 * v * (0.55 + 0.45 * Math.sin(2 * Math.PI * 3 * t));
  }
  wav = path.join(work, 'vowels.wav');
  writeFileSync(wav, wav16(samples, rate));
  site = await serveForTest({ mounts: [['/test-audio/', work]] });
});

after(async () => {
  await site?.close();
  if (work) rmSync(work, { recursive: true, force: true });
});

/**
 * In the page, before its scripts: once the page is in `mode`, logs its state as
 * "avhmm-test {json}", then once more: in file mode 1 s later (audio must still be paused
 * then), in mic mode as soon as more than 5 frames have arrived (or after 30 s, so that a
 * page that never runs fails): a loaded machine makes the run slower, not different.
 * Playwright's page.evaluate (and the waits built on it) run as a user gesture, which would
 * unlock the audio: until the click, the test only listens.
 */
function reportWhenIn(mode) {
  const report = () => {
    const app = window.avhmmApp, box = document.getElementById('message');
    console.log(`avhmm-test ${JSON.stringify({ state: app.context?.state, frames: app.framesTotal, hidden: box.hidden,
      message: box.textContent, activated: navigator.userActivation.hasBeenActive })}`);
  };
  const poll = setInterval(() => {
    if (window.avhmmApp?.mode !== mode) return;
    clearInterval(poll);
    report();
    if (mode !== 'mic') {
      setTimeout(report, 1000);  // long enough for frames, were the audio running
      return;
    }
    const started = performance.now();
    const wait = setInterval(() => {
      if (window.avhmmApp.framesTotal <= 5 && performance.now() - started < 30000) return;
      clearInterval(wait);
      report();
    }, 50);
  }, 50);
}

/** Opens `query` on the page (default model) and returns it with the two reports of reportWhenIn. */
async function openAndWatch(browser, query, mode) {
  const reports = [];
  let reported, timer;
  const second = new Promise((resolve) => { reported = resolve; });
  const page = await openPage(browser, `${site.url}${query}`, {
    beforeGoto: async (p) => {
      p.on('console', (msg) => {
        if (!msg.text().startsWith('avhmm-test ')) return;
        reports.push(JSON.parse(msg.text().slice('avhmm-test '.length)));
        if (reports.length === 2) reported();
      });
      await p.addInitScript(reportWhenIn, mode);
    },
  });
  await Promise.race([second, new Promise((_, reject) => { timer = setTimeout(() => reject(new Error(`the page never reached mode ${mode}`)), 300000); })]);
  clearTimeout(timer);
  for (const r of reports) assert.equal(r.activated, false, 'the page had a user activation before the click');
  return { page, reports };
}

test('file mode starts suspended, says so, and plays after a click anywhere', async () => {
  const browser = await launchBrowser({ autoplay: false });
  try {
    const { page, reports } = await openAndWatch(browser, '?input=file&src=/test-audio/vowels.wav', 'file');
    for (const r of reports) {
      assert.equal(r.state, 'suspended', 'the AudioContext was not suspended');
      assert.equal(r.hidden, false, 'no message on the page while audio is paused');
      assert.match(r.message, NOTICE);
      assert.equal(r.frames, 0);
    }
    await page.mouse.click(5, 5);  // the page's corner, no control there
    await page.waitForFunction(() => window.avhmmApp.context.state === 'running' && window.avhmmApp.framesTotal >= 10, null, { timeout: 300000 });
    const after = await page.evaluate(() => ({ hidden: document.getElementById('message').hidden, frames: window.avhmmApp.framesTotal,
      startTime: window.avhmmApp.session.startTime }));
    assert.equal(after.hidden, true, 'the paused notice stayed after the audio resumed');
    // The first captured sample may be the context's frame 0 (it had not rendered before the
    // click): the session still knows when it started, so the face and latency can follow it.
    assert.ok(Number.isFinite(after.startTime) && after.startTime >= 0, `session.startTime ${after.startTime}`);
    console.log(`file: suspended with the notice for 1 s (0 frames); ${after.frames} frames after the click`);
    assert.deepEqual(page.errors, []);
  } finally {
    await browser.close();
  }
});

// Chromium lets a page that is capturing the microphone start audio without a gesture, and
// the page opens the microphone before its AudioContext: live mode needs no click, and must
// not show the paused notice.
test('microphone mode runs without a click under the autoplay policy (the capture unlocks audio), no notice', async () => {
  const browser = await launchBrowser({ fakeAudio: wav, autoplay: false });
  try {
    const { page, reports } = await openAndWatch(browser, '?input=mic', 'mic');
    const last = reports.at(-1);
    assert.equal(last.state, 'running');
    assert.equal(last.hidden, true, `a message while the microphone runs: ${last.message}`);
    assert.ok(last.frames > 5, `${last.frames} frames 30 s after the microphone started`);
    console.log(`mic: running without a click, ${last.frames} frames, no notice`);
    assert.deepEqual(page.errors, []);
  } finally {
    await browser.close();
  }
});
