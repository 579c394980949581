#include "bonestream/scene/hanim_retarget.hpp"

#include <array>
#include <cmath>

#include <glm/gtc/quaternion.hpp>
#define GLM_ENABLE_EXPERIMENTAL
#include <glm/gtx/quaternion.hpp>

#include "bonestream/codec/bap_table.hpp"
#include "bonestream/scene/rotation.hpp"

namespace bonestream::scene {

std::vector<RetargetPair> CmuToHanimPairs() {
  return {
      {"HumanoidRoot", "", "Hips", ""},
      {"l_hip", "l_knee", "LeftUpLeg", "LeftLeg"},
      {"l_knee", "l_ankle", "LeftLeg", "LeftFoot"},
      {"l_ankle", "l_metatarsal", "LeftFoot", "LeftToeBase"},
      {"r_hip", "r_knee", "RightUpLeg", "RightLeg"},
      {"r_knee", "r_ankle", "RightLeg", "RightFoot"},
      {"r_ankle", "r_metatarsal", "RightFoot", "RightToeBase"},
      {"vl3", "vt12", "LowerBack", "Spine"},
      {"vt12", "vt6", "Spine", "Spine1"},
      {"vt6", "", "Spine1", ""},
      {"vc7", "vc4", "Neck", "Neck1"},
      {"vc4", "skullbase", "Neck1", "Head"},
      {"skullbase", "", "Head", ""},
      {"l_sternoclavicular", "l_shoulder", "LeftShoulder", "LeftArm"},
      {"l_shoulder", "l_elbow", "LeftArm", "LeftForeArm"},
      {"l_elbow", "l_wrist", "LeftForeArm", "LeftHand"},
      {"l_wrist", "l_middle1", "LeftFingerBase", "LFingers"},
      {"r_sternoclavicular", "r_shoulder", "RightShoulder", "RightArm"},
      {"r_shoulder", "r_elbow", "RightArm", "RightForeArm"},
      {"r_elbow", "r_wrist", "RightForeArm", "RightHand"},
      {"r_wrist", "r_middle1", "RightFingerBase", "RFingers"},
  };
}

namespace {

struct Map {
  int h = -1, hc = -1, s = -1, sc = -1;
  glm::dquat correction{1, 0, 0, 0};
  int hinge_child = -1;  // index in maps of a child joint that bends about X only
};

// A joint (3 BAPs) whose child is a hinge (knee, elbow: flexion about X, no Z BAP): turn its
// world rotation about its own bone so that the hinge axis (its X axis) is perpendicular to
// the plane of the source's upper and lower bones; then the hinge's flexion alone can
// reproduce the lower bone's direction.
glm::dquat AlignHingePlane(const glm::dquat& w, const Map& m, const Map& child, const std::vector<glm::dvec3>& hpos,
                           const std::vector<glm::dmat4>& sw) {
  if (child.sc < 0) return w;
  const glm::dvec3 u = glm::dvec3(sw[static_cast<size_t>(m.sc)][3]) - glm::dvec3(sw[static_cast<size_t>(m.s)][3]);
  const glm::dvec3 f = glm::dvec3(sw[static_cast<size_t>(child.sc)][3]) - glm::dvec3(sw[static_cast<size_t>(child.s)][3]);
  glm::dvec3 n = glm::cross(u, f);
  if (glm::length(n) < 1e-3 * glm::length(u) * glm::length(f)) return w;  // straight: keep
  n = glm::normalize(n);
  const glm::dvec3 cur = w * glm::dvec3(1, 0, 0);
  if (glm::dot(cur, n) < 0) n = -n;
  // twist about the bone's current direction that takes the current X axis closest to n
  const glm::dvec3 axis = glm::normalize(w * glm::normalize(hpos[static_cast<size_t>(m.hc)] - hpos[static_cast<size_t>(m.h)]));
  const glm::dvec3 a = glm::normalize(cur - glm::dot(cur, axis) * axis);
  const glm::dvec3 t = n - glm::dot(n, axis) * axis;
  if (glm::length(t) < 1e-9) return w;
  const glm::dvec3 bt = glm::normalize(t);
  const double angle = std::atan2(glm::dot(glm::cross(a, bt), axis), glm::dot(a, bt));
  return glm::normalize(glm::angleAxis(angle, axis) * w);
}

glm::dquat RotationOf(const glm::dmat4& m) {
  glm::dmat3 r(m);
  for (int i = 0; i < 3; ++i) r[i] = glm::normalize(r[i]);
  return glm::normalize(glm::quat_cast(r));
}

}  // namespace

Result<codec::BapSequence> RetargetToHanim(const HanimBody& body, const Skeleton& source, const Motion& motion,
                                           std::span<const RetargetPair> pairs, const RetargetOptions& options) {
  const Skeleton& hs = body.skeleton;
  std::vector<Map> maps;
  std::vector<int> mapped_of_bone(hs.bones.size(), -1);
  const Pose hrest = RestPose(hs), srest = RestPose(source);
  const auto hpos = JointPositions(hs, hrest);
  const auto spos = JointPositions(source, srest);
  for (const RetargetPair& p : pairs) {
    Map m;
    m.h = hs.IndexOfName(p.hanim);
    m.s = source.IndexOfName(p.source);
    if (m.h < 0) return MakeError(ErrorCode::kInvalidArgument, "retarget: no H-Anim joint '" + p.hanim + "'");
    if (m.s < 0) return MakeError(ErrorCode::kInvalidArgument, "retarget: the source has no joint '" + p.source + "'");
    if (!p.hanim_child.empty() && !p.source_child.empty()) {
      m.hc = hs.IndexOfName(p.hanim_child);
      m.sc = source.IndexOfName(p.source_child);
      if (m.hc < 0 || m.sc < 0) return MakeError(ErrorCode::kInvalidArgument, "retarget: unknown child joint of '" + p.hanim + "'");
      const glm::dvec3 dh = hpos[static_cast<size_t>(m.hc)] - hpos[static_cast<size_t>(m.h)];
      const glm::dvec3 ds = spos[static_cast<size_t>(m.sc)] - spos[static_cast<size_t>(m.s)];
      if (glm::length(dh) > 0 && glm::length(ds) > 0) m.correction = glm::rotation(glm::normalize(dh), glm::normalize(ds));
    }
    mapped_of_bone[static_cast<size_t>(m.h)] = static_cast<int>(maps.size());
    maps.push_back(m);
  }
  for (Map& m : maps) {
    if (m.hc < 0) continue;
    const int ci = mapped_of_bone[static_cast<size_t>(m.hc)];
    if (ci < 0) continue;
    // only a 3-BAP joint over a child without a Z BAP (hip over knee, shoulder over elbow)
    int own = 0;
    bool child_z = false;
    for (int n = 1; n <= codec::kNumStandardBaps; ++n) {
      const BapSlot& sl = body.slots[static_cast<size_t>(n)];
      if (sl.component < codec::kRa) continue;
      if (sl.bone == m.h) ++own;
      if (sl.bone == m.hc && std::abs(codec::Bap(n).axis) == codec::kBapRotZ) child_z = true;
    }
    if (own == 3 && !child_z && maps[static_cast<size_t>(ci)].sc >= 0) m.hinge_child = ci;
  }
  const int root = hs.IndexOfName("HumanoidRoot");
  const int sroot = maps.empty() ? -1 : maps.front().s;
  // the BAPs this retargeting sets
  std::vector<int> baps;
  for (int n = 1; n <= codec::kNumStandardBaps; ++n) {
    const BapSlot& s = body.slots[static_cast<size_t>(n)];
    if (s.bone >= 0 && mapped_of_bone[static_cast<size_t>(s.bone)] >= 0) baps.push_back(n);
  }
  std::vector<std::array<bool, 3>> has_bap(hs.bones.size(), {false, false, false});
  for (int n = 1; n <= codec::kNumStandardBaps; ++n) {
    const BapSlot& s = body.slots[static_cast<size_t>(n)];
    if (s.bone >= 0 && s.component >= codec::kRa && s.component <= codec::kRc) {
      has_bap[static_cast<size_t>(s.bone)][static_cast<size_t>(s.component - codec::kRa)] = true;
    }
  }
  const auto srest_world = WorldTransforms(source, srest);
  codec::BapSequence out;
  const size_t step = std::max<size_t>(1, options.frame_step);
  out.fps = motion.fps() / static_cast<double>(step);
  if (std::fabs(out.fps - std::round(out.fps)) < 1e-3) out.fps = std::round(out.fps);  // 0.0083333 s frames
  const size_t end = options.frame_count ? std::min(motion.frames.size(), options.first_frame + options.frame_count * step)
                                         : motion.frames.size();
  int number = 0;
  for (size_t f = options.first_frame; f < end; f += step) {
    const Pose& sp = motion.frames[f];
    if (sp.size() != source.bones.size()) return MakeError(ErrorCode::kInvalidArgument, "retarget: frame " + std::to_string(f) + " has the wrong bone count");
    const auto sw = WorldTransforms(source, sp);
    std::vector<glm::dquat> world(hs.bones.size(), glm::dquat(1, 0, 0, 0));
    Pose pose = hrest;
    for (size_t b = 0; b < hs.bones.size(); ++b) {
      const int parent = hs.bones[b].parent;
      const glm::dquat parent_world = parent < 0 ? glm::dquat(1, 0, 0, 0) : world[static_cast<size_t>(parent)];
      const int mi = mapped_of_bone[b];
      if (mi < 0) {
        world[b] = parent_world;  // rest rotation is the identity
        continue;
      }
      const Map& m = maps[static_cast<size_t>(mi)];
      const glm::dquat a = RotationOf(sw[static_cast<size_t>(m.s)]) * glm::inverse(RotationOf(srest_world[static_cast<size_t>(m.s)]));
      world[b] = glm::normalize(a * m.correction);
      if (m.hinge_child >= 0) world[b] = AlignHingePlane(world[b], m, maps[static_cast<size_t>(m.hinge_child)], hpos, sw);
      const glm::dquat local = glm::inverse(parent_world) * world[b];
      glm::dvec3 e = QuatToEuler(local, hs.bones[b].rotation_order);
      // keep the components that have a BAP, and continue from the rotation the joint really
      // gets, so that the children make up for what it cannot do
      for (int c = 0; c < 3; ++c) {
        if (!has_bap[b][static_cast<size_t>(c)]) e[c] = 0;
      }
      pose[b][codec::kRa] = e.x;
      pose[b][codec::kRb] = e.y;
      pose[b][codec::kRc] = e.z;
      world[b] = glm::normalize(parent_world * EulerToQuat(e, hs.bones[b].rotation_order));
    }
    if (root >= 0 && sroot >= 0) {
      const glm::dvec3 d = (glm::dvec3(sw[static_cast<size_t>(sroot)][3]) - glm::dvec3(srest_world[static_cast<size_t>(sroot)][3])) *
                           options.unit_scale;
      pose[static_cast<size_t>(root)][codec::kTx] = d.x;
      pose[static_cast<size_t>(root)][codec::kTy] = d.y;
      pose[static_cast<size_t>(root)][codec::kTz] = d.z;
    }
    const codec::BapFrame all = PoseToBapFrame(body, pose, number++);
    codec::BapFrame frame;
    frame.number = all.number;
    for (int n : baps) frame.set(n, all.at(n));
    for (int n : {181, 182, 183}) frame.set(n, all.at(n));
    out.frames.push_back(frame);
  }
  return out;
}

}  // namespace bonestream::scene
