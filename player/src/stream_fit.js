// How a BBA stream drives a glTF model: the rule of `sb_pose --stream` (tools/sb_pose.cpp) in
// JS, so that the page poses a model as the tool does.
//  1. The model's skeleton as scene/'s glTF import gives it (sb_pose_math.js gltfBones), with
//     the armature baked in as the encoder bakes it (scene/armature_bake.cpp): a bone's own
//     uniform rest scale moves into its descendants' offsets, the model's own transform (a
//     bonestream-written root, extras.bonestreamModel) goes above every root.
//  2. The fit check (tools/lib/skeleton_match.cpp, --map ids): stream bones match model bones
//     by boneID; a stream bone of a model bone with another name (as scene identifiers) is
//     another skeleton; an unnamed bone (in either) whose rest offset differs by more than
//     1e-3 of the model's height is another rig or scale; no bone matched at all is refused.
//     Errors carry sb_pose's message; stream bones the model lacks are ignored (a warning).
//  3. Rebasing (scene/registration.cpp RebaseBoneValues): a named bone whose rest registration
//     in the model differs from the stream's skeleton record (another bind pose) gets the
//     values that give it the same local transform fields.
//  4. The values are then un-baked for the model's own bones (UnbakePose).
// Values are 16 numbers per bone (sb_pose_math.js), fields { translation, rotation [x y z w],
// scale, scaleOrientation, center }.
import { animatedFields, axisAngleToQuat, composeTransform, multiply, quatInverse, quatMultiply, quatNormalize,
         quatRotate, quatToAxisAngle, quatToEuler } from './sb_pose_math.js';
import { identifierKey } from './skeleton_record.js';

const uniform = (v) => Math.abs(v[0] - v[1]) <= 1e-12 * Math.abs(v[0]) && Math.abs(v[0] - v[2]) <= 1e-12 * Math.abs(v[0]);
const isZero3 = (v) => v[0] === 0 && v[1] === 0 && v[2] === 0;

// armature_bake.cpp BakeableScale: uniform, not 1, no center to go with it.
function bakeableScale(rest) {
  return rest.scale[0] !== 1 && rest.scale[0] !== 0 && uniform(rest.scale) && isZero3(rest.center);
}

// factor[i]: the product of the bakeable scales of bone i's ancestors.
function offsetFactors(bones) {
  const f = new Array(bones.length).fill(1), own = new Array(bones.length).fill(1);
  bones.forEach((b, i) => {
    own[i] = bakeableScale(b.rest) ? b.rest.scale[0] : 1;
    if (b.parentBone >= 0 && b.parentBone < i) f[i] = f[b.parentBone] * own[b.parentBone];
  });
  return f;
}

// ArmatureOf: the model's own transform ({t, r [x y z w], s} of gltfBones' `model`, or null).
export function armatureOf(model) {
  if (!model) return { translation: [0, 0, 0], rotation: [0, 0, 0, 1], scale: 1, identity: true };
  const rotation = quatNormalize(axisAngleToQuat(...quatToAxisAngle(model.r)));
  const scale = (model.s[0] + model.s[1] + model.s[2]) / 3;
  const identity = Math.hypot(...model.t) === 0 && Math.abs(rotation[3]) >= 1 - 1e-15 && scale === 1;
  return { translation: [...model.t], rotation, scale, identity };
}

// BakeArmature on the rest skeleton: bones [{rest, parentBone}] -> baked rest fields per bone.
export function bakeSkeleton(bones, a) {
  const factor = offsetFactors(bones);
  return bones.map((b, i) => {
    const r = { ...b.rest, translation: b.rest.translation.map((x) => x * factor[i]), center: b.rest.center.map((x) => x * factor[i]) };
    if (bakeableScale(b.rest)) r.scale = [1, 1, 1];
    if (a.identity) return r;
    r.translation = r.translation.map((x) => x * a.scale);
    r.center = r.center.map((x) => x * a.scale);
    if (b.parentBone < 0) {
      const t = quatRotate(a.rotation, r.translation);
      r.translation = [a.translation[0] + t[0], a.translation[1] + t[1], a.translation[2] + t[2]];
      r.rotation = quatMultiply(a.rotation, r.rotation);
      r.center = quatRotate(a.rotation, r.center);
    }
    return r;
  });
}

// UnbakePose for one bone's values (v: 16 numbers, changed in place).
function unbakeValues(v, b, factor, a) {
  const scaleDeltas = (s) => { for (const k of [0, 1, 2, 13, 14, 15]) v[k] *= s; };
  if (!a.identity) {
    if (b.parentBone < 0) {
      const d = quatRotate(quatInverse(a.rotation), [v[0], v[1], v[2]]);
      v[0] = d[0]; v[1] = d[1]; v[2] = d[2];
    }
    scaleDeltas(1 / a.scale);
  }
  scaleDeltas(1 / factor);
  if (bakeableScale(b.rest)) for (const k of [6, 7, 8]) v[k] *= b.rest.scale[0];
}

// Skeleton::Height: the largest extent of the rest joint positions.
function height(bones, rests) {
  const world = [];
  const lo = [Infinity, Infinity, Infinity], hi = [-Infinity, -Infinity, -Infinity];
  bones.forEach((b, i) => {
    const local = composeTransform(rests[i]);
    world[i] = b.parentBone >= 0 && b.parentBone < i ? multiply(world[b.parentBone], local) : local;
    for (let k = 0; k < 3; ++k) { lo[k] = Math.min(lo[k], world[i][12 + k]); hi[k] = Math.max(hi[k], world[i][12 + k]); }
  });
  return bones.length ? Math.max(hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]) : 0;
}

// C's printf %.6g (the numbers of sb_pose's message).
export function formatG6(x) {
  if (Object.is(x, -0)) return '-0';
  if (x === 0) return '0';
  if (!Number.isFinite(x)) return Number.isNaN(x) ? 'nan' : x < 0 ? '-inf' : 'inf';
  const [mant, expText] = x.toExponential(5).split('e');
  const exp = Number(expText);
  const strip = (s) => (s.includes('.') ? s.replace(/0+$/, '').replace(/\.$/, '') : s);
  if (exp < -4 || exp >= 6) return `${strip(mant)}e${exp < 0 ? '-' : '+'}${String(Math.abs(exp)).padStart(2, '0')}`;
  return strip(x.toFixed(5 - exp));
}
const vec = (v) => `(${formatG6(v[0])} ${formatG6(v[1])} ${formatG6(v[2])})`;
const describe = (b) => `bone ${b.id}${b.name ? ` "${b.name}"` : ''}`;

// The same registration (SameRegistration) to rounding: the page derives the model's rest
// fields from the glTF in JS, scene/ in C++ — equal to the last bits, not bit for bit.
function near(a, b, tol) { return a.every((x, i) => Math.abs(x - b[i]) <= tol * Math.max(1, Math.abs(x), Math.abs(b[i]))); }
function sameRegistration(s, order, m, mOrder) {
  const tol = 1e-12;
  const sameQuat = (p, q) => near(p, q, tol) || near(p, q.map((x) => -x), tol);
  return order === mOrder && near(s.translation, m.translation, tol) && near(s.center, m.center, tol) && sameQuat(s.rotation, m.rotation) &&
    near(s.scale, m.scale, tol) && sameQuat(s.scaleOrientation, m.scaleOrientation);
}

// RebaseBoneValues: the values that give a bone with rest `to` (rotation order toOrder) the
// local fields that `v` give a bone with rest `from` (order fromOrder). out: 16 numbers.
export function rebaseValues(from, fromOrder, v, offset, to, toOrder, out = new Array(16)) {
  const f = animatedFields(from, fromOrder, v, offset);
  const r = quatToEuler(quatMultiply(quatInverse(to.rotation), f.rotation), toOrder);
  const so = quatToAxisAngle(quatMultiply(quatInverse(to.scaleOrientation), f.scaleOrientation));
  for (let k = 0; k < 3; ++k) {
    out[k] = f.translation[k] - to.translation[k];
    out[3 + k] = r[k];
    out[6 + k] = f.scale[k] - to.scale[k];
    out[13 + k] = f.center[k] - to.center[k];
  }
  for (let k = 0; k < 4; ++k) out[9 + k] = so[k];
  return out;
}

// The plan for a stream on a model. streamBones: the stream header's bones [{id, rotationOrder}];
// skeleton: the stream's skeleton record (skeleton_record.js) or null (no record: model type
// 0, or an .sbm: the values are taken as given for the model's registration, unchecked);
// modelBones: gltfBones' bones with parentBone; armature: armatureOf(...).
// -> { map (stream bone -> model bone or -1), rebased (count), warnings, modelValues(frameValues) }
// Throws Error(sb_pose's message) when the stream does not fit.
export function fitStream(streamBones, skeleton, modelBones, armature) {
  const byId = new Map(modelBones.map((b, i) => [b.id, i]));
  const baked = bakeSkeleton(modelBones, armature);
  const factor = offsetFactors(modelBones);
  const warnings = [];
  const map = streamBones.map((s) => (byId.has(s.id) ? byId.get(s.id) : -1));
  const header = new Map(streamBones.map((s, i) => [s.id, i]));
  // who drives each model bone: { m (model bone), h (header bone or -1: its rest values), order,
  // rebase: null or { from, fromOrder } }. With a skeleton record every record bone in the
  // model does (sb_pose poses a bone the stream does not animate at the stream's rest).
  const drivers = [];
  let rebased = 0;
  if (skeleton) {
    // scene/ MapBbaBones: every bone the stream animates is in its skeleton record
    const inRecord = new Set(skeleton.map((b) => b.id));
    for (const sb of streamBones)
      if (!inRecord.has(sb.id)) throw new Error(`the stream animates boneID ${sb.id} that the model does not have`);
    const tolerance = 1e-3 * Math.max(height(modelBones, baked), 1e-9);
    let matched = 0;
    const unknown = [];
    for (const s of skeleton) {  // sb_pose checks the skeleton's bones in record order
      const m = byId.has(s.id) ? byId.get(s.id) : -1;
      if (m < 0) { if (!s.endSite) unknown.push(describe(s)); continue; }
      const b = modelBones[m];
      if (s.name && b.name && identifierKey(s.name) !== identifierKey(b.name))
        throw new Error(`the stream's skeleton does not fit the model: stream ${describe(s)} is the model's ${describe(b)} (another skeleton; --map names matches bones by name)`);
      const t = s.rest.translation, u = baked[m].translation;
      if (Math.hypot(t[0] - u[0], t[1] - u[1], t[2] - u[2]) > tolerance && (!s.name || !b.name))
        throw new Error(`the stream's skeleton does not fit the model: ${describe(s)} rests at offset ${vec(t)} in the stream, ${vec(u)} in the model (another rig or scale)`);
      ++matched;
      const same = sameRegistration(s.rest, s.rotationOrder, baked[m], b.rotationOrder);
      if (!same) ++rebased;
      drivers.push({ m, h: header.has(s.id) ? header.get(s.id) : -1, order: b.rotationOrder,
                     rebase: same ? null : { from: s.rest, fromOrder: s.rotationOrder } });
    }
    if (matched === 0) throw new Error('no bone of the stream is in the model (matched by boneID)');
    if (unknown.length) warnings.push(`${unknown.length} stream bone(s) not in the model, ignored (first: ${unknown[0]})`);
  } else {
    if (!map.some((m) => m >= 0)) throw new Error('no bone of the stream is in the model (matched by boneID)');
    streamBones.forEach((sb, h) => { if (map[h] >= 0) drivers.push({ m: map[h], h, order: sb.rotationOrder, rebase: null }); });
  }
  const zeros = new Array(16).fill(0);
  // frame values (16 per stream bone) -> per model bone { values (16), order (their rotation
  // order) } or null (rest)
  const modelValues = (v) => {
    const out = new Array(modelBones.length).fill(null);
    for (const d of drivers) {
      const src = d.h >= 0 ? v : zeros, at = d.h >= 0 ? d.h * 16 : 0;
      const values = d.rebase ? rebaseValues(d.rebase.from, d.rebase.fromOrder, src, at, baked[d.m], d.order)
        : Array.from({ length: 16 }, (_, k) => src[at + k]);
      unbakeValues(values, modelBones[d.m], factor[d.m], armature);
      out[d.m] = { values, order: d.order };
    }
    return out;
  };
  return { map, rebased, warnings, modelValues };
}
