// The live message syntax of SPEC.md §11.1 (MQTT transport), in one small module so that a
// change of the join rules touches only this file and live_receiver.js.
//   head (13 bytes, big-endian): version (bits 7..4) = 1 | type (bits 3..0: 0 unit, 1 join,
//   2 end), seq uimsbf(32), capture_time uimsbf(64) µs since 1970 (0 = unknown)
//   unit: frame_number uimsbf(32), then the access unit (at least one byte)
//   join: a .bba stream prefix (preamble, HEADER, MODEL, the UNIT records from seq on)
//   end:  nothing more (exactly 13 bytes)
// Topics (§11.2): unit and end messages on T, join messages on T/join (retained).
export const LIVE_VERSION = 1;
export const MessageType = Object.freeze({ UNIT: 0, JOIN: 1, END: 2 });
export const HEAD_BYTES = 13;

export function joinTopic(topic) { return `${topic}/join`; }

// -> { type, seq, captureTime, frameNumber?, payload? (unit: the access unit; join: the .bba
// prefix) } or { malformed: 'why' } (the receiver ignores it, §11.1).
export function parseLiveMessage(bytes) {
  const b = bytes instanceof Uint8Array ? bytes : new Uint8Array(bytes);
  if (b.length < HEAD_BYTES) return { malformed: `${b.length} bytes: shorter than the 13-byte head` };
  const v = new DataView(b.buffer, b.byteOffset, b.byteLength);
  const version = b[0] >> 4, type = b[0] & 15;
  if (version !== LIVE_VERSION) return { malformed: `version ${version} (this player reads version 1)` };
  const seq = v.getUint32(1);
  const captureTime = Number(v.getBigUint64(5));
  if (type === MessageType.UNIT) {
    if (b.length < HEAD_BYTES + 5) return { malformed: 'a unit message without payload' };
    return { type, seq, captureTime, frameNumber: v.getUint32(HEAD_BYTES), payload: b.subarray(HEAD_BYTES + 4) };
  }
  if (type === MessageType.JOIN) return { type, seq, captureTime, payload: b.subarray(HEAD_BYTES) };
  if (type === MessageType.END) {
    if (b.length !== HEAD_BYTES) return { malformed: `an end message of ${b.length} bytes (13 expected)` };
    return { type, seq, captureTime };
  }
  return { malformed: `message type ${type} (0 unit, 1 join, 2 end)` };
}

// seq a after b (mod 2^32, serial-number arithmetic): a - b as a signed 32-bit number.
export function seqDelta(a, b) { return ((a - b) | 0); }
