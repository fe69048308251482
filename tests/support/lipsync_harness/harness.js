// The browser side of tests/browser/lipsync_api.test.mjs: createLipSync, a recorder of any
// node (an AudioWorklet tap on the context clock), the face's jaw sampled every 10 ms, and a
// lip sync's events, returned in forms page.evaluate can hand back to Node.
export { createLipSync, loadModel } from '/engine.js';
export { decodePcm16Wav } from '/app/audio.js';

const added = new WeakMap();

/** Records `node` from now on: {stop() → Promise<{startTime (context s of sample 0), rate, samples: base64 Float32}>}. */
export async function record(context, node) {
  if (!added.has(context)) added.set(context, context.audioWorklet.addModule(new URL('./recorder_worklet.js', import.meta.url).href));
  await added.get(context);
  const tap = new AudioWorkletNode(context, 'test-recorder', { numberOfInputs: 1, numberOfOutputs: 1, channelCount: 1, channelCountMode: 'explicit' });
  const blocks = [];
  let startFrame = -1, finished;
  const done = new Promise((resolve) => { finished = resolve; });
  tap.port.onmessage = ({ data }) => {
    if (data.startFrame !== undefined) startFrame = data.startFrame;
    if (data.samples) blocks.push(data.samples);
    if (data.done) finished();
  };
  node.connect(tap);
  tap.connect(context.destination);
  return {
    async stop() {
      tap.port.postMessage('stop');
      await done;
      node.disconnect(tap);
      tap.disconnect();
      const total = blocks.reduce((n, b) => n + b.length, 0), all = new Float32Array(total);
      let at = 0;
      for (const b of blocks) { all.set(b, at); at += b.length; }
      return { startTime: startFrame / context.sampleRate, rate: context.sampleRate, samples: toBase64(all) };
    },
  };
}

export function toBase64(floats) {
  const bytes = new Uint8Array(floats.buffer, floats.byteOffset, floats.byteLength);
  let s = '';
  for (let i = 0; i < bytes.length; i += 0x8000) s += String.fromCharCode.apply(null, bytes.subarray(i, i + 0x8000));
  return btoa(s);
}

/** sync.frameAt(context.currentTime) every 10 ms: {stop() → [[t, jawOpen, late], …]}. */
export function sampleJaw(context, sync) {
  const track = [];
  const timer = setInterval(() => {
    const t = context.currentTime, f = sync.frameAt(t);
    if (f) track.push([t, f.blendshapes.jawOpen, f.late]);
  }, 10);
  return { stop: () => { clearInterval(timer); return track; } };
}

/** Every event of a lip sync: [[type, message, context time], …]. */
export function collectEvents(sync, context) {
  const events = [];
  for (const type of ['error', 'ended', 'stalled', 'resumed', 'underrun', 'notice']) {
    sync.addEventListener(type, (e) => events.push([type, e.message, context.currentTime]));
  }
  return events;
}

/** The frames as made (onFrame): [[index, jawOpen, contextTime], …]. */
export function collectFrames(sync) {
  const frames = [];
  sync.onFrame((f) => frames.push([f.index, f.blendshapes.jawOpen, f.contextTime]));
  return frames;
}

/** Resolves once context.currentTime has reached t (polled: the context clock, not the wall's). */
export async function untilContextTime(context, t, timeoutMs = 60000) {
  const end = performance.now() + timeoutMs;
  while (context.currentTime < t && performance.now() < end) await new Promise((r) => setTimeout(r, 20));
}

/** A seeded generator in [0, 1) (the chunk sizes and delivery times of the pushPcm test). */
export function random(seed) {
  let s = seed >>> 0;
  return () => { s = (Math.imul(s, 1664525) + 1013904223) >>> 0; return s / 2 ** 32; };
}

// A WebRTC loopback in the page: the demo's own (two RTCPeerConnections, `stream` sent by one).
export { webrtcLoopback as loopback } from '/app/stream.js';
