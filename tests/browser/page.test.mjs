// The demo page in headless Chromium: it imports the wasm module and shows the core's result.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';

import { existsSync } from 'node:fs';
import path from 'node:path';

import { launchBrowser, openPage, serveForTest, artifactPath } from '../support/browser.mjs';
import { root } from '../support/paths.mjs';

let browser;
let site;

before(async () => {
  site = await serveForTest();
  browser = await launchBrowser();
});

after(async () => {
  await browser?.close();
  await site?.close();
});

test('the page loads the engine and shows its self-check', async () => {
  const page = await openPage(browser, site.url);
  const status = page.locator('#status[data-state="ready"]');
  await status.waitFor({ timeout: 20000 });
  const text = await status.textContent();
  assert.match(text, /avhmm \d+\.\d+\.\d+ ready/);
  assert.match(text, /ln 2 = 0\.693147/);
  await page.screenshot({ path: artifactPath('page-ready.png') });
  // Until the shipped default model exists, the page says so (and the browser logs the 404s).
  await page.waitForSelector('body[data-app]', { timeout: 30000 });
  if (!existsSync(path.join(root, 'models/default.json'))) {
    assert.match(await page.textContent('#message'), /The model failed to load: model \/models\/default\.json: HTTP 404/);
    page.errors = page.errors.filter((e) => !/status of 404/.test(e));
  }
  assert.deepEqual(page.errors, []);
  await page.close();
});
