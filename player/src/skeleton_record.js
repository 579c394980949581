// The skeleton record of a stream's MODEL record (model type 1, SPEC.md §2.3), read in the
// worker: uimsbf(32) record_size, then the record deflated with zlib (DecompressionStream
// 'deflate' is RFC 1950), big-endian fields. -> [{ id, parent, name, rest: { translation,
// center, rotation [x y z w], scale, scaleOrientation [x y z w] }, rotationOrder, endSite }]
export async function parseSkeletonRecord(model) {
  const b = model instanceof Uint8Array ? model : new Uint8Array(model);
  if (b.length < 4) throw new Error('skeleton record: shorter than its size field');
  const size = new DataView(b.buffer, b.byteOffset, b.byteLength).getUint32(0);
  if (size > 1 << 20) throw new Error(`skeleton record: record_size ${size} over 1 MiB`);
  const inflated = new Uint8Array(await new Response(new Blob([b.subarray(4)]).stream().pipeThrough(new DecompressionStream('deflate'))).arrayBuffer());
  if (inflated.length !== size) throw new Error(`skeleton record: inflates to ${inflated.length} bytes, record_size says ${size}`);
  const v = new DataView(inflated.buffer);
  let at = 0;
  const need = (n) => { if (at + n > inflated.length) throw new Error(`skeleton record: ends inside a bone (byte ${at})`); };
  const u8 = () => (need(1), inflated[at++]);
  const u16 = () => (need(2), (at += 2), v.getUint16(at - 2));
  const f64 = () => (need(8), (at += 8), v.getFloat64(at - 8));
  const vec = (n) => Array.from({ length: n }, f64);
  const wxyz = () => { const [w, x, y, z] = vec(4); return [x, y, z, w]; };
  const count = u16();
  const bones = [];
  for (let i = 0; i < count; ++i) {
    const id = u16(), parent = u16();
    const n = u8();
    need(n);
    const name = new TextDecoder().decode(inflated.subarray(at, at + n));
    at += n;
    const translation = vec(3), center = vec(3), rotation = wxyz(), scale = vec(3), scaleOrientation = wxyz();
    const rotationOrder = u8(), flags = u8();
    const channels = u8();
    need(channels);
    at += channels;
    u16();  // animated components
    bones.push({ id, parent: parent === 0xffff ? -1 : parent, name, rest: { translation, center, rotation, scale, scaleOrientation },
                 rotationOrder, endSite: (flags & 1) !== 0 });
  }
  if (at !== inflated.length) throw new Error(`skeleton record: ${inflated.length - at} bytes after its ${count} bones`);
  return bones;
}

// A bone name as the scene identifier it becomes (scene/ SceneIdentifier, simplified: every
// character outside [A-Za-z0-9_] is "_", a leading digit gets "_" before it), so that
// "Bone.001" and "Bone_001" are the same joint, as sb_pose compares them.
export function identifierKey(name) {
  const s = String(name).replace(/[^A-Za-z0-9_]/g, '_');
  return /^[0-9]/.test(s) ? '_' + s : s;
}
