// The npm package as a user gets it: tools/package/make_package.mjs packs the tarball, which
// is installed offline (npm's cache, filled by the repository's `npm ci`) into an empty
// temporary folder; the README's Node example, taken from the installed README, runs there on
// a WAV (a GRID utterance when ../shared has one, else a synthetic voice) and its printed jaw
// opens where the audio is loud; the installed API gives finite FAPs and blendshape/viseme
// weights in [0, 1]; the README's page example, served from that folder, runs in headless
// Chromium on a fake microphone and shows frames. Needs the built wasm and face mesh (make
// wasm face; `make test` builds them).
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { execFileSync, spawnSync } from 'node:child_process';
import { existsSync, mkdirSync, mkdtempSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import path from 'node:path';
import { pathToFileURL } from 'node:url';

import { coreVersion, makePackage } from '../../tools/package/make_package.mjs';
import { startServer } from '../../tools/serve.mjs';
import { launchBrowser, openPage } from '../support/browser.mjs';
import { root, sharedDir } from '../support/paths.mjs';
import { readWav16, wav16, wavFloat32 } from '../support/test_model.mjs';

const FRAME_RATE_HZ = 25;  // the default model's
let work, app, tarball, wav, audio;

/** The fenced block after `<!-- example: NAME -->` in a README. */
function readmeExample(readme, name) {
  const match = readme.match(new RegExp(`<!-- example: ${name} -->\\s*\`\`\`\\w*\\n([\\s\\S]*?)\`\`\``));
  assert.ok(match, `README has no example "${name}" (<!-- example: ${name} --> before a fenced block)`);
  return match[1];
}

/** 0.8 s silence, 1.6 s of a buzz through two formants at 3 syllables/s, 0.8 s silence (16 kHz). */
function syntheticVoice() {
  const rate = 16000, samples = new Float32Array(Math.round(3.2 * rate));
  for (let i = 0; i < samples.length; i++) {
    const t = i / rate;
    if (t < 0.8 || t >= 2.4) continue;
    let v = 0;
    for (let h = 1; h * 120 < 4000; h++) {
      const f = h * 120;
      v += (Math.exp(-((f - 700) ** 2) / 8e4) + 0.5 * Math.exp(-((f - 1200) ** 2) / 1.8e5) + 0.2 / h) * Math.sin(2 * Math.PI * f * t);
    }
    samples[i] = 0.1 * Math.sin(3 * Math.PI * (t - 0.8)) ** 2 * v;
  }
  return { samples, sampleRateHz: rate };
}

/** RMS of the samples in each frame's 40 ms window (frame t covers [t/25, (t+1)/25) s). */
function frameLevels(samples, rate, count) {
  return Array.from({ length: count }, (_, t) => {
    const a = Math.round((t * rate) / FRAME_RATE_HZ), b = Math.min(samples.length, Math.round(((t + 1) * rate) / FRAME_RATE_HZ));
    let sum = 0;
    for (let i = a; i < b; i++) sum += samples[i] ** 2;
    return b > a ? Math.sqrt(sum / (b - a)) : 0;
  });
}

const mean = (xs) => xs.reduce((a, b) => a + b, 0) / xs.length;

/** npm with the repository's cache, never the network. */
function npmOffline(cwd, args) {
  return spawnSync('npm', [...args, '--offline', '--no-audit', '--no-fund'], { cwd, encoding: 'utf8' });
}

before(async () => {
  for (const built of ['build/wasm/wasm/avhmm_wasm.wasm', 'build/face/canonical_face_mesh.json']) {
    assert.ok(existsSync(path.join(root, built)), `${built} is missing: run \`make wasm face\` (make test builds it)`);
  }
  work = mkdtempSync(path.join(tmpdir(), 'avhmm-package-'));
  ({ tarball } = await makePackage({ outDir: path.join(work, 'out') }));
  app = path.join(work, 'app');
  mkdirSync(app);
  // What `npm init -y` writes; without it npm would install into the nearest folder above with a package.json.
  writeFileSync(path.join(app, 'package.json'), '{ "name": "app", "version": "1.0.0", "private": true }\n');
  const install = npmOffline(app, ['install', tarball]);
  assert.equal(install.status, 0, `npm install --offline ${path.basename(tarball)} failed:\n${install.stderr}`);
  const grid = path.join(sharedDir, 'data/grid_s1/audio/bbaf2n.wav');
  audio = existsSync(grid) ? readWav16(grid) : syntheticVoice();
  audio.source = existsSync(grid) ? 'GRID bbaf2n' : 'synthetic voice';
  wav = path.join(app, 'speech.wav');
  writeFileSync(wav, wav16(audio.samples, audio.sampleRateHz));
});

after(() => {
  if (work) rmSync(work, { recursive: true, force: true });
});

test('the tarball is named by the core version; its licence, notice and types are there', () => {
  const version = coreVersion();
  assert.equal(path.basename(tarball), `avhmm-lipsync-${version}.tgz`);
  const installed = path.join(app, 'node_modules/avhmm-lipsync');
  const pkg = JSON.parse(readFileSync(path.join(installed, 'package.json'), 'utf8'));
  assert.equal(pkg.version, version);
  assert.equal(pkg.type, 'module');
  assert.equal(pkg.license, 'MIT');
  assert.match(readFileSync(path.join(installed, 'LICENSE'), 'utf8'), /^MIT License\n/);
  assert.equal(readFileSync(path.join(installed, 'LICENSE'), 'utf8'), readFileSync(path.join(root, 'LICENSE'), 'utf8'));
  // What the package redistributes, each with its licence in NOTICE.
  const notice = readFileSync(path.join(installed, 'NOTICE'), 'utf8');
  assert.ok(existsSync(path.join(installed, 'face-data/canonical_face_mesh.json')) && /MediaPipe[\s\S]*Apache License 2\.0/.test(notice), 'NOTICE: the MediaPipe mesh');
  assert.ok(existsSync(path.join(installed, 'models/default.bin')) && /GRID[\s\S]*CC BY 4\.0/.test(notice), 'NOTICE: the model\'s training data');
  assert.match(notice, /Eigen[\s\S]*Mozilla Public License 2\.0/, 'NOTICE: Eigen, compiled into the wasm');
  assert.match(readFileSync(path.join(installed, 'licenses/Apache-2.0.txt'), 'utf8'), /Apache License\s+Version 2\.0/);
  assert.match(readFileSync(path.join(installed, 'licenses/MPL-2.0.txt'), 'utf8'), /Mozilla Public License Version 2\.0/);
  // Every export target and the types exist; three is a peer, nothing else is needed.
  for (const target of Object.values(pkg.exports).flatMap((t) => (typeof t === 'string' ? [t] : Object.values(t)))) {
    if (!target.includes('*')) assert.ok(existsSync(path.join(installed, target)), `exports target ${target}`);
  }
  assert.ok(existsSync(path.join(installed, pkg.types)));
  assert.deepEqual(Object.keys(pkg.peerDependencies), ['three']);
  assert.equal(pkg.dependencies, undefined);
});

test("the README's Node example runs in the installed folder: the jaw opens where the audio is loud", () => {
  const readme = readFileSync(path.join(app, 'node_modules/avhmm-lipsync/README.md'), 'utf8');
  writeFileSync(path.join(app, 'lipsync.mjs'), readmeExample(readme, 'node'));
  const run = spawnSync(process.execPath, ['lipsync.mjs', 'speech.wav'], { cwd: app, encoding: 'utf8', env: { ...process.env, NODE_PATH: '' } });
  assert.equal(run.status, 0, `node lipsync.mjs speech.wav failed:\n${run.stderr}`);
  const rows = run.stdout.trim().split('\n').map((line) => {
    const m = line.match(/^(\d+\.\d\d) open_jaw (-?\d+) jawOpen (\d\.\d\d)$/);
    assert.ok(m, `unexpected output line: ${line}`);
    return { time: Number(m[1]), jaw: Number(m[2]), jawOpen: Number(m[3]) };
  });
  const seconds = audio.samples.length / audio.sampleRateHz;
  assert.ok(Math.abs(rows.length - seconds * FRAME_RATE_HZ) <= 2, `${rows.length} frames for ${seconds.toFixed(2)} s`);
  rows.forEach((r, t) => assert.ok(Math.abs(r.time - t / FRAME_RATE_HZ) < 0.006, `frame ${t} at ${r.time} s`));
  for (const r of rows) assert.ok(r.jawOpen >= 0 && r.jawOpen <= 1, `jawOpen ${r.jawOpen}`);
  // Loud frames (top third of the level) against quiet ones (bottom third), of this audio.
  const levels = frameLevels(audio.samples, audio.sampleRateHz, rows.length);
  const sorted = [...levels].sort((a, b) => a - b);
  const quietBelow = sorted[Math.floor(sorted.length / 3)], loudAbove = sorted[Math.floor((2 * sorted.length) / 3)];
  const loud = rows.filter((_, t) => levels[t] > loudAbove), quiet = rows.filter((_, t) => levels[t] <= quietBelow);
  const jawGap = mean(loud.map((r) => r.jaw)) - mean(quiet.map((r) => r.jaw));
  assert.ok(jawGap > 50, `${audio.source}: open_jaw loud − quiet = ${jawGap.toFixed(0)} FAPU`);
  assert.ok(mean(loud.map((r) => r.jawOpen)) > mean(quiet.map((r) => r.jawOpen)), `${audio.source}: jawOpen loud vs quiet`);
  console.log(`# ${audio.source}: ${rows.length} frames, open_jaw loud − quiet ${jawGap.toFixed(0)} FAPU`);
});

test('the installed API: finite FAPs, blendshape and viseme weights in [0, 1], loadModel from a path and from bytes', async () => {
  const installed = path.join(app, 'node_modules/avhmm-lipsync');
  const lib = await import(pathToFileURL(path.join(installed, 'index.js')).href);
  const engine = await lib.createEngine();
  const { samples, sampleRate } = lib.decodeWav(readFileSync(wav));
  assert.equal(sampleRate, audio.sampleRateHz);
  const frames = [...engine.push(samples, sampleRate), ...engine.finish()];  // the live path this time
  assert.ok(frames.length > 0);
  for (const f of frames) {
    assert.ok(f.faps && Object.keys(f.faps).length > 0, `frame ${f.index}: FAPs`);
    for (const [id, v] of Object.entries(f.faps)) assert.ok(Number.isFinite(v), `frame ${f.index} FAP ${id} = ${v}`);
    for (const group of ['blendshapes', 'visemes']) {
      assert.ok(f[group] && Object.keys(f[group]).length > 0, `frame ${f.index}: ${group}`);
      for (const [name, w] of Object.entries(f[group])) assert.ok(w >= 0 && w <= 1, `frame ${f.index} ${group}.${name} = ${w}`);
    }
  }
  engine.dispose();
  const fromPath = await lib.loadModel(path.join(installed, 'models/default.json'));
  const fromBytes = await lib.loadModel({ json: readFileSync(path.join(installed, 'models/default.json')), blob: readFileSync(path.join(installed, 'models/default.bin')) });
  assert.deepEqual(fromBytes.info, fromPath.info);
  assert.equal(fromPath.info.frameRateHz, FRAME_RATE_HZ);
  await assert.rejects(lib.loadModel(path.join(app, 'absent.json')), /absent\.json: cannot read the document: no such file/);
});

test('decodeWav reads 16-bit, 24-bit and float WAVs, averages channels, and names what it refuses', async () => {
  const { decodeWav } = await import(pathToFileURL(path.join(app, 'node_modules/avhmm-lipsync/index.js')).href);
  const x = Float32Array.from({ length: 100 }, (_, i) => Math.sin(i / 7) * 0.9);
  const int16 = decodeWav(wav16(x, 22050));
  assert.equal(int16.sampleRate, 22050);
  int16.samples.forEach((v, i) => assert.ok(Math.abs(v - x[i]) <= 1 / 32768 + 1e-7, `16-bit sample ${i}`));
  assert.deepEqual(decodeWav(wavFloat32(x, 48000)).samples, x);  // float: exact
  // A stereo 24-bit file written here byte by byte: left = v, right = -v/2 → mono v/4.
  const n = 4, data = Buffer.alloc(n * 6);
  const ints = [0x400000, -0x400000, 0x7fffff, -0x800000];  // 0.5, -0.5, ~1, -1 of full scale
  ints.forEach((v, i) => { data.writeIntLE(v, 6 * i, 3); data.writeIntLE(-(v >> 1), 6 * i + 3, 3); });
  const header = Buffer.alloc(44);
  header.write('RIFF', 0, 'ascii'); header.writeUInt32LE(36 + data.length, 4); header.write('WAVEfmt ', 8, 'ascii');
  header.writeUInt32LE(16, 16); header.writeUInt16LE(1, 20); header.writeUInt16LE(2, 22); header.writeUInt32LE(16000, 24);
  header.writeUInt32LE(16000 * 6, 28); header.writeUInt16LE(6, 32); header.writeUInt16LE(24, 34);
  header.write('data', 36, 'ascii'); header.writeUInt32LE(data.length, 40);
  const stereo24 = decodeWav(Buffer.concat([header, data]));
  assert.equal(stereo24.samples.length, n);
  stereo24.samples.forEach((v, i) => assert.ok(Math.abs(v - ints[i] / 0x800000 / 4) < 1e-6, `24-bit frame ${i}: ${v}`));
  assert.throws(() => decodeWav(Buffer.from('not a wav file at all')), /not a RIFF\/WAVE file/);
  const alaw = Buffer.from(header); alaw.writeUInt16LE(6, 20); alaw.writeUInt16LE(8, 34);
  assert.throws(() => decodeWav(Buffer.concat([alaw, data])), /format 6, 8-bit is not supported/);
});

/** Method names declared in a d.ts interface or class body `name`. */
function declaredMethods(dts, name) {
  const body = dts.match(new RegExp(`(?:interface|class) ${name}\\b[^{]*\\{([\\s\\S]*?)\\n\\}`));
  assert.ok(body, `no ${name} in the types`);
  return new Set([...body[1].matchAll(/^ {2}(\w+)\(/gm)].map((m) => m[1]).filter((m) => m !== 'constructor'));
}

/** Method names of `class name` in JS source (two-space indented `name(…) {`), without _private ones. */
function definedMethods(js, name) {
  const body = js.match(new RegExp(`class ${name}\\b[^{]*\\{([\\s\\S]*?)\\n\\}`));
  assert.ok(body, `no class ${name}`);
  return new Set([...body[1].matchAll(/^ {2}(?:static |async )?(\w+)\([^)]*\) \{/gm)].map((m) => m[1]).filter((m) => m !== 'constructor' && !m.startsWith('_')));
}

test('the types name what the code has: the engine\'s methods, the drivers\' methods, the blendshape and viseme names', async () => {
  const installed = path.join(app, 'node_modules/avhmm-lipsync');
  const read = (file) => readFileSync(path.join(installed, file), 'utf8');
  const index = read('index.d.ts');
  // The engine: every public method typed, every typed method there.
  const engineMethods = definedMethods(read('engine.js'), 'Engine');
  assert.ok(engineMethods.has('push') && engineMethods.has('invertOffline'), `engine.js Engine methods: ${[...engineMethods]}`);
  assert.deepEqual([...declaredMethods(index, 'Engine')].sort(), [...engineMethods].sort());
  // createLipSync's LipSync likewise (addEventListener is EventTarget's, typed for its events).
  const lipSyncMethods = definedMethods(read('lipsync.js'), 'LipSync');
  assert.ok(lipSyncMethods.has('pushPcm') && lipSyncMethods.has('frameAt'), `lipsync.js LipSync methods: ${[...lipSyncMethods]}`);
  assert.deepEqual([...declaredMethods(index, 'LipSync')].filter((m) => m !== 'addEventListener').sort(), [...lipSyncMethods].sort());
  assert.match(index, /export function createLipSync\(context: AudioContext, options\?: LipSyncOptions\): Promise<LipSync>;/);
  // The drivers: what the types promise exists (their loaders' helpers are not API).
  const face = definedMethods(read('face/MpegFace.js'), 'MpegFace');
  for (const m of declaredMethods(read('face.d.ts'), 'MpegFace')) assert.ok(face.has(m), `face.d.ts: MpegFace.${m} is not in MpegFace.js`);
  if (existsSync(path.join(installed, 'avatar/GltfAvatar.js'))) {
    const avatar = definedMethods(read('avatar/GltfAvatar.js'), 'GltfAvatar');
    for (const m of declaredMethods(read('avatar/GltfAvatar.d.ts'), 'GltfAvatar')) assert.ok(avatar.has(m), `GltfAvatar.d.ts: ${m} is not in GltfAvatar.js`);
  }
  // The name unions, in order, against the core's lists.
  const union = (type) => [...index.match(new RegExp(`export type ${type} =([^;]*);`))[1].matchAll(/'(\w+)'/g)].map((m) => m[1]);
  const avhmm = await (await import(pathToFileURL(path.join(installed, 'index.js')).href)).getAvhmm();
  assert.deepEqual(union('BlendshapeName'), [...avhmm.blendshapeNames()]);
  assert.deepEqual(union('VisemeName'), [...avhmm.visemeNames()]);
});

/** Opens a README page example served from the app folder, starts its microphone, waits for frames on its status line. */
async function runPageExample(browser, url, file) {
  const failed = [];  // URLs the page could not load, but the favicon the browser asks for by itself
  const page = await openPage(browser, `${url}${file}`, {
    beforeGoto: (p) => p.on('response', (r) => { if (r.status() >= 400 && !r.url().endsWith('/favicon.ico')) failed.push(`${r.status()} ${r.url()}`); }),
  });
  const explain = (what) => async (error) => {
    const status = await page.textContent('#status').catch(() => '?');
    throw new Error(`${file}: ${what}: ${error.message}; status "${status}", failed loads ${JSON.stringify(failed)}, page errors ${JSON.stringify(page.errors)}`);
  };
  await page.waitForFunction(() => document.querySelector('#start').onclick !== null, null, { timeout: 120000 })
    .catch(explain('the page did not get to its start button'));
  await page.click('#start');
  // The status line shows each frame: its time and jawOpen. Wait for 2 s of frames and for the
  // jaw to have taken several values (the fake microphone loops the WAV).
  const seen = await page.waitForFunction(() => {
    const m = document.querySelector('#status').textContent.match(/^(\d+\.\d) s {2}(?:.* {2})?jawOpen (\d\.\d\d)$/);
    if (!m) return false;
    const values = (window.seenJawOpen ??= new Set());
    values.add(m[2]);
    return Number(m[1]) >= 2 && values.size >= 3 ? { values: [...values], status: m[0] } : false;
  }, null, { timeout: 120000, polling: 100 }).catch(explain('no frames on the status line'));
  const result = await seen.jsonValue();
  for (const v of result.values.map(Number)) assert.ok(v >= 0 && v <= 1, `${file}: jawOpen ${v}`);
  assert.deepEqual(failed, [], file);
  assert.deepEqual(page.errors.filter((e) => !(failed.length === 0 && /^Failed to load resource/.test(e))), [], file);
  await page.close();
  return result;
}

test("the README's page examples, served from the installed folder, drive the face and the avatar from the microphone; createLipSync on a MediaStream", async (t) => {
  // three is the app's (an optional peer): install the repository's pinned copy from npm's cache,
  // by its tarball's URL: npm resolves a version range only with the registry's full metadata,
  // which `npm ci` does not cache (docs/package.md). The lock file omits the default registry's URL.
  const pinned = JSON.parse(readFileSync(path.join(root, 'package-lock.json'), 'utf8')).packages['node_modules/three'];
  const registry = execFileSync('npm', ['config', 'get', 'registry'], { encoding: 'utf8' }).trim().replace(/\/?$/, '/');
  let three = npmOffline(app, ['install', pinned.resolved ?? `${registry}three/-/three-${pinned.version}.tgz`]);
  if (three.status !== 0) {  // a cleaned npm cache: the checkout's copy
    console.log(`# three not in npm's cache (${three.stderr.split('\n')[0]}); installing node_modules/three`);
    three = npmOffline(app, ['install', path.join(root, 'node_modules/three')]);
  }
  assert.equal(three.status, 0, `npm install --offline three failed:\n${three.stderr}`);
  const readme = readFileSync(path.join(app, 'node_modules/avhmm-lipsync/README.md'), 'utf8');
  writeFileSync(path.join(app, 'index.html'), readmeExample(readme, 'page'));
  writeFileSync(path.join(app, 'avatar.html'), readmeExample(readme, 'avatar'));
  writeFileSync(path.join(app, 'stream.html'), readmeExample(readme, 'stream'));
  const { server, url } = await startServer({ port: 0, mounts: [['/', app]] });
  const browser = await launchBrowser({ fakeAudio: wav });
  t.after(async () => {
    await browser.close();
    await new Promise((resolve) => server.close(resolve));
  });
  await runPageExample(browser, url, 'index.html');
  // The project's test avatar has ARKit morph targets, so they drive it (not the visemes).
  const avatar = await runPageExample(browser, url, 'avatar.html');
  assert.match(avatar.status, / {2}drives arkit {2}/);
  // createLipSync on a MediaStream (the fake microphone: a local capture track, so the live model).
  const stream = await runPageExample(browser, url, 'stream.html');
  assert.match(stream.status, / {2}live {2}/);
});
