// Headless Chromium for the browser tests: Debian's /usr/bin/chromium driven by
// playwright-core, with SwiftShader WebGL and optionally a fake microphone fed from a WAV.
import { chromium } from 'playwright-core';
import { mkdirSync } from 'node:fs';

import { defaultMounts, startServer } from '../../tools/serve.mjs';
import { artifactsDir } from './paths.mjs';

export const chromiumPath = process.env.AVHMM_CHROMIUM || '/usr/bin/chromium';

/**
 * Launches Chromium. `fakeAudio`: a WAV path played as the microphone; `grantMicrophone`
 * false leaves the permission prompt unanswered (denied in headless mode); `autoplay` false
 * applies desktop Chromium's autoplay policy (an AudioContext made before any click starts
 * suspended; headless Chromium would otherwise let it run);
 * `extraArgs`: more Chromium switches (benchmarks).
 */
export async function launchBrowser({ fakeAudio, grantMicrophone = true, autoplay = true, extraArgs = [] } = {}) {
  const args = [
    '--no-sandbox', '--disable-background-networking', '--disable-component-update', '--no-first-run',
    '--disable-sync', '--disable-quic', '--use-angle=swiftshader', '--enable-unsafe-swiftshader',
  ];
  args.push(`--autoplay-policy=${autoplay ? 'no-user-gesture-required' : 'document-user-activation-required'}`);
  if (grantMicrophone) args.push('--use-fake-ui-for-media-stream');
  if (fakeAudio) args.push('--use-fake-device-for-media-stream', `--use-file-for-fake-audio-capture=${fakeAudio}`);
  return chromium.launch({ executablePath: chromiumPath, headless: true, args: [...args, ...extraArgs] });
}

/**
 * Serves the checkout on a free port for one test file; returns {url, close}. `mounts`:
 * extra [urlPrefix, folder] pairs served before the defaults (e.g. a test model folder).
 */
export async function serveForTest({ mounts = [] } = {}) {
  const { server, url } = await startServer({ port: 0, mounts: [...mounts, ...defaultMounts()] });
  return { url, close: () => new Promise((resolve) => server.close(resolve)) };
}

/**
 * Opens a page that records console errors and uncaught exceptions in `page.errors`.
 * `beforeGoto(page)`: called before navigating, e.g. to add init scripts and console listeners
 * that watch the page without page.evaluate (which runs as a user gesture: it unlocks autoplay).
 */
export async function openPage(browser, url, { viewport = { width: 640, height: 480 }, beforeGoto } = {}) {
  const page = await browser.newPage({ viewport });
  page.errors = [];
  page.on('console', (msg) => { if (msg.type() === 'error') page.errors.push(msg.text()); });
  page.on('pageerror', (error) => page.errors.push(String(error)));
  await beforeGoto?.(page);
  await page.goto(url);
  return page;
}

/** Folder for screenshots and other test artefacts (kept after the run). */
export function artifactPath(name) {
  mkdirSync(artifactsDir, { recursive: true });
  return `${artifactsDir}/${name}`;
}
