// The test's own reader/writer of .bba version 3 records (conformance/SPEC.md §2.1, §2.2) and of
// the skeleton record (§2.3), to make a stream whose skeleton record differs from the one the
// encoder wrote (unnamed bones, another scale) while its units stay byte for byte.
import { deflateSync, inflateSync } from 'node:zlib';

function crc8(bytes) {  // CRC-8/HITAG: poly 0x1D, init 0xFF
  let c = 0xff;
  for (const b of bytes) {
    c ^= b;
    for (let k = 0; k < 8; ++k) c = c & 0x80 ? ((c << 1) ^ 0x1d) & 0xff : (c << 1) & 0xff;
  }
  return c;
}
function crc16(bytes) {  // CRC-16/CCITT-FALSE
  let c = 0xffff;
  for (const b of bytes) {
    c ^= b << 8;
    for (let k = 0; k < 8; ++k) c = c & 0x8000 ? ((c << 1) ^ 0x1021) & 0xffff : (c << 1) & 0xffff;
  }
  return c;
}
function varint(n) {
  const out = [];
  do { out.push((n & 0x7f) | (n >= 0x80 ? 0x80 : 0)); n = Math.floor(n / 128); } while (n > 0);
  return out;
}

// [{ offset, size, tag, form, payloadOffset, payloadSize }] of a version 3 stream.
export function readRecords(b) {
  if (b[8] !== 3) throw new Error('not a .bba version 3 stream');
  const out = [];
  let at = 12;
  while (at < b.length) {
    const start = at, lead = b[at++], form = b[at++];
    if (lead >> 4 !== 0xb) throw new Error(`no record at byte ${start}`);
    const readVarint = () => { let v = 0, s = 1, x; do { x = b[at++]; v += (x & 0x7f) * s; s *= 128; } while (x & 0x80); return v; };
    let length;
    if (form < 0x80) length = form;
    else if (form === 0xbf) { readVarint(); length = readVarint(); }
    else if (form === 0xc0) { readVarint(); length = readVarint(); }
    else length = readVarint();
    const payloadOffset = at;
    at += length;
    at += at - start <= 30 ? 1 : 2;
    out.push({ offset: start, size: at - start, tag: lead & 15, form, payloadOffset, payloadSize: length });
    if (form === 0xe3) break;  // END
  }
  return out;
}

export function controlRecord(type, payload) {
  const head = [0xb0, 0xe0 + type, ...varint(payload.length)];
  const body = new Uint8Array(head.length + payload.length);
  body.set(head);
  body.set(payload, head.length);
  if (body.length <= 30) return new Uint8Array([...body, crc8(body)]);
  const c = crc16(body);
  return new Uint8Array([...body, c >> 8, c & 0xff]);
}

// The skeleton record of a MODEL payload (type 1) as bones with their byte fields, and back.
export function readSkeleton(modelPayload) {
  if (modelPayload[0] !== 1) throw new Error('the MODEL record is not a skeleton record (type 1)');
  const r = inflateSync(modelPayload.subarray(5));
  const v = new DataView(r.buffer, r.byteOffset, r.byteLength);
  let at = 0;
  const count = v.getUint16(at); at += 2;
  const bones = [];
  for (let i = 0; i < count; ++i) {
    const id = v.getUint16(at), parent = v.getUint16(at + 2), n = r[at + 4];
    const name = Buffer.from(r.subarray(at + 5, at + 5 + n)).toString('utf8');
    at += 5 + n;
    const f = Array.from({ length: 13 }, (_, k) => v.getFloat64(at + 8 * k));  // translation, center, rotation (w x y z), scale
    at += 104;
    const so = Array.from({ length: 4 }, (_, k) => v.getFloat64(at + 8 * k));
    at += 32;
    const order = r[at], flags = r[at + 1], channels = r.subarray(at + 3, at + 3 + r[at + 2]);
    at += 3 + channels.length;
    const animated = v.getUint16(at); at += 2;
    bones.push({ id, parent, name, translation: f.slice(0, 3), center: f.slice(3, 6), rotation: f.slice(6, 10), scale: f.slice(10, 13),
                 scaleOrientation: so, order, flags, channels: Array.from(channels), animated });
  }
  return bones;
}

export function writeSkeleton(bones) {
  const parts = [];
  const u16 = (x) => parts.push(Buffer.from([x >> 8, x & 0xff]));
  const f64 = (xs) => { const b = Buffer.alloc(8 * xs.length); xs.forEach((x, k) => b.writeDoubleBE(x, 8 * k)); parts.push(b); };
  u16(bones.length);
  for (const b of bones) {
    u16(b.id); u16(b.parent);
    const name = Buffer.from(b.name, 'utf8');
    parts.push(Buffer.from([name.length]), name);
    f64([...b.translation, ...b.center, ...b.rotation, ...b.scale, ...b.scaleOrientation]);
    parts.push(Buffer.from([b.order, b.flags, b.channels.length, ...b.channels]));
    u16(b.animated);
  }
  const record = Buffer.concat(parts);
  const size = Buffer.alloc(4);
  size.writeUInt32BE(record.length);
  return new Uint8Array(Buffer.concat([Buffer.from([1]), size, deflateSync(record)]));
}

// The stream with its MODEL record replaced by one holding modelPayload; the INDEX record is
// dropped (its offsets would move: a writer may omit it, §2.1) and END says so.
export function replaceModel(b, modelPayload) {
  const records = readRecords(b);
  const out = [b.subarray(0, 12)];
  for (const r of records) {
    if (r.form === 0xe1) out.push(controlRecord(1, modelPayload));
    else if (r.form === 0xe2) continue;  // INDEX
    else if (r.form === 0xe3) {
      const p = b.slice(r.payloadOffset, r.payloadOffset + r.payloadSize);
      p.fill(0, 0, 8);  // no INDEX
      out.push(controlRecord(3, p));
    } else out.push(b.subarray(r.offset, r.offset + r.size));
  }
  return new Uint8Array(Buffer.concat(out.map((x) => Buffer.from(x.buffer, x.byteOffset, x.byteLength))));
}

export function modelPayload(b) {
  const r = readRecords(b).find((x) => x.form === 0xe1);
  if (!r) throw new Error('the stream has no MODEL record');
  return b.subarray(r.payloadOffset, r.payloadOffset + r.payloadSize);
}
