#!/usr/bin/env node
// Serves the demo page with no dependencies: web/ at /, the built wasm package at /wasm/,
// the shipped models at /models/, three.js at /vendor/three/, the face mesh at /face-data/ and the
// MediaPipe face tracker (the training panel's) at /face-mesh/. Cross-origin isolation
// headers are set so the page may use SharedArrayBuffer (audio ring buffers).
//
//   node tools/serve.mjs [--port 8080] [--host 127.0.0.1] [--wasm-dir build/wasm/wasm]
//
// Exported as startServer() for the browser tests, which bind to port 0.
import { createServer } from 'node:http';
import { createReadStream, promises as fs } from 'node:fs';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

const root = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '..');

const MIME = {
  '.html': 'text/html; charset=utf-8', '.js': 'text/javascript; charset=utf-8',
  '.mjs': 'text/javascript; charset=utf-8', '.css': 'text/css; charset=utf-8',
  '.json': 'application/json', '.wasm': 'application/wasm', '.bin': 'application/octet-stream',
  '.wav': 'audio/wav', '.png': 'image/png', '.svg': 'image/svg+xml', '.fap': 'text/plain; charset=utf-8',
  '.txt': 'text/plain; charset=utf-8', '.csv': 'text/csv; charset=utf-8', '.ico': 'image/x-icon',
};

/** The URL prefixes served and the folders they map to. */
export function defaultMounts({ wasmDir = path.join(root, 'build/wasm/wasm') } = {}) {
  return [
    ['/wasm/', wasmDir],
    ['/models/', path.join(root, 'models')],
    ['/vendor/three/', path.join(root, 'node_modules/three')],
    ['/face-data/', path.join(root, 'build/face')],  // the face mesh, extracted by tools/face/extract_face_mesh.mjs
    ['/face-mesh/', path.join(root, 'node_modules/@mediapipe/face_mesh')],  // the MediaPipe tracker of the training panel (web/train/)
    ['/', path.join(root, 'web')],
  ];
}

function resolvePath(mounts, urlPath) {
  for (const [prefix, dir] of mounts) {
    if (!urlPath.startsWith(prefix)) continue;
    const relative = decodeURIComponent(urlPath.slice(prefix.length)) || 'index.html';
    const full = path.resolve(dir, relative);
    if (full !== dir && !full.startsWith(dir + path.sep)) return null;  // no escaping the mount
    return full;
  }
  return null;
}

/** Starts the server; resolves to {server, url}. */
export async function startServer({ port = 8080, host = '127.0.0.1', mounts = defaultMounts(), log = false } = {}) {
  const server = createServer(async (req, res) => {
    const urlPath = new URL(req.url, 'http://localhost').pathname;
    let file = resolvePath(mounts, urlPath);
    try {
      if (file && (await fs.stat(file)).isDirectory()) file = path.join(file, 'index.html');
      const stat = file ? await fs.stat(file) : null;
      if (!stat || !stat.isFile()) throw new Error('not found');
      res.writeHead(200, {
        'Content-Type': MIME[path.extname(file)] || 'application/octet-stream',
        'Content-Length': stat.size,
        'Cache-Control': 'no-cache',
        'Cross-Origin-Opener-Policy': 'same-origin',
        'Cross-Origin-Embedder-Policy': 'require-corp',
      });
      if (req.method === 'HEAD') return res.end();
      createReadStream(file).pipe(res);
      if (log) console.log(`200 ${urlPath}`);
    } catch {
      res.writeHead(404, { 'Content-Type': 'text/plain' });
      res.end(`not found: ${urlPath}\n`);
      if (log) console.log(`404 ${urlPath}`);
    }
  });
  await new Promise((resolve, reject) => {
    server.once('error', reject);
    server.listen(port, host, resolve);
  });
  const address = server.address();
  return { server, url: `http://${host}:${address.port}/` };
}

if (process.argv[1] && path.resolve(process.argv[1]) === fileURLToPath(import.meta.url)) {
  const args = process.argv.slice(2);
  const option = (name, fallback) => {
    const i = args.indexOf(name);
    return i >= 0 && args[i + 1] ? args[i + 1] : fallback;
  };
  const port = Number(option('--port', process.env.PORT || 8080));
  const host = option('--host', '127.0.0.1');
  const wasmDir = path.resolve(option('--wasm-dir', path.join(root, 'build/wasm/wasm')));
  try {
    const { url } = await startServer({ port, host, mounts: defaultMounts({ wasmDir }), log: !!process.env.AVHMM_SERVE_LOG });
    console.log(`avhmm demo: ${url}  (Ctrl-C to stop)`);
  } catch (error) {
    console.error(`avhmm serve: cannot listen on ${host}:${port}: ${error.message}`);
    process.exit(1);
  }
}
