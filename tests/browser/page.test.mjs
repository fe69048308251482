// The demo page in headless Chromium: it imports the wasm module and shows the core's result.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';

import { copyFileSync, existsSync, mkdtempSync, readFileSync, rmSync } from 'node:fs';
import os from 'node:os';
import path from 'node:path';

import { launchBrowser, openPage, serveForTest, artifactPath } from '../support/browser.mjs';
import { importAvhmm, root } from '../support/paths.mjs';

let browser;
let site;
let broken;  // a model folder with one file of each pair missing

before(async () => {
  // only-json.json has no only-json.bin beside it; absent.json is missing, and so is its blob.
  broken = mkdtempSync(path.join(os.tmpdir(), 'avhmm-page-'));
  copyFileSync(path.join(root, 'models/default.json'), path.join(broken, 'only-json.json'));
  site = await serveForTest({ mounts: [['/broken-models/', broken]] });
  browser = await launchBrowser();
});

after(async () => {
  await browser?.close();
  await site?.close();
  if (broken) rmSync(broken, { recursive: true, force: true });
});

test('the page loads the engine and the models and says what to do next', async () => {
  const page = await openPage(browser, site.url);
  const status = page.locator('#status[data-state="ready"]');
  await status.waitFor({ timeout: 300000 });
  const text = await status.textContent();
  // What is loaded (the file model and the microphone's, with its latency from the model's info) and what to do.
  const avhmm = await (await importAvhmm()).loadAvhmm();
  const live = avhmm.engineModelInfo({ json: readFileSync(path.join(root, 'models/live.json'), 'utf8'), blob: new Uint8Array(readFileSync(path.join(root, 'models/live.bin'))) });
  assert.equal(text, `Model “default”, microphone “live” (${Math.round(live.latencyMs)} ms) loaded, driving the MPEG-4 face — ` +
    'press Start microphone and speak, or open or drop a WAV.');
  assert.match(await status.getAttribute('title'), /^avhmm \d+\.\d+\.\d+$/);
  await page.screenshot({ path: artifactPath('page-ready.png') });
  // Until the shipped default model exists, the page says so (and the browser logs the 404s).
  await page.waitForSelector('body[data-app]', { timeout: 300000 });
  if (!existsSync(path.join(root, 'models/default.json'))) {
    assert.match(await page.textContent('#message'), /The model failed to load: model \/models\/default\.json: HTTP 404/);
    page.errors = page.errors.filter((e) => !/status of 404/.test(e));
  }
  assert.deepEqual(page.errors, []);
  await page.close();
});

// The page fetches NAME.json and NAME.bin at once; the message must name the missing file
// whatever order the two 404s arrive in (the JSON first when both are missing).
for (const [name, missingFile] of [['absent', 'absent.json'], ['only-json', 'only-json.bin']]) {
  test(`a model whose ${missingFile.endsWith('.json') ? 'JSON' : 'blob'} is missing: the message names ${missingFile}`, async () => {
    for (let attempt = 0; attempt < 3; ++attempt) {  // one page load could pass by luck of the order
      const page = await openPage(browser, `${site.url}?model=/broken-models/${name}.json`);
      await page.waitForSelector('body[data-app="error"]', { timeout: 300000 });
      const message = await page.textContent('#message');
      assert.equal(message, `The model failed to load: model /broken-models/${missingFile}: HTTP 404 (not found)`);
      await page.close();
    }
  });
}
