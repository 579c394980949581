// Joint limit models: the SBBone yaw/pitch/roll box (the MPEG-4 case) and the anatomical
// joint models of Aubel's thesis (hinge / pivot, knee, ellipsoidal and saddle swing,
// ball-and-socket as swing-twist). Used by the IK solver (ik_job.hpp) and by the encoder's
// --clamp-joints (ClampMotion). scene/README.md "Joint limits" maps them to the SBBone fields.
//
// Every model bounds the rotation of a bone *relative to its rest registration* (the rotation a
// BBA stream carries, as a quaternion d: local rotation = rest rotation * d). The anatomical
// models are written in a joint frame: `frame` is its orientation in the bone's rest frame, and
// the model sees d' = frame^-1 * d * frame. In the joint frame X is the flexion axis and Z the
// bone's long (twist) axis:
//  * kHinge    1 DOF: R_x(a), a in [min, max]          (elbow flexion, finger joints)
//  * kPivot    1 DOF: R_z(a), a in [min, max]          (radio-ulnar twist, neck rotation)
//  * kKnee     2 DOF: R_z(g) * R_x(a), a in [flexion min, max], g in [twist_min(a), twist_max(a)],
//              the twist range a piecewise-linear function of the flexion (Aubel's knee)
//  * kSwingEllipse  2 DOF, no twist: the swing vector s = axis * angle (perpendicular to Z)
//              inside the ellipse (s.x / a)^2 + (s.y / b)^2 <= 1 (wrist, ankle)
//  * kSaddle   2 DOF, no twist: R_x(a) * R_y(b), a and b in their own ranges (thumb CMC)
//  * kBallSocket    3 DOF swing-twist: d' = swing * twist (twist about Z); the swing carries the
//              Z axis to a direction that must lie inside a spherical polygon (star-shaped
//              around +Z, vertices counter-clockwise seen from outside), and the twist range
//              depends on the swing: it is interpolated from the range at the centre (+Z) to the
//              ranges at the polygon's vertices (shoulder, hip)
//  * kEulerBox the SBBone limits: the Euler angles of d in the bone's rotationOrder, every angle
//              about X in the yaw range, about Y in pitch, about Z in roll (absent = free).
//              `frame` is ignored (the SBBone limits are in the bone's own frame).
// Clamp returns d itself when it is inside, otherwise a rotation inside the limits: the box and
// 1-DOF ranges clamp their angles; the knee and saddle project d onto their 2-DOF family and
// clamp; the ellipse scales the swing vector radially onto the ellipse; the ball-and-socket
// moves the swing direction to the closest point of the polygon boundary (great-circle arcs),
// then clamps the twist. Every Clamp result satisfies Contains (tolerance 1e-9).
#pragma once

#include <array>
#include <string>
#include <vector>

#include <glm/glm.hpp>
#include <glm/gtc/quaternion.hpp>

#include "bonestream/codec/status.hpp"
#include "bonestream/scene/skeleton.hpp"

namespace bonestream::scene {

enum class JointKind { kEulerBox, kHinge, kPivot, kKnee, kSwingEllipse, kSaddle, kBallSocket };

// "euler_box", "hinge", "pivot", "knee", "swing_ellipse", "saddle", "ball_socket".
const char* JointKindName(JointKind kind);

struct KneeTwistKey {
  double flexion = 0;  // rad
  double twist_min = 0, twist_max = 0;
};

struct SwingPolygonVertex {
  glm::dvec3 direction{0, 0, 1};  // where the swing may carry +Z (joint frame; normalized on use)
  double twist_min = 0, twist_max = 0;
};

struct JointModel {
  JointKind kind = JointKind::kEulerBox;
  glm::dquat frame{1, 0, 0, 0};  // joint frame in the bone's rest frame (not kEulerBox)

  // kEulerBox: the SBBone fields (IkFields::has_rotation / rotation) and the bone's order.
  int rotation_order = 0;
  std::array<bool, 3> has_limit{};
  std::array<glm::dvec2, 3> limit{};  // about X (yaw), Y (pitch), Z (roll)

  // kHinge, kPivot: the angle range; kKnee: the flexion range; kSaddle: range about X.
  glm::dvec2 range{0, 0};
  // kSaddle: the range about Y.
  glm::dvec2 range2{0, 0};
  // kKnee: twist range as a function of flexion (sorted by flexion; clamped outside).
  std::vector<KneeTwistKey> knee_twist;
  // kSwingEllipse: the semi-axes (rad) of the swing vector's ellipse along X and Y.
  double ellipse_x = 0, ellipse_y = 0;
  // kBallSocket: the swing polygon and the twist range at the centre (no swing).
  std::vector<SwingPolygonVertex> polygon;
  glm::dvec2 centre_twist{0, 0};

  // Structure checks (ranges sorted, knee keys sorted, polygon of >= 3 vertices around +Z...).
  Status Validate() const;
  // True when d (relative to rest) satisfies the model within `tolerance` (rad).
  bool Contains(const glm::dquat& d, double tolerance = 1e-9) const;
  // The rotation inside the limits (see above); d itself when inside.
  glm::dquat Clamp(const glm::dquat& d) const;

  // kBallSocket: the twist range allowed at this swing direction (joint frame), and whether
  // the direction is inside the polygon.
  glm::dvec2 TwistRangeAt(const glm::dvec3& direction) const;
  bool SwingInside(const glm::dvec3& direction, double tolerance = 1e-9) const;
};

// The SBBone box of a skeleton bone: kEulerBox with the bone's order and ik rotation limits.
JointModel EulerBoxOf(const Bone& bone);

// Swing-twist decomposition about `axis` (unit): d = swing * twist, twist a rotation about
// axis, swing a rotation about an axis perpendicular to it.
void SwingTwist(const glm::dquat& d, const glm::dvec3& axis, glm::dquat* swing, glm::dquat* twist);

// Joint models per bone (Skeleton::bones order); a bone without an entry uses its SBBone box.
struct JointModels {
  std::vector<std::vector<JointModel>> per_bone;  // empty entry: the SBBone box alone
};

// Clamps every frame of `motion` to the limits: rotations through each bone's models (its
// SBBone box first, then every extra model in turn), translation deltas to the SBBone
// translation limits. Returns the number of bone-frames that changed.
size_t ClampMotion(const Skeleton& skeleton, const JointModels& models, Motion* motion);

// Joint models from JSON: {"joints": [{"bone": "l_elbow" | ID, "kind": "hinge", "frame": [x y z angle],
// "range": [min, max], ...}]} (angles in radians). Bones are matched by name, then by ID.
// scene/README.md "Joint limits" has the fields of every kind.
Result<JointModels> ParseJointModels(const std::string& json_text, const Skeleton& skeleton, const std::string& name);
Result<JointModels> ReadJointModels(const std::string& path, const Skeleton& skeleton);

}  // namespace bonestream::scene
