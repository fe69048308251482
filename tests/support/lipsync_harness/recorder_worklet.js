// AudioWorklet processor 'test-recorder': records input channel 0 from its first render
// quantum, every quantum (zeros when nothing is connected), and posts blocks with the context
// frame of the first sample, so the recording lies on the context clock.
class Recorder extends AudioWorkletProcessor {
  constructor() {
    super();
    this.block = new Float32Array(8192);
    this.n = 0;
    this.startFrame = -1;
    this.on = true;
    this.port.onmessage = ({ data }) => {
      if (data !== 'stop') return;
      this.flush();
      this.on = false;
      this.port.postMessage({ done: true });
    };
  }

  flush() {
    if (this.n) this.port.postMessage({ samples: this.block.slice(0, this.n) });
    this.n = 0;
  }

  process(inputs) {
    if (!this.on) return false;
    const channel = inputs[0]?.[0];
    if (this.startFrame < 0) {
      this.startFrame = currentFrame;
      this.port.postMessage({ startFrame: currentFrame });
    }
    for (let i = 0; i < 128; i++) {
      this.block[this.n++] = channel ? channel[i] : 0;
      if (this.n === this.block.length) this.flush();
    }
    return true;
  }
}
registerProcessor('test-recorder', Recorder);
