// Emscripten 3.1.6's loader uses CommonJS `require` and `__dirname` in its Node branch,
// which do not exist inside an ES module. This prelude defines both, only under Node, so
// the same .mjs runs in browsers, workers and Node.
const avhmmIsNode = typeof process === 'object' && typeof process.versions === 'object' &&
    typeof process.versions.node === 'string';
const require = avhmmIsNode ? (await import('node:module')).createRequire(import.meta.url) : undefined;
const __dirname = avhmmIsNode ? require('node:path').dirname(require('node:url').fileURLToPath(import.meta.url)) : '';
