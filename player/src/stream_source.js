// Where a stream's bytes come from: a URL fetched progressively, or a local File / ArrayBuffer
// (drag and drop). Every source is an async iterator of Uint8Array chunks plus the total size
// when known. Container formats register a demuxer by extension in CONTAINERS: a .bba / .fba
// file is its own elementary stream; MP4 / DASH (mp4box) and MQTT (a WebSocket topic) plug in
// here as sources whose chunks are the BBA bytes they carry.
export const CONTAINERS = {
  bba: { kind: 'bba' },
  fba: { kind: 'fba' },
};

export function streamKind(name) {
  const ext = String(name).split(/[?#]/)[0].split('.').pop().toLowerCase();
  const c = CONTAINERS[ext];
  if (!c) throw new Error(`${name}: not a stream this player opens (.${ext}; it plays ${Object.keys(CONTAINERS).map((e) => '.' + e).join(', ')})`);
  return c.kind;
}

// { total, chunks: async iterator of Uint8Array }
export async function openSource(source) {
  if (source instanceof ArrayBuffer || ArrayBuffer.isView(source)) {
    const bytes = source instanceof ArrayBuffer ? new Uint8Array(source) : new Uint8Array(source.buffer, source.byteOffset, source.byteLength);
    return { total: bytes.length, chunks: (async function* () { yield bytes; })() };
  }
  if (typeof Blob !== 'undefined' && source instanceof Blob) {
    const reader = source.stream().getReader();
    return { total: source.size, chunks: readAll(reader) };
  }
  const response = await fetch(source);
  if (!response.ok) throw new Error(`${source}: HTTP ${response.status}`);
  const length = Number(response.headers.get('content-length'));
  return { total: Number.isFinite(length) && length > 0 ? length : null, chunks: readAll(response.body.getReader()) };
}

async function* readAll(reader) {
  for (;;) {
    const { done, value } = await reader.read();
    if (done) return;
    yield value;
  }
}
