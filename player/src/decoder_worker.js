// The decoding side of the player, in a Web Worker: loads the WASM decoder, reads the stream
// (stream_source.js), decodes it as bytes arrive and posts frames to the page. It keeps the
// stream's bytes, so a seek (the page asks for a frame it does not hold) restarts the
// decoder at the intra unit at or before that frame (the index record) and decodes forward.
// An MP4 / DASH source is demuxed here with mp4box.js (mp4_track.js): a BBA track's header
// (its DecoderSpecificInfo) and model (its meta item) open the decoder (bs.openBbaTrack), and
// its samples go to it as access units (pushUnit, frame numbers from the sample times). The
// worker keeps the samples (frame, sync, bytes): a seek there starts at the sync sample at or
// before the target and decodes forward.
// An .fba stream — or an MP4 / DASH source whose track is an FBA track (SPEC-FBA.md §10: its
// DSI, the samples, the end code as one fba_object) — is posed on the default H-Anim body
// (hanim_body.js): its header lists the body's joints as stream bones, each frame the 16
// values per joint of its held BAP values.
// A live source (mqtt:// or ws:// + topic, mqtt_source.js) decodes units as they arrive; it
// keeps no bytes, so a seek there only shows frames the page still holds. Its frames carry
// joinGap (SPEC.md §11.3 item 4: held after a late join, up to the next intra unit).
// Messages in:  {type:'open', source, name, topic}, {type:'seek', frame, generation}
// Messages out: {type:'header'}, {type:'frames', frames, generation}, {type:'progress'},
//               {type:'damage'}, {type:'end'}, {type:'error', message}
import { loadBonestream } from 'bonestream-wasm';
import { openSource, streamContainer } from './stream_source.js';
import { bapFrameValues, makeHanimBody, NUM_STANDARD_BAPS } from './hanim_body.js';
import { isLiveUrl } from './live_url.js';
import { parseSkeletonRecord } from './skeleton_record.js';

let bs = null;
let stream = null;
let bytes = new Uint8Array(0);
let loaded = 0;
let complete = false;
let container = 'bba';
let generation = 0;  // of the page's last seek: frames decoded after it carry it
let skeletonRead = false;  // the MODEL record's skeleton (type 1) posted to the page
let fba = null;      // .fba: { body, frames: [values per frame number] }
let liveReceiver = null;  // live: the LiveReceiver (its counts: join gap apart from losses)
let mp4Units = null;      // MP4 / DASH BBA track: [{ frame, sync, data }] of every sample, in decode order
const FBA_END_CODE = new Uint8Array([0, 0, 1, 0xb1]);  // SPEC-FBA.md §10.3: in no sample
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

function post(frames, generation, from = 0) {
  const out = frames.filter((f) => f.number >= from)
    .map((f) => ({ number: f.number, flags: f.flags, concealed: f.concealed, joinGap: !!f.joinGap, interpolated: f.interpolated, bones: f.bones.slice() }));
  if (out.length === 0) return;
  self.postMessage({ type: 'frames', frames: out, generation }, out.map((f) => f.bones.buffer));
}

// The stream's skeleton record (model type 1), for the page's fit check and rebasing: posted
// once; `skeletonPosted` resolves after it (the page has it before the 'end' message).
let skeletonPosted = Promise.resolve();
function postSkeleton() {
  if (skeletonRead || !stream || !stream.model || stream.model.type !== 1) return;
  skeletonRead = true;
  skeletonPosted = parseSkeletonRecord(stream.model.bytes).then((bones) => self.postMessage({ type: 'skeleton', bones }),
                                                                (e) => self.postMessage({ type: 'skeleton', bones: null, error: String(e.message || e) }));
}

function status() {
  if (fba) return { type: 'progress', loaded, complete, units: fba.frames.length, unitBytes: Math.ceil(fba.bits / 8), concealed: 0, damaged: 0, lost: 0, unitErrors: 0 };
  // live: the receiver's counts, the join gap (SPEC.md §11.3 item 4) apart from losses
  const r = liveReceiver;
  return { type: 'progress', loaded, complete, units: stream.units, unitBytes: stream.unitBytes,
           model: stream.model ? { type: stream.model.type, size: stream.model.bytes.length } : null,
           concealed: r ? r.concealedFrames : stream.concealedFrames, damaged: stream.damagedBytes, lost: r ? r.unitsLost : stream.lostUnits,
           joinGap: r ? r.joinGapFrames : 0, joinGapUnits: r ? r.joinGapUnits : 0,
           unitErrors: stream.unitErrors.length };
}

function bapTable(n) {
  const c = bs.core;
  return { joint: c.UTF8ToString(c._bsw_bap_joint(n)), axis: c._bsw_bap_axis(n) };
}

// FBA frames -> body frames (numbers missing in the sequence repeat the previous pose, as
// scene/'s BapSequenceToMotion).
function fbaFrames(decoded) {
  const out = [];
  for (const d of decoded) {
    const f = fba.firstFrame ? { ...d, number: d.number + fba.firstFrame } : d;  // an MP4 FBA track joined at a later segment
    fba.bits += f.bits;
    while (fba.frames.length < f.number && fba.frames.length > 0) {
      const prev = fba.frames[fba.frames.length - 1];
      fba.frames.push({ ...prev, number: fba.frames.length });
      out.push(fba.frames[fba.frames.length - 1]);
    }
    const frame = { number: f.number, flags: f.flags, concealed: false, interpolated: false, bones: bapFrameValues(fba.body, f.baps, fba.held) };
    if (f.number < fba.frames.length) continue;  // a repeated number: the first one stays
    fba.frames.push(frame);
    out.push(frame);
  }
  return out;
}

function fbaHeader(total) {
  let headerSent = false;
  return () => {
    if (headerSent) return;
    headerSent = true;
    self.postMessage({ type: 'header', total, header: {
      fba: true, frameRate: stream.frameRate, muscles: [],
      bones: fba.body.joints.map((j) => ({ id: j.id, rotationOrder: j.rotationOrder })),
      body: fba.body.joints.map((j) => ({ id: j.id, name: j.name, parent: j.parentIndex, rest: j.rest, rotationOrder: j.rotationOrder })) } });
  };
}

function openFbaDecoder() {
  fba = { body: makeHanimBody(bapTable), frames: [], held: new Int32Array(NUM_STANDARD_BAPS + 1), bits: 0, firstFrame: null };
  stream = bs.openFba();
}

async function openFbaStream(chunks, total) {
  openFbaDecoder();
  const header = fbaHeader(total);
  for await (const chunk of chunks) {
    grow(chunk);
    const frames = fbaFrames(stream.push(chunk));
    if (frames.length) header();
    post(frames, generation);
    self.postMessage(status());
  }
  const frames = fbaFrames(stream.end());
  complete = true;
  if (fba.frames.length === 0) throw new Error('no FBA frame in the stream (not an .fba stream, or truncated before its first frame)');
  header();
  post(frames, generation);
  self.postMessage({ ...status(), type: 'end', truncated: false, damage: [], unitErrors: [] });
}

// MP4 / DASH (progressive, fragmented, init + media segments): mp4box.js reads the boxes
// (mp4_track.js), the track is a BBA track (SPEC.md §12) or an FBA track (SPEC-FBA.md §10).
async function openMp4Stream(chunks, total, name) {
  const { Mp4Track, frameNumbers } = await import('./mp4_track.js');  // npm mp4box: a chunk of its own, loaded for MP4 / DASH only
  let track = null, frameOf = null, fbaHeaderOut = null, firstDts = null;
  // FBA: the decoder numbers planes from 0; + the first sample's frame (a presentation that
  // starts at a later segment), once the first plane is decoded (the rate: its frame_rate
  // fields, SPEC-FBA.md §10.3)
  const fbaTrackFrames = (decoded) => {
    if (decoded.length && firstDts !== null && fba.firstFrame === null) fba.firstFrame = frameNumbers(track, stream.frameRate)(firstDts);
    return fbaFrames(decoded);
  };
  const mp4 = new Mp4Track({
    name,
    onTrack: (t) => {
      track = t;
      if (t.kind === 'fba') {
        openFbaDecoder();
        fbaHeaderOut = fbaHeader(total);
        post(fbaFrames(stream.push(t.dsi)), generation);
        return;
      }
      mp4Units = [];
      stream = bs.openBbaTrack(t.header, t.model, { concealment: 'hold' });
      frameOf = frameNumbers(t, stream.header.frameRate);
      self.postMessage({ type: 'header', header: stream.header, total });
      postSkeleton();
    },
    onSamples: (samples) => {
      for (const x of samples) {
        if (track.kind === 'fba') {
          if (firstDts === null) firstDts = x.dts;
          const frames = fbaTrackFrames(stream.push(x.data));
          if (frames.length) fbaHeaderOut();
          post(frames, generation);
          continue;
        }
        // a seek starts at a sync sample whose unit is intra (its first bit, SPEC.md §2.2)
        const unit = { frame: frameOf(x.dts), sync: x.sync && x.data.length > 0 && (x.data[0] & 0x80) !== 0, data: x.data };
        if (mp4Units.length && unit.frame <= mp4Units[mp4Units.length - 1].frame)
          throw new Error(`${name}: sample ${mp4Units.length + 1} has frame ${unit.frame} (dts ${x.dts}), not after the previous sample's ${mp4Units[mp4Units.length - 1].frame}`);
        mp4Units.push(unit);
        post(stream.pushUnit(unit.frame, unit.data), generation);
      }
    },
  });
  for await (const chunk of chunks) {
    loaded += chunk.length;
    mp4.push(chunk);
    if (stream) self.postMessage(status());
  }
  const end = mp4.end();
  complete = true;
  const damage = end.truncated ? [`${name}: the input ends inside sample ${end.samples + 1} of the ${end.listed} the track lists (mp4box.js)`] : [];
  if (track.kind === 'fba') {
    const frames = fbaTrackFrames([...stream.push(FBA_END_CODE), ...stream.end()]);
    if (fba.frames.length === 0) throw new Error(`${name}: no FBA frame in the MP4 FBA track (truncated before its first sample?)`);
    fbaHeaderOut();
    post(frames, generation);
    self.postMessage({ ...status(), type: 'end', truncated: end.truncated, damage, unitErrors: [] });
    return;
  }
  post(stream.flush(), generation);
  await skeletonPosted;
  for (const d of damage) self.postMessage({ type: 'damage', offset: loaded, size: 0, message: d });
  self.postMessage({ ...status(), type: 'end', truncated: end.truncated, damage, unitErrors: stream.unitErrors });
}

async function openLiveStream(name, topic) {
  container = 'live';
  stream = bs.openBba({ concealment: 'hold' });
  const { openLive } = await import('./mqtt_source.js');  // npm mqtt: a chunk of its own, loaded for live sources only
  await openLive(name, topic, stream, {
    onHeader: (header) => { self.postMessage({ type: 'header', header, total: null }); postSkeleton(); },
    onFrames: (frames) => { post(frames, generation); self.postMessage(status()); },
    onStatus: (live) => self.postMessage({ type: 'live', live: { ...live } }),
    onReceiver: (r) => (liveReceiver = r),
    onEnd: (info) => {
      complete = true;
      self.postMessage({ ...status(), type: 'end', truncated: false, live: info, damage: stream.damage.map((d) => d.message), unitErrors: stream.unitErrors });
    },
  });
}

async function open(source, name, topic) {
  bs = bs || (await loadBonestream());
  if (typeof source === 'string' && isLiveUrl(name)) return openLiveStream(name, topic);
  const c = streamContainer(name);
  container = c.container;
  const { total, chunks } = await openSource(source, name);
  if (c.kind === 'fba') return openFbaStream(chunks, total);
  if (c.container !== 'bba') return openMp4Stream(chunks, total, name);
  stream = bs.openBba({ concealment: 'hold' });
  let headerSent = false;
  for await (const chunk of chunks) {
    grow(chunk);
    const frames = stream.push(chunk);
    if (!headerSent && stream.header) {
      self.postMessage({ type: 'header', header: stream.header, total });
      headerSent = true;
    }
    postSkeleton();
    post(frames, generation);
    self.postMessage(status());
  }
  const frames = stream.end();
  complete = true;
  postSkeleton();
  await skeletonPosted;
  if (!stream.header) throw new Error(`${name}: no stream header (not a .bba / MP4 BBA stream, or truncated before its header)`);
  if (!headerSent) self.postMessage({ type: 'header', header: stream.header, total });
  post(frames, generation);
  for (const d of stream.damage) self.postMessage({ type: 'damage', offset: d.offset, size: d.size, message: d.message });
  self.postMessage({ ...status(), type: 'end', truncated: stream.truncated,
                     damage: stream.damage.map((d) => d.message), unitErrors: stream.unitErrors });
}

function seek(frame, seekGeneration) {
  generation = seekGeneration;
  if (fba) {  // every frame is held here (a few hundred bytes each)
    post(fba.frames.slice(frame, frame + 600), generation);
    self.postMessage({ type: 'seeked', frame, generation });
    return;
  }
  if (container === 'live') {  // nothing kept to decode again
    self.postMessage({ type: 'seeked', frame, generation });
    return;
  }
  if (!stream || (container !== 'bba' && !mp4Units)) {  // nothing to decode yet (an MP4 before its moov)
    self.postMessage({ type: 'seeked', frame, generation });
    return;
  }
  if (mp4Units) {  // MP4 / DASH: from the sync sample at or before `frame`
    let k = 0;
    for (let i = 0; i < mp4Units.length && mp4Units[i].frame <= frame; ++i) if (mp4Units[i].sync) k = i;
    stream.seekUnits(frame);
    self.postMessage({ type: 'seeking', frame, offset: 0, unitFrame: mp4Units.length ? mp4Units[k].frame : 0, sample: k, generation });
    for (let i = k; i < mp4Units.length; ++i) post(stream.pushUnit(mp4Units[i].frame, mp4Units[i].data), generation, frame);
    if (complete) post(stream.flush(), generation, frame);
    self.postMessage({ type: 'seeked', frame, generation });
    return;
  }
  const { offset, unitFrame } = stream.seek(frame);
  self.postMessage({ type: 'seeking', frame, offset, unitFrame, generation });
  for (let o = offset; o < loaded; o += SEEK_CHUNK) post(stream.push(bytes.subarray(o, Math.min(o + SEEK_CHUNK, loaded))), generation, frame);
  if (complete) post(stream.end(), generation, frame);
  self.postMessage({ type: 'seeked', frame, generation });
}

self.onmessage = async (e) => {
  const m = e.data;
  try {
    if (m.type === 'open') await open(m.source, m.name, m.topic);
    else if (m.type === 'seek') seek(m.frame, m.generation);
  } catch (err) {
    self.postMessage({ type: 'error', message: String(err && err.message ? err.message : err) });
  }
};
