// Moves the vertices of a neutral face mesh by MPEG-4 FAPs, on the CPU with buffers
// allocated once. Plain JS (no three.js), so Node tests run it on the real mesh.
//
// Per FAP (Xface's scheme, ../shared/fap.md): its feature point carries a region of
// influence; a vertex at geodesic distance d gets w = ½(1 + cos(π d / R)) (1 at the
// point, 0 at R) and moves by w · value · FAPU along the FAP's direction. R is the
// distance to the neighbouring feature point along the same lip contour, so neighbouring
// raised cosines sum to 1 between their points (equal FAPs move the lip evenly, no bumps).
// Inner-contour FAPs (FPs 2.x) act on the lip's inner part and outer-contour FAPs (8.x) on
// its outer part and the skin around: a lip vertex's share α = d_out / (d_in + d_out) of
// its geodesic distances to the two contours goes to the inner FAPs, 1 − α to the outer. The jaw FAPs
// (3 open_jaw, 14 thrust_jaw, 15 shift_jaw, FP 2.1) move the lower face as a rigid jaw
// blended by a per-vertex jaw weight: open_jaw is a rotation about an effective pivot
// (rotation plus condylar glide, placed so the chin drops about twice as far as it goes
// back), with the angle solved so the chin's vertical drop is exactly value · MNS.
// Lower-lip FAPs then add on top of the jaw, as the core's jaw-relative convention assumes.
//
//   const deformer = new FapDeformer({ positions, indices, featurePoints, fapTable, fapu });
//   deformer.deform({ 3: 600 }, out);   // out: Float32Array [3V]
import { MeshGraph } from './MeshGraph.js';

const JAW_FAPS = new Set([3, 14, 15]);
// The lip feature points in order along each contour (MPEG-4 Annex C layout).
const LIP_CONTOURS = [
  ['2.5', '2.7', '2.2', '2.6', '2.4'], ['2.5', '2.9', '2.3', '2.8', '2.4'],
  ['8.4', '8.6', '8.1', '8.5', '8.3'], ['8.4', '8.8', '8.2', '8.7', '8.3'],
];

function smoothstep(edge0, edge1, x) {
  const t = Math.min(1, Math.max(0, (x - edge0) / (edge1 - edge0)));
  return t * t * (3 - 2 * t);
}

export class FapDeformer {
  /**
   * @param {object} o
   * @param {Float32Array} o.positions neutral vertex positions [3V]
   * @param {Uint32Array|number[]} o.indices triangles [3F]
   * @param {Object<string, number>} o.featurePoints MPEG-4 FP ("8.3") → vertex index
   * @param {Array<{id,axis,sign,unit,featurePoint}>} o.fapTable the core's FAP table (avhmm.fapTable())
   * @param {{mns0:number, mw0:number}} o.fapu neutral-face distances (mesh units)
   * @param {MeshGraph} [o.graph] reuse a graph of the same topology
   * @param {{inner:number[], outer:number[], lip:Uint8Array}} [o.lips] the inner and outer lip
   *   contour vertices and which vertices belong to the lips (between and on the contours)
   */
  constructor({ positions, indices, featurePoints, fapTable, fapu, graph, lips }) {
    this.neutral = Float32Array.from(positions);
    this.count = positions.length / 3;
    this.fapu = fapu;
    this.featurePoints = featurePoints;
    this.graph = graph ?? new MeshGraph(positions, indices);
    this.faps = new Map();  // id → {info, unitLength, direction, vertices, weights}
    const distanceCache = new Map();
    const distances = (vertex) => {
      if (!distanceCache.has(vertex)) distanceCache.set(vertex, this.graph.distancesFrom(vertex));
      return distanceCache.get(vertex);
    };
    this.innerShare = this.lipShares(lips);
    for (const info of fapTable) {
      const vertex = featurePoints[info.featurePoint];
      if (vertex === undefined) continue;
      const unitLength = (info.unit === 'MW' ? fapu.mw0 : fapu.mns0) / 1024;
      const direction = [0, 0, 0];
      direction[info.axis] = info.sign;
      const entry = { info, vertex, unitLength, direction, vertices: new Uint32Array(0), weights: new Float32Array(0) };
      if (!JAW_FAPS.has(info.id)) {
        const radius = this.regionRadius(info.featurePoint, distances);
        const d = distances(vertex);
        const contour = LIP_CONTOURS.findIndex((c) => c.includes(info.featurePoint));
        const share = (v) => (!this.innerShare || contour < 0 ? 1 : contour < 2 ? this.innerShare[v] : 1 - this.innerShare[v]);
        const vertices = [], weights = [];
        for (let v = 0; v < this.count; v++) {
          const w = d[v] < radius ? 0.5 * (1 + Math.cos(Math.PI * d[v] / radius)) * share(v) : 0;
          if (w > 0) { vertices.push(v); weights.push(w); }
        }
        entry.vertices = Uint32Array.from(vertices);
        entry.weights = Float32Array.from(weights);
      }
      this.faps.set(info.id, entry);
    }
    this.computeJaw(distances);
    this.jaw = { angle: 0, shift: [0, 0, 0] };
  }

  /** The inner contour's share α [V] of each lip vertex (0 off the lips; see the header); null without lips. */
  lipShares(lips) {
    if (!lips) return null;
    const share = new Float32Array(this.count);
    const dIn = this.graph.distancesFrom(lips.inner), dOut = this.graph.distancesFrom(lips.outer);
    const inner = new Set(lips.inner);
    for (let v = 0; v < this.count; v++) {
      if (inner.has(v)) share[v] = 1;
      else if (lips.lip[v]) share[v] = dOut[v] / (dIn[v] + dOut[v]);
    }
    return share;
  }

  /**
   * Region radius R of a feature point: the geodesic distance to its nearest neighbour
   * along a lip contour (so neighbouring regions form a partition of unity), else 0.5 MW0.
   */
  regionRadius(fp, distances) {
    const fps = this.featurePoints;
    let radius = Infinity;
    for (const contour of LIP_CONTOURS) {
      const i = contour.indexOf(fp);
      if (i < 0) continue;
      const d = distances(fps[fp]);
      for (const j of [i - 1, i + 1]) {
        const neighbour = fps[contour[j]];
        if (neighbour !== undefined) radius = Math.min(radius, d[neighbour]);
      }
    }
    return Number.isFinite(radius) ? Math.max(radius, 0.15 * this.fapu.mw0) : 0.5 * this.fapu.mw0;
  }

  /** Per-vertex jaw weight and the effective pivot (see the file header). */
  computeJaw(distances) {
    const p = this.neutral, fp = this.featurePoints, { mns0, mw0 } = this.fapu;
    const chin = fp['2.1'];
    this.jawWeight = new Float32Array(this.count);
    if (chin === undefined || fp['2.2'] === undefined || fp['2.3'] === undefined) return;
    const up = distances(fp['2.2']), low = distances(fp['2.3']);
    const cornerY = fp['8.3'] !== undefined && fp['8.4'] !== undefined
      ? (p[3 * fp['8.3'] + 1] + p[3 * fp['8.4'] + 1]) / 2 : p[3 * fp['2.2'] + 1];
    for (let v = 0; v < this.count; v++) {
      const side = smoothstep(-0.25 * mw0, 0.25 * mw0, up[v] - low[v]);    // lower lip side of the mouth
      const below = smoothstep(cornerY + 0.3 * mns0, cornerY - 0.8 * mns0, p[3 * v + 1]);  // below the lip line
      const near = 1 - smoothstep(0.3 * mw0, 0.8 * mw0, Math.min(up[v], low[v]));
      this.jawWeight[v] = near * side + (1 - near) * below;
    }
    this.jawWeight[chin] = 1;
    // Effective pivot: 2·MW0 behind the chin and MW0 above it (chin moves down:back ≈ 2:1).
    this.pivot = [0, p[3 * chin + 1] + mw0, p[3 * chin + 2] - 2 * mw0];
    const ry = p[3 * chin + 1] - this.pivot[1], rz = p[3 * chin + 2] - this.pivot[2];
    this.chinArm = { ry, rz, r: Math.hypot(ry, rz), phi: Math.atan2(rz, ry) };
  }

  /** Jaw rotation angle (rad, about +x) that drops the chin by `drop` (≥ 0, mesh units). */
  jawAngle(drop) {
    if (!this.chinArm || !(drop > 0)) return 0;
    const { ry, r, phi } = this.chinArm;
    const c = Math.max(-1, (ry - drop) / r);
    return Math.acos(c) - phi;
  }

  /**
   * Writes the deformed positions for `faps` ({id: value in FAPU}; absent = 0) into `out`
   * [3V] and returns it. Updates this.jaw ({angle, shift}) for rigid jaw parts (teeth).
   */
  deform(faps, out) {
    const n = this.neutral;
    out.set(n);
    const value = (id) => { const v = faps[id]; return typeof v === 'number' && Number.isFinite(v) ? v : 0; };
    const open = this.faps.get(3), thrust = this.faps.get(14), shift = this.faps.get(15);
    const angle = open ? this.jawAngle(Math.max(0, value(3)) * open.unitLength) : 0;
    const sx = shift ? shift.direction[0] * value(15) * shift.unitLength : 0;
    const sz = thrust ? Math.max(0, value(14)) * thrust.unitLength : 0;
    this.jaw.angle = angle;
    this.jaw.shift[0] = sx; this.jaw.shift[2] = sz;
    if (this.pivot && (angle !== 0 || sx !== 0 || sz !== 0)) {
      const [, py, pz] = this.pivot, w = this.jawWeight;
      for (let v = 0; v < this.count; v++) {
        if (w[v] <= 0) continue;
        const a = angle * w[v], c = Math.cos(a), s = Math.sin(a);
        const y = n[3 * v + 1] - py, z = n[3 * v + 2] - pz;
        out[3 * v] += w[v] * sx;
        out[3 * v + 1] = py + y * c - z * s;
        out[3 * v + 2] = pz + y * s + z * c + w[v] * sz;
      }
    }
    for (const [id, entry] of this.faps) {
      if (JAW_FAPS.has(id)) continue;
      const v = value(id);
      if (v === 0) continue;
      const dx = entry.direction[0] * v * entry.unitLength, dy = entry.direction[1] * v * entry.unitLength,
        dz = entry.direction[2] * v * entry.unitLength;
      const { vertices, weights } = entry;
      for (let k = 0; k < vertices.length; k++) {
        const i = 3 * vertices[k], w = weights[k];
        out[i] += dx * w; out[i + 1] += dy * w; out[i + 2] += dz * w;
      }
    }
    return out;
  }
}
