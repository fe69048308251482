// AudioWorklet processor 'avhmm-train-record': while armed, posts the microphone's samples
// (input channel 0, at the context's rate) to the main thread in blocks of ~4096, each with
// the context frame of its first sample, so a take is placed on the audio clock exactly
// (a missed quantum shows as a jump in the frames, not as shifted audio). Recording is
// rare and short (minutes), so copying per block is fine here; the live path uses the
// allocation-free ring (capture_worklet.js).
class RecordProcessor extends AudioWorkletProcessor {
  constructor() {
    super();
    this.buffer = new Float32Array(4096);
    this.fill = 0;
    this.start = 0;
    this.armed = false;
    this.peak = 0;
    this.port.onmessage = ({ data }) => {
      if (data === 'start') this.armed = true;
      if (data === 'stop') {
        this.flush();
        this.armed = false;
        this.port.postMessage({ stopped: true });
      }
    };
  }

  flush() {
    if (this.fill) this.port.postMessage({ frame: this.start, samples: this.buffer.slice(0, this.fill), peak: this.peak });
    this.fill = 0;
    this.peak = 0;
  }

  process(inputs) {
    const channel = inputs[0]?.[0];
    if (!channel || !this.armed) return true;
    if (this.fill && this.start + this.fill !== currentFrame) this.flush();  // a gap: start a new block
    if (this.fill + channel.length > this.buffer.length) this.flush();
    if (this.fill === 0) this.start = currentFrame;
    this.buffer.set(channel, this.fill);
    this.fill += channel.length;
    for (let i = 0; i < channel.length; i++) this.peak = Math.max(this.peak, Math.abs(channel[i]));
    return true;
  }
}

registerProcessor('avhmm-train-record', RecordProcessor);
