// A glTF avatar whose mouth is driven by named morph targets: ARKit blendshapes (jawOpen,
// mouthSmileLeft, ...) or, when it has none of those, the Oculus visemes (viseme_aa, ...).
// Loaded with three.js's GLTFLoader, rendered on its own canvas, framed on the meshes that
// carry the morph targets (the head of a full-body avatar).
//
//   import { GltfAvatar } from './avatar/GltfAvatar.js';
//   const avatar = new GltfAvatar(canvas, { data: arrayBuffer, name: 'me.glb' });  // or { url }
//   await avatar.ready;     // rejects with a readable Error (not a GLB, broken file, HTTP error)
//   avatar.report;          // {drives: 'arkit'|'visemes'|null, arkit: {found, missing}, visemes: {found, missing}}
//   avatar.setWeights({ jawOpen: 0.4 }, { aa: 0.7 });  // frame.blendshapes, frame.visemes; absent names = 0
//   avatar.influence('jawOpen');  // the weight on the model now (tests)
//   avatar.dispose();
//
// Like MpegFace it renders on demand: setWeights() schedules one frame.
import * as THREE from 'three';
import { GLTFLoader } from 'three/addons/loaders/GLTFLoader.js';

import { ARKIT_MOUTH_BLENDSHAPES, OCULUS_VISEMES, matchMorphNames } from './morphNames.js';

async function fetchBytes(url) {
  let response;
  try {
    response = await fetch(url);
  } catch (error) {
    throw new Error(`cannot load the avatar ${url}: ${error.message}`);
  }
  if (!response.ok) throw new Error(`cannot load the avatar ${url}: HTTP ${response.status}`);
  return response.arrayBuffer();
}

/** Checks the GLB header (glTF 2.0 spec, GLB format) so a wrong file gets a plain message, not a parser's. */
function checkGlb(bytes, name) {
  if (bytes.byteLength < 20) throw new Error(`${name} is not a glTF binary: only ${bytes.byteLength} bytes`);
  const view = new DataView(bytes);
  const magic = String.fromCharCode(...new Uint8Array(bytes, 0, 4));
  if (magic !== 'glTF') {
    if (magic.trimStart().startsWith('{')) return;  // a .gltf JSON file: the loader reads it (without external buffers)
    throw new Error(`${name} is not a glTF binary: it starts with ${JSON.stringify(magic)}, a .glb starts with "glTF"`);
  }
  const version = view.getUint32(4, true), length = view.getUint32(8, true);
  if (version !== 2) throw new Error(`${name}: glTF binary version ${version}; only version 2 is supported`);
  if (length > bytes.byteLength) throw new Error(`${name} is cut short: its header says ${length} bytes, the file has ${bytes.byteLength}`);
}

export class GltfAvatar {
  /**
   * @param {HTMLCanvasElement} canvas
   * @param {object} o
   * @param {ArrayBuffer} [o.data] the GLB bytes (or `url`)
   * @param {string} [o.url]
   * @param {string} [o.name] for messages (default: the URL's last part)
   * @param {string[]} [o.blendshapes] the ARKit names to drive (default: the jaw and mouth ones)
   * @param {string[]} [o.visemes] the viseme names to drive (default: the 15 Oculus visemes)
   * @param {number} [o.pixelRatio] default 1
   */
  constructor(canvas, { data, url, name, blendshapes = ARKIT_MOUTH_BLENDSHAPES, visemes = OCULUS_VISEMES, pixelRatio = 1 } = {}) {
    this.canvas = canvas;
    this.name = name ?? (url ? url.split('/').pop() : 'avatar.glb');
    this.wanted = { arkit: blendshapes, visemes };
    this.pixelRatio = pixelRatio;
    this.frameRequest = 0;
    this.disposed = false;
    this.weights = { arkit: {}, visemes: {} };
    this.ready = this.load(data, url);
  }

  async load(data, url) {
    const bytes = data ?? await fetchBytes(url);
    checkGlb(bytes, this.name);
    let gltf;
    try {
      gltf = await new GLTFLoader().parseAsync(bytes, '');
    } catch (error) {
      throw new Error(`${this.name} is not a readable glTF file: ${error?.message ?? error}`);
    }
    if (this.disposed) return this;
    // A document the parser accepts may still have no scene to show (no "scenes", or one it cannot build).
    if (!gltf?.scene) throw new Error(`${this.name} has no scene to show (its "scenes" list is missing or empty)`);
    this.gltf = gltf;
    this.findMorphTargets(gltf.scene);
    this.buildScene(gltf.scene);
    this.renderNow();
    return this;
  }

  /** Which wanted names the model's meshes have (this.report) and where (this.bindings). */
  findMorphTargets(root) {
    this.morphMeshes = [];
    root.traverse((o) => { if (o.isMesh && o.morphTargetDictionary && o.morphTargetInfluences) this.morphMeshes.push(o); });
    const names = new Set(this.morphMeshes.flatMap((m) => Object.keys(m.morphTargetDictionary)));
    const arkit = matchMorphNames(names, this.wanted.arkit);
    const visemes = matchMorphNames(names, this.wanted.visemes, { viseme: true });
    // One set drives the mouth, never both (ReadyPlayerMe has both; summed they would open it twice).
    const drives = arkit.found.size ? 'arkit' : visemes.found.size ? 'visemes' : null;
    this.report = {
      drives, morphTargets: names.size,
      arkit: { found: [...arkit.found.keys()], missing: arkit.missing },
      visemes: { found: [...visemes.found.keys()], missing: visemes.missing },
    };
    // Per driven name: the [mesh, morph index] pairs it sets (a head and its teeth may share a name).
    this.bindings = new Map();
    const chosen = drives === 'arkit' ? arkit.found : drives === 'visemes' ? visemes.found : new Map();
    for (const [wanted, modelName] of chosen) {
      const pairs = this.morphMeshes.filter((m) => modelName in m.morphTargetDictionary).map((m) => [m, m.morphTargetDictionary[modelName]]);
      this.bindings.set(wanted, pairs);
    }
  }

  /** True when the avatar has morph targets the lip sync can drive. */
  get usable() { return Boolean(this.report?.drives); }

  buildScene(model) {
    const renderer = new THREE.WebGLRenderer({ canvas: this.canvas, antialias: false });
    renderer.setPixelRatio(this.pixelRatio);
    renderer.setSize(this.canvas.clientWidth || this.canvas.width, this.canvas.clientHeight || this.canvas.height, false);
    renderer.outputColorSpace = THREE.SRGBColorSpace;
    this.renderer = renderer;
    const scene = new THREE.Scene();
    scene.background = new THREE.Color(0x1d232b);
    scene.add(new THREE.HemisphereLight(0xfff1e6, 0x403028, 1.2));
    const key = new THREE.DirectionalLight(0xfff4ea, 2.2);
    key.position.set(0.4, 0.5, 1);
    const fill = new THREE.DirectionalLight(0xa8b8ff, 0.6);
    fill.position.set(-0.7, 0.1, 0.6);
    scene.add(key, fill, model);
    this.scene = scene;
    const { width, height } = renderer.getSize(new THREE.Vector2());
    this.camera = new THREE.PerspectiveCamera(27, width / height, 0.01, 100);
    this.frame(model);
    key.position.add(this.target);
    fill.position.add(this.target);
    key.target.position.copy(this.target);
    fill.target.position.copy(this.target);
    scene.add(key.target, fill.target);
  }

  /** Points the camera at the morph-target meshes (the head), from the front (+z, glTF's forward). */
  frame(model) {
    model.updateMatrixWorld(true);
    const box = new THREE.Box3();
    for (const mesh of this.morphMeshes.length ? this.morphMeshes : [model]) box.expandByObject(mesh, true);
    if (box.isEmpty()) box.set(new THREE.Vector3(-0.1, -0.1, -0.1), new THREE.Vector3(0.1, 0.1, 0.1));
    const size = box.getSize(new THREE.Vector3()), centre = box.getCenter(new THREE.Vector3());
    const fov = THREE.MathUtils.degToRad(this.camera.fov);
    const fit = Math.max(size.y, size.x / this.camera.aspect) * 1.15;
    const distance = fit / 2 / Math.tan(fov / 2) + size.z / 2;
    this.target = centre;
    this.camera.position.set(centre.x, centre.y, centre.z + distance);
    this.camera.near = distance / 100;
    this.camera.far = distance * 10;
    this.camera.lookAt(centre);
    this.camera.updateProjectionMatrix();
  }

  /**
   * Sets the mouth: `blendshapes` {ARKit name: weight in [0, 1]} and `visemes` {viseme: weight}
   * (frame.blendshapes, frame.visemes); the set the avatar drives is used, absent names are 0.
   */
  setWeights(blendshapes = {}, visemes = {}) {
    const source = this.report?.drives === 'visemes' ? visemes : blendshapes;
    for (const [name, pairs] of this.bindings ?? []) {
      const v = source?.[name];
      const w = typeof v === 'number' && Number.isFinite(v) ? Math.min(1, Math.max(0, v)) : 0;
      for (const [mesh, index] of pairs) mesh.morphTargetInfluences[index] = w;
    }
    this.requestFrame();
  }

  /** The weight of a driven name on the model now (NaN when the avatar lacks it). */
  influence(name) {
    const pairs = this.bindings?.get(name);
    if (!pairs?.length) return NaN;
    const [mesh, index] = pairs[0];
    return mesh.morphTargetInfluences[index];
  }

  /**
   * The canvas box {x0, y0, x1, y1} (pixels) around the vertices the driven morph targets
   * move, on the neutral shape: the mouth region, for tests and kiosks.
   */
  mouthRegionOnScreen() {
    if (!this.renderer) return null;
    const box = new THREE.Box2(), p = new THREE.Vector3();
    const { width, height } = this.renderer.getSize(new THREE.Vector2());
    for (const pairs of this.bindings.values()) {
      for (const [mesh, index] of pairs) {
        const target = mesh.geometry.morphAttributes.position?.[index];
        const base = mesh.geometry.attributes.position;
        if (!target) continue;
        const relative = mesh.geometry.morphTargetsRelative;
        for (let v = 0; v < base.count; v++) {
          const dx = target.getX(v) - (relative ? 0 : base.getX(v)), dy = target.getY(v) - (relative ? 0 : base.getY(v)),
            dz = target.getZ(v) - (relative ? 0 : base.getZ(v));
          if (Math.hypot(dx, dy, dz) === 0) continue;
          p.fromBufferAttribute(base, v).applyMatrix4(mesh.matrixWorld).project(this.camera);
          box.expandByPoint(new THREE.Vector2(((p.x + 1) / 2) * width, ((1 - p.y) / 2) * height));
        }
      }
    }
    return box.isEmpty() ? null : { x0: box.min.x, y0: box.min.y, x1: box.max.x, y1: box.max.y };
  }

  requestFrame() {
    if (this.frameRequest || this.disposed || !this.renderer) return;
    this.frameRequest = requestAnimationFrame(() => {
      this.frameRequest = 0;
      this.renderNow();
    });
  }

  /** Renders one frame synchronously. */
  renderNow() {
    if (!this.renderer || this.disposed) return;
    this.renderer.render(this.scene, this.camera);
  }

  dispose() {
    this.disposed = true;
    if (this.frameRequest) cancelAnimationFrame(this.frameRequest);
    this.frameRequest = 0;
    this.gltf?.scene.traverse((o) => {
      if (!o.isMesh) return;
      o.geometry.dispose();
      for (const material of [].concat(o.material)) {
        for (const value of Object.values(material)) if (value?.isTexture) value.dispose();
        material.dispose();
      }
    });
    // The context is ours (made on this canvas): give it back now, as pages swap avatars and browsers cap live contexts.
    this.renderer?.forceContextLoss();
    this.renderer?.dispose();
    this.renderer = null;
  }
}
