// The WebAssembly decoder against the conformance suite: every stream of
// conformance/streams/MANIFEST.txt decoded by bonestream.wasm (through the JS API, fed in
// small chunks as a player would) must dump exactly its <stem>.expected.txt (the text format
// of conformance/README.md, %.17g numbers). Also: decoding from every intra unit (bs seek)
// gives the same frames as decoding from the start, and sample() at the newest frame's time
// gives it and holds it after.
//   node wasm/test/conformance_test.mjs DIST_DIR STREAMS_DIR
import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import { pathToFileURL } from 'node:url';

const [distDir, streamsDir] = process.argv.slice(2);
if (!distDir || !streamsDir) {
  console.error('usage: conformance_test.mjs DIST_DIR STREAMS_DIR');
  process.exit(2);
}
const { loadBonestream, formatG17 } = await import(pathToFileURL(join(distDir, 'bonestream.mjs')).href);
const bs = await loadBonestream();

const CHUNK = 61;  // bytes per push: records and units straddle chunks

function bbaLine(f) {
  let line = `${f.number} ${f.interpolated ? 'I' : 'K'}`;
  for (let b = 0; b < f.bones.length / 16; ++b) {
    line += ` b${b}`;
    for (let k = 0; k < 16; ++k) line += ` ${formatG17(f.bones[b * 16 + k])}`;
  }
  f.muscles.forEach((m, i) => {
    line += ` m${i} cp`;
    for (const v of m.controlPoints) line += ` ${formatG17(v)}`;
    line += ' w';
    for (const v of m.weights) line += ` ${formatG17(v)}`;
    line += ' k';
    for (const v of m.knots) line += ` ${formatG17(v)}`;
  });
  return line;
}

function fbaLine(f) {
  let line = `${f.number}`;
  for (const [bap, v] of f.baps) line += ` ${bap}=${v}`;
  if (f.face) {
    const face = f.face;
    if (face.mask[0]) line += ` F1=${face.viseme.join(',')}`;
    if (face.mask[1]) line += ` F2=${face.expression.join(',')}`;
    for (let k = 2; k < face.mask.length; ++k) if (face.mask[k]) line += ` F${k + 1}=${face.value[k]}`;
  }
  return line;
}

function decodeAll(stream, bytes, from = 0) {
  const frames = [];
  for (let o = from; o < bytes.length; o += CHUNK) frames.push(...stream.push(bytes.subarray(o, Math.min(o + CHUNK, bytes.length))));
  frames.push(...stream.end());
  return frames;
}

let interpolatedLines = 0;
let passed = 0, failed = 0;
const fail = (name, why) => { ++failed; console.log(`FAIL ${name}: ${why}`); };

const manifest = readFileSync(join(streamsDir, 'MANIFEST.txt'), 'utf8').split('\n').filter((l) => l && !l.startsWith('#'));
for (const entry of manifest) {
  const name = entry.split(' ')[0];
  const bytes = new Uint8Array(readFileSync(join(streamsDir, name)));
  const expected = readFileSync(join(streamsDir, name.replace(/\.(bba|fba|mp4)$/, '.expected.txt')), 'utf8');
  // an .mp4 with an FBA track (SPEC-FBA.md §10) decodes as FBA: the kind read from its moov
  const mp4Fba = name.endsWith('.mp4') && bs.mp4TrackKind(bytes) === 'fba';
  const fba = name.endsWith('.fba') || mp4Fba;
  let lines;
  let stream;
  let sampleWhy = '';
  try {
    stream = fba ? bs.openFba({ mp4: mp4Fba }) : bs.openBba();
    const frames = decodeAll(stream, bytes);
    lines = frames.map(fba ? fbaLine : bbaLine);
    // sample(): at the newest frame's time it gives that frame exactly, after it holds it
    if (!fba && frames.length >= 2) {
      const b = frames[frames.length - 1];
      const same = (x, y) => x && x.bones.length === y.bones.length && x.bones.every((v, i) => v === y.bones[i]);
      // (at the older one's time it interpolates: Euler -> quaternion -> Euler, an equivalent
      // triple, not compared here; the C API test checks sampling halfway)
      if (!same(stream.sample(b.number), b)) sampleWhy = `sample(${b.number}) is not frame ${b.number}`;
      if (!sampleWhy && !same(stream.sample(b.number + 2.5), b)) sampleWhy = `sample(${b.number + 2.5}) does not hold frame ${b.number}`;
    }
  } catch (e) {
    fail(name, `decode error: ${e.message}`);
    continue;
  }
  // Every line byte for byte, interpolated frames (I) included: their slerp uses SPEC.md
  // §6.6.8's Sin/Cos/Acos/Atan2 (binary64 + − × ÷ sqrt), not emscripten's musl libm, so the
  // WASM decoder computes the native decoder's bits.
  const exp = expected.split('\n');
  if (exp[exp.length - 1] === '') exp.pop();
  let why = lines.length === exp.length ? '' : `${lines.length} frames, expected ${exp.length}`;
  for (let i = 0; !why && i < lines.length; ++i) {
    if (!fba && exp[i].split(' ')[1] === 'I') ++interpolatedLines;
    if (lines[i] !== exp[i]) why = `dump differs at line ${i + 1}:\n  expected ${String(exp[i]).slice(0, 300)}\n  got      ${String(lines[i]).slice(0, 300)}`;
  }
  if (!why && sampleWhy) why = sampleWhy;
  if (why) {
    fail(name, why);
    stream.close();
    continue;
  }
  // Random access (BBA in .bba files): from every intra unit, the tail of the same dump. An MP4
  // input is not reset in place (bs_demuxer_reset: a player opens a new demuxer on the init
  // segment and the media segment to start at), so .mp4 streams are checked from the start.
  if (!fba && !name.endsWith('.mp4')) {
    const intra = [];
    const probe = bs.openBba({ onEvent: (ev) => { if (ev.type === 'unit' && ev.intra) intra.push(ev.frame); } });
    decodeAll(probe, bytes);
    probe.close();
    let ok = true;
    for (const f of intra) {
      const { offset } = stream.seek(f);
      const tail = decodeAll(stream, bytes, offset).map(bbaLine);
      const first = lines.findIndex((l) => l.startsWith(`${f} `));
      if (first < 0 || tail.join('\n') !== lines.slice(first).join('\n')) {
        fail(name, `decoding from the intra unit of frame ${f} (byte ${offset}) differs from decoding from the start`);
        ok = false;
        break;
      }
    }
    if (!ok) { stream.close(); continue; }
  }
  stream.close();
  ++passed;
  console.log(`ok   ${name} (${lines.length} frames)`);
}
console.log(`every frame byte-exact, ${interpolatedLines} interpolated lines among them`);
console.log(`${passed} passed, ${failed} failed`);
process.exit(failed === 0 && passed > 0 ? 0 : 1);
