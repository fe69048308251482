// A scrolling line plot on a canvas: the last `seconds` of a few named series, redrawn on
// each animation frame from the points pushed (time in seconds, one value per series).
const COLORS = ['#e67e22', '#3498db', '#2ecc71', '#e74c3c', '#9b59b6', '#f1c40f', '#1abc9c'];

export class ScrollingPlot {
  constructor(canvas, names, { seconds = 8, capacity = 1024 } = {}) {
    this.canvas = canvas;
    this.context = canvas.getContext('2d');
    this.names = names;
    this.seconds = seconds;
    this.capacity = capacity;
    this.times = new Float64Array(capacity);
    this.values = names.map(() => new Float64Array(capacity));
    this.count = 0;  // points pushed in total; the ring keeps the last `capacity`
  }

  push(time, values) {
    const i = this.count % this.capacity;
    this.times[i] = time;
    for (let s = 0; s < this.names.length; s++) this.values[s][i] = values[s] ?? NaN;
    this.count++;
  }

  clear() { this.count = 0; }

  draw(now) {
    const { canvas, context: g } = this;
    const w = canvas.width, h = canvas.height;
    g.clearRect(0, 0, w, h);
    g.fillStyle = 'rgba(127,127,127,0.08)';
    g.fillRect(0, 0, w, h);
    const n = Math.min(this.count, this.capacity);
    const first = this.count - n;
    let lo = Infinity, hi = -Infinity;
    for (let s = 0; s < this.names.length; s++) {
      for (let j = first; j < this.count; j++) {
        const v = this.values[s][j % this.capacity];
        if (v < lo) lo = v;
        if (v > hi) hi = v;
      }
    }
    if (!(hi > lo)) { lo = -1; hi = 1; }
    const pad = 0.08 * (hi - lo);
    lo -= pad; hi += pad;
    const x = (t) => w - ((now - t) / this.seconds) * w;
    const y = (v) => h - ((v - lo) / (hi - lo)) * h;
    g.lineWidth = 1.5;
    for (let s = 0; s < this.names.length; s++) {
      g.strokeStyle = COLORS[s % COLORS.length];
      g.beginPath();
      let pen = false;
      for (let j = first; j < this.count; j++) {
        const i = j % this.capacity;
        const v = this.values[s][i];
        if (v !== v) { pen = false; continue; }
        if (pen) g.lineTo(x(this.times[i]), y(v)); else g.moveTo(x(this.times[i]), y(v));
        pen = true;
      }
      g.stroke();
      g.fillStyle = COLORS[s % COLORS.length];
      g.font = '11px system-ui, sans-serif';
      g.fillText(this.names[s], 6 + 70 * s, 12);
    }
  }
}
