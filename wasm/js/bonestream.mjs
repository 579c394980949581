// bonestream.mjs: the JS API of the WebAssembly decoder (wasm/README.md). It wraps the C API of
// codec/include/bonestream/bonestream.h (compiled into bonestream_core.wasm) in objects that
// own their handles: no scene code, no I/O (the caller fetches or reads the bytes).
//
//   import { loadBonestream } from './bonestream.mjs';
//   const bs = await loadBonestream();                 // or loadBonestream({ wasmBinary })
//   const s = bs.openBba();                            // a .bba stream (bs.openFba(): .fba)
//   for (const f of s.push(bytes)) draw(f);            // frames completed by these bytes
//   for (const f of s.end()) draw(f);                  // the end of the input
//   s.header  -> { bones: [{ id, rotationOrder }], muscles: [ids], frameRate, codingMode }
//   s.seek(frame) -> the byte offset to push from (the intra unit at or before `frame`)
//   s.sample(frameTime) -> a frame between the last two received (interpolated)
//   s.close()
// A demuxer of the caller's own (an MP4 track read with mp4box.js, SPEC.md §12):
//   const t = bs.openBbaTrack(headerBytes, { type, bytes });  // header + model: t.header, t.model
//   for (const f of t.pushUnit(frameNumber, sampleBytes)) draw(f);   t.flush()
//   t.seekUnits(frame): then push the units from the intra unit at or before `frame`
import createBonestreamCore from './bonestream_core.mjs';

export const Status = Object.freeze({ OK: 0, AGAIN: 1, END: 2 });
export const FrameFlags = Object.freeze({ INTRA: 1, INTERPOLATED: 2, CONCEALED: 4, START_CODE: 8, DCT_SEGMENT: 16 });
const EventType = ['header', 'model', 'unit', 'index', 'end', 'damage', 'lost'];
const BONE_COMPONENTS = 16;
const FBA_NUM_BAPS = 296;
const FBA_NUM_FAPS = 68;

export class BonestreamError extends Error {
  constructor(status, statusName, message) {
    super(`${statusName}: ${message}`);
    this.status = status;
    this.statusName = statusName;
  }
}

// Loads the module. options.wasmBinary (ArrayBuffer / Uint8Array) skips the fetch / file
// read of bonestream_core.wasm; options.locateFile as emscripten's.
export async function loadBonestream(options = {}) {
  const moduleOptions = {};
  if (options.wasmBinary) moduleOptions.wasmBinary = options.wasmBinary;
  else if (typeof process === 'object' && process.versions && process.versions.node && typeof window === 'undefined') {
    // node: read the file beside this module (emscripten 3.1.6 would fetch() a path).
    const { readFile } = await import('node:fs/promises');
    moduleOptions.wasmBinary = await readFile(new URL('./bonestream_core.wasm', import.meta.url));
  }
  if (options.locateFile) moduleOptions.locateFile = options.locateFile;
  const core = await createBonestreamCore(moduleOptions);
  return new Bonestream(core);
}

export class Bonestream {
  constructor(core) {
    this.core = core;
    this.version = core.UTF8ToString(core._bs_version());
  }
  statusName(status) { return this.core.UTF8ToString(this.core._bs_status_name(status)); }
  // options: { joinMidStream, concealment: 'hold' | 'extrapolate', maxExtrapolation, sampling,
  //            onEvent, unitData (unit events carry a copy of their access unit as `data`) }
  openBba(options = {}) { return new BbaStream(this, options); }
  // A BBA stream whose records are not bytes of a .bba stream: the header (SPEC.md §4, e.g. an
  // MP4 track's DecoderSpecificInfo after its afx_object_code) and the model (null, or
  // { type: 1 skeleton record | 2 .sbm, bytes }: an MP4 track's model item), then access units
  // by pushUnit(frameNumber, payload) as an MQTT unit message gives them. The two go to the
  // demuxer as a .bba stream's first records (SPEC.md §2: preamble, HEADER, MODEL), the way a
  // live join message does, so the header is checked and the model read as in a .bba stream.
  // options: as openBba (concealment, ...).
  openBbaTrack(header, model = null, options = {}) {
    const s = new BbaStream(this, options);
    try {
      s.push(bbaPrefix(header, model));
      if (!s.header) throw new BonestreamError(-4, 'BS_ERR_CORRUPT', `the BBA header did not parse${s.damage.length ? ': ' + s.damage[0].message : ''}`);
    } catch (e) { s.close(); throw e; }
    return s;
  }
  // options: { standardBqp, mp4 (the bytes are an MP4 file / DASH segments with an FBA track,
  //            SPEC-FBA.md §10: demuxed here, its DSI, planes and end code sent to the decoder) }
  openFba(options = {}) { return new FbaStream(this, options); }
  // The kind of an MP4's track from its first bytes (up to the track's sample entry):
  // 'bba', 'fba', or null (not read: not an MP4, or more bytes needed).
  mp4TrackKind(bytes) {
    const c = this.core, scratch = new Scratch(c, 8);
    let kind = -1;
    try {
      if (c._bs_demuxer_create(2, scratch.ptr) < 0) return null;  // BS_DEMUX_MP4
      const d = scratch.u32(), e = c._bsw_event_new();
      try {
        if (withBytes(c, bytes, (ptr, n) => c._bs_demuxer_push(d, ptr, n)) >= 0) {
          while (c._bs_demuxer_next(d, e) === Status.OK) if ((kind = c._bs_demuxer_track_kind(d)) >= 0) break;
        }
      } finally { c._bsw_free(e); c._bs_demuxer_destroy(d); }
    } finally { scratch.free(); }
    return kind === 0 ? 'bba' : kind === 1 ? 'fba' : null;
  }
}

// CRC-8/HITAG and CRC-16/CCITT-FALSE of SPEC.md §2.2.
function crc8(bytes) {
  let c = 0xff;
  for (const b of bytes) { c ^= b; for (let k = 0; k < 8; ++k) c = c & 0x80 ? ((c << 1) ^ 0x1d) & 0xff : (c << 1) & 0xff; }
  return c;
}
function crc16(bytes) {
  let c = 0xffff;
  for (const b of bytes) { c ^= b << 8; for (let k = 0; k < 8; ++k) c = c & 0x8000 ? ((c << 1) ^ 0x1021) & 0xffff : (c << 1) & 0xffff; }
  return c;
}
// A control record (SPEC.md §2.2: lead 0xB0, form 0xE0 + type, varint length, payload, CRC).
function controlRecord(type, payload) {
  if (payload.length > 1 << 24) throw new BonestreamError(-7, 'BS_ERR_LIMIT', `a record payload of ${payload.length} bytes (at most 2^24)`);
  const head = [0xb0, 0xe0 + type];
  let n = payload.length;
  do { head.push((n & 0x7f) | (n >= 0x80 ? 0x80 : 0)); n = Math.floor(n / 128); } while (n > 0);
  const body = new Uint8Array(head.length + payload.length);
  body.set(head);
  body.set(payload, head.length);
  const out = new Uint8Array(body.length + (body.length <= 30 ? 1 : 2));
  out.set(body);
  if (body.length <= 30) out[body.length] = crc8(body);
  else { const c = crc16(body); out[body.length] = c >> 8; out[body.length + 1] = c & 0xff; }
  return out;
}
// preamble (magic, version 3, reserved), HEADER, MODEL when there is one.
function bbaPrefix(header, model) {
  const parts = [new Uint8Array([0x89, 0x42, 0x42, 0x41, 0x0d, 0x0a, 0x1a, 0x0a, 3, 0, 0, 0]), controlRecord(0, header)];
  if (model) {
    const payload = new Uint8Array(1 + model.bytes.length);
    payload[0] = model.type;
    payload.set(model.bytes, 1);
    parts.push(controlRecord(1, payload));
  }
  const out = new Uint8Array(parts.reduce((n, p) => n + p.length, 0));
  let at = 0;
  for (const p of parts) { out.set(p, at); at += p.length; }
  return out;
}

// Scratch memory of the module: a few words for out-parameters.
class Scratch {
  constructor(core, bytes) { this.core = core; this.ptr = core._bsw_malloc(bytes); }
  u32(i = 0) { return this.core.HEAPU32[(this.ptr >> 2) + i]; }
  f64(i = 0) { return this.core.HEAPF64[(this.ptr >> 3) + i]; }
  free() { this.core._bsw_free(this.ptr); this.ptr = 0; }
}

// Copies `bytes` into module memory, calls fn(ptr, size), frees.
function withBytes(core, bytes, fn) {
  const ptr = core._bsw_malloc(bytes.length);
  try {
    core.HEAPU8.set(bytes, ptr);
    return fn(ptr, bytes.length);
  } finally {
    core._bsw_free(ptr);
  }
}

export class BbaStream {
  constructor(bs, options) {
    this.bs = bs;
    const c = (this.core = bs.core);
    this.options = options;
    this.scratch = new Scratch(c, 32);
    this.check(c._bs_demuxer_create(options.joinMidStream ? 1 : 0, this.scratch.ptr), () => 'bs_demuxer_create');
    this.demuxer = this.scratch.u32();
    this.event = c._bsw_event_new();
    this.check(c._bs_bba_frame_create(this.scratch.ptr), () => 'bs_bba_frame_create');
    this.frame = this.scratch.u32();
    this.decoder = 0;
    this.header = null;
    this.model = null;      // { type, bytes } of the stream's model record
    this.damage = [];       // { offset, size, status, message }
    this.unitErrors = [];   // { frame, message }: damaged units (concealed)
    this.lostUnits = 0;     // BS_EVENT_UNITS_LOST events
    this.units = 0;         // units sent to the decoder
    this.unitBytes = 0;     // their payload bytes
    this.lastUnitOffset = -1;
    this.ended = false;
    this.onEvent = options.onEvent || null;  // (event) => void for every demuxer event
    this.boneBuffer = 0;
    this.boneCapacity = 0;
  }

  check(status, what) {
    if (status < 0) {
      const c = this.core;
      let message = '';
      if (this.decoder) message = c.UTF8ToString(c._bs_bba_decoder_last_error(this.decoder));
      if (!message && this.demuxer) message = c.UTF8ToString(c._bs_demuxer_last_error(this.demuxer));
      throw new BonestreamError(status, this.bs.statusName(status), `${what()}: ${message}`);
    }
    return status;
  }

  // Hands over the next bytes of the stream (any size); returns the frames they complete.
  push(bytes) {
    const c = this.core;
    withBytes(c, bytes, (ptr, n) => this.check(c._bs_demuxer_push(this.demuxer, ptr, n), () => 'bs_demuxer_push'));
    return this.drain();
  }

  // The end of the input: the frames still held back (interpolation needs the next key).
  end() {
    const c = this.core;
    this.check(c._bs_demuxer_push_end(this.demuxer), () => 'bs_demuxer_push_end');
    const frames = this.drain();
    if (this.decoder) {
      this.check(c._bs_bba_decoder_flush(this.decoder), () => 'bs_bba_decoder_flush');
      this.receiveAll(frames);
    }
    this.ended = true;
    return frames;
  }

  drain() {
    const c = this.core;
    const frames = [];
    for (;;) {
      const s = this.check(c._bs_demuxer_next(this.demuxer, this.event), () => 'bs_demuxer_next');
      if (s !== Status.OK) break;
      const e = this.event;
      const type = EventType[c._bsw_event_type(e)];
      const ev = { type, offset: c._bsw_event_offset(e), size: c._bsw_event_size(e) };
      if (type === 'header' && !this.decoder) {
        if (c._bs_demuxer_track_kind(this.demuxer) === 1)
          throw new BonestreamError(-1, 'BS_ERR_UNSUPPORTED', 'an MP4 FBA track (SPEC-FBA.md §10): open it with bs.openFba({ mp4: true })');
        this.createDecoder();
      }
      else if (type === 'model') {
        const p = c._bsw_event_data(e), n = c._bsw_event_data_size(e);
        this.model = { type: c._bsw_event_model_type(e), bytes: c.HEAPU8.slice(p, p + n) };
      } else if (type === 'damage') {
        ev.status = c._bsw_event_error(e);
        ev.message = c.UTF8ToString(c._bsw_event_message(e));
        this.damage.push(ev);
      } else if (type === 'lost') {
        ev.lastFrame = c._bsw_event_have_last_frame(e) ? c._bsw_event_last_frame(e) : null;
        this.lostUnits++;
        if (this.decoder) this.check(c._bs_bba_decoder_send_lost(this.decoder), () => 'bs_bba_decoder_send_lost');
      } else if (type === 'unit' && this.decoder) {
        ev.frame = c._bsw_event_frame_number(e);
        ev.intra = c._bsw_event_intra(e) !== 0;
        ev.afterLoss = c._bsw_event_after_loss(e) !== 0;  // a predicted unit after a loss (SPEC.md §6.8: concealed up to it)
        if (this.options.unitData) { const p = c._bsw_event_data(e); ev.data = c.HEAPU8.slice(p, p + c._bsw_event_data_size(e)); }
        this.units++;
        this.unitBytes += c._bsw_event_data_size(e);
        this.lastUnitOffset = ev.offset;
        if (c._bs_bba_decoder_send_unit(this.decoder, e) < 0)  // damaged: concealed by the decoder
          this.unitErrors.push({ frame: ev.frame, message: c.UTF8ToString(c._bs_bba_decoder_last_error(this.decoder)) });
      }
      if (this.onEvent) this.onEvent(ev);
      if (this.decoder) this.receiveAll(frames);
    }
    return frames;
  }

  createDecoder() {
    const c = this.core, o = this.options;
    const s = c._bsw_bba_decoder_create(this.demuxer, o.concealment === 'extrapolate' ? 1 : 0, o.maxExtrapolation || 0,
                                        o.sampling === false ? 0 : 1, this.scratch.ptr);
    this.check(s, () => 'bs_bba_decoder_create');
    this.decoder = this.scratch.u32();
    const d = this.decoder;
    const bones = [];
    for (let i = 0, n = c._bs_bba_decoder_bone_count(d); i < n; ++i)
      bones.push({ id: c._bs_bba_decoder_bone_id(d, i), rotationOrder: c._bs_bba_decoder_rotation_order(d, i) });
    const muscles = [];
    for (let i = 0, n = c._bs_bba_decoder_muscle_count(d); i < n; ++i) muscles.push(c._bs_bba_decoder_muscle_id(d, i));
    this.header = { bones, muscles, frameRate: c._bs_bba_decoder_frame_rate(d), codingMode: c._bs_bba_decoder_coding_mode(d) };
    this.ensureBoneBuffer(bones.length);
  }

  ensureBoneBuffer(bones) {
    const need = Math.max(1, bones) * BONE_COMPONENTS;
    if (need <= this.boneCapacity) return;
    if (this.boneBuffer) this.core._bsw_free(this.boneBuffer);
    this.boneBuffer = this.core._bsw_malloc(need * 8);
    this.boneCapacity = need;
  }

  receiveAll(frames) {
    const c = this.core;
    for (;;) {
      const s = this.check(c._bs_bba_decoder_receive(this.decoder, this.frame), () => 'bs_bba_decoder_receive');
      if (s !== Status.OK) return;
      frames.push(this.readFrame());
    }
  }

  // The caller-owned bs_bba_frame as a JS object (copied: it outlives the next call).
  readFrame() {
    const c = this.core, f = this.frame;
    const flags = c._bs_bba_frame_flags(f);
    this.ensureBoneBuffer(c._bs_bba_frame_bone_count(f));
    const n = c._bsw_bba_frame_copy_bones(f, this.boneBuffer, this.boneCapacity);
    const base = this.boneBuffer >> 3;
    const bones = c.HEAPF64.slice(base, base + n * BONE_COMPONENTS);
    const muscles = [];
    for (let m = 0, count = c._bs_bba_frame_muscle_count(f); m < count; ++m) {
      const part = (which) => {
        const p = c._bs_bba_frame_muscle_values(f, m, which, this.scratch.ptr);
        const k = this.scratch.u32();
        return p ? c.HEAPF64.slice(p >> 3, (p >> 3) + k) : new Float64Array(0);
      };
      muscles.push({ controlPoints: part(0), weights: part(1), knots: part(2) });
    }
    return {
      number: c._bs_bba_frame_number(f),
      flags,
      interpolated: (flags & FrameFlags.INTERPOLATED) !== 0,
      concealed: (flags & FrameFlags.CONCEALED) !== 0,
      bones,
      muscles,
    };
  }

  // A live access unit that came without a record (an MQTT unit message, SPEC.md §11.1):
  // handed to the decoder as the demuxer would; returns the frames it completes. Needs the
  // header first (push the join message's bytes).
  pushUnit(frameNumber, payload) {
    const c = this.core;
    if (!this.decoder) throw new BonestreamError(-1, 'BS_ERR_INVALID_ARGUMENT', 'pushUnit: no stream header yet');
    const frames = [];
    withBytes(c, payload, (ptr, n) => {
      c._bsw_event_set_unit(this.event, frameNumber, ptr, n);
      this.units++;
      this.unitBytes += n;
      if (c._bs_bba_decoder_send_unit(this.decoder, this.event) < 0)
        this.unitErrors.push({ frame: frameNumber, message: c.UTF8ToString(c._bs_bba_decoder_last_error(this.decoder)) });
      this.receiveAll(frames);
    });
    return frames;
  }

  // Units were lost before the next one (a gap in the live sequence numbers, SPEC.md §11.3).
  sendLost() {
    const c = this.core;
    if (!this.decoder) return [];
    this.lostUnits++;
    this.check(c._bs_bba_decoder_send_lost(this.decoder), () => 'bs_bba_decoder_send_lost');
    const frames = [];
    this.receiveAll(frames);
    return frames;
  }

  // The end of a live stream (no demuxer END): the frames still held back.
  flush() {
    const c = this.core;
    const frames = [];
    if (this.decoder) {
      this.check(c._bs_bba_decoder_flush(this.decoder), () => 'bs_bba_decoder_flush');
      this.receiveAll(frames);
    }
    this.ended = true;
    return frames;
  }

  // Prepares a seek to `frame`: returns { offset, unitFrame }, the byte offset to push from
  // (the intra unit at or before `frame`, from the index record; 0 when the stream has no
  // index or it was not read yet). Frames before `frame` are not output after it.
  seek(frame) {
    const c = this.core;
    let offset = 0, unitFrame = 0;
    if (c._bsw_demuxer_seek_offset(this.demuxer, frame, this.scratch.ptr, this.scratch.ptr + 8) === Status.OK) {
      offset = this.scratch.f64(0);
      unitFrame = this.scratch.u32(2);
    }
    this.check(c._bsw_demuxer_reset(this.demuxer, offset), () => 'bs_demuxer_reset');
    if (this.decoder) this.check(c._bs_bba_decoder_seek(this.decoder, frame), () => 'bs_bba_decoder_seek');
    this.ended = false;
    return { offset, unitFrame };
  }

  // Prepares a seek to `frame` for a stream whose units the caller sends (openBbaTrack +
  // pushUnit): the caller then sends the units from the intra unit at or before `frame`;
  // frames before `frame` are not output after it.
  seekUnits(frame) {
    if (this.decoder) this.check(this.core._bs_bba_decoder_seek(this.decoder, frame), () => 'bs_bba_decoder_seek');
    this.ended = false;
  }

  // The pose at `frameTime` (frames, fractional) between the last two frames received.
  sample(frameTime) {
    const c = this.core;
    if (!this.decoder) return null;
    const s = c._bs_bba_decoder_sample(this.decoder, frameTime, this.frame);
    if (s < 0) return null;
    return this.readFrame();
  }

  get concealedFrames() { return this.decoder ? this.core._bsw_bba_decoder_concealed_frames(this.decoder) : 0; }
  get damagedBytes() { return this.core._bsw_demuxer_damaged_bytes(this.demuxer); }
  get truncated() { return this.core._bs_demuxer_truncated(this.demuxer) !== 0; }

  close() {
    const c = this.core;
    if (this.decoder) c._bs_bba_decoder_destroy(this.decoder);
    c._bs_bba_frame_destroy(this.frame);
    c._bs_demuxer_destroy(this.demuxer);
    c._bsw_free(this.event);
    if (this.boneBuffer) c._bsw_free(this.boneBuffer);
    this.scratch.free();
    this.decoder = this.frame = this.demuxer = this.event = this.boneBuffer = 0;
  }
}

export class FbaStream {
  constructor(bs, options) {
    this.bs = bs;
    const c = (this.core = bs.core);
    this.scratch = new Scratch(c, 16);
    this.check(c._bsw_fba_decoder_create(options.standardBqp ? 1 : 0, this.scratch.ptr), () => 'bs_fba_decoder_create');
    this.decoder = this.scratch.u32();
    this.frame = c._bsw_fba_frame_new();
    this.face = c._bsw_fap_frame_new();
    this.demuxer = this.event = 0;
    if (options.mp4) {  // an MP4 FBA track: the demuxer gives DSI (HEADER), planes (UNIT), end code (END)
      this.check(c._bs_demuxer_create(2, this.scratch.ptr), () => 'bs_demuxer_create');  // BS_DEMUX_MP4
      this.demuxer = this.scratch.u32();
      this.event = c._bsw_event_new();
    }
  }

  // MP4: the track's bytes from the demuxer's events, in order, to the FBA decoder.
  demux() {
    const c = this.core, d = this.demuxer, e = this.event;
    const fail = (s, what) => {
      if (s < 0) throw new BonestreamError(s, this.bs.statusName(s), `${what}: ${c.UTF8ToString(c._bs_demuxer_last_error(d))}`);
      return s;
    };
    while (fail(c._bs_demuxer_next(d, e), 'bs_demuxer_next') === Status.OK) {
      const type = EventType[c._bsw_event_type(e)];
      if (type === 'header' && c._bs_demuxer_track_kind(d) !== 1)
        throw new BonestreamError(-1, 'BS_ERR_UNSUPPORTED', 'the MP4 track is not an FBA track: open it with bs.openBba()');
      const n = c._bsw_event_data_size(e);
      if ((type === 'header' || type === 'unit' || type === 'end') && n > 0)
        this.check(c._bs_fba_decoder_send(this.decoder, c._bsw_event_data(e), n), () => 'bs_fba_decoder_send');
    }
  }

  check(status, what) {
    if (status < 0) {
      const c = this.core;
      throw new BonestreamError(status, this.bs.statusName(status),
                                `${what()}: ${c.UTF8ToString(c._bs_fba_decoder_last_error(this.decoder))}`);
    }
    return status;
  }

  push(bytes) {
    const c = this.core;
    if (this.demuxer) {
      withBytes(c, bytes, (ptr, n) => c._bs_demuxer_push(this.demuxer, ptr, n));
      this.demux();
      return this.receiveAll();
    }
    withBytes(c, bytes, (ptr, n) => this.check(c._bs_fba_decoder_send(this.decoder, ptr, n), () => 'bs_fba_decoder_send'));
    return this.receiveAll();
  }

  end() {
    if (this.demuxer) {
      this.core._bs_demuxer_push_end(this.demuxer);
      this.demux();
    }
    this.check(this.core._bs_fba_decoder_flush(this.decoder), () => 'bs_fba_decoder_flush');
    return this.receiveAll();
  }

  receiveAll() {
    const c = this.core, f = this.frame, frames = [];
    for (;;) {
      const s = this.check(c._bs_fba_decoder_receive_face(this.decoder, f, this.face), () => 'bs_fba_decoder_receive');
      if (s !== Status.OK) return frames;
      const mask = c._bsw_fba_frame_mask(f), value = c._bsw_fba_frame_value(f) >> 2;
      const baps = new Map();  // BAP number (1-based) -> value
      for (let b = 0; b < FBA_NUM_BAPS; ++b) if (c.HEAPU8[mask + b]) baps.set(b + 1, c.HEAP32[value + b]);
      frames.push({ number: c._bsw_fba_frame_number(f), flags: c._bsw_fba_frame_flags(f), skip: c._bsw_fba_frame_skip(f),
                    bits: c._bsw_fba_frame_bits(f), baps, face: this.readFace() });
    }
  }

  // The FAP part (SPEC-FBA.md §9): mask / value indexed by FAP number - 1, FAPs 1 and 2 in
  // viseme / expression; null when the plane sets no FAP.
  readFace() {
    const c = this.core, p = this.face;
    const m = c._bsw_fap_frame_mask(p);
    const mask = c.HEAPU8.slice(m, m + FBA_NUM_FAPS);
    if (!mask.some((x) => x)) return null;
    const i32 = (ptr, n) => c.HEAP32.slice(ptr >> 2, (ptr >> 2) + n);
    return { mask, value: i32(c._bsw_fap_frame_value(p), FBA_NUM_FAPS), viseme: i32(c._bsw_fap_frame_viseme(p), 4),
             expression: i32(c._bsw_fap_frame_expression(p), 6) };
  }

  get frameRate() { return this.core._bs_fba_decoder_frame_rate(this.decoder); }

  close() {
    const c = this.core;
    c._bs_fba_decoder_destroy(this.decoder);
    c._bsw_free(this.frame);
    c._bsw_free(this.face);
    if (this.demuxer) { c._bs_demuxer_destroy(this.demuxer); c._bsw_free(this.event); }
    this.scratch.free();
    this.decoder = this.frame = this.face = this.demuxer = this.event = 0;
  }
}

// "%.17g" of C printf (the conformance dumps' number format) for a JS number.
export function formatG17(v) {
  if (v === 0) return Object.is(v, -0) ? '-0' : '0';
  if (!Number.isFinite(v)) return Number.isNaN(v) ? 'nan' : v > 0 ? 'inf' : '-inf';
  const exp = Number(v.toExponential(16).split('e')[1]);
  const strip = (s) => (s.includes('.') ? s.replace(/0+$/, '').replace(/\.$/, '') : s);
  if (exp < -4 || exp >= 17) {
    const [mant, e] = v.toExponential(16).split('e');
    const n = Number(e);
    return `${strip(mant)}e${n < 0 ? '-' : '+'}${String(Math.abs(n)).padStart(2, '0')}`;
  }
  return strip(v.toFixed(16 - exp));
}
