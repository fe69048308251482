// An MPEG-4 face driven by FAPs, rendered with three.js: MediaPipe's canonical face mesh
// (Apache-2.0) with its feature points annotated (feature_points.json), deformed per FAP on
// the CPU (FapDeformer), with eyes, a mouth cavity, teeth, gums and tongue, skin and lips.
//
//   import { MpegFace } from './face/MpegFace.js';
//   const face = new MpegFace(canvas, { fapTable: avhmm.fapTable() });
//   await face.ready;                 // rejects with a readable Error if the mesh cannot load
//   face.setFaps({ 3: 600, 53: 80 }); // FAP id → value in FAPU; ids not given are 0 (neutral)
//   face.featurePointOnScreen('2.1'); // {x, y} canvas pixels of a feature point, as rendered
//   face.dispose();                   // stops the loop, frees GPU resources
//
// The face renders on demand: setFaps() schedules one frame (requestAnimationFrame), so a
// still face costs nothing; renderNow() renders synchronously (tests, benchmarks).
import * as THREE from 'three';

import { EyeBall } from './EyeBall.js';
import { FaceModel } from './FaceModel.js';
import { HeadShell } from './HeadShell.js';
import { MouthInterior } from './MouthInterior.js';
import { VertexLitMaterial } from './VertexLitMaterial.js';

const defaultUrls = {
  meshUrl: '/face-data/canonical_face_mesh.json',
  annotationUrl: new URL('./feature_points.json', import.meta.url).href,
};

async function fetchJson(url, what) {
  let response;
  try {
    response = await fetch(url);
  } catch (error) {
    throw new Error(`cannot load the ${what} (${url}): ${error.message}`);
  }
  if (!response.ok) {
    throw new Error(`cannot load the ${what} (${url}): HTTP ${response.status}` +
      (what === 'face mesh' ? ' — run `make` (tools/face/extract_face_mesh.mjs extracts it from @mediapipe/face_mesh)' : ''));
  }
  return response.json();
}

export class MpegFace {
  /**
   * @param {HTMLCanvasElement} canvas
   * @param {{fapTable: Array, meshUrl?: string, annotationUrl?: string, pixelRatio?: number, antialias?: boolean}} options
   *   antialias: MSAA (default: on, except on software WebGL); pixelRatio: default 1
   */
  constructor(canvas, options) {
    if (!options?.fapTable) throw new Error('MpegFace needs options.fapTable (avhmm.fapTable())');
    this.canvas = canvas;
    this.options = { ...defaultUrls, ...options };
    this.faps = {};
    this.frameRequest = 0;
    this.disposed = false;
    this.ready = this.load();
  }

  async load() {
    // Fetched at once, reported in a fixed order (the mesh first): the message never depends
    // on which request fails first.
    const meshPart = fetchJson(this.options.meshUrl, 'face mesh');
    const annotationPart = fetchJson(this.options.annotationUrl, 'feature-point annotation');
    annotationPart.catch(() => {});
    const mesh = await meshPart;
    const annotation = await annotationPart;
    if (this.disposed) return this;
    this.model = new FaceModel(mesh, annotation, this.options.fapTable);
    this.buildScene();
    this.renderNow();
    return this;
  }

  buildScene() {
    const model = this.model;
    // MSAA doubles the frame time of software WebGL (SwiftShader): on by default only on a GPU.
    const antialias = this.options.antialias ?? !MpegFace.softwareRenderer();
    const renderer = new THREE.WebGLRenderer({ canvas: this.canvas, antialias });
    renderer.setPixelRatio(this.options.pixelRatio ?? 1);
    renderer.setSize(this.canvas.clientWidth || this.canvas.width, this.canvas.clientHeight || this.canvas.height, false);
    renderer.outputColorSpace = THREE.SRGBColorSpace;
    this.renderer = renderer;

    const scene = new THREE.Scene();
    scene.background = new THREE.Color(0x1d232b);
    this.scene = scene;
    const { width, height } = renderer.getSize(new THREE.Vector2());
    this.camera = new THREE.PerspectiveCamera(27, width / height, 1, 300);
    this.camera.position.set(0, -1.2, 50);
    this.camera.lookAt(0, -1.2, 0);

    scene.add(new THREE.HemisphereLight(0xfff1e6, 0x403028, 0.6));
    const key = new THREE.DirectionalLight(0xfff4ea, 2.4);
    key.position.set(14, 16, 34);
    const fill = new THREE.DirectionalLight(0xa8b8ff, 0.7);
    fill.position.set(-22, 2, 20);
    scene.add(key, fill);

    const geometry = new THREE.BufferGeometry();
    this.positions = new Float32Array(model.positions);
    this.positionAttribute = new THREE.BufferAttribute(this.positions, 3).setUsage(THREE.DynamicDrawUsage);
    geometry.setAttribute('position', this.positionAttribute);
    geometry.setAttribute('color', new THREE.BufferAttribute(model.colors, 3));
    geometry.setAttribute('uv', new THREE.BufferAttribute(model.uvs, 2));
    geometry.setIndex(new THREE.BufferAttribute(model.indices, 1));
    geometry.computeVertexNormals();
    this.geometry = geometry;
    this.skin = new VertexLitMaterial(this.camera);
    this.faceMesh = new THREE.Mesh(geometry, this.skin);
    this.faceMesh.renderOrder = -1;  // first, so the depth test spares shading what it hides
    scene.add(this.faceMesh);

    const fp = (name) => model.position(model.featurePoints[name]);
    this.eyes = model.eyes.map((opening) => new EyeBall(opening, this.camera));
    this.eyes.forEach((eye) => scene.add(eye.group));
    this.mouth = new MouthInterior({ upperLip: fp('2.2'), mw0: model.fapu.mw0, pivot: model.deformer.pivot, camera: this.camera });
    scene.add(this.mouth.group);
    const skinColor = new THREE.Color().fromArray(model.colors, 3 * model.featurePoints['9.15']);
    let halfWidth = 0;
    for (let v = 0; v < model.count; v++) halfWidth = Math.max(halfWidth, Math.abs(model.positions[3 * v]));
    this.head = new HeadShell({ skinColor, chin: fp('2.1'), forehead: model.position(10), halfWidth, camera: this.camera });
    scene.add(this.head.group);
  }

  /** True when WebGL runs on a software rasteriser (SwiftShader, llvmpipe). */
  static softwareRenderer() {
    const gl = document.createElement('canvas').getContext('webgl');
    if (!gl) return false;
    const info = gl.getExtension('WEBGL_debug_renderer_info');
    const name = info ? gl.getParameter(info.UNMASKED_RENDERER_WEBGL) : gl.getParameter(gl.RENDERER);
    gl.getExtension('WEBGL_lose_context')?.loseContext();
    return /swiftshader|llvmpipe|software/i.test(String(name));
  }

  /** Sets the FAPs ({id: value in FAPU}; missing ids are 0) and schedules a frame. */
  setFaps(faps) {
    this.faps = { ...faps };
    this.requestFrame();
  }

  requestFrame() {
    if (this.frameRequest || this.disposed || !this.renderer) return;
    this.frameRequest = requestAnimationFrame(() => {
      this.frameRequest = 0;
      this.renderNow();
    });
  }

  /** Deforms the mesh for the current FAPs and renders one frame synchronously. */
  renderNow() {
    if (!this.renderer || this.disposed) return;
    const deformer = this.model.deformer;
    deformer.deform(this.faps, this.positions);
    this.positionAttribute.needsUpdate = true;
    this.geometry.computeVertexNormals();
    this.mouth.setJaw(deformer.jaw.angle, deformer.jaw.shift);
    this.renderer.render(this.scene, this.camera);
  }

  /** Canvas pixel position {x, y} of feature point `name` on the current (deformed) face. */
  featurePointOnScreen(name) {
    const v = this.model.featurePoints[name];
    if (v === undefined) return null;
    const p = new THREE.Vector3(this.positions[3 * v], this.positions[3 * v + 1], this.positions[3 * v + 2]).project(this.camera);
    const { width, height } = this.renderer.getSize(new THREE.Vector2());
    return { x: ((p.x + 1) / 2) * width, y: ((1 - p.y) / 2) * height };
  }

  /** FAPUs of the face (mesh units, cm): {mns0, mw0, es0, ens0, irisd0}. */
  get fapu() { return this.model?.fapu; }

  dispose() {
    this.disposed = true;
    if (this.frameRequest) cancelAnimationFrame(this.frameRequest);
    this.frameRequest = 0;
    if (!this.renderer) return;
    this.eyes.forEach((eye) => eye.dispose());
    this.mouth.dispose();
    this.head.dispose();
    this.geometry.dispose();
    this.skin.dispose();
    this.renderer.dispose();
    this.renderer = null;
  }
}
