// The face mesh prepared for MPEG-4 animation, without three.js (Node tests use it too):
// MediaPipe's canonical face (build/face/canonical_face_mesh.json, see
// tools/face/extract_face_mesh.mjs) plus its feature-point annotation (feature_points.json).
//
// Preparation: the triangles spanning the mouth and the eyes are removed (the canonical
// mesh covers them), so the mouth can open onto a cavity and eyeballs show through; the
// canonical mesh's lips are parted by ~5 mm, so the neutral face closes them (MPEG-4's
// neutral face has the lips in contact) by half the gap from each side; then the FAPUs are
// measured on that neutral face with the closed forms of Annex C (fapu.h in the core):
// MNS0 = 9.15.y − 2.2.y, MW0 = 8.3.x − 8.4.x, ES0 = 3.5.x − 3.6.x (pupils = eye-contour centres).
import { FapDeformer } from './FapDeformer.js';
import { MeshGraph } from './MeshGraph.js';

function centroid(positions, vertices) {
  const c = [0, 0, 0];
  for (const v of vertices) for (let a = 0; a < 3; a++) c[a] += positions[3 * v + a] / vertices.length;
  return c;
}

function insidePolygon(x, y, polygon) {
  let inside = false;
  for (let i = 0, j = polygon.length - 1; i < polygon.length; j = i++) {
    const [xi, yi] = polygon[i], [xj, yj] = polygon[j];
    if ((yi > y) !== (yj > y) && x < ((xj - xi) * (y - yi)) / (yj - yi) + xi) inside = !inside;
  }
  return inside;
}

export class FaceModel {
  /**
   * @param {{positions:number[], uvs:number[], indices:number[]}} mesh the extracted canonical mesh
   * @param {object} annotation feature_points.json
   * @param {Array} fapTable the core's FAP table (avhmm.fapTable())
   */
  constructor(mesh, annotation, fapTable) {
    this.annotation = annotation;
    this.featurePoints = { ...annotation.feature_points };
    const raw = Float32Array.from(mesh.positions);
    this.count = raw.length / 3;
    this.uvs = Float32Array.from(mesh.uvs);
    this.indices = this.cutOpenings(mesh.indices, raw);
    const graph = new MeshGraph(raw, this.indices);
    this.positions = this.closeLips(raw, graph, fapTable);
    this.graph = new MeshGraph(this.positions, this.indices);
    this.fapu = this.measureFapu();
    this.deformer = new FapDeformer({
      positions: this.positions, indices: this.indices, featurePoints: this.featurePoints,
      fapTable, fapu: this.fapu, graph: this.graph, lips: this.lips(),
    });
    this.eyes = ['eye_left', 'eye_right'].map((name) => this.eyeOpening(annotation[name]));
    this.colors = this.skinColors();
  }

  /** Drops the triangles whose three corners all lie on one inner-lip or eye contour. */
  cutOpenings(indices, positions) {
    const a = this.annotation;
    const sets = [new Set([...a.inner_lip_upper, ...a.inner_lip_lower]), new Set(a.eye_left), new Set(a.eye_right)];
    const kept = [];
    this.removedTriangles = 0;
    for (let t = 0; t < indices.length; t += 3) {
      const tri = [indices[t], indices[t + 1], indices[t + 2]];
      if (sets.some((s) => tri.every((v) => s.has(v)))) { this.removedTriangles++; continue; }
      kept.push(...tri);
    }
    // Wind triangles counter-clockwise seen from the front (+z), so normals face the viewer.
    const nose = 1;
    let facing = 0;
    for (let t = 0; t < kept.length; t += 3) {
      if (!kept.slice(t, t + 3).includes(nose)) continue;
      const [i, j, k] = kept.slice(t, t + 3).map((v) => 3 * v);
      const ux = positions[j] - positions[i], uy = positions[j + 1] - positions[i + 1];
      const vx = positions[k] - positions[i], vy = positions[k + 1] - positions[i + 1];
      facing += ux * vy - uy * vx;
    }
    if (facing < 0) for (let t = 0; t < kept.length; t += 3) [kept[t + 1], kept[t + 2]] = [kept[t + 2], kept[t + 1]];
    return Uint32Array.from(kept);
  }

  /** The neutral face: lips brought together by half the gap from each side. */
  closeLips(raw, graph, fapTable) {
    const fp = this.featurePoints, y = (v) => raw[3 * v + 1];
    const mns0 = y(fp['9.15']) - y(fp['2.2']), mw0 = raw[3 * fp['8.3']] - raw[3 * fp['8.4']];
    const deformer = new FapDeformer({ positions: raw, indices: this.indices, featurePoints: fp, fapTable, fapu: { mns0, mw0 }, graph });
    const half = (upper, lower) => ((y(fp[upper]) - y(fp[lower])) / 2) * (1024 / mns0);
    // lower_t_* moves the upper lip down, raise_b_* the lower lip up (jaw-free here).
    const faps = { 4: half('2.2', '2.3'), 5: half('2.2', '2.3'), 8: half('2.6', '2.8'), 10: half('2.6', '2.8'),
      9: half('2.7', '2.9'), 11: half('2.7', '2.9') };
    const closed = deformer.deform(faps, new Float32Array(raw.length));
    // What the smooth regions leave open between the contour points, closed per pair.
    const upper = this.annotation.inner_lip_upper, lower = this.annotation.inner_lip_lower;
    for (let i = 1; i < upper.length - 1; i++) {
      const u = 3 * upper[i] + 1, l = 3 * lower[i] + 1, mid = (closed[u] + closed[l]) / 2;
      closed[u] = mid + 0.01; closed[l] = mid - 0.01;
    }
    this.lipGapClosed = y(fp['2.2']) - y(fp['2.3']);
    return closed;
  }

  position(vertex) {
    const p = this.positions;
    return [p[3 * vertex], p[3 * vertex + 1], p[3 * vertex + 2]];
  }

  /** FAPUs of the neutral face (mesh units, cm), with the Annex C closed forms. */
  measureFapu() {
    const fp = this.featurePoints, pos = (name) => this.position(fp[name]);
    const pupilLeft = centroid(this.positions, this.annotation.eye_left);
    const pupilRight = centroid(this.positions, this.annotation.eye_right);
    return {
      mns0: pos('9.15')[1] - pos('2.2')[1],
      mw0: pos('8.3')[0] - pos('8.4')[0],
      es0: pupilLeft[0] - pupilRight[0],
      ens0: pupilLeft[1] - pos('9.15')[1],
      irisd0: pos('3.1')[1] - pos('3.3')[1],
    };
  }

  /** Inner and outer lip contours and the lip vertices (on or between them), for FapDeformer. */
  lips() {
    const a = this.annotation;
    const outer = [...a.outer_lip_upper, ...a.outer_lip_lower.slice(1, -1).reverse()];
    const polygon = outer.map((v) => this.position(v));
    const lip = new Uint8Array(this.count);
    const contours = new Set([...outer, ...a.inner_lip_upper, ...a.inner_lip_lower]);
    for (let v = 0; v < this.count; v++) {
      const [x, y] = this.position(v);
      lip[v] = contours.has(v) || insidePolygon(x, y, polygon) ? 1 : 0;
    }
    return { inner: [...new Set([...a.inner_lip_upper, ...a.inner_lip_lower])], outer: [...new Set(outer)], lip };
  }

  /** Centre, width and depth of an eye opening, for the eyeball behind it. */
  eyeOpening(contour) {
    const c = centroid(this.positions, contour);
    let minX = Infinity, maxX = -Infinity, minY = Infinity, maxY = -Infinity;
    for (const v of contour) {
      const [x, y] = this.position(v);
      minX = Math.min(minX, x); maxX = Math.max(maxX, x); minY = Math.min(minY, y); maxY = Math.max(maxY, y);
    }
    return { centre: c, width: maxX - minX, height: maxY - minY };
  }

  /** Vertex colours [3V] (linear RGB): skin, redder lips, darker brows, a little cheek colour. */
  skinColors() {
    const a = this.annotation, colors = new Float32Array(3 * this.count);
    const outer = [...a.outer_lip_upper, ...a.outer_lip_lower.slice(1, -1).reverse()].map((v) => this.position(v));
    const skin = [0.74, 0.45, 0.33], lip = [0.46, 0.12, 0.11], brow = [0.16, 0.09, 0.06];
    const brows = new Set([...a.brow_left, ...a.brow_right]);
    const cheeks = [this.position(205), this.position(425)];
    const contour = new Set([...a.outer_lip_upper, ...a.outer_lip_lower]);
    for (let v = 0; v < this.count; v++) {
      const [x, y, z] = this.position(v);
      let c = skin.slice();
      for (const ch of cheeks) {
        const d = Math.hypot(x - ch[0], y - ch[1], z - ch[2]);
        const t = 0.25 * Math.max(0, 1 - d / 2.5);
        c = c.map((s, i) => s * (1 - t) + [0.85, 0.38, 0.33][i] * t);
      }
      let t = 0;
      if (contour.has(v)) t = 0.55;
      else if (insidePolygon(x, y, outer)) t = 1;
      if (brows.has(v)) c = c.map((s, i) => 0.2 * s + 0.8 * brow[i]);
      for (let i = 0; i < 3; i++) colors[3 * v + i] = c[i] * (1 - t) + lip[i] * t;
    }
    return colors;
  }
}
