// The SharedArrayBuffer ring between the capture worklet (writer) and the engine worker
// (reader); layout documented in web/capture_worklet.js. Capacity is a power of two.
export function createRing(capacity = 1 << 17) {  // ~2.7 s at 48 kHz
  if ((capacity & (capacity - 1)) !== 0) throw new Error('ring capacity must be a power of two');
  const ring = { header: new SharedArrayBuffer(64), samples: new SharedArrayBuffer(4 * capacity) };
  // No sample captured yet: -1, not 0, since a context that has not rendered yet captures its
  // first sample at frame 0 (the autoplay file path after the click).
  new Float64Array(ring.header, 0, 4)[2] = -1;
  return ring;
}

export function ringViews(ring) {
  return {
    index: new Int32Array(ring.header, 0, 4),
    times: new Float64Array(ring.header, 0, 4),
    samples: new Float32Array(ring.samples),
  };
}
