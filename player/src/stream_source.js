// Where a stream's bytes come from: a URL fetched progressively, a local File / ArrayBuffer
// (drag and drop), or a DASH presentation (the MPD's init segment then its media segments, in
// order). Every source is an async iterator of Uint8Array chunks plus the total size when known.
// Containers by extension (CONTAINERS): a .bba / .fba file is its own elementary stream (the
// WASM demuxer / FBA decoder read it); an .mp4 (progressive or fragmented) and the
// concatenation init + segments of a DASH presentation are demuxed by mp4box.js in the worker
// (mp4_track.js). Live MQTT topics: mqtt_source.js.
import { parseMpd } from './dash_mpd.js';

export const CONTAINERS = {
  bba: { kind: 'bba', container: 'bba' },
  fba: { kind: 'fba', container: 'fba' },
  mp4: { kind: 'bba', container: 'mp4' },  // or an FBA track: mp4box.js's track says (mp4_track.js)
  m4s: { kind: 'bba', container: 'mp4' },
  mpd: { kind: 'bba', container: 'dash' },
};

function extension(name) {
  return String(name).split(/[?#]/)[0].split('.').pop().toLowerCase();
}

export function streamContainer(name) {
  const ext = extension(name);
  const c = CONTAINERS[ext];
  if (!c) throw new Error(`${name}: not a stream this player opens (.${ext}; it plays ${Object.keys(CONTAINERS).map((e) => '.' + e).join(', ')}, mqtt:// / ws:// topics)`);
  return c;
}

export function streamKind(name) { return streamContainer(name).kind; }

// { total, chunks: async iterator of Uint8Array }
export async function openSource(source, name = String(source)) {
  if (source instanceof ArrayBuffer || ArrayBuffer.isView(source)) {
    const bytes = source instanceof ArrayBuffer ? new Uint8Array(source) : new Uint8Array(source.buffer, source.byteOffset, source.byteLength);
    return { total: bytes.length, chunks: (async function* () { yield bytes; })() };
  }
  if (typeof Blob !== 'undefined' && source instanceof Blob) {
    const reader = source.stream().getReader();
    return { total: source.size, chunks: readAll(reader) };
  }
  if (streamContainer(name).container === 'dash') return openDash(source);
  const response = await fetchOk(source);
  const length = Number(response.headers.get('content-length'));
  return { total: Number.isFinite(length) && length > 0 ? length : null, chunks: readAll(response.body.getReader()) };
}

async function fetchOk(url) {
  const response = await fetch(url);
  if (!response.ok) throw new Error(`${url}: HTTP ${response.status}`);
  return response;
}

// DASH: the MPD (static, or dynamic with the same SegmentTemplate + SegmentTimeline: the
// segments it lists when fetched), then the init segment and the media segments in order.
async function openDash(mpdUrl) {
  const base = new URL(mpdUrl, self.location.href);
  const mpd = parseMpd(await (await fetchOk(base.href)).text(), base.href);
  const urls = [mpd.initialization, ...mpd.segments.map((s) => s.url)];
  return {
    total: null,
    dash: mpd,
    chunks: (async function* () {
      for (const u of urls) {
        const response = await fetchOk(u);
        yield* readAll(response.body.getReader());
      }
    })(),
  };
}

async function* readAll(reader) {
  for (;;) {
    const { done, value } = await reader.read();
    if (done) return;
    yield value;
  }
}
