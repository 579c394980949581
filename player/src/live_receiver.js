// The receiving rules of SPEC.md §11.3 over a BbaStream of the WASM decoder (bonestream.mjs):
// unit messages before the join are kept (up to 4096), the first join message starts the
// decoder (its .bba prefix pushed to the demuxer), kept units after it follow, a gap in the
// sequence numbers tells the decoder units were lost (the frames up to the next intra unit
// come out concealed), an end message flushes it. Messages come from mqtt_source.js.
import { MessageType, parseLiveMessage, seqDelta } from './live_message.js';

const MAX_KEPT = 4096;

export class LiveReceiver {
  // stream: bs.openBba(); onFrames(frames); onHeader(header); onEnd(info)
  constructor(stream, { onFrames, onHeader, onEnd }) {
    Object.assign(this, { stream, onFrames, onHeader, onEnd });
    this.joined = false;
    this.kept = [];
    this.expected = 0;
    this.joinSeq = null;
    this.ended = false;
    this.malformed = 0;
    this.lostBeforeEnd = 0;
    this.endedBeforeJoin = false;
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
    const frames = s.push(m.payload);
    if (!s.header) throw new Error('live: the join message has no stream header');
    this.onHeader(s.header);
    this.joined = true;
    this.joinSeq = m.seq;
    this.expected = (m.seq + (s.units - before)) >>> 0;
    this.onFrames(frames);
    const kept = this.kept;
    this.kept = [];
    for (const k of kept) if (seqDelta(k.seq, this.expected) >= 0 || k.type === MessageType.END) this.live(k);
  }

  live(m) {
    const d = seqDelta(m.seq, this.expected);
    if (m.type === MessageType.END) {
      if (d > 0) this.lostBeforeEnd = d;
      this.finish(m);
      return;
    }
    if (d < 0) return;  // before the join point, or repeated
    const frames = [];
    if (d > 0) frames.push(...this.stream.sendLost());
    frames.push(...this.stream.pushUnit(m.frameNumber, m.payload));
    this.expected = (m.seq + 1) >>> 0;
    this.onFrames(frames);
  }

  finish(m) {
    this.ended = true;
    const frames = this.joined ? this.stream.flush() : [];
    this.onFrames(frames);
    this.onEnd({ units: m.seq, lostBeforeEnd: this.lostBeforeEnd, endedBeforeJoin: this.endedBeforeJoin });
  }
}
