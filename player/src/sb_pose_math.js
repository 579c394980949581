// The pose math of scene/ (skeleton.cpp AnimatedFields, transform.cpp ComposeTransform,
// rotation.hpp Euler orders) in double precision JS, so that the page poses a model exactly
// as `sb_pose --stream` does. Matrices are column-major arrays of 16 numbers (three.js's
// Matrix4.elements layout); quaternions are [x, y, z, w] (glTF's order).

// A stream bone's 16 values: tx ty tz, ra rb rc (Euler, the bone's rotation order),
// sx sy sz (added to the rest scale), sox soy soz soangle (scaleOrientation delta, axis-angle),
// cx cy cz (added to the rest center). All relative to the rest registration.

export function identity() {
  return [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1];
}

export function multiply(a, b) {
  const out = new Array(16);
  for (let c = 0; c < 4; ++c)
    for (let r = 0; r < 4; ++r) {
      let s = 0;
      for (let k = 0; k < 4; ++k) s += a[k * 4 + r] * b[c * 4 + k];
      out[c * 4 + r] = s;
    }
  return out;
}

export function quatMultiply(a, b) {
  const [ax, ay, az, aw] = a, [bx, by, bz, bw] = b;
  return [aw * bx + ax * bw + ay * bz - az * by, aw * by - ax * bz + ay * bw + az * bx,
          aw * bz + ax * by - ay * bx + az * bw, aw * bw - ax * bx - ay * by - az * bz];
}

// glm::mat4_cast of a unit quaternion.
export function quatToMatrix([x, y, z, w]) {
  const xx = x * x, yy = y * y, zz = z * z, xy = x * y, xz = x * z, yz = y * z, wx = w * x, wy = w * y, wz = w * z;
  return [1 - 2 * (yy + zz), 2 * (xy + wz), 2 * (xz - wy), 0,
          2 * (xy - wz), 1 - 2 * (xx + zz), 2 * (yz + wx), 0,
          2 * (xz + wy), 2 * (yz - wx), 1 - 2 * (xx + yy), 0,
          0, 0, 0, 1];
}

function axisQuat(axis, angle) {
  const q = [0, 0, 0, Math.cos(angle / 2)];
  q[axis] = Math.sin(angle / 2);
  return q;
}

// Shoemake's order codes (rotation.hpp): code = ((inner*2 + parity)*2 + repetition)*2 + frame.
// Static "ABCs": R = R_C(a2) R_B(a1) R_A(a0) about (i, j, h); rotating "ABCr" (the axes
// reversed, (h, j, i)): R = R_A(a0) R_B(a1) R_C(a2).
const EUL_SAFE = [0, 1, 2, 0], EUL_NEXT = [1, 2, 0, 1];
export function eulerToQuat(a0, a1, a2, order) {
  const frame = order & 1, rep = (order >> 1) & 1, parity = (order >> 2) & 1, inner = (order >> 3) & 3;
  const i = EUL_SAFE[inner], j = EUL_NEXT[i + parity], k = EUL_NEXT[i + 1 - parity], h = rep ? i : k;
  if (frame === 0) return quatMultiply(quatMultiply(axisQuat(h, a2), axisQuat(j, a1)), axisQuat(i, a0));
  return quatMultiply(quatMultiply(axisQuat(h, a0), axisQuat(j, a1)), axisQuat(i, a2));
}

// VRML SFRotation -> quaternion; a zero axis is the identity.
export function axisAngleToQuat(x, y, z, angle) {
  const n = Math.hypot(x, y, z);
  if (n === 0) return [0, 0, 0, 1];
  const s = Math.sin(angle / 2) / n;
  return [x * s, y * s, z * s, Math.cos(angle / 2)];
}

// The rest registration of a glTF node: { translation, rotation, scale, center, scaleOrientation }.
export function restOfNode(node) {
  return {
    translation: node.translation ? [...node.translation] : [0, 0, 0],
    rotation: node.rotation ? [...node.rotation] : [0, 0, 0, 1],
    scale: node.scale ? [...node.scale] : [1, 1, 1],
    center: [0, 0, 0],
    scaleOrientation: [0, 0, 0, 1],
  };
}

// AnimatedFields: the local transform fields of a bone with rest `rest`, rotation order
// `order`, values v (16 numbers from `offset`).
export function animatedFields(rest, order, v, offset = 0) {
  const t = {
    translation: [rest.translation[0] + v[offset], rest.translation[1] + v[offset + 1], rest.translation[2] + v[offset + 2]],
    rotation: rest.rotation,
    scale: [rest.scale[0] + v[offset + 6], rest.scale[1] + v[offset + 7], rest.scale[2] + v[offset + 8]],
    scaleOrientation: rest.scaleOrientation,
    center: [rest.center[0] + v[offset + 13], rest.center[1] + v[offset + 14], rest.center[2] + v[offset + 15]],
  };
  if (v[offset + 3] !== 0 || v[offset + 4] !== 0 || v[offset + 5] !== 0)
    t.rotation = quatMultiply(rest.rotation, eulerToQuat(v[offset + 3], v[offset + 4], v[offset + 5], order));
  if (v[offset + 12] !== 0 && (v[offset + 9] !== 0 || v[offset + 10] !== 0 || v[offset + 11] !== 0))
    t.scaleOrientation = quatMultiply(rest.scaleOrientation, axisAngleToQuat(v[offset + 9], v[offset + 10], v[offset + 11], v[offset + 12]));
  return t;
}

function translation([x, y, z]) {
  return [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, x, y, z, 1];
}

// ComposeTransform: M = T * C * R * SR * S * SR^-1 * C^-1 (VRML97 Transform).
export function composeTransform(t) {
  const so = t.scaleOrientation;
  const S = [t.scale[0], 0, 0, 0, 0, t.scale[1], 0, 0, 0, 0, t.scale[2], 0, 0, 0, 0, 1];
  let m = multiply(translation(t.translation), translation(t.center));
  m = multiply(m, quatToMatrix(t.rotation));
  m = multiply(m, quatToMatrix(so));
  m = multiply(m, S);
  m = multiply(m, quatToMatrix([-so[0], -so[1], -so[2], so[3]]));
  return multiply(m, translation([-t.center[0], -t.center[1], -t.center[2]]));
}

function lerp3(a, b, s) { return [a[0] + (b[0] - a[0]) * s, a[1] + (b[1] - a[1]) * s, a[2] + (b[2] - a[2]) * s]; }

// Shortest-arc slerp of [x, y, z, w] quaternions.
export function slerp(a, b, s) {
  let d = a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3];
  let bb = b;
  if (d < 0) { d = -d; bb = b.map((x) => -x); }
  if (d > 0.9999995) {
    const q = a.map((x, i) => x + (bb[i] - x) * s);
    const n = Math.hypot(...q);
    return q.map((x) => x / n);
  }
  const th = Math.acos(d), sn = Math.sin(th);
  const wa = Math.sin((1 - s) * th) / sn, wb = Math.sin(s * th) / sn;
  return a.map((x, i) => wa * x + wb * bb[i]);
}

// The fields between two frames' fields (display-rate sampling): lerp of translation, scale and
// center, slerp of the rotations. s = 0 gives `a` exactly.
export function interpolateFields(a, b, s) {
  if (s === 0) return a;
  return {
    translation: lerp3(a.translation, b.translation, s),
    rotation: slerp(a.rotation, b.rotation, s),
    scale: lerp3(a.scale, b.scale, s),
    scaleOrientation: slerp(a.scaleOrientation, b.scaleOrientation, s),
    center: lerp3(a.center, b.center, s),
  };
}

// The model's bones by the rule of scene/'s glTF import (scene/README.md "glTF import"):
// the skin of the first node with a mesh and a skin; its joints get boneIDs 0..N-1 in joint
// order; every non-joint ancestor of a joint gets N, N+1, ... in node order; a node's
// extras.boneID / extras.rotationOrder (files written by bonestream) override.
// Returns [{ node, id, parent (node index or -1), rest, rotationOrder }] parents first.
export function gltfBones(json) {
  const nodes = json.nodes || [];
  const skinned = nodes.findIndex((n) => n.mesh !== undefined && n.skin !== undefined);
  if (skinned < 0) throw new Error('the model has no skinned mesh (a node with both a mesh and a skin)');
  const joints = json.skins[nodes[skinned].skin].joints;
  const parent = new Array(nodes.length).fill(-1);
  nodes.forEach((n, i) => (n.children || []).forEach((c) => (parent[c] = i)));
  const inSkeleton = new Set(joints);
  for (const j of joints) for (let p = parent[j]; p >= 0; p = parent[p]) inSkeleton.add(p);
  const id = new Map();
  joints.forEach((j, k) => id.set(j, k));
  let next = joints.length;
  for (let i = 0; i < nodes.length; ++i) if (inSkeleton.has(i) && !id.has(i)) id.set(i, next++);
  const bones = [];
  const visit = (i) => {
    if (!inSkeleton.has(i)) return;
    const e = nodes[i].extras || {};
    bones.push({ node: i, id: Number.isInteger(e.boneID) ? e.boneID : id.get(i), parent: parent[i],
                 rest: restOfNode(nodes[i]), rotationOrder: Number.isInteger(e.rotationOrder) ? e.rotationOrder : 0,
                 name: nodes[i].name || `node${i}`, sourceName: nodes[i].name || '' });
    (nodes[i].children || []).forEach(visit);
  };
  nodes.forEach((_, i) => { if (parent[i] < 0) visit(i); });
  return { bones, skinnedNode: skinned, joints };
}

// Stream bone index -> model bone index (by boneID, sb_pose --stream's default --map ids);
// -1 for a stream bone not in the model. Throws when no bone matches.
export function matchStreamBones(streamBones, modelBones) {
  const byId = new Map(modelBones.map((b, i) => [b.id, i]));
  const map = streamBones.map((s) => (byId.has(s.id) ? byId.get(s.id) : -1));
  if (!map.some((m) => m >= 0)) throw new Error('no bone of the stream is in the model (matched by boneID)');
  return map;
}

// Stream bone index -> model bone index by H-Anim joint name (an .fba stream on a glTF whose
// joints carry H-Anim names; a "hanim_" prefix and the case are ignored). Throws when none.
export function matchStreamBonesByName(streamBones, modelBones) {
  const key = (n) => String(n).toLowerCase().replace(/^hanim_/, '');
  const byName = new Map(modelBones.map((b, i) => [key(b.name), i]));
  const map = streamBones.map((s) => (byName.has(key(s.name)) ? byName.get(key(s.name)) : -1));
  if (!map.some((m) => m >= 0)) throw new Error('no H-Anim joint of the stream is in the model (matched by name)');
  return map;
}
