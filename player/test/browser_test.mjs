// The player in a real headless Chromium (Debian's /usr/bin/chromium through playwright-core):
//   node browser_test.mjs SITE_DIR WASM_DIST_DIR BIN_DIR WORK_DIR MODEL.glb   (SITE_DIR: player/build.mjs's output)
// 1. bap_encode MODEL -o clip.bba (the model's own animation); the page opened at
//    ?model&stream&t&paused=1: bone world matrices equal `sb_pose --stream --frame N --joints`
//    (position within 1e-5 of the model size, rotation within 1e-5), skinnedPositions() equals
//    sb_pose's OBJ within 1e-4 of the model size, at two frames;
// 2. seeking forward and backward (cache=8 frames: far seeks go through the worker's
//    index seek) lands on the requested frame, with the pose of a fresh page opened there;
// 3. the stream cut inside a unit plays up to the unit before the cut and the overlay says so;
// 4. a screenshot is not blank (the model covers 1%..90% of the view): WORK_DIR/player.png;
// 5. MP4 / DASH: clip.mp4 (bap_encode -o X.mp4), a fragmented one, and a DASH folder
//    (bba_package) served here, demuxed by the page with mp4box.js: state at t equals
//    sb_pose --stream on the same stream; seeks in an MP4 land on the frame, decoded from the
//    sync sample at or before it; a moov-last MP4, an MP4 cut inside a sample (played to the
//    last whole sample), an MP4 whose track is not a BBA track (refused, its track listed);
// 5e. (node, first) the page's mp4_track.js on every conformance .mp4 equals the C API's MP4
//    demuxer (frames, values, model record);
// 5d. sb_pose --stream's rule (stream_fit.js): a model whose joints rest in another
//    registration (animation_with_skeleton.glb through .bt and back) plays its original clip
//    rebased, bones and skin equal to sb_pose's; an unnamed, scaled skeleton record is refused
//    with sb_pose's message;
// 6. FBA: a VREng .bap (BAP_FILE) -> bap_encode -> .fba, played on the default H-Anim body:
//    every joint's world matrix at t equals bba_decode's BVH of the .fba (a BVH reader here)
//    within 1e-5 of the body's height; the same for the .bap in a fragmented MP4 (FBA track);
// 7. MQTT over WebSocket: a mosquitto of the test's own (loopback TCP + websockets listeners),
//    bba_live publishes the clip (--record: the stream it sent); a page subscribed before and
//    a page joining mid-stream (the retained join message) decode frames equal to sb_pose's
//    on the recorded stream.
// node browser_test.mjs SITE WASM_DIST BIN WORK MODEL.glb BAP_FILE
import { execFileSync, spawn, spawnSync } from 'node:child_process';
import { createServer as createNetServer, connect as netConnect } from 'node:net';
import { mkdirSync, readFileSync, symlinkSync, writeFileSync, existsSync, rmSync } from 'node:fs';
import { join, resolve } from 'node:path';
import { pathToFileURL } from 'node:url';
import { chromium } from 'playwright-core';
import { serve } from '../serve.mjs';
import { controlRecord, modelPayload, readRecords, readSkeleton, replaceModel, writeSkeleton } from './bba_records.mjs';
const playerDir = new URL('..', import.meta.url).pathname;

const [siteDir, wasmDist, binDir, workDir, modelPath, bapPath] = process.argv.slice(2).map((p) => resolve(p));
const CHROMIUM = process.env.BONESTREAM_CHROMIUM || '/usr/bin/chromium';
const DEADLINE_MS = 420000;
setTimeout(() => { console.log('FAIL: the browser test ran out of time (420 s)'); process.exit(1); }, DEADLINE_MS).unref();
const started = Date.now();

let passed = 0, failed = 0;
const lap = (what) => console.log(`time: ${what} at ${((Date.now() - started) / 1000).toFixed(1)} s`);
function check(ok, what) {
  if (ok) { ++passed; console.log(`ok   ${what}`); } else { ++failed; console.log(`FAIL ${what}`); }
}

rmSync(workDir, { recursive: true, force: true });
mkdirSync(workDir, { recursive: true });
const data = join(workDir, 'data');
mkdirSync(data);
symlinkSync(modelPath, join(data, 'model.glb'));
const run = (tool, args) => execFileSync(join(binDir, tool), args, { stdio: ['ignore', 'pipe', 'pipe'] }).toString();
run('bap_encode', [modelPath, '-o', join(data, 'clip.bba')]);

// sb_pose's frame N: joints (world position + quaternion) and the posed skin.
function sbPose(frame, stream = 'clip.bba') {
  const tag = stream.replace(/\W/g, '_');
  const j = join(workDir, `joints_${tag}_${frame}.json`), o = join(workDir, `posed_${tag}_${frame}.obj`);
  run('sb_pose', [modelPath, '--stream', join(data, stream), '--frame', String(frame), '--joints', j, '-o', o]);
  const joints = JSON.parse(readFileSync(j, 'utf8')).bones;
  const verts = readFileSync(o, 'utf8').split('\n').filter((l) => l.startsWith('v ')).map((l) => l.split(' ').slice(1).map(Number));
  return { joints, verts };
}

// sb_pose --stream MODEL STREAM --frame N: what it says on stderr (its exit code aside)
function sbPoseStderr(model, stream, frame, outputs = ['--joints', join(workDir, 'stderr_probe.json')]) {
  return spawnSync(join(binDir, 'sb_pose'), [model, '--stream', stream, '--frame', String(frame), ...outputs], { encoding: 'utf8' }).stderr;
}

// A .glb's JSON chunk, and a copy of a .glb with its JSON changed (the BIN chunk as it is).
function glbJson(path) {
  const b = readFileSync(path);
  return JSON.parse(b.subarray(20, 20 + b.readUInt32LE(12)).toString());
}
function rewriteGlb(from, to, change) {
  const b = readFileSync(from);
  const len = b.readUInt32LE(12);
  const json = JSON.parse(b.subarray(20, 20 + len).toString());
  change(json);
  let text = Buffer.from(JSON.stringify(json));
  text = Buffer.concat([text, Buffer.alloc((4 - (text.length % 4)) % 4, 0x20)]);
  const rest = b.subarray(20 + len), head = Buffer.alloc(20);
  head.writeUInt32LE(0x46546c67, 0); head.writeUInt32LE(2, 4); head.writeUInt32LE(20 + text.length + rest.length, 8);
  head.writeUInt32LE(text.length, 12); head.writeUInt32LE(0x4e4f534a, 16);
  writeFileSync(to, Buffer.concat([head, text, rest]));
}

// The stream's units (offset, frame) and frame rate, from the WASM demuxer under node.
const { loadBonestream } = await import(pathToFileURL(join(wasmDist, 'bonestream.mjs')).href);
const bs = await loadBonestream();
const clip = new Uint8Array(readFileSync(join(data, 'clip.bba')));
const units = [];
const probe = bs.openBba({ onEvent: (e) => { if (e.type === 'unit') units.push({ offset: e.offset, size: e.size, frame: e.frame }); } });
const allFrames = [...probe.push(clip), ...probe.end()];
const fps = probe.header.frameRate;
probe.close();
const frameCount = allFrames.length;
console.log(`clip: ${frameCount} frames at ${fps} fps, ${units.length} units, ${clip.length} bytes`);

// Model size: the extent of the rest-pose joints of sb_pose (its "height").
function extent(points) {
  const lo = [Infinity, Infinity, Infinity], hi = [-Infinity, -Infinity, -Infinity];
  for (const p of points) for (let k = 0; k < 3; ++k) { lo[k] = Math.min(lo[k], p[k]); hi[k] = Math.max(hi[k], p[k]); }
  return Math.max(hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]);
}

function quatMatrix([w, x, y, z]) {  // column-major 3x3 as 9 numbers
  return [1 - 2 * (y * y + z * z), 2 * (x * y + w * z), 2 * (x * z - w * y),
          2 * (x * y - w * z), 1 - 2 * (x * x + z * z), 2 * (y * z + w * x),
          2 * (x * z + w * y), 2 * (y * z - w * x), 1 - 2 * (x * x + y * y)];
}

function compareBones(state, joints, size, what) {
  let maxPos = 0, maxRot = 0, matched = 0;
  const byId = new Map(state.bones.map((b) => [b.id, b]));
  for (const j of joints) {
    const b = byId.get(j.boneID);
    if (!b || !b.world) continue;
    ++matched;
    const w = b.world;
    for (let k = 0; k < 3; ++k) maxPos = Math.max(maxPos, Math.abs(w[12 + k] - j.position[k]));
    const r = quatMatrix(j.quaternion);
    for (let c = 0; c < 3; ++c) {
      const n = Math.hypot(w[4 * c], w[4 * c + 1], w[4 * c + 2]) || 1;
      for (let k = 0; k < 3; ++k) maxRot = Math.max(maxRot, Math.abs(w[4 * c + k] / n - r[3 * c + k]));
    }
  }
  check(matched === joints.length && matched > 0, `${what}: every sb_pose bone (${joints.length}) is in the page's state()`);
  check(maxPos <= 1e-5 * size, `${what}: bone world positions equal sb_pose's (max ${maxPos.toExponential(2)}, limit ${(1e-5 * size).toExponential(2)})`);
  check(maxRot <= 1e-5, `${what}: bone world rotations equal sb_pose's (max ${maxRot.toExponential(2)})`);
}

function compareSkin(positions, verts, size, what) {
  let max = 0;
  const ok = positions.length === verts.length * 3;
  for (let v = 0; ok && v < verts.length; ++v)
    for (let k = 0; k < 3; ++k) max = Math.max(max, Math.abs(positions[3 * v + k] - verts[v][k]));
  check(ok && max <= 1e-4 * size,
        `${what}: skinnedPositions() (${positions.length / 3} vertices) equal sb_pose's OBJ (${verts.length}; max ${max.toExponential(2)}, limit ${(1e-4 * size).toExponential(2)})`);
}

// ---- a BVH reader (the reference of the FBA check): joints, OFFSET, CHANNELS, frames; the
// world matrix of a joint = parent world · T(OFFSET + position channels) · R(channel 1) ·
// R(channel 2) · R(channel 3) (the rotation channels in the order listed, degrees) ----
function readBvh(text) {
  const tok = text.split(/\s+/).filter(Boolean);
  let i = 0;
  const joints = [];
  const parse = (parent) => {
    const kind = tok[i++];
    const name = kind === 'End' ? (i++, null) : tok[i++];
    if (tok[i++] !== '{') throw new Error('BVH: { expected');
    const j = { name, parent, offset: [0, 0, 0], channels: [] };
    const self = name ? joints.push(j) - 1 : parent;
    for (;;) {
      const t = tok[i];
      if (t === 'OFFSET') { j.offset = [Number(tok[i + 1]), Number(tok[i + 2]), Number(tok[i + 3])]; i += 4; }
      else if (t === 'CHANNELS') { const n = Number(tok[i + 1]); j.channels = tok.slice(i + 2, i + 2 + n); i += 2 + n; }
      else if (t === 'JOINT' || t === 'End') parse(self);
      else if (t === '}') { ++i; return; }
      else throw new Error(`BVH: unexpected ${t}`);
    }
  };
  if (tok[i++] !== 'HIERARCHY') throw new Error('BVH: HIERARCHY expected');
  parse(-1);
  if (tok[i++] !== 'MOTION') throw new Error('BVH: MOTION expected');
  const frames = Number(tok[i + 1]);
  i += 2;
  const frameTime = Number(tok[i + 2]);
  i += 3;
  const width = joints.reduce((n, j) => n + j.channels.length, 0);
  const values = tok.slice(i, i + frames * width).map(Number);
  return { joints, frames, frameTime, width, values };
}

function mat4Multiply(a, b) {  // column-major
  const o = new Array(16).fill(0);
  for (let c = 0; c < 4; ++c) for (let r = 0; r < 4; ++r) for (let k = 0; k < 4; ++k) o[c * 4 + r] += a[k * 4 + r] * b[c * 4 + k];
  return o;
}

function axisRotation(axis, degrees) {
  const a = (degrees * Math.PI) / 180, c = Math.cos(a), s = Math.sin(a);
  const m = [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1];
  const p = (axis + 1) % 3, q = (axis + 2) % 3;  // p -> q
  m[p * 4 + p] = c; m[p * 4 + q] = s; m[q * 4 + p] = -s; m[q * 4 + q] = c;
  return m;
}

function bvhWorld(bvh, frame) {
  const v = bvh.values.slice(frame * bvh.width, (frame + 1) * bvh.width);
  let k = 0;
  const world = [];
  for (const j of bvh.joints) {
    const t = [...j.offset];
    let r = [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1];
    for (const ch of j.channels) {
      const x = v[k++];
      const axis = 'XYZ'.indexOf(ch[0]);
      if (ch.endsWith('position')) t[axis] += x;
      else r = mat4Multiply(r, axisRotation(axis, x));
    }
    const local = mat4Multiply([1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, t[0], t[1], t[2], 1], r);
    world.push(j.parent < 0 ? local : mat4Multiply(world[j.parent], local));
  }
  return world;
}

// ---- a mosquitto broker of the test's own: loopback TCP + websockets listeners ----
function freePort() {
  return new Promise((ok) => {
    const s = createNetServer();
    s.listen(0, '127.0.0.1', () => { const p = s.address().port; s.close(() => ok(p)); });
  });
}
function portAccepts(port) {
  return new Promise((ok) => {
    const c = netConnect(port, '127.0.0.1');
    c.on('connect', () => { c.destroy(); ok(true); });
    c.on('error', () => ok(false));
  });
}
async function startMosquitto(dir) {
  const program = ['/usr/sbin/mosquitto', '/usr/bin/mosquitto'].find((p) => existsSync(p));
  if (!program) return null;
  const port = await freePort();
  let wsPort = await freePort();
  while (wsPort === port) wsPort = await freePort();
  const conf = join(dir, 'mosquitto.conf');
  writeFileSync(conf, `# the player test's broker (loopback only)\npersistence false\nallow_anonymous true\nlog_dest none\n` +
                      `listener ${port} 127.0.0.1\nlistener ${wsPort} 127.0.0.1\nprotocol websockets\n`);
  const proc = spawn(program, ['-c', conf], { stdio: 'ignore' });
  const deadline = Date.now() + 10000;
  while (Date.now() < deadline) {
    if (proc.exitCode !== null) return { error: `mosquitto exited at start (${proc.exitCode})` };
    if ((await portAccepts(port)) && (await portAccepts(wsPort))) return { proc, port, wsPort };
    await new Promise((r) => setTimeout(r, 50));
  }
  proc.kill('SIGKILL');
  return { error: 'mosquitto did not listen within 10 s' };
}

// 0. the live receiver (live_receiver.js, SPEC.md §11.3) under node on messages made here from
// clip_ip10.bba by the syntax of §11.1:
// a. a join message at unit 0 (the .bba prefix + the first intra unit's record), unit messages
//    with units 13 and 14 dropped, a repeated unit, a malformed message, the end message:
//    frames 13..19 come out concealed (up to the intra unit of frame 20), counted as lost, not
//    join gap; every other frame equals the file's decode exactly.
// b. a late joiner (§11.3 item 4): the join message of the second intra unit J, the three
//    units after it never received (the join gap) and one more gap before the next intra unit
//    I (still the join gap), then the live units with two lost after I: frame J at once and
//    exact, J+1..I-1 held (frame J's pose) and flagged joinGap, counted apart (4 join-gap
//    units), I on exact except the frames concealed for the 2 lost units (not joinGap).
function liveHead(type, seq, extra = 0) {
  const m = new Uint8Array(13 + extra);
  const v = new DataView(m.buffer);
  m[0] = (1 << 4) | type;
  v.setUint32(1, seq);
  v.setBigUint64(5, 0n);
  return m;
}
// The page's MP4 demuxer (mp4_track.js: mp4box.js + SPEC.md §12's mapping, as the worker
// uses it) under node on every conformance .mp4, against the C API's own MP4 demuxer in the
// WASM build: the same frames (numbers, flags, every value), the same model record.
async function mp4TrackCheck(streams = null) {
  const { Mp4Track, frameNumbers } = await import(pathToFileURL(join(playerDir, 'src/mp4_track.js')).href);
  if (!streams) {
    const dir = join(playerDir, '..', 'conformance', 'streams');
    const { readdirSync } = await import('node:fs');
    streams = readdirSync(dir).filter((n) => n.endsWith('.mp4')).sort().map((n) => ({ name: `conformance ${n}`, bytes: new Uint8Array(readFileSync(join(dir, n))) }));
  }
  for (const { name, bytes } of streams) {
    const fbaTrack = bs.mp4TrackKind(bytes) === 'fba';
    const ref = fbaTrack ? bs.openFba({ mp4: true }) : bs.openBba();
    const want = [...ref.push(bytes), ...ref.end()];
    const wantModel = fbaTrack ? null : ref.model;
    ref.close();
    let got = [], s = null, frameOf = null, kind = null, model = null, track = null;
    const t = new Mp4Track({ name, onTrack: (tr) => {
      kind = tr.kind;
      track = tr;
      if (kind === 'fba') { s = bs.openFba(); got.push(...s.push(tr.dsi)); return; }
      s = bs.openBbaTrack(tr.header, tr.model);
      model = s.model;
      frameOf = frameNumbers(tr, s.header.frameRate);
    }, onSamples: (samples) => { for (const x of samples) got.push(...(kind === 'fba' ? s.push(x.data) : s.pushUnit(frameOf(x.dts), x.data))); } });
    for (let at = 0; at < bytes.length; at += 1000) t.push(bytes.subarray(at, at + 1000));  // in chunks, as fetched
    const end = t.end();
    got.push(...(kind === 'fba' ? [...s.push(new Uint8Array([0, 0, 1, 0xb1])), ...s.end()] : s.flush()));
    s.close();
    const same = (a, b) => a.number === b.number && a.flags === b.flags &&
      (fbaTrack ? a.baps.size === b.baps.size && [...a.baps].every(([k, v]) => b.baps.get(k) === v)
                : a.bones.length === b.bones.length && a.bones.every((v, k) => Object.is(v, b.bones[k])));
    const bad = got.findIndex((f, i) => !want[i] || !same(f, want[i]));
    const sameModel = !wantModel ? !model : !!model && model.type === wantModel.type && model.bytes.length === wantModel.bytes.length && model.bytes.every((v, i) => v === wantModel.bytes[i]);
    check(kind === (fbaTrack ? 'fba' : 'bba') && got.length === want.length && bad < 0 && sameModel && !end.truncated,
          `mp4_track.js (mp4box.js) on ${name}: ${kind} track${track && track.emptyEdit ? ' (an empty edit)' : ''}, ${got.length} frames (${got.length ? got[0].number : '-'}..${got.length ? got[got.length - 1].number : '-'}) equal the C demuxer's ${want.length}${bad >= 0 ? ` (first difference at frame index ${bad})` : ''}, model ${wantModel ? `type ${wantModel.type}, ${wantModel.bytes.length} bytes` : 'none'}: ${sameModel ? 'the same' : 'differs'}`);
  }
}

async function liveReceiverCheck() {
  const { LiveReceiver } = await import(pathToFileURL(join(playerDir, 'src/live_receiver.js')).href);
  run('bap_encode', [modelPath, '--intra-period', '10', '-o', join(data, 'clip_ip10.bba')]);
  const file = new Uint8Array(readFileSync(join(data, 'clip_ip10.bba')));
  const u = [];
  const ref = bs.openBba({ unitData: true, onEvent: (e) => { if (e.type === 'unit') u.push(e); } });
  const want = [...ref.push(file), ...ref.end()];
  ref.close();
  const prefix = file.subarray(0, u[0].offset);  // preamble, HEADER, MODEL
  // the join message of intra unit k: the prefix + k's UNIT record (its tag, the continuity
  // counter, is k mod 16: a reader has no previous unit to compare it with)
  const joinMessage = (k) => {
    const m = liveHead(1, k, prefix.length + u[k].size);
    m.set(prefix, 13);
    m.set(file.subarray(u[k].offset, u[k].offset + u[k].size), 13 + prefix.length);
    return m;
  };
  const unitMessage = (k) => {
    const m = liveHead(0, k, 4 + u[k].data.length);
    new DataView(m.buffer).setUint32(13, u[k].frame);
    m.set(u[k].data, 17);
    return m;
  };
  const receive = (feed) => {
    const stream = bs.openBba({ concealment: 'hold' });
    const got = [];
    let ended = null;
    const r = new LiveReceiver(stream, { onFrames: (f) => got.push(...f), onHeader: () => {}, onEnd: (i) => (ended = i) });
    feed(r);
    stream.close();
    return { r, got, ended };
  };
  const same = (f, g) => f.bones.every((x, i) => x === g.bones[i]);
  const list = (frames) => frames.map((f) => f.number).join(' ') || 'none';
  {  // a.
    const { r, got, ended } = receive((r) => {
      r.message(unitMessage(1), false);  // before the join: kept, then taken after the join's unit 0
      r.message(joinMessage(0), true);
      for (let k = 2; k < u.length; ++k) {
        if (k === 13 || k === 14) continue;  // lost
        r.message(unitMessage(k), false);
        if (k === 5) r.message(unitMessage(k), false);  // repeated: dropped
      }
      r.message(new Uint8Array(5), false);  // malformed: ignored
      r.message(liveHead(2, u.length), false);
    });
    const conceal = got.filter((f) => f.concealed);
    const exact = got.filter((f) => !f.concealed).every((f) => same(f, want[f.number]));
    check(ended && got.length === want.length && got.every((f, i) => f.number === i) && list(conceal) === '13 14 15 16 17 18 19' && exact && r.malformed === 1 &&
          !got.some((f) => f.joinGap) && r.unitsLost === 2 && r.joinGapUnits === 0 && r.concealedFrames === 7 && r.joinGapFrames === 0,
          `live receiver (node): ${got.length} frames of ${want.length}, concealed ${list(conceal)} (units 13, 14 lost, intra at 20), join gap ${list(got.filter((f) => f.joinGap))}, ` +
          `the others equal the file's decode: ${exact}, malformed ignored ${r.malformed}, lost ${r.unitsLost} units, join gap ${r.joinGapUnits} units`);
  }
  {  // b.
    const intra = u.map((e, k) => (e.intra ? k : -1)).filter((k) => k >= 0);
    check(intra.length >= 3 && intra[2] + 3 < (intra[3] ?? u.length), `clip_ip10.bba has intra units at units ${intra.join(' ')} (3 or more needed)`);
    const kJ = intra[1], kI = intra[2], gap = [kJ + 1, kJ + 2, kJ + 3, kJ + 5], lost = [kI + 2, kI + 3];  // kJ + 5: a further gap before I, still the join gap
    const J = u[kJ].frame, I = u[kI].frame;
    const { r, got, ended } = receive((r) => {
      r.message(unitMessage(kJ - 1), false);  // before the join point: kept, then dropped
      r.message(joinMessage(kJ), true);
      for (let k = kJ + 1; k < u.length; ++k) if (!gap.includes(k) && !lost.includes(k)) r.message(unitMessage(k), false);
      r.message(liveHead(2, u.length), false);
    });
    const next = intra.find((k) => k > kI);
    const lostFrames = [];
    for (let f = u[lost[0]].frame; f < (next === undefined ? want.length : u[next].frame); ++f) lostFrames.push(f);
    const gapFrames = got.filter((f) => f.joinGap), conceal = got.filter((f) => f.concealed && !f.joinGap);
    const wantGap = [];
    for (let f = J + 1; f < I; ++f) wantGap.push(f);
    const held = gapFrames.every((f) => f.concealed && same(f, want[J]));
    const exact = got.filter((f) => !f.concealed).every((f) => same(f, want[f.number]));
    check(ended && got.length === want.length - J && got.every((f, i) => f.number === J + i) && !got[0].concealed && same(got[0], want[J]) &&
          list(gapFrames) === wantGap.join(' ') && held && list(conceal) === lostFrames.join(' ') && exact &&
          r.joinFrame === J && r.joinGapUnits === 4 && r.unitsLost === 2 && r.joinGapFrames === wantGap.length && r.concealedFrames === lostFrames.length,
          `live receiver (node), late join at unit ${kJ} (frame ${J}), units ${gap.join(' ')} not received, ${lost.join(' ')} lost: frames ${got.length ? got[0].number : '-'}..${got.length ? got[got.length - 1].number : '-'}, ` +
          `the first exact: ${got.length > 0 && !got[0].concealed && same(got[0], want[J])}; join gap ${list(gapFrames)} (want ${wantGap.join(' ')}, frame ${J}'s pose held: ${held}), ` +
          `concealed for the loss ${list(conceal)} (want ${lostFrames.join(' ')}), the others exact: ${exact}; counts: join gap ${r.joinGapUnits} units / ${r.joinGapFrames} frames, lost ${r.unitsLost} units / ${r.concealedFrames} frames`);
  }
}

// 0b. stream_fit.js (sb_pose --stream's rule) under node, without a browser, on the cases of
// 5d and more: the bones it rebases and the world matrices it gives equal sb_pose's.
async function streamFitCheck(cases) {
  const { gltfBones, animatedFields, composeTransform, multiply } = await import(pathToFileURL(join(playerDir, 'src/sb_pose_math.js')).href);
  const { armatureOf, fitStream } = await import(pathToFileURL(join(playerDir, 'src/stream_fit.js')).href);
  const { parseSkeletonRecord } = await import(pathToFileURL(join(playerDir, 'src/skeleton_record.js')).href);
  for (const { model, stream, frame, what } of cases) {
    const { bones, model: transform } = gltfBones(model.endsWith('.glb') ? glbJson(model) : JSON.parse(readFileSync(model, 'utf8')));
    const index = new Map(bones.map((x, i) => [x.node, i]));
    for (const x of bones) x.parentBone = x.parent >= 0 && index.has(x.parent) ? index.get(x.parent) : -1;
    const st = bs.openBba({});
    const frames = [...st.push(new Uint8Array(readFileSync(stream))), ...st.end()];
    const skeleton = await parseSkeletonRecord(st.model.bytes);
    const header = st.header;
    st.close();
    const j = join(workDir, 'fit_probe.json');
    rmSync(j, { force: true });
    const said = sbPoseStderr(model, stream, frame, ['--joints', j]);
    let fit = null, refusal = null;
    try { fit = fitStream(header.bones, skeleton, bones, armatureOf(transform)); } catch (e) { refusal = e.message; }
    if (!existsSync(j)) {  // sb_pose: "sb_pose: error: STREAM[ on MODEL]: MESSAGE"
      const last = said.trim().split('\n').pop();
      const same = refusal !== null && last.endsWith(`: ${refusal}`) && /: error: /.test(last);
      check(same, `stream_fit (node), ${what}: refused with sb_pose's message (${same}): "${refusal}" (sb_pose: "${last}")`);
      continue;
    }
    const sbRebased = Number((/(\d+) bone\(s\) of \S+ have another registration/.exec(said) || [0, 0])[1]);
    if (!fit) { check(false, `stream_fit (node), ${what}: refused ("${refusal}"), sb_pose plays it`); continue; }
    const values = fit.modelValues(frames[frame].bones);
    const top = transform ? composeTransform({ translation: transform.t, rotation: transform.r, scale: transform.s, center: [0, 0, 0], scaleOrientation: [0, 0, 0, 1] }) : null;
    const world = [];
    bones.forEach((x, i) => {
      const local = composeTransform(values[i] ? animatedFields(x.rest, values[i].order, values[i].values) : x.rest);
      world[i] = x.parentBone >= 0 ? multiply(world[x.parentBone], local) : top ? multiply(top, local) : local;
    });
    const joints = JSON.parse(readFileSync(j, 'utf8')).bones;
    const size = extent(joints.map((b) => b.position));
    compareBones({ bones: bones.map((x, i) => ({ id: x.id, world: world[i] })) }, joints, size, `stream_fit (node), ${what}, frame ${frame}`);
    check(fit.rebased === sbRebased, `stream_fit (node), ${what}: ${fit.rebased} bones rebased (sb_pose: ${sbRebased})`);
  }
}

const server = await serve(siteDir, data, 0);
const base = `http://127.0.0.1:${server.address().port}/`;
const userDataDir = join(workDir, 'chromium-profile');
// a new empty profile each run (launchPersistentContext passes it as --user-data-dir)
const browser = await chromium.launchPersistentContext(userDataDir, {
  executablePath: CHROMIUM,
  headless: true,
  viewport: { width: 640, height: 480 },
  args: ['--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run', '--disable-background-networking',
         '--disable-component-update', '--disable-sync', '--use-angle=swiftshader', '--enable-unsafe-swiftshader'],
});
const pageErrors = [];
async function open(query) {
  const page = await browser.newPage();
  page.on('pageerror', (e) => pageErrors.push(String(e)));
  page.on('console', (m) => { if (m.type() === 'error') pageErrors.push(m.text()); });
  await page.goto(`${base}?${query}`);
  await page.evaluate(() => window.bonestreamPlayer.ready);
  return page;
}
const state = (page) => page.evaluate(() => window.bonestreamPlayer.state());
let refusingPage = null;  // Testwuson.glb, kept from 5c for 5d (a page less to open)

try {
  await liveReceiverCheck();
  await mp4TrackCheck();
  lap('1 (after the node checks)');
  const rest = sbPose(0);
  const size = extent(rest.joints.map((j) => j.position));
  console.log(`model size (joint extent) ${size}`);

  // 1. at t: bones and skin equal sb_pose
  const frames = [Math.min(7, frameCount - 1), Math.floor(frameCount * 0.6)];
  for (const f of frames) {
    const t = f / fps;
    const page = await open(`model=/data/model.glb&stream=/data/clip.bba&t=${t}&paused=1`);
    const s = await state(page);
    check(s.frame === f && !s.error, `opened at t=${t.toFixed(4)} s shows frame ${f} (got ${s.frame}${s.error ? ', error ' + s.error : ''})`);
    const want = sbPose(f);
    compareBones(s, want.joints, size, `frame ${f}`);
    compareSkin(await page.evaluate(() => window.bonestreamPlayer.skinnedPositions()), want.verts, size, `frame ${f}`);
    await page.close();
  }

  // 2. seeks forward and backward, through the worker (cache of 8 frames)
  {
    const page = await open('model=/data/model.glb&stream=/data/clip.bba&paused=1&cache=8');
    const targets = [Math.floor(frameCount * 0.8), 3, frameCount - 1, Math.floor(frameCount / 2), 0];
    for (const f of targets) {
      await page.evaluate((t) => window.bonestreamPlayer.seek(t), f / fps);
      const s = await state(page);
      const want = sbPose(f);
      check(s.frame === f, `seek to ${(f / fps).toFixed(4)} s lands on frame ${f} (got ${s.frame})`);
      compareBones(s, want.joints, size, `after the seek to frame ${f}`);
    }
    await page.close();
  }

  // 3. truncated: cut in the middle of a unit 60% into the stream
  {
    const k = Math.floor(units.length * 0.6);
    const cut = units[k].offset + Math.floor(units[k].size / 2);
    writeFileSync(join(data, 'cut.bba'), clip.subarray(0, cut));
    const expectedLast = units[k - 1].frame;
    const page = await open('model=/data/model.glb&stream=/data/cut.bba&paused=1');
    let s = await state(page);
    check(s.truncated && s.lastFrame === expectedLast,
          `the stream cut at byte ${cut} (inside the unit of frame ${units[k].frame}) decodes up to frame ${expectedLast} (got ${s.lastFrame}, truncated ${s.truncated})`);
    check(/truncated/.test(s.overlay), `the overlay shows the loss: "${s.overlay.split('\n').find((l) => /truncated/.test(l)) || s.overlay}"`);
    await page.evaluate((t) => window.bonestreamPlayer.seek(t), (expectedLast + 5) / fps);
    s = await state(page);
    check(s.frame === expectedLast, `a seek past the cut holds the last intact frame ${expectedLast} (got ${s.frame})`);
    await page.close();
  }

  // 3b. a flipped byte in a unit of a clip with an intra unit every 10 frames: a DAMAGE event,
  // the frames up to the next intra unit concealed (held), the rest decoded
  {
    run('bap_encode', [modelPath, '--intra-period', '10', '-o', join(data, 'clip_ip10.bba')]);
    const ip = new Uint8Array(readFileSync(join(data, 'clip_ip10.bba')));
    const ipUnits = [];
    const p2 = bs.openBba({ onEvent: (e) => { if (e.type === 'unit') ipUnits.push({ offset: e.offset, size: e.size, frame: e.frame, intra: e.intra }); } });
    p2.push(ip); p2.end(); p2.close();
    const k = ipUnits.findIndex((u) => !u.intra && u.frame > 10);
    const bad = ip.slice();
    bad[ipUnits[k].offset + Math.floor(ipUnits[k].size / 2)] ^= 0x5a;
    writeFileSync(join(data, 'damaged.bba'), bad);
    const f = ipUnits[k].frame;
    const page = await open(`model=/data/model.glb&stream=/data/damaged.bba&paused=1&t=${f / fps}`);
    const s = await state(page);
    const line = s.overlay.split('\n').find((l) => /concealed frames/.test(l)) || '';
    check(s.frame === f && s.frameConcealed && s.concealed > 0 && /concealed frames [1-9]/.test(line) && s.lastFrame === frameCount - 1,
          `a flipped byte in the unit of frame ${f}: frame ${s.frame} is shown concealed, ${s.concealed} frames concealed, frames up to ${s.lastFrame} out; overlay "${line}"`);
    await page.close();
  }

  // 3c. the README's embedding example (/embed/) decodes the clip
  {
    const page = await browser.newPage();
    page.on('pageerror', (e) => pageErrors.push(String(e)));
    await page.goto(`${base}embed/?stream=/data/clip.bba`);
    await page.waitForFunction(() => { const o = document.getElementById('out'); return o && !o.textContent.startsWith('decoding'); }, null, { timeout: 20000 });
    const text = await page.evaluate(() => document.getElementById('out').textContent);
    check(text.startsWith(`${frameCount} frames at ${fps} fps`) && /truncated: false/.test(text),
          `the embedding example decodes the clip: "${text.split('\n')[0]}"`);
    await page.close();
  }

  // 5. MP4 / DASH: the same clips in an .mp4 (progressive), a fragmented .mp4 and a DASH folder
  lap('5 (MP4 / DASH)');
  {
    run('bap_encode', [modelPath, '-o', join(data, 'clip.mp4')]);
    run('bap_encode', [modelPath, '--intra-period', '10', '--fragment', '0.3', '-o', join(data, 'clip_frag.mp4')]);
    run('bba_package', [join(data, 'clip_ip10.bba'), '-o', join(data, 'dash'), '--segment', '0']);
    const segments = [...readFileSync(join(data, 'dash', 'stream.mpd'), 'utf8').match(/<S [^>]*\/>/g)]
      .reduce((n, tag) => n + 1 + Number((/ r="(\d+)"/.exec(tag) || [0, 0])[1]), 0);  // <S t d r>: 1 + r segments
    const f = Math.floor(frameCount * 0.6);
    let fragPage = null;
    for (const [query, stream, what] of [['stream=/data/clip.mp4', 'clip.mp4', 'clip.mp4 (bap_encode -o X.mp4)'],
                                         ['stream=/data/clip_frag.mp4', 'clip_frag.mp4', 'clip_frag.mp4 (fragmented)'],
                                         ['stream=/data/dash/stream.mpd', 'clip_ip10.bba', `DASH (bba_package: stream.mpd, init.mp4, ${segments} segments)`]]) {
      const page = await open(`model=/data/model.glb&${query}&t=${f / fps}&paused=1`);
      const s = await state(page);
      check(s.frame === f && !s.error && s.lastFrame === frameCount - 1,
            `${what}: opened at frame ${f} (got ${s.frame}, ${s.lastFrame + 1} frames${s.error ? ', error ' + s.error : ''})`);
      compareBones(s, sbPose(f, stream).joints, size, `${what} frame ${f}`);
      if (stream === 'clip_frag.mp4') fragPage = page;
      else await page.close();
    }
    check(segments > 1, `the DASH folder has several media segments (${segments})`);
    {  // the page's MP4 mapping (node) on a stream whose first unit is frame 10 (an empty edit,
       // SPEC.md §12), on DASH joined at its second segment and on the MP4s above
      const b = new Uint8Array(readFileSync(join(data, 'clip_ip10.bba')));
      const records = readRecords(b);
      const first = records.findIndex((r) => r.form === 0xc0 && r.offset > records.find((x) => x.form === 0xc0).offset);  // the second intra unit
      const kept = [b.subarray(0, 12), ...records.filter((r, i) => r.form >= 0xe0 ? r.form !== 0xe2 && r.form !== 0xe3 : i >= first).map((r) => b.subarray(r.offset, r.offset + r.size))];
      const end = records.find((r) => r.form === 0xe3), p = b.slice(end.payloadOffset, end.payloadOffset + end.payloadSize);
      p.fill(0, 0, 8);  // no INDEX
      writeFileSync(join(data, 'late.bba'), Buffer.concat([...kept, controlRecord(3, p)].map((x) => Buffer.from(x.buffer, x.byteOffset, x.byteLength))));
      run('bba_package', [join(data, 'late.bba'), '-o', join(data, 'late_dash'), '--segment', '0']);
      const dashBytes = (dir, from = 1) => {  // init.mp4, then seg-FROM.m4s, seg-FROM+1.m4s, ... (bba_package's names)
        const parts = [readFileSync(join(data, dir, 'init.mp4'))];
        for (let k = from; existsSync(join(data, dir, `seg-${k}.m4s`)); ++k) parts.push(readFileSync(join(data, dir, `seg-${k}.m4s`)));
        return new Uint8Array(Buffer.concat(parts));
      };
      await mp4TrackCheck([{ name: 'DASH of a stream starting at frame 10 (late.bba)', bytes: dashBytes('late_dash') },
                           { name: 'DASH joined at its second segment', bytes: dashBytes('dash', 2) },
                           ...['clip.mp4', 'clip_frag.mp4'].map((n) => ({ name: n, bytes: new Uint8Array(readFileSync(join(data, n))) }))]);
    }
    const page = fragPage;
    // the intra units of the fragmented MP4 (intra period 10), from the WASM demuxer under node
    // (the C API's MP4 reader: a second implementation beside the page's mp4box.js)
    const intraOf = (file) => {
      const intra = [], last = { frame: -1 };
      const st = bs.openBba({ onEvent: (e) => { if (e.type === 'unit') { last.frame = e.frame; if (e.intra) intra.push(e.frame); } } });
      try { st.push(new Uint8Array(readFileSync(join(data, file)))); st.end(); } catch (e) { last.error = e.message; }
      st.close();
      return { intra, last };
    };
    const fragIntra = intraOf('clip_frag.mp4').intra;
    await page.evaluate(() => window.bonestreamPlayer.setCache(8));
    for (const g of [frameCount - 2, 2, Math.floor(frameCount / 2)]) {
      await page.evaluate((t) => window.bonestreamPlayer.seek(t), g / fps);
      const s = await state(page);
      const from = Math.max(...fragIntra.filter((k) => k <= g));
      check(s.frame === g && s.seekFrom === from,
            `clip_frag.mp4: a seek to frame ${g} lands on it (got ${s.frame}), decoded from the sync sample at frame ${from} (the page: ${s.seekFrom})`);
      compareBones(s, sbPose(g, 'clip_frag.mp4').joints, size, `clip_frag.mp4 after the seek to frame ${g}`);
    }
    // more MP4s through the page's mp4box.js demuxer, in the same page (bonestreamPlayer.open):
    // moov last (mp4box.js asks for the mdat again after the moov), a file cut inside a sample,
    // a track that is not a BBA track (its objectTypeIndication changed: refused, tracks listed)
    run('bap_encode', [modelPath, '--no-faststart', '-o', join(data, 'clip_last.mp4')]);
    const mp4 = readFileSync(join(data, 'clip.mp4'));
    writeFileSync(join(data, 'clip_cut.mp4'), mp4.subarray(0, mp4.length - 60));
    const other = Buffer.from(mp4);
    const dcd = other.indexOf(Buffer.from([0x04]), other.indexOf('esds'));  // DecoderConfigDescriptor: tag 4, size, OTI 0x05, streamType 3 << 2 | 1
    const oti = other.indexOf(Buffer.from([0x05, 0x0d]), dcd);
    other[oti] = 0x06;
    writeFileSync(join(data, 'clip_oti6.mp4'), other);
    await page.evaluate(() => window.bonestreamPlayer.setCache(600));
    await page.evaluate((u) => window.bonestreamPlayer.open(u), '/data/clip_last.mp4');
    await page.evaluate((t) => window.bonestreamPlayer.seek(t), f / fps);
    let s = await state(page);
    check(s.frame === f && !s.error && s.lastFrame === frameCount - 1,
          `clip_last.mp4 (moov last): at frame ${f} (got ${s.frame}, ${s.lastFrame + 1} frames${s.error ? ', error ' + s.error : ''})`);
    compareBones(s, sbPose(f, 'clip_last.mp4').joints, size, `clip_last.mp4 (moov last) frame ${f}`);
    const cut = intraOf('clip_cut.mp4');
    await page.evaluate((u) => window.bonestreamPlayer.open(u), '/data/clip_cut.mp4');
    s = await state(page);
    check(s.truncated && s.lastFrame === cut.last.frame && s.lastFrame < frameCount - 1 && /stream truncated/.test(s.overlay),
          `clip.mp4 cut 60 bytes before its end: plays to frame ${s.lastFrame}, the last whole sample's (the C demuxer: ${cut.last.frame}, "${cut.last.error}"), overlay says truncated (${s.truncated})`);
    await page.evaluate((u) => window.bonestreamPlayer.open(u), '/data/clip_oti6.mp4');
    s = await state(page);
    check(/no BBA track/.test(s.error || '') && /track 1: handler sdsm, sample entry mp4s, streamType 0x03, objectTypeIndication 0x06/.test(s.error || ''),
          `an MP4 whose track has objectTypeIndication 6 is refused, its track listed: "${s.error}"`);
    await page.close();
  }

  lap('5b (.sbm)');
  // 5b. a stream whose model record is a Skin&Bones .sbm (bap_encode --embed-model): the page
  // says to convert it natively; sb_convert's .glb of it plays the stream as sb_pose poses it
  {
    run('bap_encode', [modelPath, '--embed-model', '-o', join(data, 'embedded.bba')]);
    let page = await open('stream=/data/embedded.bba&paused=1');
    let s = await state(page);
    check(/Skin&Bones model/.test(s.error || '') && /sb_convert/.test(s.error || ''), `a stream carrying an .sbm model without ?model: "${s.error}"`);
    await page.close();
    run('sb_convert', [join(data, 'embedded.bba'), '-o', join(data, 'embedded.glb')]);
    const f = Math.floor(frameCount / 3);
    page = await open(`model=/data/embedded.glb&stream=/data/embedded.bba&t=${f / fps}&paused=1`);
    s = await state(page);
    check(s.frame === f && !s.error, `sb_convert's .glb of the embedded model plays the stream (frame ${s.frame}${s.error ? ', error ' + s.error : ''})`);
    const j = join(workDir, 'joints_embedded.json');
    run('sb_pose', [join(data, 'embedded.bba'), '--frame', String(f), '--joints', j]);
    compareBones(s, JSON.parse(readFileSync(j, 'utf8')).bones, size, `embedded model frame ${f} (sb_pose on the .bba's own model)`);
    await page.close();
  }

  // 5c. a stream made for another skeleton (animation_with_skeleton.glb's clip) on this model:
  // refused by the fit check of its skeleton record, as sb_pose --stream refuses it
  {
    const other = join(modelPath, '..', 'animation_with_skeleton.glb');
    run('bap_encode', [other, '-o', join(data, 'other.bba')]);
    let sbPoseRefuses = false;
    try { run('sb_pose', [modelPath, '--stream', join(data, 'other.bba'), '--frame', '1', '--joints', join(workDir, 'other.json')]); } catch { sbPoseRefuses = true; }
    refusingPage = await open('model=/data/model.glb&stream=/data/other.bba&paused=1');  // kept for 5d's misfit
    const s = await state(refusingPage);
    check(sbPoseRefuses && /does not fit the model/.test(s.error || ''), `a stream of another skeleton is refused (sb_pose too: ${sbPoseRefuses}): "${s.error}"`);
  }

  lap("5d (sb_pose's rule)");
  // 5d. sb_pose --stream's rule beyond the names (stream_fit.js): a model whose joints rest
  // elsewhere than the stream's skeleton (another registration) gets the stream's values
  // rebased, and an unnamed stream bone resting elsewhere is another rig.
  // aws_bind.glb: animation_with_skeleton.glb written as .bt (its bind pose becomes the rest
  // fields, sb_convert) and back to .glb — its joints rest in the bind pose, its Armature
  // (scale 100) is baked, several joints are sheared matrix nodes; aws_moved.glb: the same with
  // a model transform (its bonestreamModel root translated, rotated, scaled by 2: baked too);
  // the stream: bap_encode of the original .glb's animation (its node rest pose).
  {
    const other = join(modelPath, '..', 'animation_with_skeleton.glb');
    run('bap_encode', [other, '-o', join(data, 'aws.bba')]);
    run('bap_encode', [other, '--fragment', '0.3', '-o', join(data, 'aws_frag.mp4')]);
    run('sb_convert', [other, '-o', join(workDir, 'aws_bind.bt')]);
    run('sb_convert', [join(workDir, 'aws_bind.bt'), '-o', join(data, 'aws_bind.glb')]);
    rewriteGlb(join(data, 'aws_bind.glb'), join(data, 'aws_moved.glb'), (json) => {
      const root = json.nodes.find((n) => n.extras && n.extras.bonestreamModel);
      Object.assign(root, { translation: [120, -30, 45], rotation: [0, Math.sin(0.25), 0, Math.cos(0.25)], scale: [2, 2, 2] });
    });
    // the clip's skeleton record with its bone names removed (the same offsets: it fits), and
    // also with its offsets scaled by 1.1 (another scale: refused); the units byte for byte
    const b = new Uint8Array(readFileSync(join(data, 'clip.bba')));
    const bones = readSkeleton(modelPayload(b));
    for (const x of bones) x.name = '';
    writeFileSync(join(data, 'unnamed.bba'), replaceModel(b, writeSkeleton(bones)));
    for (const x of bones) { x.translation = x.translation.map((v) => v * 1.1); x.center = x.center.map((v) => v * 1.1); }
    writeFileSync(join(data, 'unnamed_scaled.bba'), replaceModel(b, writeSkeleton(bones)));
    {  // a skeleton record without one of the bones the stream animates (a leaf, so no bone loses its parent)
      const record = readSkeleton(modelPayload(b));
      const k = record.findIndex((x, i) => x.animated && !record.some((y) => y.parent === i));
      const kept = record.filter((_, i) => i !== k).map((x) => ({ ...x, parent: x.parent !== 0xffff && x.parent > k ? x.parent - 1 : x.parent }));
      writeFileSync(join(data, 'short_record.bba'), replaceModel(b, writeSkeleton(kept)));
    }
    await streamFitCheck([
      { model: modelPath, stream: join(data, 'clip.bba'), frame: 7, what: 'Testwuson with its own clip' },
      { model: join(data, 'aws_bind.glb'), stream: join(data, 'aws.bba'), frame: 12, what: 'aws_bind.glb (bind pose as rest) with the original clip' },
      { model: join(data, 'aws_moved.glb'), stream: join(data, 'aws.bba'), frame: 20, what: 'aws_moved.glb (a model transform) with the original clip' },
      { model: join(data, 'aws_moved.glb'), stream: join(data, 'aws_frag.mp4'), frame: 9, what: 'aws_moved.glb with the original clip in a fragmented MP4 (its skeleton record from the MP4)' },
      { model: other, stream: join(data, 'aws.bba'), frame: 5, what: 'animation_with_skeleton.glb with its own clip' },
      { model: modelPath, stream: join(data, 'unnamed.bba'), frame: 7, what: 'Testwuson with its clip, bone names removed' },
      { model: modelPath, stream: join(data, 'unnamed_scaled.bba'), frame: 7, what: 'Testwuson with its clip, names removed, offsets x 1.1' },
      { model: modelPath, stream: join(data, 'aws.bba'), frame: 1, what: 'Testwuson with another skeleton\'s clip' },
      { model: modelPath, stream: join(data, 'short_record.bba'), frame: 1, what: 'Testwuson with its clip, an animated bone left out of the record' },
    ]);
    // in the page: aws_moved.glb's bones and skin equal sb_pose's, as many bones rebased
    const f = 12;
    const j = join(workDir, 'joints_aws_moved.json'), o = join(workDir, 'posed_aws_moved.obj'), r = join(workDir, 'rest_aws_moved.json');
    const said = sbPoseStderr(join(data, 'aws_moved.glb'), join(data, 'aws.bba'), f, ['--joints', j, '-o', o]);
    run('sb_pose', [join(data, 'aws_moved.glb'), '--joints', r]);
    const awsSize = extent(JSON.parse(readFileSync(r, 'utf8')).bones.map((x) => x.position));
    const sbRebased = Number((/(\d+) bone\(s\) of \S+ have another registration/.exec(said) || [0, -1])[1]);
    const page = await open(`model=/data/aws_moved.glb&stream=/data/aws.bba&t=${f / 30}&paused=1`);  // bap_encode samples glTF at 30 fps
    const s = await state(page);
    check(s.frame === f && !s.error && s.rebased > 0 && s.rebased === sbRebased && /values rebased/.test(s.overlay),
          `a model in another registration and with a model transform (aws_moved.glb): frame ${s.frame}, ${s.rebased} bones rebased (sb_pose: ${sbRebased})${s.error ? ', error ' + s.error : ''}`);
    const verts = readFileSync(o, 'utf8').split('\n').filter((l) => l.startsWith('v ')).map((l) => l.split(' ').slice(1).map(Number));
    compareBones(s, JSON.parse(readFileSync(j, 'utf8')).bones, awsSize, `rebased stream on aws_moved.glb frame ${f}`);
    compareSkin(await page.evaluate(() => window.bonestreamPlayer.skinnedPositions()), verts, awsSize, `rebased stream on aws_moved.glb frame ${f}`);
    await page.close();
  }
  {  // the page refuses the scaled unnamed skeleton with sb_pose's message (5c's page, another stream)
    const said = sbPoseStderr(modelPath, join(data, 'unnamed_scaled.bba'), 1);
    const want = (/ on \S+: (the stream's skeleton does not fit the model: .*)$/m.exec(said) || [])[1];
    const page = refusingPage;
    await page.evaluate(() => window.bonestreamPlayer.open('/data/unnamed_scaled.bba'));
    const s = await state(page);
    check(want && /rests at offset/.test(want) && s.error === `stream on model: ${want}`,
          `an unnamed skeleton at 1.1 times the scale is refused with sb_pose's message: page "${s.error}", sb_pose "${want}"`);
    await page.close();
  }

  lap('6 (FBA)');
  // 6. FBA on the default H-Anim body: a VREng .bap -> bap_encode -> .fba; reference: bba_decode's BVH.
  // 6b. the same .bap in a fragmented MP4 (an FBA track, SPEC-FBA.md §10) plays the same way.
  if (bapPath && existsSync(bapPath)) {
    // the page at `stream` opened at frames[0] then seeking to the others: every joint's world
    // matrix equals the BVH bba_decode writes of the same stream
    const fbaCheck = async (stream, what, pick, reuse = null, reference = stream) => {
      const bvhPath = join(workDir, `${reference.replace(/\W/g, '_')}.bvh`);
      run('bba_decode', [join(data, reference), '--decimals', '10', '-o', bvhPath]);
      const bvh = readBvh(readFileSync(bvhPath, 'utf8'));
      const bodyFps = 1 / bvh.frameTime;
      const height = extent(bvhWorld(bvh, 0).map((m) => m.slice(12, 15)));
      const frames = pick(bvh.frames);
      let page = reuse;
      if (page) await page.evaluate((u) => window.bonestreamPlayer.open(u), `/data/${stream}`);  // another stream in the same page
      else page = await open(`stream=/data/${stream}&t=${frames[0] / bodyFps}&paused=1`);
      for (const f of frames) {
        if (f !== frames[0] || reuse) await page.evaluate((t) => window.bonestreamPlayer.seek(t), f / bodyFps);
        const s = await state(page);
        check(s.frame === f && !s.error, `${what}: opened at frame ${f} of ${bvh.frames} (got ${s.frame}${s.error ? ', error ' + s.error : ''})`);
        const world = bvhWorld(bvh, f);
        const byName = new Map(s.bones.map((b) => [b.name, b]));
        let matched = 0, maxPos = 0, maxRot = 0;
        bvh.joints.forEach((j, k) => {
          const b = byName.get(j.name);
          if (!b) return;
          ++matched;
          for (let c = 0; c < 3; ++c) maxPos = Math.max(maxPos, Math.abs(b.world[12 + c] - world[k][12 + c]));
          for (let c = 0; c < 12; ++c) if (c % 4 !== 3) maxRot = Math.max(maxRot, Math.abs(b.world[c] - world[k][c]));
        });
        check(matched === bvh.joints.length && s.bones.length === bvh.joints.length, `${what} frame ${f}: the page's H-Anim body has the BVH's ${bvh.joints.length} joints (matched ${matched}, page ${s.bones.length})`);
        check(maxPos <= 1e-5 * height && maxRot <= 1e-5,
              `${what} frame ${f}: joint world matrices equal bba_decode's BVH (position max ${maxPos.toExponential(2)}, limit ${(1e-5 * height).toExponential(2)}; rotation max ${maxRot.toExponential(2)})`);
      }
      return page;
    };
    run('bap_encode', [bapPath, '-o', join(data, 'body.fba')]);
    const page = await fbaCheck('body.fba', `${bapPath.split('/').pop()} as .fba`, (n) => [Math.floor(n * 0.3), n - 1, 2]);
    await page.screenshot({ path: join(workDir, 'player-fba.png') });  // an artifact only (VREng's motion is GPL data: not in docs/)
    lap('6b (MP4 FBA track)');
    run('bap_encode', [bapPath, '--fragment', '0.5', '-o', join(data, 'body_frag.mp4')]);
    await fbaCheck('body_frag.mp4', `${bapPath.split('/').pop()} as a fragmented MP4 FBA track`, (n) => [Math.floor(n * 0.6), 1], page);  // the same page, open(url)
    // DASH of the .fba (bba_package: init + media segments), against the BVH of the .fba it packages
    run('bba_package', [join(data, 'body.fba'), '-o', join(data, 'body_dash'), '--segment', '0']);
    await fbaCheck('body_dash/stream.mpd', `${bapPath.split('/').pop()} as DASH (an FBA track)`, (n) => [Math.floor(n * 0.8)], page, 'body.fba');
    await page.close();
  } else check(false, `the VREng .bap ${bapPath} is missing`);

  lap('7 (MQTT)');
  // 7. MQTT over WebSocket: mosquitto + bba_live; a page subscribed before, one joining mid-stream
  {
    const broker = await startMosquitto(workDir);
    if (!broker) console.log('skip (MQTT): mosquitto is not installed (Debian package mosquitto)');
    else if (broker.error) check(false, `MQTT: ${broker.error}`);
    else {
      try {
        const topic = 'bonestream/player-test';
        const live = `model=/data/model.glb&stream=${encodeURIComponent(`ws://127.0.0.1:${broker.wsPort}/`)}&topic=${encodeURIComponent(topic)}&paused=1`;
        const early = await open(live);
        await early.waitForFunction(() => { const l = window.bonestreamPlayer.state().live; return l && l.subscribed; }, null, { timeout: 10000 });
        const late = await open('model=/data/model.glb&paused=1&cache=2000');  // the topic is opened mid-stream below
        const seconds = 2, rate = 0.4;  // 60 frames in 5 s: time for the late page to subscribe on a loaded machine
        const publisher = spawn(join(binDir, 'bba_live'), [modelPath, '--mqtt', `mqtt://127.0.0.1:${broker.port}/${topic}`, '--intra-period', '10',
                                                           '--rate', String(rate), '--seconds', String(seconds), '--loop', '--record', join(data, 'live.bba'), '-q'], { stdio: ['ignore', 'ignore', 'pipe'] });
        let publisherErr = '';
        publisher.stderr.on('data', (d) => (publisherErr += d));
        const published = new Promise((ok) => publisher.on('exit', (code) => ok(code)));
        await new Promise((r) => setTimeout(r, 800));
        // the late page opens the topic: it shows the join message's intra frame at once (not
        // at the next intra unit). It had a join gap unless it subscribed between a join message
        // and the next unit (about 1 in 10): then it opens the topic again (up to 2 more times,
        // 0.35 s later each), so that the gap's frames are checked below.
        let firstShown = null, attempts = 0;
        for (;;) {
          ++attempts;
          await late.evaluate(([u, t]) => window.bonestreamPlayer.open(u, t), [`ws://127.0.0.1:${broker.wsPort}/`, topic]);
          firstShown = await late.waitForFunction(() => {
            const st = window.bonestreamPlayer.state();
            return st.frame >= 0 && st.live && st.live.joined ? { frame: st.frame, joinFrame: st.live.joinFrame, frameJoinGap: st.frameJoinGap, concealed: st.frameConcealed,
                                                                  held: window.bonestreamPlayer.frames() } : null;
          }, null, { timeout: 10000 }).then((h) => h.jsonValue(), () => null);
          if (!firstShown) break;
          // the first frame after the join frame says whether there was a gap
          const after = await late.waitForFunction((j) => {
            const f = window.bonestreamPlayer.frameFlags().find((x) => x.number > j);
            const l = window.bonestreamPlayer.state().live;
            return f ? { joinGap: f.joinGap } : l && l.ended ? { joinGap: false, ended: true } : null;
          }, firstShown.joinFrame, { timeout: 10000 }).then((h) => h.jsonValue(), () => null);
          if (!after || after.joinGap || after.ended || attempts === 3) break;
          await new Promise((r) => setTimeout(r, 350));
        }
        const code = await published;
        check(code === 0, `bba_live published ${seconds} s of the clip (exit ${code}${publisherErr ? ': ' + publisherErr.trim().split('\n').pop() : ''})`);
        const liveUnits = [];
        const lp = bs.openBba({ onEvent: (e) => { if (e.type === 'unit') liveUnits.push({ frame: e.frame, intra: e.intra }); } });
        const liveWant = [...lp.push(new Uint8Array(readFileSync(join(data, 'live.bba')))), ...lp.end()];
        lp.close();
        const liveFrames = liveWant.length;
        const sameValues = (a, b) => a.length === b.length && a.every((x, i) => x === b[i]);
        for (const [page, what] of [[early, 'subscribed before the stream'], [late, 'joined mid-stream']]) {
          const ended = await page.waitForFunction(() => { const l = window.bonestreamPlayer.state().live; return l && l.ended; }, null, { timeout: 10000 })
            .then(() => true, () => false);
          if (!ended) {
            check(false, `MQTT page ${what}: the end message never came (live status ${JSON.stringify((await state(page)).live)})`);
            continue;
          }
          const flags = await page.evaluate(() => window.bonestreamPlayer.frameFlags(true));
          const s = await state(page);
          const first = flags.length ? flags[0].number : -1, last = flags.length ? flags[flags.length - 1].number : -1;
          const J = s.live.joinFrame;
          // the next intra unit after the join frame: exact from there (SPEC.md §11.3 item 4)
          const nextIntra = (liveUnits.find((e) => e.intra && e.frame > J) || { frame: last + 1 }).frame;
          const gapWanted = s.live.joinGapUnits > 0 ? nextIntra - J - 1 : 0;  // no gap when it subscribed right after the join message
          const gap = flags.filter((f) => f.joinGap), conceal = flags.filter((f) => f.concealed && !f.joinGap);
          const gapOk = gap.length === gapWanted && gap.every((f) => f.concealed && f.number > J && f.number < nextIntra && sameValues(f.bones, liveWant[J].bones));
          const exact = flags.filter((f) => !f.joinGap);
          const exactOk = exact.every((f) => !f.concealed && sameValues(f.bones, liveWant[f.number].bones));
          check(s.live.joined && first === J && last === liveFrames - 1 && flags.length === last - first + 1 && conceal.length === 0 && s.concealed === 0 &&
                s.live.unitsLost === 0 && gapOk && exactOk && s.joinGap === gap.length && new RegExp(`join gap frames ${gap.length}\\b`).test(s.overlay),
                `MQTT page ${what}: joined at unit ${s.live.joinSeq} (frame ${J}), frames ${first}..${last} (the recorded stream has ${liveFrames}); ` +
                `join gap ${s.live.joinGapUnits} units, frames ${gap.length ? gap[0].number + '..' + gap[gap.length - 1].number : 'none'} held at frame ${J}'s values (want ${gapWanted}: up to the intra frame ${nextIntra}): ${gapOk}; ` +
                `every other frame exact (live.bba's decode): ${exactOk}; concealed for losses ${conceal.length} / state ${s.concealed}, lost units ${s.live.unitsLost}, ${s.live.messages} messages`);
          if (what === 'joined mid-stream') {
            check(J > 0, `the late page joined through the retained join message at frame ${J} > 0`);
            check(gap.length > 0, `the late page had a join gap (${gap.length} frames; topic opened ${attempts} time(s))`);
            check(firstShown && firstShown.frame === J && firstShown.joinFrame === J && !firstShown.concealed && !firstShown.frameJoinGap,
                  `the late page showed its first frame at once: frame ${firstShown && firstShown.frame} (the join frame ${J}, exact), ` +
                  `then holding frames ${firstShown ? firstShown.held[0] + '..' + firstShown.held[firstShown.held.length - 1] : '-'} (the next intra frame ${nextIntra})`);
          }
          else check(J === 0 && gap.length === 0, `the early page joined at frame 0 (got ${J}) without a join gap (${gap.length} frames)`);
          const probe = [first, gap.length ? gap[Math.floor(gap.length / 2)].number : null, gap.length ? nextIntra : null, Math.floor((first + last) / 2), last];
          for (const f of [...new Set(probe.filter((x) => x !== null && x <= last))]) {
            await page.evaluate((t) => window.bonestreamPlayer.seek(t), f / fps);
            const st = await state(page);
            const held = st.frameJoinGap;
            check(st.frame === f && held === (f > J && f < nextIntra && gap.length > 0), `MQTT page ${what}: frame ${f} shown (got ${st.frame})${held ? ', flagged join gap' : ''}`);
            // a join-gap frame holds the join frame's pose
            compareBones(st, sbPose(held ? J : f, 'live.bba').joints, size, `MQTT page ${what} frame ${f}${held ? ` (join gap: frame ${J}'s pose)` : ''}`);
          }
          await page.close();
        }
      } finally {
        broker.proc.kill('SIGTERM');
      }
    }
  }

  lap('4 (screenshot)');
  // 4. screenshot: the model covers a plausible part of the view
  {
    const page = await open(`model=/data/model.glb&stream=/data/clip.bba&t=${frames[1] / fps}&paused=1`);
    await page.waitForTimeout(300);
    const shot = join(workDir, 'player.png');
    await page.screenshot({ path: shot });
    const cover = await page.evaluate(() => {
      const src = document.querySelector('#view canvas');
      const c = document.createElement('canvas');
      c.width = src.width; c.height = src.height;
      const g = c.getContext('2d');
      g.drawImage(src, 0, 0);
      const d = g.getImageData(0, 0, c.width, c.height).data;
      let model = 0;
      // background 0x20242b and the grid's greys: the model is what is neither
      for (let i = 0; i < d.length; i += 4) {
        const r = d[i], gg = d[i + 1], b = d[i + 2];
        const grey = Math.abs(r - gg) < 14 && Math.abs(gg - b) < 20 && r < 0x70;
        if (!grey) ++model;
      }
      return model / (d.length / 4);
    });
    check(cover > 0.01 && cover < 0.9, `the screenshot shows the model on ${(cover * 100).toFixed(1)}% of the view (${shot})`);
    await page.close();
  }
  check(pageErrors.length === 0, `no page errors${pageErrors.length ? ': ' + pageErrors.slice(0, 3).join(' | ') : ''}`);
} catch (e) {
  check(false, `browser test: ${e.stack || e}`);
} finally {
  await browser.close();
  server.close();
}
console.log(`browser test: ${((Date.now() - started) / 1000).toFixed(1)} s`);
console.log(`${passed} passed, ${failed} failed`);
process.exit(failed === 0 && passed > 0 ? 0 : 1);
