// The page's MP4 / DASH demuxer: mp4box.js (npm mp4box, GPAC's MP4 parser) reads the boxes of
// a progressive or fragmented .mp4, or of a DASH init segment followed by its media segments;
// this file maps its track to what the WASM decoder takes (conformance/SPEC.md §12 for a BBA
// track, SPEC-FBA.md §10 for an FBA track):
//   * the track: a BBA track is `mp4s` + streamType 3 + objectTypeIndication 5 + DSI[0] = 7,
//     its header the DecoderSpecificInfo after that byte; an FBA track is `mp4v` + streamType 4
//     + OTI 0x20 + a DSI starting 00 00 01 BA (or 00 00 01 01), the fba_object's first bytes;
//   * the model: the primary item of the track's `meta` (handler `bsmo`), its bytes in `idat`
//     (construction_method 1), record type 1 (application/x-bonestream-skeleton) or 2 (-sbm);
//   * the units: one per sample, intra = sync sample, frame number = F0 + dts / D (F0 from an
//     empty edit, D = timescale / frame rate, the rate from the header: frameNumbers());
// Moov last: mp4box.js asks for the mdat bytes again once it has the moov (appendBuffer's
// next position); this file holds what arrived and hands it over again.
//   const t = new Mp4Track({ onTrack(track), onSamples(samples) })
//   t.push(chunk) ... t.end()   track = { kind: 'bba' | 'fba', id, timescale, header|dsi, model, ... }
//   samples: [{ dts, duration, sync, data }] in decode order
import { createFile, Log } from 'mp4box';

Log.setLogLevel(Log.error);

const MODEL_TYPES = { 'application/x-bonestream-skeleton': 1, 'application/x-bonestream-sbm': 2 };

const FIRST_BOXES = ['ftyp', 'styp', 'moov', 'moof', 'sidx', 'free', 'mdat'];

function hex(n) { return n === undefined ? '-' : '0x' + n.toString(16).padStart(2, '0'); }

// The facts of one track (14496-1 esds: DecoderConfigDescriptor tag 4, DecoderSpecificInfo 5).
function describeTrack(trak) {
  const entry = trak.mdia.minf.stbl.stsd.entries[0] || {};
  const dcd = entry.esds && entry.esds.esd ? entry.esds.esd.findDescriptor(4) : null;
  const dsiDescriptor = dcd ? dcd.findDescriptor(5) : null;
  return { id: trak.tkhd.track_id, handler: trak.mdia.hdlr.handler, entry: entry.type, streamType: dcd ? dcd.streamType : undefined,
           oti: dcd ? dcd.oti : undefined, dsi: dsiDescriptor && dsiDescriptor.data ? new Uint8Array(dsiDescriptor.data) : new Uint8Array(0) };
}

function trackKind(d) {
  if (d.entry === 'mp4s' && d.streamType === 3 && d.oti === 5 && d.dsi.length > 1 && d.dsi[0] === 7) return 'bba';
  const s = d.dsi;
  if (d.entry === 'mp4v' && d.streamType === 4 && d.oti === 0x20 && s.length >= 4 && s[0] === 0 && s[1] === 0 && s[2] === 1 && (s[3] === 0xba || s[3] === 0x01)) return 'fba';
  return null;
}

// The model item of a track's meta box (SPEC.md §12 "The model: a meta item"), or null.
function modelItem(trak, where) {
  const m = trak.meta;
  if (!m || !m.hdlr || m.hdlr.handler !== 'bsmo') return null;
  const id = m.pitm ? m.pitm.item_id : 1;
  const loc = m.iloc && m.iloc.items ? m.iloc.items.find((i) => i.item_ID === id) : null;
  const info = m.iinf && m.iinf.item_infos ? m.iinf.item_infos.find((i) => i.item_ID === id) || m.iinf.item_infos[0] : null;
  if (!loc || !info) throw new Error(`${where}: the track's bsmo meta box has no item ${id} in iloc / iinf`);
  const type = MODEL_TYPES[info.content_type];
  if (!type) throw new Error(`${where}: the model item's content type "${info.content_type}" is not one of ${Object.keys(MODEL_TYPES).join(', ')}`);
  if (loc.construction_method !== 1 || !m.idat || !m.idat.data) throw new Error(`${where}: the model item is not in the meta box's idat (construction_method ${loc.construction_method}; SPEC.md §12 uses 1)`);
  const idat = m.idat.data, parts = [];
  for (const e of loc.extents) {
    const from = (loc.base_offset || 0) + e.extent_offset, n = e.extent_length || idat.length - from;
    if (from + n > idat.length) throw new Error(`${where}: the model item's extent (${from} + ${n}) overruns idat (${idat.length} bytes)`);
    parts.push(idat.subarray(from, from + n));
  }
  const bytes = new Uint8Array(parts.reduce((n, p) => n + p.length, 0));
  let at = 0;
  for (const p of parts) { bytes.set(p, at); at += p.length; }
  return { type, bytes };
}

export class Mp4Track {
  constructor({ name = 'MP4', onTrack, onSamples }) {
    this.name = name;
    this.onTrack = onTrack;
    this.onSamples = onSamples;
    this.file = createFile();
    this.error = null;
    this.track = null;
    this.held = new Uint8Array(0);  // every byte so far (mp4box.js may ask for some again)
    this.loaded = 0;
    this.delivered = 0;             // samples handed to onSamples
    this.file.onError = (module, message) => { this.error = this.error || new Error(`${this.name}: mp4box.js: ${message || module}`); };
    // the caller's errors (thrown in onTrack / onSamples) end the stream: held here, thrown by push / end
    const guard = (fn) => (...args) => { if (this.error) return; try { fn(...args); } catch (e) { this.error = e; } };
    this.file.onReady = guard((info) => this.ready(info));
    this.file.onSamples = guard((id, user, samples) => this.samples(samples));
  }

  ready(info) {
    const traks = info.tracks.map((t) => this.file.getTrackById(t.id));
    const described = traks.map(describeTrack);
    const k = described.findIndex((d) => trackKind(d));
    if (k < 0) {
      this.error = new Error(`${this.name}: no BBA track (and no FBA track) in the MP4 (mp4box.js found ${described.length ? described.map((d) => `track ${d.id}: handler ${d.handler}, sample entry ${d.entry}, streamType ${hex(d.streamType)}, objectTypeIndication ${hex(d.oti)}`).join('; ') : 'no track'})`);
      return;
    }
    const d = described[k], trak = traks[k];
    const edit = (trak.edts && trak.edts.elst && trak.edts.elst.entries) || [];
    const empty = edit.length > 1 && edit[0].media_time === -1 ? edit[0].segment_duration : 0;  // the first unit's frame F0, in movie time
    this.track = { kind: trackKind(d), id: d.id, timescale: trak.mdia.mdhd.timescale, movieTimescale: this.file.moov.mvhd.timescale,
                   emptyEdit: empty, fragmented: info.isFragmented,
                   header: d.dsi.subarray(1), dsi: d.dsi, model: modelItem(trak, `${this.name}: track ${d.id}`) };
    this.onTrack(this.track);
    this.file.setExtractionOptions(d.id, null, { nbSamples: 1 });  // each sample as soon as its bytes are in
    this.file.start();
  }

  samples(samples) {
    const out = samples.map((s) => ({ dts: s.dts, duration: s.duration, sync: !!s.is_sync, data: s.data }));
    this.delivered += out.length;
    this.file.releaseUsedSamples(this.track.id, samples[samples.length - 1].number + 1);  // the page keeps its own copy
    this.onSamples(out);
  }

  // The next bytes (any size).
  push(chunk) {
    if (this.error) throw this.error;
    if (this.loaded < 8 && this.loaded + chunk.length >= 8) {  // SPEC.md §12 Errors: the first box
      const b = new Uint8Array(8);
      b.set(this.held.subarray(0, this.loaded));
      b.set(chunk.subarray(0, 8 - this.loaded), this.loaded);
      const type = String.fromCharCode(...b.subarray(4, 8));
      if (!FIRST_BOXES.includes(type))
        throw new Error(`${this.name}: not an MP4 file (the first box is ${JSON.stringify(type)}, not one of ${FIRST_BOXES.join(', ')})`);
    }
    if (this.loaded + chunk.length > this.held.length) {
      const b = new Uint8Array(Math.max(this.held.length * 2, this.loaded + chunk.length, 65536));
      b.set(this.held.subarray(0, this.loaded));
      this.held = b;
    }
    this.held.set(chunk, this.loaded);
    let from = this.loaded;
    this.loaded += chunk.length;
    // mp4box.js returns the file position it wants next; below what it was given (the mdat of
    // a moov-last file, after the moov) means: those bytes again.
    for (let again = 0; again < 4 && from < this.loaded; ++again) {
      const ab = this.held.slice(from, this.loaded).buffer;
      ab.fileStart = from;
      const next = this.file.appendBuffer(ab);
      if (this.error) throw this.error;
      if (!(typeof next === 'number' && next < from)) break;
      from = next;
    }
  }

  // The end of the input: what is wrong if no track came out, and whether samples are missing.
  end() {
    this.file.flush();
    if (this.error) throw this.error;
    if (!this.track) throw new Error(`${this.name}: ${this.file.moov ? 'no track read' : 'no moov box (not an MP4 file, or truncated before its moov)'} (mp4box.js)`);
    const trak = this.file.getTrackById(this.track.id);
    const listed = trak.samples.length;
    return { samples: this.delivered, listed, truncated: this.delivered < listed };
  }
}

// frame number of a sample = F0 + dts / D, D = timescale / frame rate (SPEC.md §12 "Samples").
export function frameNumbers(track, frameRate) {
  const D = Math.max(1, Math.round(track.timescale / frameRate));
  const F0 = track.emptyEdit ? Math.round((track.emptyEdit / track.movieTimescale) * frameRate) : 0;
  return (dts) => F0 + Math.round(dts / D);
}
