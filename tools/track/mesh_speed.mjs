#!/usr/bin/env node
// How fast the MediaPipe face mesh tracks in headless Chromium (SwiftShader, as the browser
// tests run it), per configuration: the frames of a few videos (ffmpeg, RGBA) are loaded
// into the page once as ImageData, then tracked in order by each configuration, and the
// milliseconds of mesh.send per frame printed (median and mean after the first 5 frames; the
// first, which also starts the graph and runs the face detector, apart), with the cost of
// drawing the frame on a canvas and the wall-clock frames per second of the whole loop.
// For the training panel's tracker (web/train/track_worker.js; figures in docs/web.md).
//
//   node tools/track/mesh_speed.mjs [--frames N] [--config NAME ...] VIDEO...
//
// NAME = WHERE[-refine][-imagedata]. WHERE: cpu (the page's main thread, CPU inference), gpu
// (main thread, WebGL inference), half (main thread, the frame downscaled 2× first), worker
// (a Worker, fed ImageBitmaps), worker2 (two Workers in parallel, frames alternating).
// -refine: refineLandmarks (the lips and eyes refined, as the panel runs it); -imagedata: the
// mesh fed the ImageData itself instead of a canvas or bitmap. LIPS=1 also prints each
// frame's inner-lip opening (v14.y − v13.y, normalised) per configuration, to compare them.
import { spawn } from 'node:child_process';
import { existsSync, readFileSync } from 'node:fs';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

const root = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '../..');
const meshDir = path.join(root, 'node_modules/@mediapipe/face_mesh');
const ORIGIN = 'http://avhmm-mesh.invalid';

const args = process.argv.slice(2);
let frames = 150;
const configs = [], videos = [];
for (let i = 0; i < args.length; ++i) {
  if (args[i] === '--frames') frames = Number(args[++i]);
  else if (args[i] === '--config') configs.push(args[++i]);
  else videos.push(args[i]);
}
if (!videos.length) { process.stderr.write('usage: mesh_speed.mjs [--frames N] [--config NAME ...] VIDEO...\n'); process.exit(2); }
if (!configs.length) configs.push('cpu-refine', 'cpu', 'gpu-refine', 'half-refine', 'worker-refine', 'worker2-refine');

function decode(video) {
  return new Promise((resolve, reject) => {
    const child = spawn('ffmpeg', ['-nostdin', '-v', 'error', '-i', video, '-f', 'rawvideo', '-pix_fmt', 'rgba', '-'], { stdio: ['ignore', 'pipe', 'inherit'] });
    const out = [];
    child.stdout.on('data', (d) => out.push(d));
    child.on('close', (s) => (s ? reject(new Error(`${video}: ffmpeg ${s}`)) : resolve(Buffer.concat(out))));
  });
}

const { chromium } = await import('playwright-core');
const browser = await chromium.launch({
  executablePath: process.env.AVHMM_CHROMIUM || '/usr/bin/chromium', headless: true,
  args: ['--no-sandbox', '--use-angle=swiftshader', '--enable-unsafe-swiftshader'],
});
const page = await browser.newPage();
const workerSource = `
importScripts('/mesh/face_mesh.js');
let mesh, resolveResult;
self.onmessage = async ({ data }) => {
  if (data.options) {
    mesh = new FaceMesh({ locateFile: (f) => '/mesh/' + f });
    mesh.setOptions(data.options);
    mesh.onResults((r) => { const f = resolveResult; resolveResult = null; f?.(r); });
    await mesh.initialize();
    // This build's worker path leaves the solution's WebGL context unset (its page path sets it).
    const solution = mesh.g;
    if (solution && !solution.J && solution.l) solution.J = solution.l.getContext('webgl2') || solution.l.getContext('webgl');
    self.postMessage({ ready: true });
    return;
  }
  const t0 = performance.now();
  const result = new Promise((resolve) => { resolveResult = resolve; });
  await mesh.send({ image: data.bitmap });
  const r = await result;
  data.bitmap.close?.();
  self.postMessage({ i: data.i, ms: performance.now() - t0, face: !!r.multiFaceLandmarks?.[0], lip: r.multiFaceLandmarks?.[0] ? r.multiFaceLandmarks[0][14].y - r.multiFaceLandmarks[0][13].y : NaN });
};`;
await page.route('**/*', async (route) => {
  const url = new URL(route.request().url());
  if (url.origin !== ORIGIN) return route.abort();
  if (url.pathname === '/') return route.fulfill({ contentType: 'text/html', body: '<!doctype html><canvas id="c"></canvas>' });
  if (url.pathname === '/worker.js') return route.fulfill({ contentType: 'text/javascript', body: workerSource });
  const file = path.join(meshDir, path.basename(url.pathname));
  if (!existsSync(file)) return route.fulfill({ status: 404, body: '' });
  const type = file.endsWith('.js') ? 'text/javascript' : file.endsWith('.wasm') ? 'application/wasm' : 'application/octet-stream';
  return route.fulfill({ contentType: type, body: readFileSync(file) });
});
page.on('pageerror', (e) => process.stderr.write(`pageerror: ${e}\n`));
if (process.env.DEBUG) page.on('console', (m) => process.stderr.write(`console: ${m.text()}\n`));
await page.goto(`${ORIGIN}/`);
await page.addScriptTag({ url: `${ORIGIN}/mesh/face_mesh.js` });
await page.evaluate(() => { window.frames_ = []; });

let loaded = 0;
for (const video of videos) {
  const probe = await new Promise((resolve) => {
    const c = spawn('ffprobe', ['-v', 'error', '-select_streams', 'v:0', '-show_entries', 'stream=width,height', '-of', 'csv=p=0', video]);
    let s = ''; c.stdout.on('data', (d) => { s += d; }); c.on('close', () => resolve(s.trim().split(',').map(Number)));
  });
  const [w, h] = probe;
  const rgba = await decode(video);
  for (let off = 0; off + w * h * 4 <= rgba.length && loaded < frames; off += w * h * 4, ++loaded) {
    await page.evaluate(([b, w, h]) => {
      const bytes = Uint8ClampedArray.from(atob(b), (c) => c.charCodeAt(0));
      window.frames_.push(new ImageData(bytes, w, h));
    }, [rgba.subarray(off, off + w * h * 4).toString('base64'), w, h]);
  }
  if (loaded >= frames) break;
}
process.stderr.write(`${loaded} frames loaded\n`);

const summary = (ms) => {
  const s = ms.slice(5).sort((a, b) => a - b);
  return { median: s[Math.floor(s.length / 2)], mean: s.reduce((a, b) => a + b, 0) / s.length, first: ms[0] };
};

for (const config of configs) {
  const refine = config.includes('refine');
  const gpu = config.startsWith('gpu');
  const options = { maxNumFaces: 1, refineLandmarks: refine, useCpuInference: !gpu };
  let result;
  await page.evaluate((on) => { window.imageData = on; }, config.includes('imagedata'));
  if (config.startsWith('worker')) {
    const count = config.startsWith('worker2') ? 2 : 1;
    result = await page.evaluate(async ({ options, count }) => {
      const workers = [];
      for (let k = 0; k < count; k++) {
        const w = new Worker('/worker.js');
        await new Promise((resolve, reject) => {
          w.onmessage = resolve;
          w.onerror = (e) => reject(new Error(`worker: ${e.message}`));
          w.postMessage({ options });
        });
        workers.push(w);
      }
      const ms = [], lips = [];
      const t0 = performance.now();
      // Each worker tracks its frames in order, one at a time; the workers run in parallel.
      await Promise.all(workers.map((w, k) => (async () => {
        for (let i = k; i < window.frames_.length; i += count) {
          const bitmap = window.imageData ? window.frames_[i] : await createImageBitmap(window.frames_[i]);
          const r = await new Promise((resolve) => { w.onmessage = ({ data }) => resolve(data); w.postMessage({ i, bitmap }, window.imageData ? [] : [bitmap]); });
          ms[i] = r.ms; lips[i] = r.lip;
        }
      })()));
      const wall = performance.now() - t0;
      workers.forEach((w) => w.terminate());
      return { ms, wall, lips, faces: lips.filter((x) => Number.isFinite(x)).length };
    }, { options, count });
  } else {
    const scale = config.startsWith('half') ? 0.5 : 1;
    result = await page.evaluate(async ({ options, scale }) => {
      const mesh = new window.FaceMesh({ locateFile: (f) => `/mesh/${f}` });
      mesh.setOptions(options);
      let resolveResult = null;
      mesh.onResults((r) => { const f = resolveResult; resolveResult = null; f?.(r); });
      await mesh.initialize();
      const source = document.createElement('canvas');
      const canvas = document.getElementById('c');
      const g = canvas.getContext('2d'), gs = source.getContext('2d');
      const ms = [], put = [], lips = [];
      const t0 = performance.now();
      for (const image of window.frames_) {
        const p0 = performance.now();
        source.width = image.width; source.height = image.height;
        gs.putImageData(image, 0, 0);
        canvas.width = Math.round(image.width * scale); canvas.height = Math.round(image.height * scale);
        g.drawImage(source, 0, 0, canvas.width, canvas.height);
        const s0 = performance.now();
        const result = new Promise((resolve) => { resolveResult = resolve; });
        await mesh.send({ image: window.imageData ? image : canvas });
        const r = await result;
        ms.push(performance.now() - s0); put.push(s0 - p0);
        const face = r.multiFaceLandmarks?.[0];
        lips.push(face ? face[14].y - face[13].y : NaN);
      }
      const wall = performance.now() - t0;
      await mesh.close();
      return { ms, put, wall, lips, faces: lips.filter((x) => Number.isFinite(x)).length };
    }, { options, scale });
  }
  const s = summary(result.ms);
  const put = result.put ? `, canvas ${summary(result.put).median.toFixed(1)} ms` : '';
  console.log(`${config}: send median ${s.median.toFixed(1)} ms, mean ${s.mean.toFixed(1)} ms, first ${s.first.toFixed(0)} ms${put}; ` +
    `wall ${(result.wall / result.ms.length).toFixed(1)} ms/frame (${(1000 * result.ms.length / result.wall).toFixed(1)} fps); ${result.faces}/${result.ms.length} faces`);
  if (process.env.LIPS) console.log(`lips ${config}: ${result.lips.map((x) => x.toFixed(4)).join(' ')}`);
}
await browser.close();
