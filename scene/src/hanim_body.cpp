#include "bonestream/scene/hanim_body.hpp"

#include <cmath>
#include <string>

#include <glm/gtc/quaternion.hpp>

#include "bonestream/codec/bap_table.hpp"
#include "bonestream/scene/rotation.hpp"

namespace bonestream::scene {
namespace {

using glm::dvec3;

// Project-made default centres for a 1.74 m adult, arms down (H-Anim frame). Left side
// listed; the right side mirrors X.
struct Side {
  const char* name;
  const char* parent;
  double x, y, z;
};

constexpr Side kLeft[] = {
    {"hip", "sacroiliac", 0.090, 0.880, 0.000},
    {"knee", "hip", 0.088, 0.495, 0.010},
    {"ankle", "knee", 0.085, 0.080, -0.015},
    {"subtalar", "ankle", 0.085, 0.045, -0.030},
    {"midtarsal", "subtalar", 0.088, 0.035, 0.060},
    {"metatarsal", "midtarsal", 0.090, 0.015, 0.140},
    {"sternoclavicular", "vt1", 0.025, 1.355, 0.035},
    {"acromioclavicular", "sternoclavicular", 0.130, 1.385, 0.000},
    {"shoulder", "acromioclavicular", 0.170, 1.360, -0.005},
    {"elbow", "shoulder", 0.195, 1.085, -0.015},
    {"wrist", "elbow", 0.215, 0.845, 0.000},
    {"thumb1", "wrist", 0.225, 0.825, 0.030},
    {"thumb2", "thumb1", 0.235, 0.795, 0.045},
    {"thumb3", "thumb2", 0.240, 0.770, 0.055},
    {"index0", "wrist", 0.218, 0.825, 0.015},
    {"index1", "index0", 0.228, 0.750, 0.025},
    {"index2", "index1", 0.231, 0.715, 0.027},
    {"index3", "index2", 0.233, 0.690, 0.028},
    {"middle0", "wrist", 0.218, 0.825, 0.000},
    {"middle1", "middle0", 0.230, 0.745, 0.005},
    {"middle2", "middle1", 0.233, 0.705, 0.006},
    {"middle3", "middle2", 0.235, 0.677, 0.006},
    {"ring0", "wrist", 0.216, 0.825, -0.012},
    {"ring1", "ring0", 0.227, 0.750, -0.015},
    {"ring2", "ring1", 0.230, 0.713, -0.016},
    {"ring3", "ring2", 0.232, 0.688, -0.016},
    {"pinky0", "wrist", 0.213, 0.825, -0.022},
    {"pinky1", "pinky0", 0.222, 0.760, -0.030},
    {"pinky2", "pinky1", 0.224, 0.733, -0.031},
    {"pinky3", "pinky2", 0.225, 0.714, -0.031},
};

// Spine from the pelvis up; each joint's parent is the one before it.
constexpr const char* kSpine[] = {"vl5", "vl4",  "vl3", "vl2", "vl1", "vt12", "vt11", "vt10", "vt9", "vt8", "vt7", "vt6",
                                  "vt5", "vt4",  "vt3", "vt2", "vt1", "vc7",  "vc6",  "vc5",  "vc4", "vc3", "vc2", "vc1",
                                  "skullbase"};

struct JointStore {
  std::vector<std::string> names, parents;
  std::vector<HanimJointDef> defs;
  JointStore() {
    auto add = [&](std::string n, std::string p, dvec3 c) {
      names.push_back(std::move(n));
      parents.push_back(std::move(p));
      centers.push_back(c);
    };
    add("HumanoidRoot", "", {0, 0.900, 0});
    add("sacroiliac", "HumanoidRoot", {0, 0.920, 0});
    // legs first (parents first order holds: every parent is listed before its child)
    for (const char* prefix : {"l_", "r_"}) {
      const double sx = prefix[0] == 'l' ? 1.0 : -1.0;
      for (const Side& s : kLeft) {
        const std::string parent(s.parent);
        if (parent == "vt1") continue;  // arms after the spine
        add(prefix + std::string(s.name), parent == "sacroiliac" ? parent : prefix + parent, {sx * s.x, s.y, s.z});
        if (std::string(s.name) == "metatarsal") break;
      }
    }
    double y = 0.960;
    for (size_t i = 0; i < std::size(kSpine); ++i) {
      add(kSpine[i], i == 0 ? "HumanoidRoot" : kSpine[i - 1], {0, y, i < 17 ? -0.02 : 0.0});
      y += 0.025;
    }
    for (const char* prefix : {"l_", "r_"}) {
      const double sx = prefix[0] == 'l' ? 1.0 : -1.0;
      bool arms = false;
      for (const Side& s : kLeft) {
        const std::string parent(s.parent);
        if (parent == "vt1") arms = true;
        if (!arms) continue;
        add(prefix + std::string(s.name), parent == "vt1" ? parent : prefix + parent, {sx * s.x, s.y, s.z});
      }
    }
    for (size_t i = 0; i < names.size(); ++i) defs.push_back({names[i], parents[i], centers[i]});
  }
  std::vector<dvec3> centers;
};

const JointStore& Store() {
  static const JointStore store;
  return store;
}

char AxisLetter(int axis) { return static_cast<char>('X' + (std::abs(axis) - 1)); }

}  // namespace

std::span<const HanimJointDef> DefaultHanimJoints() {
  const auto& d = Store().defs;
  return {d.data(), d.size()};
}

HanimBody MakeDefaultHanimBody(double scale) {
  HanimBody body;
  const auto joints = DefaultHanimJoints();
  for (size_t i = 0; i < joints.size(); ++i) {
    Bone b;
    b.id = static_cast<int>(i);
    b.name = std::string(joints[i].name);
    b.parent = joints[i].parent.empty() ? -1 : body.skeleton.IndexOfName(std::string(joints[i].parent));
    const dvec3 parent_c = b.parent < 0 ? dvec3(0.0) : joints[static_cast<size_t>(b.parent)].center;
    b.rest.translation = (joints[i].center - parent_c) * scale;
    body.skeleton.bones.push_back(b);
  }
  // per joint: its rotation BAPs in increasing number -> Euler slots
  std::vector<std::vector<int>> rot_baps(joints.size());
  for (int n = 1; n <= codec::kNumStandardBaps; ++n) {
    const codec::BapInfo& info = codec::Bap(n);
    const int bone = body.skeleton.IndexOfName(std::string(info.joint));
    if (bone < 0) continue;
    if (info.is_translation()) {
      const int comp = info.axis == codec::kBapTransX ? codec::kTx : info.axis == codec::kBapTransY ? codec::kTy : codec::kTz;
      body.slots[static_cast<size_t>(n)] = {bone, comp, codec::kBapTranslationUnit};
    } else {
      rot_baps[static_cast<size_t>(bone)].push_back(n);
    }
  }
  for (size_t j = 0; j < joints.size(); ++j) {
    std::string axes;
    for (int n : rot_baps[j]) {
      const char a = AxisLetter(codec::Bap(n).axis);
      body.slots[static_cast<size_t>(n)] = {static_cast<int>(j), codec::kRa + static_cast<int>(axes.size()),
                                           (codec::Bap(n).axis < 0 ? -1.0 : 1.0) * codec::kBapAngleUnit};
      axes.push_back(a);
    }
    for (char a : {'X', 'Y', 'Z'}) {
      if (axes.find(a) == std::string::npos) axes.push_back(a);
    }
    auto order = RotationOrderFromAxes(axes[0], axes[1], axes[2], true);
    body.skeleton.bones[j].rotation_order = order.ok() ? *order : 0;
    codec::BoneMask m = 0;
    for (size_t k = 0; k < rot_baps[j].size(); ++k) m = static_cast<codec::BoneMask>(m | (1u << (codec::kRa + k)));
    if (j == 0) m = static_cast<codec::BoneMask>(m | (1u << codec::kTx) | (1u << codec::kTy) | (1u << codec::kTz));
    body.skeleton.bones[j].animated = m;
  }
  return body;
}

Pose BapFrameToPose(const HanimBody& body, const codec::BapFrame& frame, const Pose& previous) {
  Pose pose = previous;
  if (pose.size() != body.skeleton.bones.size()) pose = RestPose(body.skeleton);
  for (int n = 1; n <= codec::kNumStandardBaps; ++n) {
    const BapSlot& s = body.slots[static_cast<size_t>(n)];
    if (s.bone < 0 || !frame.has(n)) continue;
    pose[static_cast<size_t>(s.bone)][static_cast<size_t>(s.component)] = s.scale * frame.at(n);
  }
  return pose;
}

Motion BapSequenceToMotion(const HanimBody& body, const codec::BapSequence& sequence) {
  Motion m;
  m.frame_time = sequence.fps > 0 ? 1.0 / sequence.fps : 1.0 / 25.0;
  Pose pose = RestPose(body.skeleton);
  for (const codec::BapFrame& f : sequence.frames) {
    while (static_cast<int>(m.frames.size()) < f.number) m.frames.push_back(pose);
    pose = BapFrameToPose(body, f, pose);
    m.frames.push_back(pose);
  }
  return m;
}

codec::BapFrame PoseToBapFrame(const HanimBody& body, const Pose& pose, int number) {
  codec::BapFrame f;
  f.number = number;
  for (int n = 1; n <= codec::kNumStandardBaps; ++n) {
    const BapSlot& s = body.slots[static_cast<size_t>(n)];
    if (s.bone < 0 || static_cast<size_t>(s.bone) >= pose.size()) continue;
    const double v = pose[static_cast<size_t>(s.bone)][static_cast<size_t>(s.component)] / s.scale;
    const double clamped = std::fmax(-2147483647.0, std::fmin(2147483647.0, std::round(v)));
    f.set(n, static_cast<int32_t>(clamped));
  }
  return f;
}

std::vector<glm::dquat> WorldRotations(const Skeleton& skeleton, const Pose& pose) {
  std::vector<glm::dquat> out(skeleton.bones.size());
  for (size_t i = 0; i < skeleton.bones.size(); ++i) {
    const Bone& b = skeleton.bones[i];
    const TransformFields t = AnimatedFields(b, pose[i]);
    const glm::dquat local = t.rotation;
    out[i] = b.parent < 0 ? local : out[static_cast<size_t>(b.parent)] * local;
  }
  return out;
}

}  // namespace bonestream::scene
