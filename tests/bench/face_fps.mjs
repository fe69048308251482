#!/usr/bin/env node
// Benchmark (not a test): frames per second of the MPEG-4 face (web/face/) in headless
// Chromium with SwiftShader WebGL at 640×480, animating the jaw and lips every frame.
//   display:  an empty requestAnimationFrame loop — the rate the headless browser offers
//             (its 60 Hz begin-frame clock minus what the compositor drops)
//   paced:    the same loop animating the face — what the page gets, including the browser's
//             compositing of each frame; "holds the display rate" when it matches `display`
//   uncapped: back-to-back deform + render + a 1-pixel readPixels (which waits for the frame)
//   deform:   the CPU deformation + normals alone, ms per frame
// Each is measured twice: with the test tier's Chromium switches, and with
// --disable-gpu-compositing added (the browser composites in software instead of through
// SwiftShader's GL; WebGL itself is SwiftShader either way).
//
//   node tests/bench/face_fps.mjs [--seconds 5] [--frames 300]
import { cpus, loadavg } from 'node:os';

import { launchBrowser, openPage, serveForTest } from '../support/browser.mjs';
import { ensureCanonicalFaceMesh } from '../../tools/face/extract_face_mesh.mjs';

const arg = (name, fallback) => {
  const i = process.argv.indexOf(name);
  return i > 0 ? Number(process.argv[i + 1]) : fallback;
};
const seconds = arg('--seconds', 5), frames = arg('--frames', 300);

async function measure(site, extraArgs) {
  const browser = await launchBrowser({ extraArgs });
  try {
    // A 640×480 window showing only the canvas, so the browser composites nothing else.
    const page = await openPage(browser, `${site.url}player.html`, { viewport: { width: 640, height: 480 } });
    await page.waitForSelector('body[data-player="ready"]', { timeout: 30000 });
    await page.addStyleTag({ content: 'header, .sliders, .transport, #message { display: none !important; } body { margin: 0; padding: 0; }' });
    return await page.evaluate(async ({ seconds, frames }) => {
      const face = window.avhmmPlayer.face;
      const faps = (t) => ({ 3: 300 + 300 * Math.sin(t * 7), 4: 60 * Math.sin(t * 5), 5: 120 * Math.sin(t * 6),
        53: 80 * Math.sin(t * 3), 54: 80 * Math.sin(t * 3), 59: 100 * Math.sin(t * 2), 60: 100 * Math.sin(t * 2) });
      const gl = face.renderer.getContext();
      const pixel = new Uint8Array(4);
      // Frames per second and the 50th/90th percentile interval between frames (ms).
      const rafLoop = (work) => new Promise((resolve) => {
        const intervals = [];
        const start = performance.now();
        let last = start;
        const tick = (now) => {
          work(now);
          intervals.push(now - last);
          last = now;
          if (now - start < seconds * 1000) { requestAnimationFrame(tick); return; }
          intervals.sort((a, b) => a - b);
          const at = (q) => intervals[Math.min(intervals.length - 1, Math.floor(q * intervals.length))];
          resolve({ fps: intervals.length / ((now - start) / 1000), p50: at(0.5), p90: at(0.9) });
        };
        requestAnimationFrame(tick);
      });
      const display = await rafLoop(() => {});
      const paced = await rafLoop((now) => { face.faps = faps(now / 1000); face.renderNow(); });
      let t0 = performance.now();
      for (let i = 0; i < frames; i++) {
        face.faps = faps(i / 60);
        face.renderNow();
        gl.readPixels(0, 0, 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, pixel);
      }
      const uncapped = frames / ((performance.now() - t0) / 1000);
      const deformer = face.model.deformer;
      t0 = performance.now();
      for (let i = 0; i < frames; i++) {
        deformer.deform(faps(i / 60), face.positions);
        face.geometry.computeVertexNormals();
      }
      const deformMs = (performance.now() - t0) / frames;
      const size = face.renderer.getSize(new face.camera.position.constructor());
      const info = gl.getExtension('WEBGL_debug_renderer_info');
      const renderer = info ? gl.getParameter(info.UNMASKED_RENDERER_WEBGL) : gl.getParameter(gl.RENDERER);
      return { display, paced, uncapped, deformMs, width: size.x, height: size.y, renderer };
    }, { seconds, frames });
  } finally {
    await browser.close();
  }
}

ensureCanonicalFaceMesh();
const site = await serveForTest();
try {
  for (const extraArgs of [[], ['--disable-gpu-compositing']]) {
    const r = await measure(site, extraArgs);
    const label = extraArgs.length ? extraArgs.join(' ') : 'test-tier switches';
    console.log(`face_fps [${label}]: ${r.width}x${r.height}, ${r.renderer}; ${cpus().length} cores, load average ${loadavg()[0].toFixed(2)}`);
    const loop = (x) => `${x.fps.toFixed(1)} fps (frame interval p50 ${x.p50.toFixed(2)} ms, p90 ${x.p90.toFixed(2)} ms)`;
    console.log(`face_fps [${label}]: display rate (empty requestAnimationFrame loop) ${loop(r.display)}`);
    console.log(`face_fps [${label}]: paced (requestAnimationFrame, animating) ${loop(r.paced)}`);
    console.log(`face_fps [${label}]: uncapped ${r.uncapped.toFixed(1)} fps (${(1000 / r.uncapped).toFixed(2)} ms per frame)`);
    console.log(`face_fps [${label}]: deformation + normals ${r.deformMs.toFixed(3)} ms per frame`);
  }
} finally {
  await site.close();
}
