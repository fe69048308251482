// The FAP player page in headless Chromium: the face renders, open_jaw = +600 changes the
// mouth region clearly and nothing above it (pixel statistics on the two kept screenshots),
// and bad .fap input shows the core's message while the face keeps rendering.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';

import { launchBrowser, openPage, serveForTest, artifactPath } from '../support/browser.mjs';
import { ensureCanonicalFaceMesh } from '../../tools/face/extract_face_mesh.mjs';

let browser;
let site;
let page;

before(async () => {
  ensureCanonicalFaceMesh();
  site = await serveForTest();
  browser = await launchBrowser();
  page = await openPage(browser, `${site.url}player.html`, { viewport: { width: 1280, height: 800 } });
  await page.waitForSelector('body[data-player]', { timeout: 300000 });
});

after(async () => {
  await browser?.close();
  await site?.close();
});

/** Sets FAPs, renders, screenshots the canvas into test-artifacts/NAME; returns the PNG. */
async function shoot(faps, name) {
  await page.evaluate((f) => { window.avhmmPlayer.setFaps(f); window.avhmmPlayer.face.renderNow(); }, faps);
  return page.locator('#face').screenshot({ path: artifactPath(name) });
}

/** Decodes two PNGs in the page and returns per-region change statistics (max channel |Δ| > 24). */
async function compare(a, b, regions) {
  return page.evaluate(async ({ a, b, regions }) => {
    const pixels = async (base64) => {
      const bitmap = await createImageBitmap(await (await fetch(`data:image/png;base64,${base64}`)).blob());
      const canvas = new OffscreenCanvas(bitmap.width, bitmap.height);
      const context = canvas.getContext('2d');
      context.drawImage(bitmap, 0, 0);
      return context.getImageData(0, 0, bitmap.width, bitmap.height);
    };
    const [pa, pb] = [await pixels(a), await pixels(b)];
    const stats = {};
    for (const [name, inside] of Object.entries(regions)) stats[name] = { pixels: 0, changed: 0, sumDiff: 0 };
    for (let y = 0; y < pa.height; y++) {
      for (let x = 0; x < pa.width; x++) {
        const i = 4 * (y * pa.width + x);
        const d = Math.max(Math.abs(pa.data[i] - pb.data[i]), Math.abs(pa.data[i + 1] - pb.data[i + 1]), Math.abs(pa.data[i + 2] - pb.data[i + 2]));
        for (const [name, r] of Object.entries(regions)) {
          const inBox = x >= r.x0 && x < r.x1 && y >= r.y0 && y < r.y1;
          if (inBox !== !r.outside) continue;
          const s = stats[name];
          s.pixels++; s.sumDiff += d; if (d > 24) s.changed++;
        }
      }
    }
    for (const s of Object.values(stats)) { s.fraction = s.changed / s.pixels; s.meanDiff = s.sumDiff / s.pixels; }
    return stats;
  }, { a: a.toString('base64'), b: b.toString('base64'), regions });
}

test('the player shows the face, ready, without console errors', async () => {
  assert.match(await page.textContent('#message'), /Face ready: MW0 4\.\d+ cm, MNS0 2\.\d+ cm/);
  const size = await page.evaluate(() => [document.getElementById('face').width, document.getElementById('face').height]);
  assert.deepEqual(size, [640, 480]);
  assert.deepEqual(page.errors, []);
});

test('open_jaw = +600 changes the mouth region clearly and leaves the upper face unchanged', async () => {
  const closed = await shoot({}, 'face-open_jaw-0.png');
  const points = await page.evaluate(() => Object.fromEntries(['9.15', '8.3', '8.4', '2.1'].map((n) => [n, window.avhmmPlayer.face.featurePointOnScreen(n)])));
  const open = await shoot({ 3: 600 }, 'face-open_jaw-600.png');
  const chinOpen = await page.evaluate(() => window.avhmmPlayer.face.featurePointOnScreen('2.1'));
  const mouthWidth = points['8.3'].x - points['8.4'].x;
  // The mouth region: from the nose base down to below the lowered chin, across the lower face.
  const mouth = { x0: points['8.4'].x - 0.9 * mouthWidth, x1: points['8.3'].x + 0.9 * mouthWidth, y0: points['9.15'].y, y1: chinOpen.y + 0.3 * mouthWidth };
  const stats = await compare(closed, open, {
    mouth,
    outside: { ...mouth, outside: true },
    upperFace: { x0: 0, x1: 640, y0: 0, y1: points['9.15'].y - 4 },
  });
  console.log(JSON.stringify({ points, chinOpen, stats }));
  assert.ok(chinOpen.y - points['2.1'].y > 10, 'the chin moved down on screen');
  assert.ok(stats.mouth.fraction > 0.10, `only ${(100 * stats.mouth.fraction).toFixed(1)} % of the mouth region changed`);
  assert.ok(stats.mouth.meanDiff > 8, `mean change in the mouth region ${stats.mouth.meanDiff.toFixed(1)}`);
  assert.ok(stats.outside.fraction < 0.005, `${(100 * stats.outside.fraction).toFixed(2)} % of the pixels outside the mouth region changed`);
  assert.equal(stats.upperFace.changed, 0, 'pixels above the nose base changed');
  assert.deepEqual(page.errors, []);
});

test('a bad .fap file shows the core message on the page and the face keeps rendering', async () => {
  await shoot({ 3: 300 }, 'face-before-bad-fap.png');
  const mask = (ids, n = 68) => Array.from({ length: n }, (_, i) => (ids.includes(i + 1) ? 1 : 0)).join(' ');
  const cases = [
    [`2.1 bad 25 1\n${mask([3], 67)}\n0 100\n`, /bad\.fap:2: mask of frame 0 has 67 flags, expected 68/],
    [`2.1 bad 25 1\n${mask([3])}\n0 inf\n`, /bad\.fap:3: "inf" is not a finite number \(FAP 3 open_jaw/],
    ['not a fap file', /expected the header/],
  ];
  for (const [text, expected] of cases) {
    const ok = await page.evaluate((t) => window.avhmmPlayer.loadFapText(t, 'bad.fap'), text);
    assert.equal(ok, false);
    assert.equal(await page.getAttribute('#message', 'data-state'), 'error');
    assert.match(await page.textContent('#message'), expected);
  }
  // The face still shows its last good frame: the same picture as before the bad files.
  const after = await shoot({ 3: 300 }, 'face-after-bad-fap.png');
  const before = await shoot({ 3: 300 }, 'face-before-bad-fap.png');
  const stats = await compare(before, after, { all: { x0: 0, x1: 640, y0: 0, y1: 480 } });
  assert.equal(stats.all.changed, 0);
  assert.ok(await page.evaluate(() => window.avhmmPlayer.face.renderer !== null));
  assert.deepEqual(page.errors, []);
});

test('a good .fap stream loads and plays to its last frame', async () => {
  const mask = (ids) => Array.from({ length: 68 }, (_, i) => (ids.includes(i + 1) ? 1 : 0)).join(' ');
  const frames = Array.from({ length: 5 }, (_, t) => `${mask([3, 53])}\n${t} ${t * 100} ${t * 10}`).join('\n');
  assert.equal(await page.evaluate((t) => window.avhmmPlayer.loadFapText(t, 'good.fap'), `2.1 good 25 5\n${frames}\n`), true);
  assert.match(await page.textContent('#message'), /good\.fap: 5 frames at 25 fps/);
  await page.click('#play');
  await page.waitForFunction(() => document.getElementById('frame-info').textContent.startsWith('frame 4 '), null, { timeout: 300000 });
  assert.equal(await page.inputValue('input[data-fap="3"]'), '400');
  assert.deepEqual(page.errors, []);
});
