// The default H-Anim 1.1 body that FBA streams animate, as scene/'s hanim_body.cpp builds it
// (MakeDefaultHanimBody): the 87 joints BAPs 1..186 name with their default centres (metres,
// +Y up, facing +Z), each bone's rest translation = its centre - its parent's centre, every
// joint frame aligned with the world; and the BAP -> (joint, component, scale) slots built
// from the decoder's own BAP table (wasm bsw_bap_joint / bsw_bap_axis):
//  * the rotation BAPs of a joint fill its Euler slots ra, rb, rc in increasing BAP number,
//    value · 1e-5 rad, negated for a negative axis code; the joint's rotation order is the
//    rotating order of those axes completed with the missing ones in X, Y, Z order;
//  * BAPs 181..183 (axis codes 4..6) translate HumanoidRoot along X / Y / Z by value / 1000;
//  * a BAP a frame does not set keeps its previous value (0 before the first);
//  * extension BAPs (187..296) are not applied.
// A decoded FBA frame becomes 16 values per joint, the layout of a BBA frame, so the page
// poses the body with the code that poses BBA streams (sb_pose_math.js).

const LEFT = [
  ['hip', 'sacroiliac', 0.090, 0.880, 0.000], ['knee', 'hip', 0.088, 0.495, 0.010],
  ['ankle', 'knee', 0.085, 0.080, -0.015], ['subtalar', 'ankle', 0.085, 0.045, -0.030],
  ['midtarsal', 'subtalar', 0.088, 0.035, 0.060], ['metatarsal', 'midtarsal', 0.090, 0.015, 0.140],
  ['sternoclavicular', 'vt1', 0.025, 1.355, 0.035], ['acromioclavicular', 'sternoclavicular', 0.130, 1.385, 0.000],
  ['shoulder', 'acromioclavicular', 0.170, 1.360, -0.005], ['elbow', 'shoulder', 0.195, 1.085, -0.015],
  ['wrist', 'elbow', 0.215, 0.845, 0.000], ['thumb1', 'wrist', 0.225, 0.825, 0.030],
  ['thumb2', 'thumb1', 0.235, 0.795, 0.045], ['thumb3', 'thumb2', 0.240, 0.770, 0.055],
  ['index0', 'wrist', 0.218, 0.825, 0.015], ['index1', 'index0', 0.228, 0.750, 0.025],
  ['index2', 'index1', 0.231, 0.715, 0.027], ['index3', 'index2', 0.233, 0.690, 0.028],
  ['middle0', 'wrist', 0.218, 0.825, 0.000], ['middle1', 'middle0', 0.230, 0.745, 0.005],
  ['middle2', 'middle1', 0.233, 0.705, 0.006], ['middle3', 'middle2', 0.235, 0.677, 0.006],
  ['ring0', 'wrist', 0.216, 0.825, -0.012], ['ring1', 'ring0', 0.227, 0.750, -0.015],
  ['ring2', 'ring1', 0.230, 0.713, -0.016], ['ring3', 'ring2', 0.232, 0.688, -0.016],
  ['pinky0', 'wrist', 0.213, 0.825, -0.022], ['pinky1', 'pinky0', 0.222, 0.760, -0.030],
  ['pinky2', 'pinky1', 0.224, 0.733, -0.031], ['pinky3', 'pinky2', 0.225, 0.714, -0.031],
];
const SPINE = ['vl5', 'vl4', 'vl3', 'vl2', 'vl1', 'vt12', 'vt11', 'vt10', 'vt9', 'vt8', 'vt7', 'vt6', 'vt5', 'vt4',
               'vt3', 'vt2', 'vt1', 'vc7', 'vc6', 'vc5', 'vc4', 'vc3', 'vc2', 'vc1', 'skullbase'];

// [{ name, parent (name or ''), center: [x, y, z] }] parents first (hanim_body.cpp's order).
export function defaultHanimJoints() {
  const out = [];
  const add = (name, parent, center) => out.push({ name, parent, center });
  add('HumanoidRoot', '', [0, 0.9, 0]);
  add('sacroiliac', 'HumanoidRoot', [0, 0.92, 0]);
  for (const [prefix, sx] of [['l_', 1], ['r_', -1]]) {
    for (const [name, parent, x, y, z] of LEFT) {
      if (parent === 'vt1') continue;
      add(prefix + name, parent === 'sacroiliac' ? parent : prefix + parent, [sx * x, y, z]);
      if (name === 'metatarsal') break;
    }
  }
  let y = 0.96;
  SPINE.forEach((name, i) => {
    add(name, i === 0 ? 'HumanoidRoot' : SPINE[i - 1], [0, y, i < 17 ? -0.02 : 0]);
    y += 0.025;
  });
  for (const [prefix, sx] of [['l_', 1], ['r_', -1]]) {
    let arms = false;
    for (const [name, parent, x, yy, z] of LEFT) {
      if (parent === 'vt1') arms = true;
      if (!arms) continue;
      add(prefix + name, parent === 'vt1' ? parent : prefix + parent, [sx * x, yy, z]);
    }
  }
  return out;
}

// Shoemake order code of the rotating order whose angles are about axes a0, a1, a2 (0..2),
// R = R_a0 · R_a1 · R_a2 (scene/rotation.cpp RotationOrderFromAxes(..., rotating = true)).
export function rotatingOrder(a0, a1, a2) {
  const next = [1, 2, 0, 1];
  for (let order = 1; order < 24; order += 2) {
    const rep = (order >> 1) & 1, odd = (order >> 2) & 1, i = (order >> 3) % 3;
    const j = next[i + odd], k = next[i + 1 - odd], h = rep ? i : k;
    if (h === a0 && j === a1 && i === a2) return order;
  }
  return 0;
}

export const BAP_ANGLE_UNIT = 1e-5, BAP_TRANSLATION_UNIT = 1e-3, NUM_STANDARD_BAPS = 186;
const TX = 0, RA = 3;

// bapTable(n) -> { joint, axis } for n in 1..186 (the decoder's table).
// Returns { joints: [{ name, parent, parentIndex, center, rest, rotationOrder, id }],
//           slots: [BAP number -> { bone, component, scale } | null] }.
export function makeHanimBody(bapTable, scale = 1) {
  const joints = defaultHanimJoints();
  const index = new Map(joints.map((j, i) => [j.name, i]));
  joints.forEach((j, i) => {
    j.id = i;
    j.parentIndex = j.parent ? index.get(j.parent) : -1;
    const pc = j.parentIndex < 0 ? [0, 0, 0] : joints[j.parentIndex].center;
    j.rest = { translation: [0, 1, 2].map((k) => (j.center[k] - pc[k]) * scale), rotation: [0, 0, 0, 1], scale: [1, 1, 1],
               center: [0, 0, 0], scaleOrientation: [0, 0, 0, 1] };
  });
  const slots = new Array(NUM_STANDARD_BAPS + 1).fill(null);
  const rotBaps = joints.map(() => []);
  for (let n = 1; n <= NUM_STANDARD_BAPS; ++n) {
    const { joint, axis } = bapTable(n);
    const bone = index.has(joint) ? index.get(joint) : -1;
    if (bone < 0) continue;
    if (axis >= 4) slots[n] = { bone, component: TX + (axis - 4), scale: BAP_TRANSLATION_UNIT };
    else if (axis !== 0) rotBaps[bone].push({ n, axis });
  }
  joints.forEach((j, b) => {
    const axes = [];
    for (const { n, axis } of rotBaps[b]) {
      slots[n] = { bone: b, component: RA + axes.length, scale: (axis < 0 ? -1 : 1) * BAP_ANGLE_UNIT };
      axes.push(Math.abs(axis) - 1);
    }
    for (const a of [0, 1, 2]) if (!axes.includes(a)) axes.push(a);
    j.rotationOrder = rotatingOrder(axes[0], axes[1], axes[2]);
  });
  return { joints, slots };
}

// The 16 values per joint of a BAP frame given the held BAP values (Int32Array, index = BAP
// number; `held` is updated with the frame's BAPs, the others keep theirs).
export function bapFrameValues(body, baps, held) {
  for (const [n, v] of baps) if (n <= NUM_STANDARD_BAPS) held[n] = v;
  const out = new Float64Array(body.joints.length * 16);
  for (let n = 1; n <= NUM_STANDARD_BAPS; ++n) {
    const s = body.slots[n];
    if (s) out[s.bone * 16 + s.component] = s.scale * held[n];
  }
  return out;
}
