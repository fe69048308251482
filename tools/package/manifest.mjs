// What the npm package avhmm-lipsync holds and where each file comes from (make_package.mjs
// reads this). To ship another file, add an entry; a module entry brings what it imports.
//
// The package is laid out as tools/serve.mjs serves the demo (engine.js beside wasm/, models/,
// face/), so web/'s relative imports and URLs work unchanged in Node and in a page.

/** Package path prefix → repository folder. The first mount whose prefix matches and that
 * holds the file wins; a file found under two '' mounts is an error (no silent shadowing). */
export const mounts = [
  { prefix: 'wasm/', dir: 'build/wasm/wasm' },       // the wasm module (make wasm)
  { prefix: 'models/', dir: 'models' },              // the shipped models
  { prefix: 'face-data/', dir: 'build/face' },       // the face mesh (make face), MediaPipe, Apache-2.0
  { prefix: '', dir: 'tools/package/template' },     // the package's own entry points, types, README
  { prefix: '', dir: 'web' },                        // engine.js, the face and avatar drivers
];

/**
 * The package's files. `path`: where it goes in the package; `from`: a repository file when
 * it is not found by the mounts; `glob`: every file of a folder (`avatar/*.js`); `optional`:
 * skipped when absent (a driver not written yet). `.js`/`.mjs` files are followed: everything
 * they import (statically or by a literal import()) or load by `new URL('…', import.meta.url)`
 * is packaged too; bare imports (`three`) must be peer dependencies.
 */
export const entries = [
  { path: 'index.js' },                          // createEngine, loadModel, decodeWav: Node and pages, no three
  { path: 'face.js' },                           // MpegFace with the bundled mesh (needs three)
  { path: 'wasm/avhmm_wasm.wasm' },              // fetched by wasm/avhmm_wasm.mjs, not imported
  { path: 'models/default.json' },
  { path: 'models/default.bin' },
  { path: 'models/live.json' },                  // createLipSync's model for a microphone (use 'live')
  { path: 'models/live.bin' },
  { path: 'face-data/canonical_face_mesh.json' },
  { glob: 'avatar/*.js' },                       // the glTF avatar driver (web/avatar/)
  { glob: 'avatar/*.d.ts' },                     // its types (template/avatar/)
  { path: 'face-data/avhmm_test_avatar.glb' },  // the project's test avatar (make face), the README's avatar example
  { path: 'index.d.ts' },
  { path: 'face.d.ts' },
  { path: 'README.md' },
  { glob: 'licenses/*.txt' },                    // texts NOTICE refers to (Apache-2.0, MPL-2.0)
  { path: 'LICENSE', from: 'LICENSE' },
  { path: 'NOTICE', from: 'NOTICE' },
];

/** The package.json fields beyond name/version (make_package.mjs adds version, peers, files). */
export const packageJson = {
  name: 'avhmm-lipsync',
  description: 'Live lip sync in the browser and Node: speech to MPEG-4 FAPs, ARKit blendshapes and visemes by AV-HMM inversion (WebAssembly)',
  type: 'module',
  license: 'MIT',
  main: './index.js',
  types: './index.d.ts',
  exports: {
    '.': { types: './index.d.ts', default: './index.js' },
    './face.js': { types: './face.d.ts', default: './face.js' },
    './engine.js': './engine.js',
    './wasm/avhmm.mjs': './wasm/avhmm.mjs',
    './models/*': './models/*',
    './face-data/*': './face-data/*',
    './package.json': './package.json',
  },
  // three: the face and avatar drivers put three objects into the app's scene, so they must use
  // the app's one copy (a nested second copy breaks instanceof and three warns); npm >= 7
  // installs a peer by itself, so an empty folder still gets it. The "." entry never loads it.
  peerDependencies: ['three'],  // ranges: ^ the repository's pinned versions (package.json)
  keywords: ['lip-sync', 'lipsync', 'mpeg-4', 'fap', 'blendshapes', 'arkit', 'visemes', 'hmm', 'webassembly', 'three'],
};
