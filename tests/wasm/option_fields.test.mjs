// One definition of the front end's options: MfccOptions::Fields (core/avhmm/frontend/
// mfcc_options.h), read here through the module (mfccFields()), and the four lists that must
// agree with it, each read from its own place: the flags `avhmm mfcc --help` prints (with
// their defaults), the options createFrontEnd accepts (and the ones it refuses), the keys of
// a model file's frontend.mfcc (the shipped model, written by the CLI) and of the wasm
// model info, and the package's TypeScript MfccOptions.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import { existsSync, readFileSync } from 'node:fs';
import path from 'node:path';

import { cliPath, importAvhmm, root } from '../support/paths.mjs';

const { loadAvhmm } = await importAvhmm();
const avhmm = await loadAvhmm();
const fields = avhmm.mfccFields();

test('the table: snake_case names with units, camelCase JS names, the core defaults', () => {
  assert.ok(fields.length >= 18, `${fields.length} fields`);
  for (const f of fields) {
    assert.match(f.name, /^[a-z][a-z0-9_]*$/, f.name);
    assert.equal(f.js, f.name.replace(/_(.)/g, (_, c) => c.toUpperCase()));
    if (f.unit === 'Hz') assert.ok(f.name.endsWith('_hz'), `${f.name}: unit Hz, not in the name`);
    if (f.unit === 's') assert.ok(f.name.endsWith('_s'), `${f.name}: unit s, not in the name`);
    assert.ok(f.help.length > 0, `${f.name} has no help`);
  }
  const byName = Object.fromEntries(fields.map((f) => [f.name, f]));
  // The defaults documented in mfcc_options.h (the paper's features).
  assert.equal(byName.sample_rate_hz.default, 11025);
  assert.equal(byName.frame_rate_hz.default, 30);
  assert.equal(byName.high_freq_hz.default, 5512.5);
  assert.equal(byName.num_ceps.default, 11);
  assert.equal(byName.include_c0.default, false);
  assert.deepEqual(byName.window_type.choices, ['hamming', 'hann']);
  assert.equal(byName.window_type.default, 'hamming');
});

test('avhmm mfcc --help has a flag for each field that names one, with the field\'s default', { skip: existsSync(cliPath) ? false : 'native CLI not built' }, () => {
  const help = execFileSync(cliPath, ['mfcc', '--help'], { encoding: 'utf8' });
  const flags = new Set([...help.matchAll(/(?:^|[\s,])(--[a-z0-9][a-z0-9-]*)/gm)].map((m) => m[1]));
  const own = ['--help', '--output', '--context', '--htk'];  // the command's own: not MfccOptions fields
  const expected = fields.filter((f) => f.flag).map((f) => f.flag);
  assert.deepEqual([...flags].filter((f) => !own.includes(f)).sort(), [...expected].sort());
  // CLI11 prints "  --high-freq FLOAT=5512.5    Upper band edge, …", the help on the next
  // line when the first is full.
  const lines = help.split('\n');
  for (const f of fields.filter((x) => x.flag)) {
    const at = lines.findIndex((l) => l.trim().startsWith(`${f.flag} `) || l.trim() === f.flag);
    assert.ok(at >= 0, `${f.flag}: no help line`);
    const text = `${lines[at]} ${lines[at + 1].startsWith('   ') && !lines[at + 1].trim().startsWith('-') ? lines[at + 1] : ''}`;
    assert.ok(text.includes(f.help), `${f.flag}: help "${f.help}" not in "${text.trim()}"`);
    if (f.type === 'boolean') continue;  // a switch: no value
    const shown = lines[at].trim().split(/\s+/)[1].match(/=(.*)$/)?.[1];
    assert.equal(f.type === 'choice' ? shown : Number(shown), f.default, `${f.flag}: default in --help ${shown}`);
    if (f.type === 'choice') assert.ok(lines[at].includes(`{${f.choices.join(',')}}`), `${f.flag}: choices`);
  }
});

test('createFrontEnd takes every JS field of the table, by its type, and no other', () => {
  const wrong = { number: 'x', integer: 1.5, unsigned: -1, boolean: 1, choice: 'nope' };
  for (const f of fields) {
    if (f.inJs) {
      avhmm.createFrontEnd({ [f.js]: f.default }).dispose();
      assert.throws(() => avhmm.createFrontEnd({ [f.js]: wrong[f.type] }), { message: new RegExp(`^front end: option ${f.js} must be`) });
    } else {
      assert.throws(() => avhmm.createFrontEnd({ [f.js]: f.default }), { message: `front end: option '${f.js}' is unknown` });
    }
  }
  // A field's value arrives: the frame rate and window set through the table frame as asked.
  const fe = avhmm.createFrontEnd({ sampleRateHz: 16000, frameRateHz: 25, windowLengthS: 0.025, fftLength: 1024 });
  assert.deepEqual([fe.info.hopSamples, fe.info.windowLength, fe.info.fftLength], [640, 400, 1024]);
  fe.dispose();
});

test('the model file stores the fields the table says it does, and the model info shows them in camelCase', () => {
  const json = readFileSync(path.join(root, 'models/default.json'), 'utf8');
  const inFile = fields.filter((f) => f.inFile);
  assert.deepEqual(Object.keys(JSON.parse(json).frontend.mfcc).sort(), inFile.map((f) => f.name).sort());
  const model = avhmm.loadModel(json, readFileSync(path.join(root, 'models/default.bin')));
  assert.deepEqual(Object.keys(model.info.mfcc).sort(), inFile.map((f) => f.js).sort());
  model.dispose();
});

test('the package types declare MfccOptions as the table\'s JS fields, in order, with their types', () => {
  const types = readFileSync(path.join(root, 'tools/package/template/index.d.ts'), 'utf8');
  const body = types.match(/export interface MfccOptions \{([\s\S]*?)\n\}/)[1];
  const declared = [...body.matchAll(/^ {2}(\w+)\??: ([^;]+);/gm)].map((m) => ({ js: m[1], type: m[2] }));
  const js = fields.filter((f) => f.inJs);
  assert.deepEqual(declared.map((d) => d.js), js.map((f) => f.js));
  const tsType = (f) => (f.type === 'boolean' ? 'boolean' : f.type === 'choice' ? f.choices.map((c) => `'${c}'`).join(' | ') : 'number');
  declared.forEach((d, i) => assert.equal(d.type, tsType(js[i]), d.js));
});
