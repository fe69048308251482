// Types of avhmm-lipsync/face.js: the MPEG-4 face (three.js) that frame.faps drive.
import type { Avhmm, Faps } from './index.js';

/** URL of the bundled face mesh (MediaPipe canonical face model, Apache-2.0). */
export const faceMeshUrl: string;

export interface MpegFaceOptions {
  /** The FAP table of the wasm module: (await getAvhmm()).fapTable(). */
  fapTable: ReturnType<Avhmm['fapTable']>;
  /** The face mesh (default: faceMeshUrl). */
  meshUrl?: string;
  /** The feature-point annotation (default: the bundled face/feature_points.json). */
  annotationUrl?: string;
  /** Renderer pixel ratio (default 1). */
  pixelRatio?: number;
  /** MSAA (default: on, except on software WebGL). */
  antialias?: boolean;
}

/** The face on a canvas; renders on demand (setFaps schedules one frame). */
export class MpegFace {
  constructor(canvas: HTMLCanvasElement, options: MpegFaceOptions);
  /** Resolves when the mesh is loaded and the face drawn; rejects with a readable Error. */
  readonly ready: Promise<MpegFace>;
  /** FAP id → value in FAPU; ids not given are 0 (neutral). */
  setFaps(faps: Faps): void;
  /** Canvas pixels of an MPEG-4 feature point ('2.1', …) as rendered. */
  featurePointOnScreen(point: string): { x: number; y: number };
  /** Renders now (tests, benchmarks). */
  renderNow(): void;
  /** Stops the loop and frees GPU resources. */
  dispose(): void;
}
