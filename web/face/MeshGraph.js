// The edge graph of a triangle mesh and geodesic (shortest edge path) distances on it.
// Distances along the surface keep influence regions from jumping across the open mouth:
// the upper lip's vertices are far from the lower lip's once the mouth is cut open.
export class MeshGraph {
  /**
   * @param {Float32Array|number[]} positions [3V]
   * @param {Uint32Array|number[]} indices [3F] triangles
   */
  constructor(positions, indices) {
    this.count = positions.length / 3;
    const neighbours = Array.from({ length: this.count }, () => new Map());
    const link = (a, b) => {
      const d = Math.hypot(positions[3 * a] - positions[3 * b], positions[3 * a + 1] - positions[3 * b + 1],
        positions[3 * a + 2] - positions[3 * b + 2]);
      neighbours[a].set(b, d);
      neighbours[b].set(a, d);
    };
    for (let t = 0; t < indices.length; t += 3) {
      link(indices[t], indices[t + 1]);
      link(indices[t + 1], indices[t + 2]);
      link(indices[t + 2], indices[t]);
    }
    this.neighbours = neighbours.map((m) => [...m.entries()]);
  }

  /** Geodesic distances [V] from vertex `source` or the nearest of several (Dijkstra; Infinity beyond `maxDistance`). */
  distancesFrom(source, maxDistance = Infinity) {
    const dist = new Float64Array(this.count).fill(Infinity);
    const done = new Uint8Array(this.count);
    for (const s of [].concat(source)) dist[s] = 0;
    // O(V²) selection: V = 468, a few ms per source and no heap to get wrong.
    for (;;) {
      let best = -1;
      for (let v = 0; v < this.count; v++) if (!done[v] && dist[v] < Infinity && (best < 0 || dist[v] < dist[best])) best = v;
      if (best < 0 || dist[best] > maxDistance) break;
      done[best] = 1;
      for (const [n, w] of this.neighbours[best]) if (dist[best] + w < dist[n]) dist[n] = dist[best] + w;
    }
    for (let v = 0; v < this.count; v++) if (dist[v] > maxDistance) dist[v] = Infinity;
    return dist;
  }
}
