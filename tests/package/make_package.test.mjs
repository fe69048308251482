// The package generator's pieces that decide what goes in: which references a module makes
// (so the package holds everything it imports or loads, and nothing from a comment), and the
// package.json it writes (peer ranges from the repository's pins, bare imports refused unless
// they are peers). Needs nothing built.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync } from 'node:fs';
import path from 'node:path';

import { coreVersion, makePackageJson, referencesOf } from '../../tools/package/make_package.mjs';
import { root } from '../support/paths.mjs';

test('referencesOf: static, multi-line, re-export, side-effect and literal dynamic imports, and import.meta.url assets; not comments', () => {
  const source = [
    '// import { Old } from \'./in-a-line-comment.js\';',
    '/**',
    ' *   import { Example } from \'./in-a-doc-comment.js\';',
    ' */',
    'import * as THREE from \'three\';',
    'import {',
    '  A,',
    '  B,',
    '} from \'./multi/line.js\';',
    'export { decodeWav } from "./wav.js";',
    'import \'./side-effect.js\';',
    'const face = await import(\'./face/MpegFace.js\');',
    'const fs = await import(\'node:fs/promises\');',
    'const mesh = new URL(\'./feature_points.json\', import.meta.url).href;',
    'wasmBinaryFile = new URL("avhmm_wasm.wasm", import.meta.url).toString();',
    'const later = import(name);  // not a literal: not followed',
  ].join('\n');
  assert.deepEqual(referencesOf(source).sort(), [
    './face/MpegFace.js', './feature_points.json', './avhmm_wasm.wasm', './multi/line.js', './side-effect.js', './wav.js',
    'node:fs/promises', 'three',
  ].sort());
});

test('makePackageJson: the core version, MIT, three as an optional peer at ^ the pinned version, files from the packaged paths', () => {
  const pinned = JSON.parse(readFileSync(path.join(root, 'package.json'), 'utf8')).dependencies.three;
  const files = new Map([['index.js', ''], ['wasm/avhmm.mjs', ''], ['avatar/GltfAvatar.js', ''], ['README.md', '']]);
  const pkg = makePackageJson(coreVersion(), files, new Map([['three', 'face/MpegFace.js']]));
  assert.equal(pkg.version, coreVersion());
  assert.equal(pkg.license, 'MIT');
  assert.equal(pkg.type, 'module');
  assert.deepEqual(pkg.peerDependencies, { three: `^${pinned}` });
  assert.deepEqual(pkg.peerDependenciesMeta, { three: { optional: true } });
  assert.deepEqual(pkg.files, ['README.md', 'avatar/', 'index.js', 'wasm/']);
  assert.equal(pkg.exports['./avatar/*'], './avatar/*');
  assert.equal(pkg.dependencies, undefined);
});

test('makePackageJson refuses a bare import that is not a peer, naming the importer', () => {
  assert.throws(() => makePackageJson('1.0.0', new Map([['index.js', '']]), new Map([['lodash', 'avatar/Thing.js']])),
    /avatar\/Thing\.js imports 'lodash', which is not a peer dependency/);
});
