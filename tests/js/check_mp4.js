// Reads MP4 files (progressive, fragmented, or a DASH init segment followed by media segments
// concatenated) with mp4box.js, GPAC's JavaScript MP4 parser, and prints what it found as
// JSON, for tests/mp4_mp4box_test.cpp to compare with what the bonestream encoder wrote:
//   node check_mp4.js info FILE...          -> one JSON object per file, one per line
//   node check_mp4.js segment IN OUT N      -> OUT = mp4box's init segment + its media
//                                              segments of N samples (at sync samples)
// Exit 1 on a parse error, 2 when mp4box is not installed.
'use strict';
const fs = require('fs');
let MP4Box;
try {
  MP4Box = require('mp4box');
} catch (e) {
  console.error('mp4box is not installed: run scripts/install-deps.sh (npm ci in tests/js)');
  process.exit(2);
}
MP4Box.Log.setLogLevel(MP4Box.Log.error);

function load(file, setup) {
  const data = fs.readFileSync(file);
  const buf = data.buffer.slice(data.byteOffset, data.byteOffset + data.byteLength);
  buf.fileStart = 0;
  const mp4 = MP4Box.createFile();
  let info = null;
  let error = null;
  mp4.onError = (e) => { error = e; };
  mp4.onReady = (i) => { info = i; if (setup) setup(mp4, i); };
  mp4.appendBuffer(buf);
  mp4.flush();
  if (error) throw new Error(file + ': ' + error);
  if (!info) throw new Error(file + ': mp4box found no moov');
  return { mp4, info };
}

function describe(file) {
  const samplesById = {};
  const { mp4, info } = load(file, (m, i) => {
    for (const t of i.tracks) {
      samplesById[t.id] = [];
      m.setExtractionOptions(t.id, null, { nbSamples: 1e9 });
    }
    m.onSamples = (id, user, samples) => { for (const s of samples) samplesById[id].push(s); };
    m.start();
  });
  mp4.flush();
  const tracks = info.tracks.map((t) => {
    const trak = mp4.getTrackById(t.id);
    const entry = trak.mdia.minf.stbl.stsd.entries[0];
    const out = { id: t.id, handler: trak.mdia.hdlr.handler, sample_entry: entry.type, codec: t.codec, timescale: t.timescale,
                  nb_samples: t.nb_samples, fragmented: info.isFragmented };
    if (entry.esds && entry.esds.esd) {
      const dcd = entry.esds.esd.findDescriptor(4);
      out.es_id = entry.esds.esd.ES_ID;
      if (dcd) {
        out.stream_type = dcd.streamType;
        out.object_type = dcd.oti;
        out.buffer_size = dcd.bufferSize;
        const dsi = dcd.findDescriptor(5);
        if (dsi) out.dsi = Buffer.from(dsi.data).toString('hex');
      }
    }
    const samples = samplesById[t.id] || [];
    out.samples = samples.length;
    out.sync = samples.map((s, k) => (s.is_sync ? k : -1)).filter((k) => k >= 0);
    out.durations = samples.map((s) => s.duration);
    out.dts = samples.map((s) => s.dts);
    out.sizes = samples.map((s) => s.size);
    const meta = trak.meta;
    if (meta && meta.hdlr) out.meta_handler = meta.hdlr.handler;
    if (meta && meta.iinf && meta.iinf.item_infos) out.meta_items = meta.iinf.item_infos.map((i) => ({ type: i.item_type, content_type: i.content_type }));
    return out;
  });
  return { file, brands: info.brands, tracks };
}

function segment(input, output, n) {
  const parts = [];
  let init = null;
  load(input, (m, i) => {
    m.onSegment = (id, user, buffer) => { parts.push(Buffer.from(buffer)); };
    for (const t of i.tracks) m.setSegmentOptions(t.id, null, { nbSamples: n });
    init = m.initializeSegmentation();
    m.start();
  });
  if (!init) throw new Error(input + ': no init segment');
  fs.writeFileSync(output, Buffer.concat([Buffer.from(init.buffer), ...parts]));
  console.log(JSON.stringify({ segments: parts.length }));
}

try {
  const [mode, ...args] = process.argv.slice(2);
  if (mode === 'info') {
    for (const f of args) console.log(JSON.stringify(describe(f)));
  } else if (mode === 'segment') {
    segment(args[0], args[1], Number(args[2]));
  } else {
    console.error('usage: node check_mp4.js info FILE... | segment IN OUT N');
    process.exit(1);
  }
} catch (e) {
  console.error(String(e && e.stack ? e.stack : e));
  process.exit(1);
}
