// How the avatar driver recognises a model's morph target names (web/avatar/morphNames.js):
// the spellings exporters and avatar makers use for the ARKit blendshapes and the visemes.
import { test } from 'node:test';
import assert from 'node:assert/strict';

import { ARKIT_BLENDSHAPES, ARKIT_MOUTH_BLENDSHAPES, OCULUS_VISEMES, matchMorphNames, morphKey } from '../../web/avatar/morphNames.js';
import { importAvhmm } from '../support/paths.mjs';

test('the name lists are the core\'s (as sets: the core orders them as Live Link Face does)', async () => {
  const avhmm = await (await importAvhmm()).loadAvhmm();
  assert.deepEqual([...ARKIT_BLENDSHAPES].sort(), [...avhmm.blendshapeNames()].sort());
  assert.deepEqual(OCULUS_VISEMES, [...avhmm.visemeNames()]);
  assert.equal(ARKIT_MOUTH_BLENDSHAPES.length, 27);
});

test('ARKit names match across case, separators, namespaces and _L/_R', () => {
  const model = ['blendShape1.jawOpen', 'ARKit:MouthSmileLeft', 'mouthSmile_R', 'mouth-funnel', 'Mouth Pucker', 'eyeBlinkLeft', 'Key 1'];
  const { found, missing } = matchMorphNames(model, ['jawOpen', 'mouthSmileLeft', 'mouthSmileRight', 'mouthFunnel', 'mouthPucker', 'mouthClose']);
  assert.deepEqual(Object.fromEntries(found), { jawOpen: 'blendShape1.jawOpen', mouthSmileLeft: 'ARKit:MouthSmileLeft',
    mouthSmileRight: 'mouthSmile_R', mouthFunnel: 'mouth-funnel', mouthPucker: 'Mouth Pucker' });
  assert.deepEqual(missing, ['mouthClose']);
});

test('visemes match with or without ReadyPlayerMe\'s viseme_ prefix, and only when asked for', () => {
  const model = ['viseme_sil', 'viseme_PP', 'VISEME_aa', 'oh', 'jawOpen'];
  const { found, missing } = matchMorphNames(model, OCULUS_VISEMES, { viseme: true });
  assert.deepEqual(Object.fromEntries(found), { sil: 'viseme_sil', PP: 'viseme_PP', aa: 'VISEME_aa', oh: 'oh' });
  assert.equal(missing.length, 11);
  assert.equal(matchMorphNames(['viseme_aa'], ['aa']).found.size, 0);
  assert.equal(morphKey('mouthSmile_L'), morphKey('mouthSmileLeft'));
  assert.notEqual(morphKey('mouthSmileLeft'), morphKey('mouthSmileRight'));
});
