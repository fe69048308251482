#!/usr/bin/env node
// Builds the npm package avhmm-lipsync from the checkout and the built wasm module and face
// mesh (make wasm face): the folder OUT/avhmm-lipsync/ and OUT/avhmm-lipsync-VERSION.tgz,
// `npm pack` of it. What goes in is tools/package/manifest.mjs; the version is the core's
// (core/avhmm/version.h). Both outputs are built under temporary names and renamed into place.
//
//   node tools/package/make_package.mjs [--out build/package]
//
// Prints the tarball's path. Fails naming the file when something the manifest needs is
// missing, or a packaged module imports a path the package cannot hold.
import { execFileSync } from 'node:child_process';
import { copyFileSync, existsSync, mkdirSync, readdirSync, readFileSync, renameSync, rmSync, statSync, writeFileSync } from 'node:fs';
import path from 'node:path';
import { fileURLToPath, pathToFileURL } from 'node:url';

import { entries, mounts, packageJson } from './manifest.mjs';

const root = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '../..');
const posix = path.posix;

/** The version written in core/avhmm/version.h (kVersion). */
export function coreVersion() {
  const header = readFileSync(path.join(root, 'core/avhmm/version.h'), 'utf8');
  const match = header.match(/kVersion\s*=\s*"([^"]+)"/);
  if (!match) throw new Error('core/avhmm/version.h: no `kVersion = "…"` found');
  return match[1];
}

/** The repository file that holds package path `to`, or null. Throws when two '' mounts hold it. */
function sourceOf(to) {
  const found = [];
  for (const { prefix, dir } of mounts) {
    if (!to.startsWith(prefix)) continue;
    const file = path.join(root, dir, to.slice(prefix.length));
    if (existsSync(file) && statSync(file).isFile()) found.push({ prefix, file });
  }
  if (found.length > 1 && found[0].prefix === found[1].prefix) {
    throw new Error(`package path ${to}: both ${path.relative(root, found[0].file)} and ${path.relative(root, found[1].file)} exist; rename one`);
  }
  return found[0]?.file ?? null;
}

/** The package paths matching FOLDER/*SUFFIX across the mounts (for glob entries). */
function globbed(pattern) {
  const dir = posix.dirname(pattern), ext = posix.basename(pattern).slice(1);
  if (!posix.basename(pattern).startsWith('*') || ext.includes('*')) throw new Error(`manifest glob ${pattern}: only FOLDER/*SUFFIX is supported`);
  const names = new Set();
  for (const { prefix, dir: from } of mounts) {
    const rel = `${dir}/`.startsWith(prefix) ? `${dir}/`.slice(prefix.length) : null;
    if (rel === null) continue;
    const folder = path.join(root, from, rel);
    if (!existsSync(folder)) continue;
    for (const name of readdirSync(folder)) if (name.endsWith(ext)) names.add(`${dir}/${name}`);
  }
  return [...names].sort();
}

/** Comment-free text: whole-line // comments and block comments (JSDoc) go, so examples in them are not followed. */
function stripComments(text) {
  return text.replace(/\/\*[\s\S]*?\*\//g, '').replace(/^\s*\/\/.*$/gm, '');
}

/**
 * What a JS file refers to: module specifiers, and import.meta.url-relative assets written as
 * './x' (a URL's 'x' is relative too, as emscripten writes the .wasm's).
 */
export function referencesOf(text) {
  const code = stripComments(text);
  const found = [];
  const modules = [
    /^\s*(?:import|export)\s[^;]*?\sfrom\s*['"]([^'"]+)['"]/gm,     // import … from 'x' / export … from 'x'
    /^\s*import\s*['"]([^'"]+)['"]/gm,                               // import 'x'
    /\bimport\(\s*['"]([^'"]+)['"]\s*\)/g,                            // import('x')
  ];
  for (const pattern of modules) for (const match of code.matchAll(pattern)) found.push(match[1]);
  for (const match of code.matchAll(/new URL\(\s*['"]([^'"]+)['"]\s*,\s*import\.meta\.url\s*\)/g)) {
    found.push(/^([./]|[a-z][a-z\d+.-]+:)/i.test(match[1]) ? match[1] : `./${match[1]}`);
  }
  return found;
}

/**
 * Everything the manifest asks for: Map package path → repository file, and the bare module
 * names imported (each must be a peer dependency).
 */
export function collectFiles() {
  const files = new Map(), bare = new Map();  // bare name → first importer
  const queue = [];
  const add = (to, from, why) => {
    if (files.has(to)) return;
    const file = from ? path.join(root, from) : sourceOf(to);
    if (!file || !existsSync(file)) {
      throw new Error(`package path ${to} (${why}): not found${from ? ` at ${from}` : ` under ${mounts.filter((m) => to.startsWith(m.prefix)).map((m) => m.dir).join(', ')}`}` +
        (to.startsWith('wasm/') ? ' — run `make wasm`' : to.startsWith('face-data/') ? ' — run `make face`' : ''));
    }
    files.set(to, file);
    if (/\.m?js$/.test(to)) queue.push(to);
  };
  for (const entry of entries) {
    if (entry.glob) {
      const matched = globbed(entry.glob);
      if (!matched.length && !entry.optional) throw new Error(`manifest glob ${entry.glob}: no file matches`);
      for (const to of matched) add(to, null, 'manifest');
    } else if (entry.optional && !(entry.from ? existsSync(path.join(root, entry.from)) : sourceOf(entry.path))) {
      continue;
    } else {
      add(entry.path, entry.from, 'manifest');
    }
  }
  while (queue.length) {
    const to = queue.shift();
    for (const spec of referencesOf(readFileSync(files.get(to), 'utf8'))) {
      if (/^[a-z][a-z\d+.-]+:/i.test(spec)) continue;  // a full URL: not ours to pack
      if (spec.startsWith('/')) {
        throw new Error(`${path.relative(root, files.get(to))} refers to '${spec}': an absolute path does not resolve inside an installed package; make it relative`);
      }
      if (spec.startsWith('.')) {
        const target = posix.normalize(posix.join(posix.dirname(to), spec));
        if (target.startsWith('..')) throw new Error(`${path.relative(root, files.get(to))} refers to '${spec}', outside the package`);
        add(target, null, `referred to by ${to}`);
      } else {
        const name = spec.startsWith('@') ? spec.split('/').slice(0, 2).join('/') : spec.split('/')[0];
        if (!bare.has(name)) bare.set(name, to);
      }
    }
  }
  return { files, bare };
}

/** package.json of the package: the manifest's fields, the version, peer ranges, files. */
export function makePackageJson(version, files, bare) {
  const repoPackage = JSON.parse(readFileSync(path.join(root, 'package.json'), 'utf8'));
  const pinned = { ...repoPackage.dependencies, ...repoPackage.devDependencies };
  const peerDependencies = {};
  for (const name of packageJson.peerDependencies) {
    if (!pinned[name]) throw new Error(`manifest peer dependency ${name}: not in the repository's package.json`);
    peerDependencies[name] = `^${pinned[name].replace(/^[\^~]/, '')}`;
  }
  for (const [name, importer] of bare) {
    if (!peerDependencies[name]) throw new Error(`${importer} imports '${name}', which is not a peer dependency in tools/package/manifest.mjs`);
  }
  const exportsMap = { ...packageJson.exports };
  if ([...files.keys()].some((to) => to.startsWith('avatar/'))) exportsMap['./avatar/*'] = './avatar/*';
  // npm always packs package.json, README and LICENSE; `files` names the rest (top level).
  const top = new Set([...files.keys()].map((to) => (to.includes('/') ? `${to.split('/')[0]}/` : to)));
  return {
    name: packageJson.name,
    version,
    description: packageJson.description,
    type: packageJson.type,
    license: packageJson.license,
    main: packageJson.main,
    types: packageJson.types,
    exports: exportsMap,
    files: [...top].sort(),
    peerDependencies,
    peerDependenciesMeta: Object.fromEntries(Object.keys(peerDependencies).map((name) => [name, { optional: true }])),
    keywords: packageJson.keywords,
  };
}

/**
 * Loads the staged wasm module as a user would and checks it is the core's version: a .mjs
 * and .wasm of two builds (copied while `make wasm` relinks) fail here, not in a user's app.
 */
async function checkWasm(staging, version) {
  let avhmm;
  try {
    avhmm = await (await import(pathToFileURL(path.join(staging, 'wasm/avhmm.mjs')).href)).loadAvhmm();
  } catch (error) {
    throw new Error(`the wasm module of build/wasm/wasm does not load (${error.message}); rebuild it (make wasm) and retry`);
  }
  if (avhmm.version !== version) throw new Error(`build/wasm/wasm is version ${avhmm.version}, core/avhmm/version.h says ${version}: run make wasm`);
}

/** Writes the folder and the tarball into outDir; resolves to {folder, tarball, version, files, size}. */
export async function makePackage({ outDir = path.join(root, 'build/package') } = {}) {
  const version = coreVersion();
  const { files, bare } = collectFiles();
  const pkg = makePackageJson(version, files, bare);
  const licence = readFileSync(files.get('LICENSE'), 'utf8');
  if (pkg.license === 'MIT' && !/^MIT License/.test(licence)) throw new Error('LICENSE is not the MIT licence that package.json\'s "license" says');

  mkdirSync(outDir, { recursive: true });
  const folder = path.join(outDir, pkg.name);
  const staging = path.join(outDir, `.${pkg.name}.${process.pid}`);
  rmSync(staging, { recursive: true, force: true });
  for (const [to, from] of files) {
    mkdirSync(path.join(staging, path.dirname(to)), { recursive: true });
    copyFileSync(from, path.join(staging, to));
  }
  writeFileSync(path.join(staging, 'package.json'), `${JSON.stringify(pkg, null, 2)}\n`);
  await checkWasm(staging, version);
  // Swap the folder in: the old one is moved aside first (a directory cannot be renamed over one).
  const aside = `${staging}.old`;
  if (existsSync(folder)) renameSync(folder, aside);
  renameSync(staging, folder);
  rmSync(aside, { recursive: true, force: true });

  const packDir = `${staging}.pack`;
  mkdirSync(packDir, { recursive: true });
  const report = JSON.parse(execFileSync('npm', ['pack', '--json', '--offline', '--ignore-scripts', '--pack-destination', packDir, folder],
    { encoding: 'utf8', stdio: ['ignore', 'pipe', 'inherit'] }));
  const tarball = path.join(outDir, `${pkg.name}-${version}.tgz`);
  renameSync(path.join(packDir, report[0].filename), tarball);
  rmSync(packDir, { recursive: true, force: true });
  return { folder, tarball, version, files: report[0].files.map((f) => f.path), size: report[0].size };
}

if (process.argv[1] && path.resolve(process.argv[1]) === fileURLToPath(import.meta.url)) {
  const args = process.argv.slice(2);
  const i = args.indexOf('--out');
  try {
    const { tarball, files, size } = await makePackage(i >= 0 ? { outDir: path.resolve(args[i + 1]) } : {});
    console.log(`${path.relative(process.cwd(), tarball)}: ${files.length} files, ${(size / 1024).toFixed(0)} KiB`);
  } catch (error) {
    console.error(`make_package: ${error.message}`);
    process.exit(1);
  }
}
