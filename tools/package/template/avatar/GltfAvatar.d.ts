// Types of avhmm-lipsync/avatar/GltfAvatar.js: a glTF/GLB avatar whose ARKit or viseme morph
// targets frame.blendshapes / frame.visemes drive (three.js GLTFLoader).
import type { BlendshapeName, Blendshapes, VisemeName, Visemes } from '../index.js';

export interface GltfAvatarOptions {
  /** The GLB (or .gltf with embedded buffers) bytes; or give `url`. */
  data?: ArrayBuffer;
  url?: string;
  /** For messages (default: the URL's last part). */
  name?: string;
  /** The ARKit names to drive (default: the jaw and mouth ones). */
  blendshapes?: BlendshapeName[];
  /** The visemes to drive (default: all 15). */
  visemes?: VisemeName[];
  /** Renderer pixel ratio (default 1). */
  pixelRatio?: number;
}

export interface MorphTargetReport {
  /** Which set drives the mouth: the ARKit names when the model has any, else the visemes, else none. */
  drives: 'arkit' | 'visemes' | null;
  /** How many distinct morph target names the model has. */
  morphTargets: number;
  arkit: { found: string[]; missing: string[] };
  visemes: { found: string[]; missing: string[] };
}

/** The avatar on a canvas; renders on demand (setWeights schedules one frame). */
export class GltfAvatar {
  constructor(canvas: HTMLCanvasElement, options: GltfAvatarOptions);
  /** Resolves when loaded and drawn; rejects with a readable Error (not a GLB, broken file, HTTP error). */
  readonly ready: Promise<GltfAvatar>;
  /** Which names the model has and lacks (after ready). */
  readonly report: MorphTargetReport;
  /** True when the avatar has morph targets the lip sync can drive. */
  readonly usable: boolean;
  /** frame.blendshapes, frame.visemes: the set the avatar drives is used; absent names are 0. */
  setWeights(blendshapes?: Partial<Blendshapes> | null, visemes?: Partial<Visemes> | null): void;
  /** The weight on the model now for a driven name (NaN when the avatar lacks it). */
  influence(name: string): number;
  /** Canvas pixels {x0, y0, x1, y1} around what the driven morph targets move (the mouth); null before ready or with none. */
  mouthRegionOnScreen(): { x0: number; y0: number; x1: number; y1: number } | null;
  renderNow(): void;
  dispose(): void;
}
