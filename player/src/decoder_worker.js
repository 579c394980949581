// The decoding side of the player, in a Web Worker: loads the WASM decoder, reads the stream
// (stream_source.js), decodes it as bytes arrive and posts frames to the page. It keeps the
// stream's bytes, so a seek (the page asks for a frame it does not hold) restarts the
// decoder at the intra unit at or before that frame (the index record) and decodes forward.
// Messages in:  {type:'open', source, name}, {type:'seek', frame, generation}
// Messages out: {type:'header'}, {type:'frames', frames, generation}, {type:'progress'},
//               {type:'damage'}, {type:'end'}, {type:'error', message}
import { loadBonestream } from 'bonestream-wasm';
import { openSource, streamKind } from './stream_source.js';

let bs = null;
let stream = null;
let bytes = new Uint8Array(0);
let loaded = 0;
let complete = false;
let kind = 'bba';
let generation = 0;  // of the page's last seek: frames decoded after it carry it
const SEEK_CHUNK = 64 * 1024;

function grow(chunk) {
  if (loaded + chunk.length > bytes.length) {
    const b = new Uint8Array(Math.max(bytes.length * 2, loaded + chunk.length, 65536));
    b.set(bytes.subarray(0, loaded));
    bytes = b;
  }
  bytes.set(chunk, loaded);
  loaded += chunk.length;
}

function post(frames, generation) {
  if (frames.length === 0) return;
  const out = frames.map((f) => ({ number: f.number, flags: f.flags, concealed: f.concealed, interpolated: f.interpolated, bones: f.bones }));
  self.postMessage({ type: 'frames', frames: out, generation }, out.map((f) => f.bones.buffer));
}

function status() {
  return { type: 'progress', loaded, complete, units: stream.units, unitBytes: stream.unitBytes,
           concealed: stream.concealedFrames, damaged: stream.damagedBytes, lost: stream.lostUnits,
           unitErrors: stream.unitErrors.length };
}

async function open(source, name) {
  bs = bs || (await loadBonestream());
  kind = streamKind(name);
  if (kind !== 'bba') throw new Error(`${name}: .fba streams play on the H-Anim body, which this page does not have yet`);
  stream = bs.openBba({ concealment: 'hold' });
  let headerSent = false;
  const { total, chunks } = await openSource(source);
  for await (const chunk of chunks) {
    grow(chunk);
    const frames = stream.push(chunk);
    if (!headerSent && stream.header) {
      self.postMessage({ type: 'header', header: stream.header, total });
      headerSent = true;
    }
    post(frames, generation);
    self.postMessage(status());
  }
  const frames = stream.end();
  complete = true;
  if (!stream.header) throw new Error(`${name}: no stream header (not a .bba stream, or truncated before its header)`);
  post(frames, generation);
  for (const d of stream.damage) self.postMessage({ type: 'damage', offset: d.offset, size: d.size, message: d.message });
  self.postMessage({ ...status(), type: 'end', truncated: stream.truncated,
                     damage: stream.damage.map((d) => d.message), unitErrors: stream.unitErrors });
}

function seek(frame, seekGeneration) {
  generation = seekGeneration;
  const { offset, unitFrame } = stream.seek(frame);
  self.postMessage({ type: 'seeking', frame, offset, unitFrame, generation });
  for (let o = offset; o < loaded; o += SEEK_CHUNK) post(stream.push(bytes.subarray(o, Math.min(o + SEEK_CHUNK, loaded))), generation);
  if (complete) post(stream.end(), generation);
  self.postMessage({ type: 'seeked', frame, generation });
}

self.onmessage = async (e) => {
  const m = e.data;
  try {
    if (m.type === 'open') await open(m.source, m.name);
    else if (m.type === 'seek') seek(m.frame, m.generation);
  } catch (err) {
    self.postMessage({ type: 'error', message: String(err && err.message ? err.message : err) });
  }
};
