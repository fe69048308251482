// The place of a glTF avatar on a page that shows the MPEG-4 face: loads a GLB into a canvas
// of its own beside the face's, shows it instead of the face when it has morph targets the
// lip sync drives, and otherwise leaves the face in place and says why. Shared by the demo
// page and the FAP player.
//
//   const slot = new AvatarSlot({ faceCanvas, statusLine, avhmm });
//   const outcome = await slot.load({ url });   // or { data: arrayBuffer, name }
//   // outcome: {state: 'ready' | 'fallback' | 'error', text}; statusLine shows text, data-avatar = state
//   slot.avatar;                    // the GltfAvatar shown, or null (the face is)
//   slot.drive(faps, frame);        // frame.blendshapes / frame.visemes, else the core's mapping of `faps`
//   slot.dispose();
import { GltfAvatar } from './GltfAvatar.js';

export class AvatarSlot {
  /**
   * @param {object} o
   * @param {HTMLCanvasElement} o.faceCanvas the MPEG-4 face's canvas (hidden while an avatar shows)
   * @param {HTMLElement} o.statusLine where the outcome is written
   * @param {object} o.avhmm the wasm module: blendshapeNames(), visemeNames(), fapsToBlendshapes(), fapsToVisemes()
   */
  constructor({ faceCanvas, statusLine, avhmm }) {
    this.faceCanvas = faceCanvas;
    this.statusLine = statusLine;
    this.avhmm = avhmm;
    this.avatar = null;
  }

  say(state, text) {
    this.statusLine.dataset.avatar = state;
    this.statusLine.textContent = text;
    return { state, text };
  }

  /** Loads {url} or {data, name}; shows it if usable (see the file header). */
  async load(source) {
    const name = source.name ?? String(source.url).split('/').pop();
    this.say('loading', `Loading the avatar ${name}…`);
    const canvas = Object.assign(document.createElement('canvas'), { width: this.faceCanvas.width, height: this.faceCanvas.height });
    canvas.className = this.faceCanvas.className;
    // The jaw and mouth names the core computes (it leaves the others at 0): the report lists what speech moves.
    const blendshapes = this.avhmm.blendshapeNames?.().filter((n) => /^(jaw|mouth)/.test(n));
    const avatar = new GltfAvatar(canvas, { ...source, name, blendshapes, visemes: this.avhmm.visemeNames?.() });
    const instead = this.avatar ? `keeping the avatar ${this.avatar.name}` : 'showing the MPEG-4 face';
    try {
      await avatar.ready;
    } catch (error) {
      avatar.dispose();
      return { ...this.say('error', `The avatar ${name} could not be loaded (${instead}): ${error.message}`),
        error: `The avatar ${name} could not be loaded: ${error.message}` };
    }
    if (!avatar.usable) {
      avatar.dispose();
      return this.say('fallback', `${name} has no morph targets named as ARKit blendshapes (jawOpen, mouthSmileLeft, …) or Oculus visemes ` +
        `(viseme_aa, …) (${avatar.report.morphTargets} morph targets in all): ${instead} instead.`);
    }
    this.remove();
    canvas.id = 'avatar';
    this.avatar = avatar;
    this.faceCanvas.style.display = 'none';
    this.faceCanvas.after(canvas);
    const r = avatar.report, kind = r.drives === 'arkit' ? 'ARKit blendshapes' : 'visemes', part = r[r.drives];
    return this.say('ready', `Avatar ${name}: drives ${part.found.length} of ${part.found.length + part.missing.length} ${kind}` +
      (part.missing.length ? ` (missing: ${part.missing.join(', ')})` : '') + '.');
  }

  /** Drives the avatar from a frame's weights, or from the core's mapping of `faps` when it carries none. */
  drive(faps, { blendshapes, visemes } = {}) {
    if (!this.avatar) return;
    if (!blendshapes && !visemes) {
      if (this.avatar.report.drives === 'visemes') visemes = this.avhmm.fapsToVisemes?.(faps);
      else blendshapes = this.avhmm.fapsToBlendshapes?.(faps);
    }
    this.avatar.setWeights(blendshapes ?? {}, visemes ?? {});
  }

  /** Takes the avatar away and shows the face again. */
  remove() {
    if (!this.avatar) return;
    this.avatar.canvas.remove();
    this.avatar.dispose();
    this.avatar = null;
    this.faceCanvas.style.display = '';
  }

  dispose() { this.remove(); }
}
