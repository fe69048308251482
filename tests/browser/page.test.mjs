// The demo page in headless Chromium: it imports the wasm module and shows the core's result.
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';

import { launchBrowser, openPage, serveForTest, artifactPath } from '../support/browser.mjs';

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
  assert.deepEqual(page.errors, []);
  await page.close();
});
