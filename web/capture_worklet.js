// AudioWorklet processor 'avhmm-capture': copies input channel 0 (the microphone or a
// playing file, at the context's native rate) into a SharedArrayBuffer ring that the engine
// worker drains, and keeps the block peak for the level meter. Allocates nothing per block.
//
// Ring layout (see web/app/ring.js): Int32 [0] samples written (wraps), [1] samples read,
// [2] armed (1 = capture on; 2 = done: the processor ends, so a disposed node can be freed), [3] wake-at: the reader's next due count of samples written;
// Float64 [2] context frame of the first captured sample (−1 until then),
// [3] peak |x| since the main thread last reset it; then Float32 samples [capacity].
//
// The worker is woken (Atomics.notify on [0]) only when the samples written reach wake-at,
// which it sets to where the engine's next frame can become ready (one MFCC hop, 25 times a
// second): every wake-up then has a frame to compute, in the render quantum that completes
// it, instead of ~90 wake-ups a second of which most only copy samples.

class CaptureProcessor extends AudioWorkletProcessor {
  constructor(options) {
    super();
    const { header, samples } = options.processorOptions;
    this.index = new Int32Array(header, 0, 4);
    this.times = new Float64Array(header, 0, 4);
    this.ring = new Float32Array(samples);
    this.mask = this.ring.length - 1;
    this.started = false;
  }

  process(inputs) {
    const armed = Atomics.load(this.index, 2);
    if (armed === 2) return false;
    const channel = inputs[0]?.[0];
    if (!channel || armed !== 1) return true;
    if (!this.started) {
      this.started = true;
      this.times[2] = currentFrame;
    }
    const before = Atomics.load(this.index, 0);
    let write = before;
    let peak = this.times[3];
    for (let i = 0; i < channel.length; i++) {
      const x = channel[i];
      this.ring[write & this.mask] = x;
      write = (write + 1) | 0;
      const a = x < 0 ? -x : x;
      if (a > peak) peak = a;
    }
    this.times[3] = peak;
    Atomics.store(this.index, 0, write);
    const wakeAt = Atomics.load(this.index, 3);
    if (((write - wakeAt) | 0) >= 0 && ((before - wakeAt) | 0) < 0) Atomics.notify(this.index, 0);  // crossed it
    return true;
  }
}

registerProcessor('avhmm-capture', CaptureProcessor);
