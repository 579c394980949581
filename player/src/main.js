// The player page: a glTF model (three.js), a BBA stream decoded by the WASM decoder in a
// Web Worker (decoder_worker.js), posed as `sb_pose --stream` poses it (sb_pose_math.js) and
// skinned by three.js. Query: ?model=URL&stream=URL&t=SECONDS&paused=1&cache=FRAMES.
// Automation: window.bonestreamPlayer (player/README.md).
import * as THREE from 'three';
import { GLTFLoader } from 'three/examples/jsm/loaders/GLTFLoader.js';
import { OrbitControls } from 'three/examples/jsm/controls/OrbitControls.js';
import { animatedFields, composeTransform, gltfBones, interpolateFields, matchStreamBonesByName, multiply } from './sb_pose_math.js';
import { armatureOf, fitStream } from './stream_fit.js';

const params = new URLSearchParams(location.search);
const $ = (id) => document.getElementById(id);

// ---- three.js scene ----
const renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
renderer.setPixelRatio(1);
$('view').appendChild(renderer.domElement);
const scene = new THREE.Scene();
scene.background = new THREE.Color(0x20242b);
const camera = new THREE.PerspectiveCamera(40, 1, 0.01, 1000);
const controls = new OrbitControls(camera, renderer.domElement);
scene.add(new THREE.HemisphereLight(0xffffff, 0x444455, 2.2));
const sun = new THREE.DirectionalLight(0xffffff, 1.5);
sun.position.set(3, 5, 4);
scene.add(sun);
const grid = new THREE.GridHelper(10, 20, 0x556070, 0x343a44);
scene.add(grid);

function resize() {
  const w = $('view').clientWidth, h = $('view').clientHeight;
  renderer.setSize(w, h, false);
  camera.aspect = w / Math.max(h, 1);
  camera.updateProjectionMatrix();
}
window.addEventListener('resize', resize);

// ---- state ----
const player = {
  model: null,        // { root, bones: [{node, id, rest, object, parent}], skinned, json }
  header: null,       // the stream header (bones, frameRate)
  boneMap: null,      // stream bone index -> model bone index
  fit: null,          // a BBA stream on a glTF model: stream_fit.js fitStream (sb_pose --stream's rule)
  frames: new Map(),  // frame number -> {number, flags, concealed, bones}
  lastFrame: -1,      // the highest frame number decoded
  time: 0,
  playing: params.get('paused') !== '1',
  speed: 1,
  loop: true,
  shownFrame: -1,
  shownConcealed: false,
  progress: { loaded: 0, total: null, units: 0, unitBytes: 0, concealed: 0, damaged: 0, lost: 0, joinGap: 0, joinGapUnits: 0 },
  ended: null,        // the worker's end message
  error: null,
  generation: 0,      // of seeks: frames of older generations are dropped
  pendingSeek: null,  // { frame, resolve }
  cacheFrames: Number(params.get('cache')) || 600,
  skeletonHelper: null,
};

function setError(message) {
  player.error = message;
  $('error').textContent = message;
  $('error').hidden = false;
}

// ---- model ----
async function loadModel(source) {
  const loader = new GLTFLoader();
  const gltf = await new Promise((resolve, reject) => {
    if (typeof source === 'string') loader.load(source, resolve, undefined, reject);
    else loader.parse(source, '', resolve, reject);
  });
  if (player.model) scene.remove(player.model.root);
  const json = gltf.parser.json;
  const { bones, model: modelTransform } = gltfBones(json);
  // glTF node index -> three.js object
  const objects = new Map();
  gltf.scene.traverse((o) => {
    const a = gltf.parser.associations.get(o);
    if (a && a.nodes !== undefined && !o.isSkinnedMesh && !objects.has(a.nodes)) objects.set(a.nodes, o);
  });
  const index = new Map(bones.map((b, i) => [b.node, i]));
  for (const b of bones) {
    b.object = objects.get(b.node);
    b.parentBone = b.parent >= 0 && index.has(b.parent) ? index.get(b.parent) : -1;
    if (b.object) b.object.matrixAutoUpdate = false;
  }
  let skinned = null;
  gltf.scene.traverse((o) => { if (!skinned && o.isSkinnedMesh) skinned = o; });
  scene.add(gltf.scene);
  gltf.scene.updateMatrixWorld(true);
  player.model = { root: gltf.scene, bones, skinned, json, armature: armatureOf(modelTransform) };
  if (player.skeletonHelper) scene.remove(player.skeletonHelper);
  player.skeletonHelper = new THREE.SkeletonHelper(gltf.scene);
  player.skeletonHelper.visible = $('skeleton').checked;
  scene.add(player.skeletonHelper);
  frameCamera(gltf.scene);
  mapBones();
  $('modelName').textContent = typeof source === 'string' ? source.split('/').pop() : 'dropped model';
}

function frameCamera(object) {
  const box = new THREE.Box3().setFromObject(object);
  const size = box.getSize(new THREE.Vector3()), center = box.getCenter(new THREE.Vector3());
  const r = Math.max(size.x, size.y, size.z) || 1;
  camera.near = r / 100;
  camera.far = r * 100;
  camera.position.copy(center).add(new THREE.Vector3(0.3 * r, 0.2 * r, 1.45 * r));
  camera.updateProjectionMatrix();
  controls.target.copy(center);
  controls.update();
  grid.scale.setScalar(r / 4);
  grid.position.y = box.min.y;
}

// The default H-Anim body of an .fba stream (header.body, hanim_body.js): a three.js bone per
// joint and a stick per segment (a cylinder from each joint to its child), no skin.
function buildHanimBody(joints) {
  if (player.model) scene.remove(player.model.root);
  const root = new THREE.Group();
  root.name = 'H-Anim body';
  const material = new THREE.MeshStandardMaterial({ color: 0xd9a066, roughness: 0.7 });
  const joint = new THREE.SphereGeometry(0.018, 10, 8);
  const bones = joints.map((j) => {
    const object = new THREE.Bone();
    object.name = j.name;
    object.matrixAutoUpdate = false;
    return { node: j.id, id: j.id, name: j.name, parent: j.parent, parentBone: j.parent, rest: j.rest, rotationOrder: j.rotationOrder, object };
  });
  bones.forEach((b) => {
    (b.parentBone >= 0 ? bones[b.parentBone].object : root).add(b.object);
    b.object.add(new THREE.Mesh(joint, material));
    if (b.parentBone < 0) return;
    const v = new THREE.Vector3(...b.rest.translation);
    const len = v.length();
    if (len < 1e-6) return;
    const stick = new THREE.Mesh(new THREE.CylinderGeometry(0.012, 0.012, len, 8), material);
    // in the parent's frame, where the child's rest translation lies: from its centre to the child's
    stick.position.copy(v).multiplyScalar(0.5);
    stick.quaternion.setFromUnitVectors(new THREE.Vector3(0, 1, 0), v.clone().normalize());
    bones[b.parentBone].object.add(stick);
  });
  scene.add(root);
  root.updateMatrixWorld(true);
  player.model = { root, bones, skinned: null, json: null, hanim: true };
  applyFields(bones.map((b) => b.rest));
  if (player.skeletonHelper) scene.remove(player.skeletonHelper);
  player.skeletonHelper = new THREE.SkeletonHelper(root);
  player.skeletonHelper.visible = $('skeleton').checked;
  scene.add(player.skeletonHelper);
  frameCamera(root);
  $('modelName').textContent = 'default H-Anim body';
}

const HANIM_NAME = /^(hanim_)?(HumanoidRoot|sacroiliac|[lr]_(hip|knee|ankle|shoulder|elbow|wrist)|skullbase)$/i;

function mapBones() {
  if (!player.header) return;
  if (player.header.fba && (!player.model || (!player.model.hanim && !player.model.bones.some((b) => HANIM_NAME.test(b.name)))))
    buildHanimBody(player.header.body);
  if (!player.model) return;
  player.fit = null;
  player.boneMap = null;
  try {
    if (player.header.fba) {
      player.boneMap = player.model.hanim ? player.header.bones.map((sb) => player.model.bones.findIndex((b) => b.id === sb.id)) : matchStreamBonesByName(player.header.body, player.model.bones);
    } else {
      // sb_pose --stream's rule (stream_fit.js): the fit check of the stream's skeleton record,
      // rebasing of bones resting elsewhere, the armature bake
      player.fit = fitStream(player.header.bones, player.streamSkeleton, player.model.bones, player.model.armature);
    }
  } catch (e) {
    setError(`stream on model: ${e.message}`);
  }
}

// ---- stream (worker) ----
let worker = null;
const LIVE_URL = /^(mqtt|mqtts|ws|wss):\/\//i;
function openStream(source, name, topic = null) {
  if (worker) worker.terminate();
  worker = new Worker(new URL('./decoder_worker.js', import.meta.url), { type: 'module' });
  Object.assign(player, { header: null, boneMap: null, frames: new Map(), lastFrame: -1, ended: null, error: null, time: 0,
                          shownFrame: -1, generation: 0, live: typeof source === 'string' && LIVE_URL.test(name), liveStatus: null,
                          streamSkeleton: null, fit: null, seekFrom: null });
  $('error').hidden = true;
  player.streamReady = new Promise((resolve) => (player.resolveStream = resolve));
  worker.onmessage = (e) => onWorker(e.data);
  worker.postMessage({ type: 'open', source, name, topic });
  $('streamName').textContent = name.split('/').pop();
}

function onWorker(m) {
  if (m.type === 'header') {
    player.header = m.header;
    player.progress.total = m.total;
    mapBones();
  } else if (m.type === 'frames') {
    if (m.generation !== player.generation) return;
    for (const f of m.frames) {
      player.frames.set(f.number, f);
      player.lastFrame = Math.max(player.lastFrame, f.number);
    }
    // live: a receiver that joined mid-stream starts at its first frame
    if (player.live && m.frames.length && player.time * fps() < m.frames[0].number && player.shownFrame < 0) {
      player.time = m.frames[0].number / fps();
      if (!player.playing) poseAt(player.time);
    }
    evict();
    if (player.pendingSeek && player.frames.has(player.pendingSeek.frame)) finishSeek();
  } else if (m.type === 'progress' || m.type === 'end') {
    Object.assign(player.progress, m);
    // a Skin&Bones model in the stream's model record (SPEC.md §2.7, type 2): converted on the
    // native side, not decoded here (player/README.md "Models")
    if (m.model && m.model.type === 2 && !player.model && !player.error)
      setError(`the stream carries a Skin&Bones model (.sbm, ${m.model.size} bytes), which this page does not decode: ` +
               'extract it as glTF with "sb_convert STREAM.bba -o model.glb" and open the page with ?model=model.glb&stream=STREAM.bba');
    if (m.type === 'end') {
      player.ended = m;
      player.resolveStream();
    }
  } else if (m.type === 'skeleton') {
    player.streamSkeleton = m.bones;
    if (m.error) setError(`the stream's skeleton record: ${m.error}`);
    mapBones();
    if (!player.playing) poseAt(player.time);
  } else if (m.type === 'live') {
    player.liveStatus = m.live;
    if (m.live.subscribed) player.resolveStream();  // a live stream is ready once subscribed
  } else if (m.type === 'seeking') {  // the worker decodes again from the intra unit (sync sample) at unitFrame
    if (m.generation === player.generation) player.seekFrom = m.unitFrame;
  } else if (m.type === 'seeked') {
    if (player.pendingSeek && m.generation === player.generation) finishSeek();
  } else if (m.type === 'error') {
    setError(m.message);
    player.resolveStream();
  }
}

// Keeps the frames around the playhead (cache=FRAMES): a seek outside them goes to the worker.
function evict() {
  if (player.frames.size <= player.cacheFrames) return;
  const now = Math.floor(player.time * fps());
  const keep = [now - Math.floor(player.cacheFrames / 4), now + player.cacheFrames];
  for (const k of player.frames.keys()) if (k < keep[0] || k > keep[1]) player.frames.delete(k);
}

function fps() { return player.header ? player.header.frameRate : 30; }
function duration() { return player.ended ? (player.lastFrame + 1) / fps() : Math.max(0, player.lastFrame + 1) / fps(); }

// ---- posing ----
// The local fields of every model bone at a stream frame (rest for bones the stream lacks).
function fieldsAt(frame) {
  const { bones } = player.model;
  const fields = bones.map((b) => b.rest);
  if (frame && player.fit) {
    player.fit.modelValues(frame.bones).forEach((v, m) => { if (v) fields[m] = animatedFields(bones[m].rest, v.order, v.values); });
    return fields;
  }
  if (!frame || !player.boneMap) return fields;
  const sb = player.header.bones;
  player.boneMap.forEach((m, i) => {
    if (m >= 0) fields[m] = animatedFields(bones[m].rest, sb[i].rotationOrder, frame.bones, i * 16);
  });
  return fields;
}

// Sets every bone's matrix from fields; returns the world matrices (model bone order).
function applyFields(fields) {
  const { bones } = player.model;
  const world = new Array(bones.length);
  bones.forEach((b, i) => {
    const local = composeTransform(fields[i]);
    world[i] = b.parentBone >= 0 ? multiply(world[b.parentBone], local) : local;
    if (b.object) {
      b.object.matrix.fromArray(local);
      b.object.matrixWorldNeedsUpdate = true;
    }
  });
  player.model.root.updateMatrixWorld(true);
  player.world = world;
  return world;
}

// The pose at time t (seconds): frame floor(t * fps), interpolated towards the next one.
function poseAt(t) {
  if (!player.model) return;
  const ft = t * fps();
  let f0 = Math.floor(ft + 1e-9);
  const s = Math.max(0, ft - f0);
  if (f0 > player.lastFrame && player.lastFrame >= 0 && player.ended) f0 = player.lastFrame;
  const a = player.frames.get(f0), b = player.frames.get(f0 + 1);
  let fields = fieldsAt(a);
  if (a && b && s > 1e-9) {
    const fb = fieldsAt(b);
    fields = fields.map((x, i) => interpolateFields(x, fb[i], s));
  }
  applyFields(fields);
  if (a) {
    player.shownFrame = f0;
    player.shownConcealed = a.concealed;
    player.shownJoinGap = !!a.joinGap;
  }
}

function seekFrame(frame) {
  let target = Math.max(0, Math.floor(frame));
  if (player.ended && player.lastFrame >= 0 && target > player.lastFrame) target = player.lastFrame;  // holds the last frame
  player.time = target / fps();
  if (player.live && !player.frames.has(target)) {  // nothing to decode again: the nearest held frame
    let best = -1;
    for (const k of player.frames.keys()) if (k <= target && k > best) best = k;
    if (best >= 0) player.time = best / fps();
    poseAt(player.time);
    return Promise.resolve(player.shownFrame);
  }
  if (player.frames.has(target)) {
    poseAt(player.time);
    return Promise.resolve(target);
  }
  return new Promise((resolve) => {
    player.generation++;
    for (const k of [...player.frames.keys()]) player.frames.delete(k);
    player.pendingSeek = { frame: target, resolve };
    worker.postMessage({ type: 'seek', frame: target, generation: player.generation });
  });
}

function finishSeek() {
  const p = player.pendingSeek;
  player.pendingSeek = null;
  if (!player.frames.has(p.frame) && player.lastFrame >= 0) player.time = Math.min(p.frame, player.lastFrame) / fps();
  poseAt(player.time);
  p.resolve(player.shownFrame);
}

// ---- skinning (double precision, the glTF formula v' = Σ w · World_joint · IBM_joint · v,
// weights renormalised to sum 1, as scene/'s skinning) ----
function skinnedPositions() {
  const mesh = player.model && player.model.skinned;
  if (!mesh) return [];
  const json = player.model.json;
  const g = mesh.geometry;
  const pos = g.attributes.position, ji = g.attributes.skinIndex, wi = g.attributes.skinWeight;
  const skeletonBones = mesh.skeleton.bones, inverses = mesh.skeleton.boneInverses;
  const m = skeletonBones.map((b, k) => multiply(b.matrixWorld.elements.slice(), inverses[k].elements.slice()));
  void json;
  const out = new Array(pos.count * 3);
  for (let v = 0; v < pos.count; ++v) {
    const x = pos.getX(v), y = pos.getY(v), z = pos.getZ(v);
    let sum = 0, px = 0, py = 0, pz = 0;
    for (let k = 0; k < 4; ++k) {
      const w = wi.getComponent(v, k);
      if (!(w > 0)) continue;
      const e = m[ji.getComponent(v, k)];
      sum += w;
      px += w * (e[0] * x + e[4] * y + e[8] * z + e[12]);
      py += w * (e[1] * x + e[5] * y + e[9] * z + e[13]);
      pz += w * (e[2] * x + e[6] * y + e[10] * z + e[14]);
    }
    if (sum > 0) { px /= sum; py /= sum; pz /= sum; }
    out[3 * v] = px; out[3 * v + 1] = py; out[3 * v + 2] = pz;
  }
  return out;
}

// ---- UI ----
function kbps() {
  const p = player.progress;
  const seconds = (player.lastFrame + 1) / fps();
  return seconds > 0 ? (p.unitBytes * 8) / seconds / 1000 : 0;
}

function updateOverlay() {
  const p = player.progress;
  const buffered = player.frames.size ? `${Math.min(...player.frames.keys())}–${Math.max(...player.frames.keys())}` : '–';
  const lines = [
    `frame ${player.shownFrame < 0 ? '–' : player.shownFrame}${player.shownJoinGap ? ' (join gap: held)' : player.shownConcealed ? ' (concealed)' : ''} / ${player.lastFrame + 1}` +
      `  ${player.time.toFixed(3)} s @ ${fps()} fps`,
    `bit rate ${kbps().toFixed(1)} kbps  (${p.units} units, ${p.unitBytes} B)`,
    `loaded ${p.loaded}${p.total ? ' / ' + p.total : ''} B  buffered frames ${buffered}`,
    `concealed frames ${p.concealed}  damaged bytes ${p.damaged}  lost units ${p.lost}`,
  ];
  // live: the frames held after a late join (SPEC.md §11.3 item 4), not losses
  if (player.live) lines.push(`join gap frames ${p.joinGap || 0}  (${p.joinGapUnits || 0} units before the first live intra unit)`);
  const live = player.liveStatus;
  if (live) lines.push(`live ${live.topic}: ${live.ended ? 'ended' : live.joined ? `joined at unit ${live.joinSeq}` : live.subscribed ? 'waiting for a join message' : 'connecting'}, ${live.messages} messages${live.malformed ? `, ${live.malformed} malformed` : ''}`);
  // sb_pose --stream's rule: bones of the model resting elsewhere than in the stream's skeleton
  if (player.fit && player.fit.rebased) lines.push(`model: ${player.fit.rebased} bone(s) in another registration than the stream's skeleton: values rebased`);
  if (player.header && !player.header.fba && player.model && !player.model.hanim && player.ended && !player.streamSkeleton)
    lines.push('the stream carries no skeleton record: bones matched by boneID, unchecked');
  if (player.ended && player.ended.truncated) lines.push(`stream truncated: played to frame ${player.lastFrame}, the last intact unit`);
  if (player.ended && player.ended.damage.length) lines.push(`damage: ${player.ended.damage[0]}`);
  $('overlay').textContent = lines.join('\n');
  const d = duration();
  $('timeline').max = String(Math.max(d, 0.001));
  if (document.activeElement !== $('timeline')) $('timeline').value = String(player.time);
  $('play').textContent = player.playing ? 'Pause' : 'Play';
}

let last = performance.now();
function tick(now) {
  const dt = (now - last) / 1000;
  last = now;
  if (player.playing && player.header && !player.pendingSeek) {
    player.time += dt * player.speed;
    const d = duration();
    if (player.ended && player.time >= d) player.time = player.loop ? player.time % Math.max(d, 1e-6) : d - 1e-6;
    else if (!player.ended) player.time = Math.min(player.time, Math.max(0, player.lastFrame / fps()));
    const f = Math.floor(player.time * fps() + 1e-9);
    if (!player.frames.has(f) && player.ended && f <= player.lastFrame) seekFrame(f);
    else poseAt(player.time);
  }
  updateOverlay();
  controls.update();
  renderer.render(scene, camera);
  requestAnimationFrame(tick);
}

$('play').onclick = () => { player.playing = !player.playing; };
$('speed').onchange = (e) => { player.speed = Number(e.target.value); };
$('loop').onchange = (e) => { player.loop = e.target.checked; };
$('timeline').oninput = (e) => { seekFrame(Number(e.target.value) * fps()); };
$('skeleton').onchange = (e) => {
  if (player.skeletonHelper) player.skeletonHelper.visible = e.target.checked;
  if (player.model && player.model.skinned) player.model.skinned.material.wireframe = e.target.checked;
};
document.body.addEventListener('dragover', (e) => e.preventDefault());
document.body.addEventListener('drop', async (e) => {
  e.preventDefault();
  for (const file of e.dataTransfer.files) {
    const ext = file.name.split('.').pop().toLowerCase();
    if (ext === 'glb' || ext === 'gltf') await loadModel(ext === 'glb' ? await file.arrayBuffer() : await file.text());
    else if (ext === 'sbm') setError(`${file.name}: a Skin&Bones .sbm model: convert it to .glb on the native side (sb_convert ${file.name} -o model.glb), then drop the .glb`);
    else openStream(file, file.name);
  }
});

// ---- automation hook ----
async function start() {
  resize();
  requestAnimationFrame(tick);
  const model = params.get('model'), streamUrl = params.get('stream');
  if (model) await loadModel(model);
  if (streamUrl) {
    openStream(streamUrl, streamUrl, params.get('topic'));
    await player.streamReady;
  }
  if (params.has('t')) await seekFrame(Math.floor(Number(params.get('t')) * fps() + 1e-9));
  else poseAt(player.time);
}

window.bonestreamPlayer = {
  ready: null,
  seek: (t) => seekFrame(Math.floor(t * fps() + 1e-9)),
  state: () => ({
    frame: player.shownFrame,
    time: player.time,
    concealed: player.progress.concealed,
    frameConcealed: player.shownConcealed,
    joinGap: player.progress.joinGap || 0,  // live: frames held after a late join (not counted in concealed)
    frameJoinGap: !!player.shownJoinGap,
    lastFrame: player.lastFrame,
    truncated: !!(player.ended && player.ended.truncated),
    seekFrom: player.seekFrom,  // the intra unit's frame the worker's last seek decoded from (null: none yet)
    error: player.error,
    rebased: player.fit ? player.fit.rebased : 0,  // model bones whose values are rebased (another registration)
    warnings: player.fit ? player.fit.warnings : [],
    live: player.liveStatus,
    overlay: $('overlay').textContent,
    // world: the matrix three.js renders the bone with (column-major)
    bones: player.model ? player.model.bones.map((b, i) => ({ id: b.id, name: b.name,
      world: b.object ? b.object.matrixWorld.elements.slice() : player.world ? player.world[i].slice() : null })) : [],
  }),
  skinnedPositions,
  // opens another stream in this page (a URL, or mqtt:// / ws:// with a topic): a promise,
  // resolved when it is read (a live one: when subscribed)
  open: (url, topic = null) => { openStream(url, url, topic); return player.streamReady; },
  setCache: (frames) => { player.cacheFrames = Math.max(2, Number(frames) || 600); evict(); },  // as &cache=FRAMES
  frames: () => [...player.frames.keys()].sort((a, b) => a - b),  // the frame numbers the page holds
  // the held frames' flags: [{number, concealed, joinGap}] in frame order (values: with the
  // decoded values too, .bones: 16 numbers per stream bone, as the decoder gives them)
  frameFlags: (values = false) => [...player.frames.values()].sort((a, b) => a.number - b.number)
    .map((f) => ({ number: f.number, concealed: !!f.concealed, joinGap: !!f.joinGap, ...(values ? { bones: Array.from(f.bones) } : {}) })),
  play: () => { player.playing = true; },
  pause: () => { player.playing = false; },
};
window.bonestreamPlayer.ready = start().catch((e) => { setError(String(e.message || e)); throw e; });
