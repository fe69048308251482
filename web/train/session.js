// "Save recording": a take of the training panel as one download, NAME-session.zip, that
// `avhmm corpus import session DIR` turns into the corpus the page trains on (the same core
// take_to_corpus on the same numbers). Format: docs/session-format.md. The zip is stored
// (no compression: the samples and vertices are floats, which barely compress) and written
// here, CRC-32 and all, so the page needs no zip library:
//   session.json   the manifest: format "avhmm-session", version 1, the audio's rate and
//                  start frame, the frame count, the sentences {id, text, start_s, end_s,
//                  wall_start_s, wall_end_s},
//                  the take options the page used
//   audio.wav      mono IEEE float 32-bit WAV at the AudioContext's rate, the take's samples
//                  from its first block on (zeros where a block is missing)
//   frames.csv     frame,time_s,face: every tracked video frame's time on the audio clock
//                  (the shortest decimal that reads back as the same double) and 1/0
//   vertices.f32   little-endian float32 [frames, 468, 3]: the face-mesh vertices in pixels
//                  (y down; z scaled like x), NaN for a frame without a face
import { takeInput } from './take.js';

export const SESSION_FORMAT = 'avhmm-session';
export const SESSION_VERSION = 1;

let crcTable = null;
/** CRC-32 (ISO-HDLC, zip's) of bytes, continuing from `crc` for data in pieces. */
export function crc32(bytes, crc = 0) {
  if (!crcTable) {
    crcTable = new Uint32Array(256);
    for (let n = 0; n < 256; n++) {
      let c = n;
      for (let k = 0; k < 8; k++) c = c & 1 ? 0xEDB88320 ^ (c >>> 1) : c >>> 1;
      crcTable[n] = c >>> 0;
    }
  }
  let c = ~crc >>> 0;
  for (let i = 0; i < bytes.length; i++) c = crcTable[(c ^ bytes[i]) & 0xFF] ^ (c >>> 8);
  return ~c >>> 0;
}

/** Mono IEEE float WAV: format 3 with its cbSize and the fact chunk non-PCM WAVs carry. */
export function wavFloat32(samples, sampleRateHz) {
  const data = samples.length * 4;
  const bytes = new Uint8Array(58 + data);
  const v = new DataView(bytes.buffer);
  const text = (at, s) => { for (let i = 0; i < s.length; i++) bytes[at + i] = s.charCodeAt(i); };
  text(0, 'RIFF'); v.setUint32(4, 50 + data, true); text(8, 'WAVE');
  text(12, 'fmt '); v.setUint32(16, 18, true);
  v.setUint16(20, 3, true); v.setUint16(22, 1, true); v.setUint32(24, sampleRateHz, true);
  v.setUint32(28, sampleRateHz * 4, true); v.setUint16(32, 4, true); v.setUint16(34, 32, true); v.setUint16(36, 0, true);
  text(38, 'fact'); v.setUint32(42, 4, true); v.setUint32(46, samples.length, true);
  text(50, 'data'); v.setUint32(54, data, true);
  // Float32Array is in the platform's order, little-endian wherever a browser runs; the data
  // start at byte 58, not 4-aligned, so the floats are copied in as bytes.
  const floats = samples instanceof Float32Array ? samples : Float32Array.from(samples);
  bytes.set(new Uint8Array(floats.buffer, floats.byteOffset, data), 58);
  return bytes;
}

/**
 * A stored (uncompressed) zip of files [{name, bytes: Uint8Array}] → Blob. Names in UTF-8
 * (flag bit 11); no zip64, so every file and the whole archive must stay under 4 GiB.
 */
export function storedZip(files, date = new Date()) {
  const encoder = new TextEncoder();
  const time = (date.getHours() << 11) | (date.getMinutes() << 5) | (date.getSeconds() >> 1);
  const day = ((Math.max(1980, date.getFullYear()) - 1980) << 9) | ((date.getMonth() + 1) << 5) | date.getDate();
  const parts = [], central = [];
  let offset = 0;
  for (const file of files) {
    const name = encoder.encode(file.name);
    const size = file.bytes.length;
    if (size >= 0xFFFFFFFF || offset + size >= 0xFFFFFFFF) throw new Error(`${file.name}: the recording is too large to save (over 4 GiB)`);
    const crc = crc32(file.bytes);
    const local = new Uint8Array(30 + name.length);
    const l = new DataView(local.buffer);
    l.setUint32(0, 0x04034B50, true); l.setUint16(4, 10, true); l.setUint16(6, 0x0800, true); l.setUint16(8, 0, true);
    l.setUint16(10, time, true); l.setUint16(12, day, true); l.setUint32(14, crc, true);
    l.setUint32(18, size, true); l.setUint32(22, size, true); l.setUint16(26, name.length, true); l.setUint16(28, 0, true);
    local.set(name, 30);
    const entry = new Uint8Array(46 + name.length);
    const c = new DataView(entry.buffer);
    c.setUint32(0, 0x02014B50, true); c.setUint16(4, 20, true); c.setUint16(6, 10, true); c.setUint16(8, 0x0800, true);
    c.setUint16(10, 0, true); c.setUint16(12, time, true); c.setUint16(14, day, true); c.setUint32(16, crc, true);
    c.setUint32(20, size, true); c.setUint32(24, size, true); c.setUint16(28, name.length, true);
    c.setUint32(42, offset, true);  // extra, comment, disk, attributes: 0
    entry.set(name, 46);
    parts.push(local, file.bytes);
    central.push(entry);
    offset += local.length + size;
  }
  const centralSize = central.reduce((n, e) => n + e.length, 0);
  const end = new Uint8Array(22);
  const e = new DataView(end.buffer);
  e.setUint32(0, 0x06054B50, true); e.setUint16(8, files.length, true); e.setUint16(10, files.length, true);
  e.setUint32(12, centralSize, true); e.setUint32(16, offset, true);
  return new Blob([...parts, ...central, end], { type: 'application/zip' });
}

/**
 * The take → the session's files [{name, bytes}] and its manifest. `options`: the take
 * options the page builds its corpus with (avhmm.takeOptions()), recorded so that the CLI
 * applies the same ones.
 */
export function sessionFiles(take, { name = 'my-voice', options, created = new Date() } = {}) {
  const input = takeInput(take);
  const frames = input.frameTimes.length;
  const manifest = {
    format: SESSION_FORMAT,
    version: SESSION_VERSION,
    name,
    created: created.toISOString(),
    clock: 'seconds on the page\'s AudioContext clock',
    audio: { file: 'audio.wav', sample_rate_hz: input.sampleRateHz, start_frame: input.audioStartFrame, samples: input.samples.length },
    frames: { file: 'frames.csv', count: frames },
    vertices: { file: 'vertices.f32', encoding: 'float32le', shape: [frames, 468, 3], units: 'px, y down; z scaled like x' },
    sentences: input.sentences.map((s) => ({
      id: s.id, text: s.text, start_s: s.start, end_s: s.end,
      ...('wallStart' in s ? { wall_start_s: s.wallStart, wall_end_s: s.wallEnd } : {}),
    })),
  };
  if (options) {
    manifest.options = {
      frame_rate_hz: options.frameRateHz, max_gap_s: options.maxGapS, min_face_fraction: options.minFaceFraction,
      neutral_frames: options.neutralFrames, held_out_fraction: options.heldOutFraction,
      min_seconds: options.minSeconds, min_utterances: options.minUtterances,
      max_clock_drift: options.maxClockDrift, min_drift_span_s: options.minDriftSpanS,
      drift_tolerance_s: options.driftToleranceS, max_sentence_s: options.maxSentenceS,
    };
  }
  const encoder = new TextEncoder();
  const rows = ['frame,time_s,face'];
  take.frames.forEach((f, i) => rows.push(`${i},${input.frameTimes[i]},${f.vertices ? 1 : 0}`));
  const files = [
    { name: 'session.json', bytes: encoder.encode(`${JSON.stringify(manifest, null, 2)}\n`) },
    { name: 'audio.wav', bytes: wavFloat32(input.samples, input.sampleRateHz) },
    { name: 'frames.csv', bytes: encoder.encode(`${rows.join('\n')}\n`) },
    { name: 'vertices.f32', bytes: new Uint8Array(input.vertices.buffer, input.vertices.byteOffset, input.vertices.byteLength) },
  ];
  return { files, manifest };
}

/** The take as NAME-session.zip → {blob, fileName}. */
export function sessionZip(take, { name = 'my-voice', options, created = new Date() } = {}) {
  const { files } = sessionFiles(take, { name, options, created });
  return { blob: storedZip(files, created), fileName: `${name}-session.zip` };
}
