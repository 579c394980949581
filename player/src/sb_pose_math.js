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

// glm::quat_cast of a 3x3 matrix (column-major m[c][r] as a 16-element 4x4 array here), the
// same branch rule (the largest of w, x, y, z) -> [x, y, z, w].
export function quatCast(m) {
  const M = (c, r) => m[c * 4 + r];
  const fx = M(0, 0) - M(1, 1) - M(2, 2), fy = M(1, 1) - M(0, 0) - M(2, 2), fz = M(2, 2) - M(0, 0) - M(1, 1);
  let big = M(0, 0) + M(1, 1) + M(2, 2), index = 0;
  if (fx > big) { big = fx; index = 1; }
  if (fy > big) { big = fy; index = 2; }
  if (fz > big) { big = fz; index = 3; }
  const v = Math.sqrt(big + 1) * 0.5, mult = 0.25 / v;
  if (index === 0) return [(M(1, 2) - M(2, 1)) * mult, (M(2, 0) - M(0, 2)) * mult, (M(0, 1) - M(1, 0)) * mult, v];
  if (index === 1) return [v, (M(0, 1) + M(1, 0)) * mult, (M(2, 0) + M(0, 2)) * mult, (M(1, 2) - M(2, 1)) * mult];
  if (index === 2) return [(M(0, 1) + M(1, 0)) * mult, v, (M(1, 2) + M(2, 1)) * mult, (M(2, 0) - M(0, 2)) * mult];
  return [(M(2, 0) + M(0, 2)) * mult, (M(1, 2) + M(2, 1)) * mult, v, (M(0, 1) - M(1, 0)) * mult];
}

export function quatNormalize(q) {
  const n = Math.hypot(q[0], q[1], q[2], q[3]);
  return q.map((x) => x / n);
}

export function quatInverse([x, y, z, w]) {  // of a unit quaternion
  return [-x, -y, -z, w];
}

export function quatRotate(q, v) {  // q * v (glm::dquat * dvec3)
  const p = quatMultiply(quatMultiply(q, [v[0], v[1], v[2], 0]), quatInverse(q));
  return [p[0], p[1], p[2]];
}

// rotation.cpp QuatToAxisAngle: [x, y, z, w] -> [ax, ay, az, angle], the angle in [0, pi].
export function quatToAxisAngle(qIn) {
  const n = Math.hypot(...qIn);
  if (!(n > 0)) return [0, 0, 1, 0];
  let q = qIn.map((x) => x / n);
  if (q[3] < 0) q = q.map((x) => -x);
  const s = Math.hypot(q[0], q[1], q[2]);
  if (!(s > 0)) return [0, 0, 1, 0];
  return [q[0] / s, q[1] / s, q[2] / s, 2 * Math.atan2(s, q[3])];
}

// rotation.cpp MatrixToEuler (Shoemake's orders, the first angle by atan2, the other two from
// M * R_i(-a0)); m: a rotation as a column-major 4x4 array.
export function matrixToEuler(m, order) {
  if (!(order >= 0 && order < 24)) return [0, 0, 0];
  const rotating = (order & 1) !== 0, repeat = ((order >> 1) & 1) !== 0, odd = ((order >> 2) & 1) !== 0;
  const i = (order >> 3) % 3, j = EUL_NEXT[i + (odd ? 1 : 0)], k = EUL_NEXT[i + 1 - (odd ? 1 : 0)];
  const M = (r, c) => m[c * 4 + r];
  const kLock = 1e-14;
  let x, y, z;
  if (repeat) {
    x = Math.hypot(M(i, j), M(i, k)) < kLock ? 0 : Math.atan2(M(i, j), M(i, k));
    const cx = Math.cos(x), sx = Math.sin(x);
    y = Math.atan2(M(i, j) * sx + M(i, k) * cx, M(i, i));
    if (y < 0) y = -y;
    z = Math.atan2(M(k, j) * cx - M(k, k) * sx, M(j, j) * cx - M(j, k) * sx);
  } else {
    x = Math.hypot(M(k, j), M(k, k)) < kLock ? 0 : Math.atan2(M(k, j), M(k, k));
    const cx = Math.cos(x), sx = Math.sin(x);
    y = Math.atan2(-M(k, i), M(k, j) * sx + M(k, k) * cx);
    z = Math.atan2(M(i, k) * sx - M(i, j) * cx, M(j, j) * cx - M(j, k) * sx);
  }
  if (odd) { x = -x; y = -y; z = -z; }
  return rotating ? [z, y, x] : [x, y, z];
}

export function quatToEuler(q, order) {
  const n = Math.hypot(...q);
  if (!(n > 0)) return [0, 0, 0];
  return matrixToEuler(quatToMatrix(q.map((x) => x / n)), order);
}

// gltf_import.cpp ReadNodeTrs: a node's local TRS; a `matrix` is decomposed (translation,
// column lengths as scale with the sign of the determinant on x, the normalised rest as
// rotation: the nearest TRS of a sheared matrix, as the C++ import takes it).
export function nodeTrs(node) {
  if (Array.isArray(node.matrix) && node.matrix.length === 16) {
    const m = node.matrix;
    const col = (c) => [m[c * 4], m[c * 4 + 1], m[c * 4 + 2]];
    const c0 = col(0), c1 = col(1), c2 = col(2);
    const s = [Math.hypot(...c0), Math.hypot(...c1), Math.hypot(...c2)];
    const det = c0[0] * (c1[1] * c2[2] - c2[1] * c1[2]) - c1[0] * (c0[1] * c2[2] - c2[1] * c0[2]) + c2[0] * (c0[1] * c1[2] - c1[1] * c0[2]);
    if (det < 0) s[0] = -s[0];
    const rot = [c0[0] / s[0], c0[1] / s[0], c0[2] / s[0], 0, c1[0] / s[1], c1[1] / s[1], c1[2] / s[1], 0,
                 c2[0] / s[2], c2[1] / s[2], c2[2] / s[2], 0, 0, 0, 0, 1];
    return { t: [m[12], m[13], m[14]], r: quatNormalize(quatCast(rot)), s };
  }
  const r = node.rotation ? quatNormalize(node.rotation) : [0, 0, 0, 1];
  return { t: node.translation ? [...node.translation] : [0, 0, 0], r, s: node.scale ? [...node.scale] : [1, 1, 1] };
}

// The rest registration of a glTF node as scene/ holds it: { translation, rotation, scale,
// center, scaleOrientation } (the rotation through SFRotation, as SBBone stores it).
export function restOfNode(node) {
  const { t, r, s } = nodeTrs(node);
  return { translation: t, rotation: axisAngleToQuat(...quatToAxisAngle(r)), scale: s, center: [0, 0, 0], scaleOrientation: [0, 0, 0, 1] };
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

// The model's bones by the rule of scene/'s glTF import (scene/README.md "glTF import",
// gltf_import.cpp): the skin of the first node with a mesh and a skin; its joints and their
// ancestors are the bones; a root that is not a joint and carries extras.bonestreamModel
// (written by bonestream for the SBSkinnedModel frame) is the model's own transform instead
// (`model`: its TRS, null when there is none). boneIDs: the joints 0..N-1 in joint order, every
// other bone N, N+1, ... in node order — unless every bone has a distinct extras.boneID
// (0..1023), then those; extras.rotationOrder (0..23) else 0; names: the node's, `node<i>`
// when it has none. Order: depth first, parents first, roots in node order.
// Returns { bones: [{ node, id, parent (node index or -1), rest, rotationOrder, name }], skinnedNode, joints, model }.
export function gltfBones(json) {
  const nodes = json.nodes || [];
  const skinned = nodes.findIndex((n) => n.mesh !== undefined && n.skin !== undefined);
  if (skinned < 0) throw new Error('the model has no skinned mesh (a node with both a mesh and a skin)');
  const joints = json.skins[nodes[skinned].skin].joints;
  const parent = new Array(nodes.length).fill(-1);
  nodes.forEach((n, i) => (n.children || []).forEach((c) => (parent[c] = i)));
  const inSkeleton = new Set(joints);
  for (const j of joints) for (let p = parent[j]; p >= 0; p = parent[p]) inSkeleton.add(p);
  const jointSet = new Set(joints);
  let modelRoot = -1;
  for (let i = 0; i < nodes.length && modelRoot < 0; ++i) {
    if (parent[i] === -1 && inSkeleton.has(i) && !jointSet.has(i) && nodes[i].extras && nodes[i].extras.bonestreamModel === true) {
      modelRoot = i;
      inSkeleton.delete(i);
      (nodes[i].children || []).forEach((c) => (parent[c] = -1));
    }
  }
  const id = new Map();
  joints.forEach((j, k) => id.set(j, k));
  let next = joints.length;
  for (let i = 0; i < nodes.length; ++i) if (inSkeleton.has(i) && !id.has(i)) id.set(i, next++);
  {  // extras.boneID when every bone has a distinct one
    const ids = new Map(), seen = new Set();
    let all = true;
    for (let i = 0; i < nodes.length && all; ++i) {
      if (!inSkeleton.has(i)) continue;
      const e = nodes[i].extras || {};
      const v = Number.isInteger(e.boneID) ? e.boneID : -1;
      if (v < 0 || v > 1023 || seen.has(v)) all = false;
      seen.add(v);
      ids.set(i, v);
    }
    if (all) for (const [i, v] of ids) id.set(i, v);
  }
  const bones = [];
  const visit = (i) => {
    if (!inSkeleton.has(i)) return;
    const e = nodes[i].extras || {};
    const order = Number.isInteger(e.rotationOrder) && e.rotationOrder >= 0 && e.rotationOrder < 24 ? e.rotationOrder : 0;
    bones.push({ node: i, id: id.get(i), parent: parent[i], rest: restOfNode(nodes[i]), rotationOrder: order, name: nodes[i].name || `node${i}` });
    (nodes[i].children || []).forEach(visit);
  };
  nodes.forEach((_, i) => { if (parent[i] < 0) visit(i); });
  const model = modelRoot >= 0 ? { node: modelRoot, ...nodeTrs(nodes[modelRoot]) } : null;
  return { bones, skinnedNode: skinned, joints, model };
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
