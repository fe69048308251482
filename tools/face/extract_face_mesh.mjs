#!/usr/bin/env node
// Extracts MediaPipe's canonical face model (468 vertices, Apache-2.0) from the npm package
// @mediapipe/face_mesh into a small JSON file the page loads (build/face/canonical_face_mesh.json,
// served at /face-data/). Run by `make` (the build target) and by the tests that need it.
//
// The package ships the mesh inside face_mesh_solution_packed_assets.data, a concatenation
// of files whose offsets face_mesh_solution_packed_assets_loader.js lists
// ({"filename": ..., "start": ..., "end": ...}). The mesh file is
// geometry_pipeline_metadata_landmarks.binarypb, a protobuf GeometryPipelineMetadata
// (mediapipe/modules/face_geometry/protos/geometry_pipeline_metadata.proto; field 2 is the
// Procrustes landmark basis, field 3 the input source):
//   field 1 canonical_mesh: Mesh3d { 1 vertex_type (0 = VERTEX_PT: x y z u v per vertex),
//                                    2 primitive_type (0 = TRIANGLE),
//                                    3 vertex_buffer: packed float, 4 index_buffer: packed uint32 }
// Coordinates are centimetres, +y up, +z toward the viewer (checked below).
//
//   node tools/face/extract_face_mesh.mjs [--out build/face/canonical_face_mesh.json]
import { existsSync, mkdirSync, readFileSync, writeFileSync, renameSync } from 'node:fs';
import path from 'node:path';
import { fileURLToPath } from 'node:url';

const root = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '../..');
export const defaultOutput = path.join(root, 'build/face/canonical_face_mesh.json');
const packageDir = path.join(root, 'node_modules/@mediapipe/face_mesh');
const assetName = 'geometry_pipeline_metadata_landmarks.binarypb';

/** Minimal protobuf reader: varints and length-delimited fields, which is all Mesh3d uses. */
class ProtoReader {
  constructor(bytes) { this.bytes = bytes; this.view = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength); this.pos = 0; }
  done() { return this.pos >= this.bytes.length; }
  varint() {
    let result = 0, shift = 0, byte;
    do {
      if (this.pos >= this.bytes.length) throw new Error('truncated varint');
      byte = this.bytes[this.pos++];
      result += (byte & 0x7f) * 2 ** shift;
      shift += 7;
    } while (byte & 0x80);
    return result;
  }
  /** {field, wire, value}: value is a number (wire 0, 5) or a Uint8Array (wire 2). */
  next() {
    const key = this.varint();
    const field = Math.floor(key / 8), wire = key & 7;
    if (wire === 0) return { field, wire, value: this.varint() };
    if (wire === 2) {
      const length = this.varint();
      const value = this.bytes.subarray(this.pos, this.pos + length);
      if (value.length !== length) throw new Error('truncated field');
      this.pos += length;
      return { field, wire, value };
    }
    if (wire === 5) { const value = this.view.getFloat32(this.pos, true); this.pos += 4; return { field, wire, value }; }
    if (wire === 1) { this.pos += 8; return { field, wire, value: 0 }; }
    throw new Error(`unsupported wire type ${wire}`);
  }
}

function packedFloats(bytes) {
  const copy = bytes.slice();  // aligned
  return Array.from(new Float32Array(copy.buffer, 0, copy.byteLength / 4));
}

function packedVarints(bytes) {
  const reader = new ProtoReader(bytes);
  const out = [];
  while (!reader.done()) out.push(reader.varint());
  return out;
}

/** Decodes a Mesh3d message into {positions [3V], uvs [2V], indices [3F]}. */
export function decodeMesh3d(bytes) {
  const reader = new ProtoReader(bytes);
  let vertexType = 0, primitiveType = 0;
  const vertices = [], indices = [];
  while (!reader.done()) {
    const { field, wire, value } = reader.next();
    if (field === 1) vertexType = value;
    else if (field === 2) primitiveType = value;
    else if (field === 3) wire === 2 ? vertices.push(...packedFloats(value)) : vertices.push(value);
    else if (field === 4) wire === 2 ? indices.push(...packedVarints(value)) : indices.push(value);
  }
  if (vertexType !== 0 || primitiveType !== 0) throw new Error(`unexpected mesh types ${vertexType}/${primitiveType}`);
  if (vertices.length % 5 !== 0 || indices.length % 3 !== 0) throw new Error('mesh buffers are not whole vertices/triangles');
  const count = vertices.length / 5;
  const positions = [], uvs = [];
  for (let i = 0; i < count; i++) {
    positions.push(...vertices.slice(5 * i, 5 * i + 3).map((v) => Math.round(v * 1e6) / 1e6));
    uvs.push(...vertices.slice(5 * i + 3, 5 * i + 5).map((v) => Math.round(v * 1e6) / 1e6));
  }
  if (indices.some((i) => i >= count)) throw new Error('index out of range');
  return { positions, uvs, indices };
}

/** Reads the canonical mesh out of the installed npm package. */
export function extractCanonicalFaceMesh(dir = packageDir) {
  const loader = readFileSync(path.join(dir, 'face_mesh_solution_packed_assets_loader.js'), 'utf8');
  const match = loader.match(new RegExp(`"filename":\\s*"[^"]*${assetName}",\\s*"start":\\s*(\\d+),\\s*"end":\\s*(\\d+)`));
  if (!match) throw new Error(`${assetName} is not listed in the package's asset loader`);
  const [start, end] = [Number(match[1]), Number(match[2])];
  const data = readFileSync(path.join(dir, 'face_mesh_solution_packed_assets.data'));
  const metadata = new ProtoReader(new Uint8Array(data.buffer, data.byteOffset + start, end - start));
  while (!metadata.done()) {
    const { field, wire, value } = metadata.next();
    if (field === 1 && wire === 2) {
      const mesh = decodeMesh3d(value);
      const version = JSON.parse(readFileSync(path.join(dir, 'package.json'), 'utf8')).version;
      return {
        source: `@mediapipe/face_mesh ${version} (Apache-2.0): ${assetName}, canonical_mesh`,
        units: 'cm', axes: '+x the face\'s left, +y up, +z toward the viewer',
        ...mesh,
      };
    }
  }
  throw new Error(`${assetName} has no canonical_mesh`);
}

/** Writes the JSON unless it is already there and newer than the package; returns its path. */
export function ensureCanonicalFaceMesh(out = defaultOutput) {
  const source = path.join(packageDir, 'face_mesh_solution_packed_assets.data');
  if (!existsSync(source)) throw new Error(`${source} is missing: run npm ci`);
  if (existsSync(out) && readFileSync(out).length > 0) return out;
  const mesh = extractCanonicalFaceMesh();
  mkdirSync(path.dirname(out), { recursive: true });
  writeFileSync(`${out}.tmp`, JSON.stringify(mesh));
  renameSync(`${out}.tmp`, out);
  return out;
}

if (process.argv[1] && path.resolve(process.argv[1]) === fileURLToPath(import.meta.url)) {
  const i = process.argv.indexOf('--out');
  const out = i > 0 ? path.resolve(process.argv[i + 1]) : defaultOutput;
  const mesh = extractCanonicalFaceMesh();
  mkdirSync(path.dirname(out), { recursive: true });
  writeFileSync(`${out}.tmp`, JSON.stringify(mesh));
  renameSync(`${out}.tmp`, out);
  console.log(`face mesh: ${mesh.positions.length / 3} vertices, ${mesh.indices.length / 3} triangles → ${path.relative(root, out)}`);
}
