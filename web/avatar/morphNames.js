// The morph target names avatars use for the mouth, and how a model's own spelling of them
// is recognised. Plain JS (no three.js), so Node code can use it too.
//
// ARKit: Apple's 52 ARFaceAnchor blendshapes, as ReadyPlayerMe, VRoid exports and
// ARKit-rigged heads name their morph targets (`jawOpen`, `mouthSmileLeft`, ...; Left/Right
// are the face's own sides). Visemes: the 15 Oculus (Meta) lip-sync visemes; ReadyPlayerMe
// names them `viseme_aa`, `viseme_PP`, ...
//
// Matching ignores case, separators and a namespace before the last '.', ':' or '|'
// (Maya/Blender exports: `blendShape1.jawOpen`, `ARKit:jawOpen`), reads `_L`/`_R` as Left/Right,
// and accepts a viseme with or without its `viseme` prefix.

/** The 52 ARKit blendshape names. */
export const ARKIT_BLENDSHAPES = [
  'eyeBlinkLeft', 'eyeLookDownLeft', 'eyeLookInLeft', 'eyeLookOutLeft', 'eyeLookUpLeft', 'eyeSquintLeft', 'eyeWideLeft',
  'eyeBlinkRight', 'eyeLookDownRight', 'eyeLookInRight', 'eyeLookOutRight', 'eyeLookUpRight', 'eyeSquintRight', 'eyeWideRight',
  'jawForward', 'jawLeft', 'jawRight', 'jawOpen',
  'mouthClose', 'mouthFunnel', 'mouthPucker', 'mouthLeft', 'mouthRight', 'mouthSmileLeft', 'mouthSmileRight',
  'mouthFrownLeft', 'mouthFrownRight', 'mouthDimpleLeft', 'mouthDimpleRight', 'mouthStretchLeft', 'mouthStretchRight',
  'mouthRollLower', 'mouthRollUpper', 'mouthShrugLower', 'mouthShrugUpper', 'mouthPressLeft', 'mouthPressRight',
  'mouthLowerDownLeft', 'mouthLowerDownRight', 'mouthUpperUpLeft', 'mouthUpperUpRight',
  'browDownLeft', 'browDownRight', 'browInnerUp', 'browOuterUpLeft', 'browOuterUpRight',
  'cheekPuff', 'cheekSquintLeft', 'cheekSquintRight', 'noseSneerLeft', 'noseSneerRight', 'tongueOut',
];

/** The ARKit names speech moves (jaw and mouth): what lip sync drives by default. */
export const ARKIT_MOUTH_BLENDSHAPES = ARKIT_BLENDSHAPES.filter((name) => /^(jaw|mouth)/.test(name));

/** The 15 Oculus visemes, in their documented order. */
export const OCULUS_VISEMES = ['sil', 'PP', 'FF', 'TH', 'DD', 'kk', 'CH', 'SS', 'nn', 'RR', 'aa', 'E', 'ih', 'oh', 'ou'];

/** The comparison key of a morph target name (see the file header). */
export function morphKey(name) {
  let key = String(name).replace(/^.*[.:|]/, '');
  key = key.replace(/[_\-\s]([LR])$/i, (_, side) => (side.toUpperCase() === 'L' ? 'Left' : 'Right'));
  return key.replace(/[_\-\s]/g, '').toLowerCase();
}

/**
 * Finds `wanted` names among a model's morph target names: returns {found: Map(wanted →
 * the model's name), missing: [wanted names]}. `viseme`: also try the `viseme` prefix.
 */
export function matchMorphNames(modelNames, wanted, { viseme = false } = {}) {
  const byKey = new Map();
  for (const name of modelNames) if (!byKey.has(morphKey(name))) byKey.set(morphKey(name), name);
  const found = new Map(), missing = [];
  for (const name of wanted) {
    const hit = (viseme && byKey.get(morphKey(`viseme_${name}`))) || byKey.get(morphKey(name));
    if (hit) found.set(name, hit);
    else missing.push(name);
  }
  return { found, missing };
}
