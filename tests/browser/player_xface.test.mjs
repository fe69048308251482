// The FAP player page plays .fap files written by another tool (Xface's layout, values
// beyond the recommended ranges, FAP 1/2 entries): loaded by ?fap=URL and by the file
// input, the status shows the warnings, the face moves between frames (the chin's screen
// position at frames the page shows on request), and the face shows out-of-range values
// clamped to the range while the parsed stream keeps them as written.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { mkdtempSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import path from 'node:path';

import { launchBrowser, openPage, serveForTest } from '../support/browser.mjs';
import { xfaceLikeFap } from '../support/xface_fap.mjs';
import { ensureCanonicalFaceMesh } from '../../tools/face/extract_face_mesh.mjs';

const joy = xfaceLikeFap('joy');
const last = joy.expected.frames - 1;
let browser;
let site;
let page;

before(async () => {
  ensureCanonicalFaceMesh();
  const dir = mkdtempSync(path.join(tmpdir(), 'avhmm-xface-page-'));
  writeFileSync(path.join(dir, 'joy.fap'), joy.text);
  site = await serveForTest({ mounts: [['/test-fap/', dir]] });
  browser = await launchBrowser();
  page = await openPage(browser, `${site.url}player.html?fap=/test-fap/joy.fap`);
  await page.waitForSelector('body[data-player]', { timeout: 300000 });
});

after(async () => {
  await browser?.close();
  await site?.close();
});

/** Shows frame `index`, renders it, returns {faps the face shows, chin (FP 2.1) on screen}. */
async function frameOnScreen(index) {
  return page.evaluate((i) => {
    const player = window.avhmmPlayer;
    player.stop();
    player.showFrame(i);
    player.face.renderNow();
    return { faps: { ...player.face.faps }, chin: player.face.featurePointOnScreen('2.1') };
  }, index);
}

test('?fap=URL plays the file to its last frame and the status shows the warnings', async () => {
  assert.equal(await page.getAttribute('body', 'data-player'), 'ready', await page.textContent('#message'));
  // The page plays what ?fap= names; it ends on the last frame (whatever frames it skipped).
  await page.waitForFunction((n) => document.getElementById('frame-info').textContent.startsWith(`frame ${n} `), last, { timeout: 300000 });
  const status = await page.textContent('#message');
  assert.match(status, /joy\.fap: 12 frames at 10 fps \("joy"\); 3 warnings: values beyond the standard's range, shown clamped/);
  assert.equal(await page.getAttribute('#message', 'data-state'), 'ready');
  assert.equal(await page.getAttribute('#message', 'data-warnings'), '3');
  const items = await page.$$eval('#fap-warnings li', (lis) => lis.map((li) => li.textContent));
  const jawLine = joy.expected.warnings['3 open_jaw'].firstLine;
  assert.deepEqual(items, [
    `FAP 2 expression_intensity1: 1 value outside [0, 63], kept (first 70 at joy.fap:${joy.expected.warnings['2 expression_intensity1'].firstLine})`,
    `FAP 3 open_jaw: 4 values outside [0, 1080], kept (first -5 at joy.fap:${jawLine})`,
    `FAP 53 stretch_l_cornerlip_o: 1 value outside [-600, 600], kept (first 700 at joy.fap:${joy.expected.warnings['53 stretch_l_cornerlip_o'].firstLine})`,
  ]);
  // The last frame is on the face, and its viseme beside the frame number.
  const shown = await page.evaluate(() => ({ index: window.avhmmPlayer.frameIndex, jaw: window.avhmmPlayer.face.faps[3] }));
  assert.deepEqual(shown, { index: last, jaw: joy.expected.openJaw[last] });
  const v = joy.expected.visemeOfFrame(last);
  assert.match(await page.textContent('#frame-info'), new RegExp(`viseme ${v.select1}\\+${v.select2} blend ${v.blend}`));
  assert.deepEqual(page.errors, []);
});

test('the face moves between frames and shows out-of-range values clamped', async () => {
  const closed = await frameOnScreen(1);    // open_jaw 0
  const half = await frameOnScreen(6);      // open_jaw 750
  const beyond = await frameOnScreen(9);    // open_jaw 1400 (shown as 1080), stretch_l_cornerlip_o 700 (shown as 600)
  const below = await frameOnScreen(0);     // open_jaw -5 (shown as 0)
  assert.equal(closed.faps[3], 0);
  assert.equal(half.faps[3], 750);
  assert.equal(beyond.faps[3], 1080);
  assert.equal(beyond.faps[53], 600);
  assert.equal(below.faps[3], 0);
  assert.ok(half.chin.y - closed.chin.y > 5, `the chin dropped ${half.chin.y - closed.chin.y} px from frame 1 to 6`);
  assert.ok(beyond.chin.y > half.chin.y, 'the chin drops further at frame 9');
  // Frame 9 looks exactly like the face set to the range's ends.
  const atLimit = await page.evaluate(() => {
    window.avhmmPlayer.face.setFaps({ 3: 1080, 53: 600 });
    window.avhmmPlayer.face.renderNow();
    return window.avhmmPlayer.face.featurePointOnScreen('2.1');
  });
  assert.deepEqual(atLimit, beyond.chin);
  // The stream keeps the values as written.
  const stream = await page.evaluate(() => window.avhmmPlayer.stream.frames.map((f) => f.faps[3]));
  assert.deepEqual(stream, joy.expected.openJaw);
  assert.deepEqual(page.errors, []);
});

test('a file opened through the file input plays too; FAP 2 entries are shown', async () => {
  const anger = xfaceLikeFap('anger');
  await page.setInputFiles('#fap-file', { name: 'anger.fap', mimeType: 'text/plain', buffer: Buffer.from(anger.text) });
  await page.waitForFunction(() => document.getElementById('message').textContent.startsWith('anger.fap: '), null, { timeout: 300000 });
  assert.match(await page.textContent('#message'), /anger\.fap: 12 frames at 10 fps \("anger"\); 3 warnings/);
  const e = anger.expected.expression;
  await frameOnScreen(anger.expected.expressionFrame);
  assert.match(await page.textContent('#frame-info'), new RegExp(`^frame 4 \\(5/12\\).*expression ${e.select1}@${e.intensity1} ${e.select2}@${e.intensity2}`));
  await page.click('#play');
  await page.waitForFunction((n) => document.getElementById('frame-info').textContent.startsWith(`frame ${n} `), last, { timeout: 300000 });
  assert.equal(await page.evaluate(() => window.avhmmPlayer.face.faps[3]), anger.expected.openJaw[last]);
  assert.deepEqual(page.errors, []);
});
