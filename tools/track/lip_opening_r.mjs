#!/usr/bin/env node
// Per-clip agreement of the face mesh with face-api's landmarks: the Pearson r of the
// inner-lip opening, mesh |v14 - v13| against iBUG |p66 - p62|, over the frames both found,
// for every MESH_DIR/ID.mesh.csv (or ID.csv) that has a LANDMARKS68_DIR/ID.csv.
//
//   node tools/track/lip_opening_r.mjs MESH_DIR [LANDMARKS68_DIR (default ../shared/data/grid_s1/landmarks68)]
//
// Prints "ID r" per clip, then the minimum and median.
import { existsSync, readdirSync, readFileSync } from 'node:fs';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

const root = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '../..');
const [meshDir, landmarksDir = path.join(root, '../shared/data/grid_s1/landmarks68')] = process.argv.slice(2);
if (!meshDir) {
  process.stderr.write('usage: lip_opening_r.mjs MESH_DIR [LANDMARKS68_DIR]\n');
  process.exit(2);
}

function opening(file, [upper, lower]) {
  const [header, ...rows] = readFileSync(file, 'utf8').split('\n').filter((l) => l && !l.startsWith('#'));
  const h = header.split(',');
  const c = (n) => h.indexOf(n);
  return rows.map((line) => {
    const v = line.split(',').map(Number);
    return Math.hypot(v[c(`x${lower}`)] - v[c(`x${upper}`)], v[c(`y${lower}`)] - v[c(`y${upper}`)]);
  });
}

function pearson(a, b) {
  const n = a.length, ma = a.reduce((s, x) => s + x, 0) / n, mb = b.reduce((s, x) => s + x, 0) / n;
  let sab = 0, saa = 0, sbb = 0;
  for (let i = 0; i < n; ++i) { sab += (a[i] - ma) * (b[i] - mb); saa += (a[i] - ma) ** 2; sbb += (b[i] - mb) ** 2; }
  return sab / Math.sqrt(saa * sbb);
}

const results = [];
for (const name of readdirSync(meshDir).sort()) {
  const id = name.replace(/(\.mesh)?\.csv$/, '');
  const reference = path.join(landmarksDir, `${id}.csv`);
  if (!name.endsWith('.csv') || !existsSync(reference)) continue;
  const m = opening(path.join(meshDir, name), [13, 14]), l = opening(reference, [62, 66]);
  const a = [], b = [];
  for (let f = 0; f < Math.min(m.length, l.length); ++f) {
    if (Number.isFinite(m[f]) && Number.isFinite(l[f])) { a.push(m[f]); b.push(l[f]); }
  }
  const r = pearson(a, b);
  results.push(r);
  console.log(`${id} ${r.toFixed(3)}`);
}
if (results.length === 0) {
  process.stderr.write(`no clip of ${meshDir} has landmarks in ${landmarksDir}\n`);
  process.exit(1);
}
const sorted = [...results].sort((x, y) => x - y);
console.log(`${results.length} clips: min ${sorted[0].toFixed(3)}, median ${sorted[Math.floor(sorted.length / 2)].toFixed(3)}`);
