// A WAV reader for Node (pages decode audio with Web Audio's decodeAudioData): RIFF/WAVE with
// 16-, 24- or 32-bit integer PCM or 32-bit float, channels averaged to mono as the CLI reads
// files, integers scaled by 1/2^(bits-1) (full scale ±1).

const FORMAT_PCM = 1, FORMAT_FLOAT = 3, FORMAT_EXTENSIBLE = 0xfffe;

/**
 * WAV file bytes (Uint8Array, Node Buffer or ArrayBuffer) → {samples: Float32Array (mono),
 * sampleRate (Hz)}. Throws naming what is wrong with the file.
 */
export function decodeWav(bytes) {
  const u8 = bytes instanceof ArrayBuffer ? new Uint8Array(bytes) : bytes;
  if (!(u8 instanceof Uint8Array)) throw new Error('decodeWav: expected the file\'s bytes (Uint8Array, Buffer or ArrayBuffer)');
  const view = new DataView(u8.buffer, u8.byteOffset, u8.byteLength);
  const tag = (at) => String.fromCharCode(u8[at], u8[at + 1], u8[at + 2], u8[at + 3]);
  if (u8.length < 12 || tag(0) !== 'RIFF' || tag(8) !== 'WAVE') throw new Error('decodeWav: not a RIFF/WAVE file');
  let format = 0, channels = 0, rate = 0, bits = 0, data = null;
  for (let pos = 12; pos + 8 <= u8.length;) {
    const id = tag(pos), size = view.getUint32(pos + 4, true);
    if (id === 'fmt ' && size >= 16) {
      format = view.getUint16(pos + 8, true);
      channels = view.getUint16(pos + 10, true);
      rate = view.getUint32(pos + 12, true);
      bits = view.getUint16(pos + 22, true);
      if (format === FORMAT_EXTENSIBLE && size >= 26) format = view.getUint16(pos + 32, true);  // the sub-format's tag
    } else if (id === 'data') {
      data = { start: pos + 8, size: Math.min(size, u8.length - pos - 8) };  // a truncated file keeps what it has
    }
    pos += 8 + size + (size & 1);
  }
  if (!rate || !channels) throw new Error('decodeWav: no fmt chunk (or 0 channels / 0 Hz)');
  if (!data) throw new Error('decodeWav: no data chunk');
  const pcm = format === FORMAT_PCM && (bits === 16 || bits === 24 || bits === 32);
  if (!pcm && !(format === FORMAT_FLOAT && bits === 32)) {
    throw new Error(`decodeWav: format ${format}, ${bits}-bit is not supported (16/24/32-bit PCM or 32-bit float)`);
  }
  const width = bits / 8, frames = Math.floor(data.size / (width * channels));
  const read = format === FORMAT_FLOAT ? (at) => view.getFloat32(at, true)
    : bits === 16 ? (at) => view.getInt16(at, true) / 32768
      : bits === 24 ? (at) => ((view.getUint8(at) | (view.getUint8(at + 1) << 8) | (view.getInt8(at + 2) << 16))) / 8388608
        : (at) => view.getInt32(at, true) / 2147483648;
  const samples = new Float32Array(frames);
  for (let i = 0; i < frames; i++) {
    let sum = 0;
    for (let c = 0; c < channels; c++) sum += read(data.start + (i * channels + c) * width);
    samples[i] = sum / channels;
  }
  return { samples, sampleRate: rate };
}
