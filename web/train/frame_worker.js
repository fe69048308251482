// The training panel's frame keeper: reads every camera frame (a MediaStreamTrackProcessor's
// stream, transferred here, so a busy main thread drops none) and while armed posts each
// frame's pixels (VideoFrame.copyTo: its own format, I420 from most cameras, 1.5 bytes a
// pixel, no encoding; a JPEG encode took 150–400 ms a frame under SwiftShader, slower than
// the camera) with its capture time, for the tracker (track_worker.js, via the page) to work
// through at its own pace. A slow tracker then delays training instead of losing frames.
//
// Capture time: VideoFrame.timestamp (µs) counts on the camera's clock, whose origin is not
// performance's; its offset is taken as the least (receipt − timestamp) seen so far (the
// frame that reached this idle worker quickest), and a frame's capture time is timestamp +
// offset, in absolute ms (performance.timeOrigin + now(), which every realm shares).
//
// In: {readable} once, then 'start' / 'stop'. Out: {pixels: ArrayBuffer, init (the
// VideoFrame init that rebuilds the frame), width, height, time (absolute ms)}.
let armed = false;
let offset = Infinity;

self.onmessage = async ({ data }) => {
  if (data === 'start') { armed = true; return; }
  if (data === 'stop') { armed = false; return; }
  if (!data.readable) return;
  const reader = data.readable.getReader();
  for (;;) {
    const { value: frame, done } = await reader.read();
    if (done) break;
    const receipt = performance.timeOrigin + performance.now();
    offset = Math.min(offset, receipt - frame.timestamp / 1000);
    if (!armed || !frame.format) { frame.close(); continue; }
    try {
      const pixels = new ArrayBuffer(frame.allocationSize());
      const layout = await frame.copyTo(pixels);
      const { x, y, width, height } = frame.visibleRect;
      const init = { format: frame.format, codedWidth: frame.codedWidth, codedHeight: frame.codedHeight, timestamp: frame.timestamp,
        layout, visibleRect: { x, y, width, height } };
      self.postMessage({ pixels, init, width: frame.displayWidth, height: frame.displayHeight, time: frame.timestamp / 1000 + offset }, [pixels]);
    } finally {
      frame.close();
    }
  }
};
