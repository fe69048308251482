// A small glTF 2.0 binary (GLB) writer for triangle meshes with vertex colours and named
// morph targets: what the project's test avatar needs, without three.js or a DOM in Node.
//
// Layout (glTF 2.0 spec, "GLB File Format Specification"): a 12-byte header
// (magic 'glTF', version 2, total length), a JSON chunk (padded with spaces to 4 bytes),
// a BIN chunk (padded with zeros). One buffer, one buffer view per accessor; morph target
// names go in mesh.extras.targetNames (the convention three.js's GLTFLoader and Blender read).
//
//   const glb = writeGlb({ meshes: [{ name, primitives: [{ positions, normals, colors, indices,
//     targets: [{ name, positions, normals }], material: { name, color: [r, g, b], roughness } }] }] });
//   // positions/normals/colors: Float32Array [3V]; indices: Uint32Array [3F]; target arrays are deltas [3V]
//   writeFileSync('x.glb', glb);   // a Buffer

const FLOAT = 5126, UNSIGNED_INT = 5125;
const ARRAY_BUFFER = 34962, ELEMENT_ARRAY_BUFFER = 34963;

function minMax(values) {
  const min = [Infinity, Infinity, Infinity], max = [-Infinity, -Infinity, -Infinity];
  for (let i = 0; i < values.length; i += 3) {
    for (let a = 0; a < 3; a++) { min[a] = Math.min(min[a], values[i + a]); max[a] = Math.max(max[a], values[i + a]); }
  }
  return { min, max };
}

/** Returns the GLB bytes (a Buffer) of `meshes`, each a node of the default scene. */
export function writeGlb({ meshes, generator = 'avhmm tools/face/glb_writer.mjs' }) {
  const json = { asset: { version: '2.0', generator }, scene: 0, scenes: [{ nodes: [] }], nodes: [], meshes: [],
    materials: [], accessors: [], bufferViews: [], buffers: [] };
  const chunks = [];
  let length = 0;
  const addAccessor = (array, { type, target, bounds = false }) => {
    for (const v of array) if (!Number.isFinite(v)) throw new Error('glb_writer: an attribute holds a non-finite value');
    const bytes = Buffer.from(array.buffer, array.byteOffset, array.byteLength);
    json.bufferViews.push({ buffer: 0, byteOffset: length, byteLength: bytes.length, target });
    chunks.push(bytes);
    length += bytes.length;  // every element is 4 bytes: views stay 4-byte aligned
    const components = type === 'VEC3' ? 3 : 1;
    const accessor = { bufferView: json.bufferViews.length - 1, componentType: array instanceof Uint32Array ? UNSIGNED_INT : FLOAT,
      count: array.length / components, type };
    if (bounds) Object.assign(accessor, minMax(array));
    json.accessors.push(accessor);
    return json.accessors.length - 1;
  };
  for (const mesh of meshes) {
    const out = { name: mesh.name, primitives: [] };
    let targetNames = null;
    for (const p of mesh.primitives) {
      const attributes = { POSITION: addAccessor(p.positions, { type: 'VEC3', target: ARRAY_BUFFER, bounds: true }) };
      if (p.normals) attributes.NORMAL = addAccessor(p.normals, { type: 'VEC3', target: ARRAY_BUFFER });
      if (p.colors) attributes.COLOR_0 = addAccessor(p.colors, { type: 'VEC3', target: ARRAY_BUFFER });
      const primitive = { attributes, indices: addAccessor(p.indices, { type: 'SCALAR', target: ELEMENT_ARRAY_BUFFER }), mode: 4 };
      const m = p.material ?? {};
      json.materials.push({ name: m.name ?? `${mesh.name}_material`,
        pbrMetallicRoughness: { baseColorFactor: [...(m.color ?? [1, 1, 1]), 1], metallicFactor: 0, roughnessFactor: m.roughness ?? 0.7 },
        ...(m.doubleSided ? { doubleSided: true } : {}) });
      primitive.material = json.materials.length - 1;
      if (p.targets?.length) {
        // Morph deltas need min/max on POSITION (spec 3.7.2.2).
        primitive.targets = p.targets.map((t) => {
          const target = { POSITION: addAccessor(t.positions, { type: 'VEC3', bounds: true }) };
          if (t.normals) target.NORMAL = addAccessor(t.normals, { type: 'VEC3' });
          return target;
        });
        const names = p.targets.map((t) => t.name);
        if (targetNames && targetNames.join() !== names.join()) throw new Error(`glb_writer: mesh ${mesh.name}: primitives with different morph targets`);
        targetNames = names;
      }
      out.primitives.push(primitive);
    }
    if (targetNames) {
      out.weights = targetNames.map(() => 0);
      out.extras = { targetNames };
    }
    json.meshes.push(out);
    json.nodes.push({ name: mesh.name, mesh: json.meshes.length - 1 });
    json.scenes[0].nodes.push(json.nodes.length - 1);
  }
  json.buffers.push({ byteLength: length });
  const pad = (buffer, fill) => Buffer.concat([buffer, Buffer.alloc((4 - (buffer.length % 4)) % 4, fill)]);
  const jsonChunk = pad(Buffer.from(JSON.stringify(json), 'utf8'), 0x20);
  const binChunk = pad(Buffer.concat(chunks), 0);
  const header = Buffer.alloc(12), jsonHeader = Buffer.alloc(8), binHeader = Buffer.alloc(8);
  header.write('glTF', 0, 'ascii');
  header.writeUInt32LE(2, 4);
  header.writeUInt32LE(12 + 8 + jsonChunk.length + 8 + binChunk.length, 8);
  jsonHeader.writeUInt32LE(jsonChunk.length, 0);
  jsonHeader.write('JSON', 4, 'ascii');
  binHeader.writeUInt32LE(binChunk.length, 0);
  binHeader.write('BIN\0', 4, 'binary');
  return Buffer.concat([header, jsonHeader, jsonChunk, binHeader, binChunk]);
}
