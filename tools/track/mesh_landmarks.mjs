#!/usr/bin/env node
// MediaPipe face-mesh landmarks of every frame of a video, offline: ffmpeg decodes the
// frames (rgb24, every decoded frame kept: -fps_mode passthrough), headless Chromium runs
// @mediapipe/face_mesh (from node_modules, no network) on each in order, and one CSV per
// video is written:
//
//   # mesh_landmarks width=W height=H fps=R vertices=468 video=NAME
//   # (what the columns are)
//   frame,t_s,face,x0,y0,z0,...,x467,y467,z467
//
// x, y in pixels of the decoded frame (origin top-left, y down), z in the same pixel scale
// (MediaPipe's z is relative to the face's centre, scaled like x); face = 1 when a face was
// found, 0 otherwise (the coordinates are then nan). t_s is the frame's presentation time
// from the first frame's (the decoder's best-effort timestamp, s); fps is the stream's
// average rate (ffprobe's avg_frame_rate). A constant-rate video has t_s = f / fps; in a
// variable-rate one (phones, browser recordings, dropped frames) they wander, and `avhmm
// corpus import video` resamples the frames onto a constant grid itself
// (tools/avhmm/corpus/import_video_mesh.h).
//
//   node tools/track/mesh_landmarks.mjs [--refine] [--frame-rate R] VIDEO -o OUT.csv [VIDEO -o OUT.csv ...]
//
// --refine: the mesh's attention model for lips and eyes (refineLandmarks); --frame-rate R: frames resampled to a
// constant R fps by ffmpeg's fps filter first (frame k is the one shown at k / R s; t_s = k / R).
// The mesh follows the face from frame to frame (this build has no static-image mode) and
// starts afresh at each video.
//
// Exit status: 0 ok; 2 bad arguments; 3 ffmpeg missing or the video does not decode; 4 no
// Chromium / playwright-core / face mesh. Messages go to stderr, one line, naming the file.
// Progress on stderr: "VIDEO: N frames, K without a face" per video.
import { spawn } from 'node:child_process';
import { existsSync, readFileSync, renameSync, writeFileSync } from 'node:fs';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

const root = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '../..');
const meshDir = path.join(root, 'node_modules/@mediapipe/face_mesh');
const chromiumPath = process.env.AVHMM_CHROMIUM || '/usr/bin/chromium';
const VERTICES = 468;
const ORIGIN = 'http://avhmm-mesh.invalid';

class Failure extends Error {
  constructor(message, code) { super(message); this.code = code; }
}

function parseArgs(argv) {
  const jobs = [];
  const options = { refine: false, frameRate: 0 };
  let video = null;
  for (let i = 0; i < argv.length; ++i) {
    const a = argv[i];
    if (a === '--refine') options.refine = true;
    else if (a === '--frame-rate') {
      options.frameRate = Number(argv[++i]);
      if (!(options.frameRate > 0)) throw new Failure(`--frame-rate ${argv[i]}: expected a rate in fps > 0`, 2);
    }
    else if (a === '-o' || a === '--output') {
      if (video === null || i + 1 >= argv.length) throw new Failure(`${a}: expected VIDEO -o OUT.csv`, 2);
      jobs.push({ video, out: argv[++i] });
      video = null;
    } else if (a.startsWith('-')) throw new Failure(`unknown option ${a}`, 2);
    else {
      if (video !== null) throw new Failure(`${video}: no -o OUT.csv after it`, 2);
      video = a;
    }
  }
  if (video !== null) throw new Failure(`${video}: no -o OUT.csv after it`, 2);
  if (jobs.length === 0) throw new Failure('usage: mesh_landmarks.mjs [--refine] [--frame-rate R] VIDEO -o OUT.csv ...', 2);
  return { jobs, options };
}

function run(cmd, args) {
  return new Promise((resolve, reject) => {
    const child = spawn(cmd, args, { stdio: ['ignore', 'pipe', 'pipe'] });
    const out = [], err = [];
    child.stdout.on('data', (d) => out.push(d));
    child.stderr.on('data', (d) => err.push(d));
    child.on('error', (e) => reject(e.code === 'ENOENT'
      ? new Failure(`${cmd} is not installed (Debian: apt-get install ffmpeg)`, 3) : e));
    child.on('close', (status) => resolve({ status, stdout: Buffer.concat(out), stderr: Buffer.concat(err).toString() }));
  });
}

// Size, average frame rate and frame times of the first video stream (`frameRate` > 0: the
// rate it is resampled to, frame k at k / frameRate).
async function probe(video, frameRate) {
  if (!existsSync(video)) throw new Failure(`${video}: no such file`, 3);
  const r = await run('ffprobe', ['-v', 'error', '-select_streams', 'v:0', '-show_entries',
    'stream=width,height,avg_frame_rate,r_frame_rate', '-of', 'json', video]);
  const stream = r.status === 0 ? JSON.parse(r.stdout.toString()).streams?.[0] : null;
  if (!stream || !stream.width) {
    throw new Failure(`${video}: not a video ffmpeg can decode${r.stderr ? ': ' + r.stderr.trim().split('\n')[0] : ' (no video stream)'}`, 3);
  }
  if (frameRate > 0) return { width: stream.width, height: stream.height, fps: frameRate, resample: true, times: null };
  const rate = (s) => { const [n, d] = String(s).split('/').map(Number); return d ? n / d : n; };
  // The decoder's own frame times, in output order (what -fps_mode passthrough hands on).
  const frames = await run('ffprobe', ['-v', 'error', '-select_streams', 'v:0', '-show_entries',
    'frame=best_effort_timestamp_time', '-of', 'csv=p=0', video]);
  const times = frames.stdout.toString().split('\n').map((line) => line.split(',')[0].trim()).filter((t) => t !== '')
    .map(Number);
  if (frames.status !== 0 || !times.length || !times.every(Number.isFinite)) {
    throw new Failure(`${video}: ffprobe could not read its frame times${frames.stderr ? ': ' + frames.stderr.trim().split('\n').pop() : ''}`, 3);
  }
  const average = rate(stream.avg_frame_rate) > 0 ? rate(stream.avg_frame_rate)
    : (times.length > 1 ? (times.length - 1) / (times[times.length - 1] - times[0]) : rate(stream.r_frame_rate));
  return { width: stream.width, height: stream.height, fps: average, resample: false, times };
}

// Every decoded frame as rgb24, in order (no frames dropped or repeated).
async function* frames(video, width, height, resampleFps = 0) {
  const filter = resampleFps > 0 ? ['-vf', `fps=${resampleFps}`] : [];
  const child = spawn('ffmpeg', ['-nostdin', '-v', 'error', '-i', video, '-map', '0:v:0', ...filter, '-fps_mode', 'passthrough',
    '-f', 'rawvideo', '-pix_fmt', 'rgb24', '-'], { stdio: ['ignore', 'pipe', 'pipe'] });
  let stderr = '';
  child.stderr.on('data', (d) => { stderr += d; });
  const closed = new Promise((resolve) => child.on('close', resolve));
  const size = width * height * 3;
  let pending = Buffer.alloc(0);
  for await (const chunk of child.stdout) {
    pending = pending.length ? Buffer.concat([pending, chunk]) : chunk;
    while (pending.length >= size) {
      yield pending.subarray(0, size);
      pending = pending.subarray(size);
    }
  }
  const status = await closed;
  if (status !== 0) throw new Failure(`${video}: ffmpeg could not decode it: ${stderr.trim().split('\n').pop()}`, 3);
}

async function openTracker(options) {
  let chromium;
  try {
    ({ chromium } = await import('playwright-core'));
  } catch {
    throw new Failure('playwright-core is not installed (run npm ci in the checkout)', 4);
  }
  if (!existsSync(chromiumPath)) throw new Failure(`no Chromium at ${chromiumPath} (Debian: apt-get install chromium; or set AVHMM_CHROMIUM)`, 4);
  if (!existsSync(path.join(meshDir, 'face_mesh.js'))) throw new Failure(`${meshDir} is missing (run npm ci)`, 4);
  const browser = await chromium.launch({
    executablePath: chromiumPath, headless: true,
    args: ['--no-sandbox', '--disable-background-networking', '--disable-component-update', '--no-first-run',
      '--disable-sync', '--use-angle=swiftshader', '--enable-unsafe-swiftshader'],
  });
  const page = await browser.newPage();
  // The page and the mesh's files come from disk; nothing else is reachable.
  await page.route('**/*', async (route) => {
    const url = new URL(route.request().url());
    if (url.origin !== ORIGIN) return route.abort();
    if (url.pathname === '/') return route.fulfill({ contentType: 'text/html', body: '<!doctype html><canvas id="c"></canvas>' });
    const file = path.join(meshDir, path.basename(url.pathname));
    if (!url.pathname.startsWith('/mesh/') || !existsSync(file)) return route.fulfill({ status: 404, body: '' });
    const type = file.endsWith('.js') ? 'text/javascript' : file.endsWith('.wasm') ? 'application/wasm' : 'application/octet-stream';
    return route.fulfill({ contentType: type, body: readFileSync(file) });
  });
  const errors = [];
  page.on('pageerror', (e) => errors.push(String(e)));
  if (process.env.AVHMM_MESH_DEBUG) page.on('console', (m) => process.stderr.write(`console: ${m.text()}\n`));
  await page.goto(`${ORIGIN}/`);
  await page.addScriptTag({ url: `${ORIGIN}/mesh/face_mesh.js` });
  await page.evaluate(async ({ refine }) => {
    const mesh = new window.FaceMesh({ locateFile: (f) => `/mesh/${f}` });
    // The package's defaults otherwise (detection and tracking confidence 0.5): setting
    // minDetectionConfidence breaks the detector's options in this build (RET_CHECK
    // has_num_classes). Inference on the CPU (XNNPACK): no GPU is needed and SwiftShader
    // would be slower.
    mesh.setOptions({ maxNumFaces: 1, refineLandmarks: refine, useCpuInference: true });
    let resolveResult = null;
    mesh.onResults((r) => { const f = resolveResult; resolveResult = null; f?.(r); });
    const canvas = document.getElementById('c');
    const context = canvas.getContext('2d');
    // One frame (rgb24, base64) in, its 468 landmarks (x, y, z normalised) or null out.
    window.trackFrame = async (base64, width, height) => {
      const rgb = Uint8Array.from(atob(base64), (c) => c.charCodeAt(0));
      if (canvas.width !== width || canvas.height !== height) { canvas.width = width; canvas.height = height; }
      const image = context.createImageData(width, height);
      for (let i = 0, j = 0; i < rgb.length; i += 3, j += 4) {
        image.data[j] = rgb[i]; image.data[j + 1] = rgb[i + 1]; image.data[j + 2] = rgb[i + 2]; image.data[j + 3] = 255;
      }
      context.putImageData(image, 0, 0);
      const result = new Promise((resolve) => { resolveResult = resolve; });
      await mesh.send({ image: canvas });
      const r = await result;
      const face = r.multiFaceLandmarks?.[0];
      if (!face) return null;
      const out = new Float64Array(face.length * 3);
      face.forEach((p, k) => { out[3 * k] = p.x; out[3 * k + 1] = p.y; out[3 * k + 2] = p.z; });
      return Array.from(out);
    };
    await mesh.initialize();
    window.resetTracker = () => mesh.reset();
  }, options).catch((e) => { throw new Failure(`the face mesh did not start in Chromium: ${e.message.split('\n')[0]} ${errors.join(' ')}`, 4); });
  return { page, close: () => browser.close() };
}

function formatNumber(v) { return Number.isFinite(v) ? v.toFixed(3) : 'nan'; }

async function trackVideo(tracker, { video, out, probe: { width, height, fps, resample, times } }) {
  await tracker.page.evaluate(() => window.resetTracker());
  const header = ['frame', 't_s', 'face'];
  for (let k = 0; k < VERTICES; ++k) header.push(`x${k}`, `y${k}`, `z${k}`);
  const lines = [
    `# mesh_landmarks width=${width} height=${height} fps=${fps} vertices=${VERTICES} ` +
      `${resample ? 'resampled=fps_filter ' : ''}video=${path.basename(video)}`,
    `# MediaPipe face mesh (@mediapipe/face_mesh) per decoded frame; x, y, z in pixels, origin top-left, y down; ` +
      'face 0 = no face found (nan)',
    header.join(','),
  ];
  let frame = 0, missing = 0;
  for await (const rgb of frames(video, width, height, resample ? fps : 0)) {
    const points = await tracker.page.evaluate(([b, w, h]) => window.trackFrame(b, w, h),
      [Buffer.from(rgb).toString('base64'), width, height]);
    if (times && frame >= times.length) throw new Failure(`${video}: ffmpeg decoded more frames than ffprobe timed (${times.length})`, 3);
    const t = times ? times[frame] - times[0] : frame / fps;
    if (times && frame > 0 && !(times[frame] > times[frame - 1])) {
      throw new Failure(`${video}: frame ${frame} at ${times[frame]} s is not after frame ${frame - 1} (${times[frame - 1]} s)`, 3);
    }
    const found = points && points.length >= 3 * VERTICES;
    const row = [frame, Number(t.toFixed(6)), found ? 1 : 0];
    for (let k = 0; k < VERTICES; ++k) {
      if (found) row.push(formatNumber(points[3 * k] * width), formatNumber(points[3 * k + 1] * height),
        formatNumber(points[3 * k + 2] * width));
      else row.push('nan', 'nan', 'nan');
    }
    if (!found) ++missing;
    lines.push(row.join(','));
    ++frame;
  }
  if (frame === 0) throw new Failure(`${video}: ffmpeg decoded no frames`, 3);
  if (times && frame !== times.length) throw new Failure(`${video}: ffmpeg decoded ${frame} frames, ffprobe timed ${times.length}`, 3);
  const partial = `${out}.partial-${process.pid}`;
  writeFileSync(partial, lines.join('\n') + '\n');
  renameSync(partial, out);
  process.stderr.write(`${video}: ${frame} frames, ${missing} without a face\n`);
}

async function main() {
  const { jobs, options } = parseArgs(process.argv.slice(2));
  // Every video must decode before Chromium starts.
  for (const job of jobs) job.probe = await probe(job.video, options.frameRate);
  const tracker = await openTracker(options);
  try {
    for (const job of jobs) await trackVideo(tracker, job);
  } finally {
    await tracker.close();
  }
}

main().catch((e) => {
  process.stderr.write(`mesh_landmarks: ${e.message}\n`);
  process.exit(e instanceof Failure ? e.code : 1);
});
