// The receiving rules of SPEC.md §11.3 over a BbaStream of the WASM decoder (bonestream.mjs):
// unit messages before the join are kept (up to 4096), the first join message starts the
// decoder (its .bba prefix pushed to the demuxer: header, model, an intra unit J), kept units
// after it follow, an end message flushes it. A gap in the sequence numbers tells the decoder
// units were lost (§6.8: the frames up to the next intra unit come out concealed). A gap
// before the first live unit after the join (and any further gap before the next intra unit)
// is the *join gap* (§11.3 item 4): the units published between the join message's intra unit
// and this receiver's subscription. It is concealed the same way (the join frame held) but
// counted apart (joinGapUnits, joinGapFrames) and its frames are flagged (frame.joinGap), as
// transport/'s LiveReceiver does (LiveFrameInfo::join_gap). Messages come from mqtt_source.js.
import { MessageType, parseLiveMessage, seqDelta } from './live_message.js';

const MAX_KEPT = 4096;

export class LiveReceiver {
  // stream: bs.openBba(); onFrames(frames: each with .joinGap); onHeader(header); onEnd(info)
  constructor(stream, { onFrames, onHeader, onEnd }) {
    Object.assign(this, { stream, onFrames, onHeader, onEnd });
    this.joined = false;
    this.kept = [];
    this.expected = 0;
    this.joinSeq = null;
    this.joinFrame = null;     // the frame of the join message's intra unit
    this.ended = false;
    this.malformed = 0;
    this.lostBeforeEnd = 0;
    this.endedBeforeJoin = false;
    this.firstLive = false;    // no live unit taken since the join yet
    this.inJoinGap = false;    // a join gap is open (closed by the next intra unit)
    this.joinGapEnd = 0;       // the intra frame that closed it: concealed frames before it are the gap's
    this.joinGapUnits = 0;     // units of the join gap (not losses)
    this.unitsLost = 0;        // units lost after the join gap
    this.joinGapFrames = 0;    // frames emitted concealed for the join gap
    this.concealedFrames = 0;  // frames emitted concealed for losses / damage (the join gap's not included)
  }

  // One message of topic T (isJoin: of T/join). Returns true once the receiver has joined.
  message(bytes, isJoin) {
    if (this.ended) return this.joined;
    const m = parseLiveMessage(bytes);
    if (m.malformed) { this.malformed++; return this.joined; }
    if (isJoin || m.type === MessageType.JOIN) {
      if (m.type !== MessageType.JOIN || this.joined || m.payload.length === 0) return this.joined;
      this.join(m);
      return true;
    }
    if (!this.joined) {
      if (m.type === MessageType.END) { this.endedBeforeJoin = true; this.finish(m); }
      else if (this.kept.length < MAX_KEPT) this.kept.push(m);
      return false;
    }
    this.live(m);
    return true;
  }

  join(m) {
    const s = this.stream;
    const before = s.units;
    let joinFrame = null;
    const previous = s.onEvent;
    s.onEvent = (e) => { if (e.type === 'unit' && joinFrame === null) joinFrame = e.frame; if (previous) previous(e); };
    let frames;
    try { frames = s.push(m.payload); } finally { s.onEvent = previous; }
    if (!s.header) throw new Error('live: the join message has no stream header');
    if (joinFrame === null) throw new Error(`live: the join message (seq ${m.seq}) has no unit record`);
    this.onHeader(s.header);
    this.joined = true;
    this.joinSeq = m.seq;
    this.joinFrame = joinFrame;
    this.expected = (m.seq + (s.units - before)) >>> 0;
    this.firstLive = true;
    this.emit(frames);
    const kept = this.kept;
    this.kept = [];
    for (const k of kept) if (seqDelta(k.seq, this.expected) >= 0 || k.type === MessageType.END) this.live(k);
  }

  live(m) {
    const d = seqDelta(m.seq, this.expected);
    const gap = this.firstLive || this.inJoinGap;
    if (m.type === MessageType.END) {
      if (d > 0) {
        if (gap) this.joinGapUnits += d;
        else { this.unitsLost += d; this.lostBeforeEnd = d; }
      }
      this.finish(m);
      return;
    }
    if (d < 0) return;  // before the join point, or repeated
    const frames = [];
    if (d > 0) {
      if (gap) { this.joinGapUnits += d; this.inJoinGap = true; }
      else this.unitsLost += d;
      frames.push(...this.stream.sendLost());
    }
    this.firstLive = false;
    if (this.inJoinGap && m.payload.length > 0 && (m.payload[0] & 0x80) !== 0) {  // an intra unit closes the join gap
      this.inJoinGap = false;
      this.joinGapEnd = m.frameNumber;
    }
    frames.push(...this.stream.pushUnit(m.frameNumber, m.payload));
    this.expected = (m.seq + 1) >>> 0;
    this.emit(frames);
  }

  // Flags the frames (joinGap: concealed, after the join frame, before the intra unit that
  // closed the gap or while it is open) and counts them.
  emit(frames) {
    for (const f of frames) {
      f.joinGap = !!f.concealed && f.number > this.joinFrame && (this.inJoinGap || f.number < this.joinGapEnd);
      if (f.joinGap) this.joinGapFrames++;
      else if (f.concealed) this.concealedFrames++;
    }
    this.onFrames(frames);
  }

  finish(m) {
    this.ended = true;
    const frames = this.joined ? this.stream.flush() : [];
    this.emit(frames);
    this.onEnd({ units: m.seq, lostBeforeEnd: this.lostBeforeEnd, endedBeforeJoin: this.endedBeforeJoin,
                 joinGapUnits: this.joinGapUnits, joinGapFrames: this.joinGapFrames, unitsLost: this.unitsLost });
  }
}
