// Joint limit models (joint_limits.hpp).
#include "bonestream/scene/joint_limits.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <numbers>
#include <sstream>

#include <nlohmann/json.hpp>

#include "bonestream/scene/rotation.hpp"

namespace bonestream::scene {
namespace {

constexpr double kPi = std::numbers::pi;

double Clamp1(double v, glm::dvec2 r) { return std::min(std::max(v, r.x), r.y); }
bool In1(double v, glm::dvec2 r, double tol) { return v >= r.x - tol && v <= r.y + tol; }

glm::dquat AxisQuat(int axis, double angle) {
  glm::dvec3 a(0.0);
  a[axis] = 1.0;
  return glm::angleAxis(angle, a);
}

// The angle of a rotation about one coordinate axis (the twist part), in (-pi, pi].
double TwistAngle(const glm::dquat& q, int axis) {
  const double c = axis == 0 ? q.x : axis == 1 ? q.y : q.z;
  double a = 2.0 * std::atan2(c, q.w);
  if (a > kPi) a -= 2 * kPi;
  if (a <= -kPi) a += 2 * kPi;
  return a;
}

double RotationAngle(const glm::dquat& q) {
  const double s = glm::length(glm::dvec3(q.x, q.y, q.z));
  return 2.0 * std::atan2(s, std::abs(q.w));
}

double Angle(const glm::dvec3& a, const glm::dvec3& b) {
  return std::atan2(glm::length(glm::cross(a, b)), glm::dot(a, b));
}

// Shortest-arc rotation carrying unit vector a to unit vector b.
glm::dquat Arc(const glm::dvec3& a, const glm::dvec3& b) {
  const glm::dvec3 c = glm::cross(a, b);
  const double d = glm::dot(a, b);
  if (d < -1.0 + 1e-15) {
    // opposite: any perpendicular axis
    glm::dvec3 p = std::abs(a.x) < 0.9 ? glm::cross(a, glm::dvec3(1, 0, 0)) : glm::cross(a, glm::dvec3(0, 1, 0));
    return glm::angleAxis(kPi, glm::normalize(p));
  }
  return glm::normalize(glm::dquat(1.0 + d, c.x, c.y, c.z));
}

glm::dvec2 Lerp(glm::dvec2 a, glm::dvec2 b, double t) { return a + (b - a) * t; }

// Azimuth of a direction around +Z.
double Azimuth(const glm::dvec3& d) { return std::atan2(d.y, d.x); }

double Wrap2Pi(double a) {
  a = std::fmod(a, 2 * kPi);
  return a < 0 ? a + 2 * kPi : a;
}

// The closest point of the great-circle arc a..b (unit, less than pi apart) to unit d.
glm::dvec3 ClosestOnArc(const glm::dvec3& a, const glm::dvec3& b, const glm::dvec3& d) {
  const glm::dvec3 n = glm::normalize(glm::cross(a, b));
  const glm::dvec3 p0 = d - glm::dot(d, n) * n;
  if (glm::length(p0) > 1e-12) {
    const glm::dvec3 p = glm::normalize(p0);
    if (glm::dot(glm::cross(a, p), n) >= 0 && glm::dot(glm::cross(p, b), n) >= 0) return p;
  }
  return glm::dot(a, d) >= glm::dot(b, d) ? a : b;
}

}  // namespace

const char* JointKindName(JointKind kind) {
  switch (kind) {
    case JointKind::kEulerBox: return "euler_box";
    case JointKind::kHinge: return "hinge";
    case JointKind::kPivot: return "pivot";
    case JointKind::kKnee: return "knee";
    case JointKind::kSwingEllipse: return "swing_ellipse";
    case JointKind::kSaddle: return "saddle";
    case JointKind::kBallSocket: return "ball_socket";
  }
  return "?";
}

void SwingTwist(const glm::dquat& d, const glm::dvec3& axis, glm::dquat* swing, glm::dquat* twist) {
  const glm::dvec3 v(d.x, d.y, d.z);
  const glm::dvec3 p = glm::dot(v, axis) * axis;
  glm::dquat t(d.w, p.x, p.y, p.z);
  const double len = std::sqrt(t.w * t.w + glm::dot(p, p));
  t = len < 1e-15 ? glm::dquat(1, 0, 0, 0) : glm::dquat(t.w / len, t.x / len, t.y / len, t.z / len);
  *twist = t;
  *swing = d * glm::conjugate(t);
}

JointModel EulerBoxOf(const Bone& bone) {
  JointModel m;
  m.kind = JointKind::kEulerBox;
  m.rotation_order = bone.rotation_order;
  m.has_limit = bone.ik.has_rotation;
  m.limit = bone.ik.rotation;
  return m;
}

Status JointModel::Validate() const {
  const std::string where = std::string(JointKindName(kind)) + " joint: ";
  auto sorted = [&](glm::dvec2 r, const char* what) -> Status {
    if (!(r.x <= r.y) || !std::isfinite(r.x) || !std::isfinite(r.y))
      return MakeError(ErrorCode::kInvalidArgument, where + what + " [" + std::to_string(r.x) + ", " + std::to_string(r.y) +
                                                        "]: expected finite min <= max");
    return Status::Ok();
  };
  switch (kind) {
    case JointKind::kEulerBox:
      if (rotation_order < 0 || rotation_order >= kRotationOrderCount)
        return MakeError(ErrorCode::kOutOfRange, where + "rotationOrder " + std::to_string(rotation_order) + ", expected 0..23");
      for (int k = 0; k < 3; ++k)
        if (has_limit[k]) BS_RETURN_IF_ERROR(sorted(limit[k], "limit"));
      return Status::Ok();
    case JointKind::kHinge:
    case JointKind::kPivot:
      return sorted(range, "range");
    case JointKind::kKnee:
      BS_RETURN_IF_ERROR(sorted(range, "flexion"));
      if (knee_twist.empty()) return MakeError(ErrorCode::kInvalidArgument, where + "no twist keys (flexion, min, max)");
      for (size_t i = 0; i < knee_twist.size(); ++i) {
        BS_RETURN_IF_ERROR(sorted({knee_twist[i].twist_min, knee_twist[i].twist_max}, "twist"));
        if (i > 0 && !(knee_twist[i].flexion > knee_twist[i - 1].flexion))
          return MakeError(ErrorCode::kInvalidArgument, where + "twist key " + std::to_string(i) + ": flexion values must increase");
      }
      return Status::Ok();
    case JointKind::kSwingEllipse:
      if (!(ellipse_x > 0 && ellipse_y > 0 && ellipse_x <= kPi && ellipse_y <= kPi))
        return MakeError(ErrorCode::kInvalidArgument, where + "ellipse semi-axes must lie in (0, pi]");
      return Status::Ok();
    case JointKind::kSaddle:
      BS_RETURN_IF_ERROR(sorted(range, "range about X"));
      return sorted(range2, "range about Y");
    case JointKind::kBallSocket: {
      BS_RETURN_IF_ERROR(sorted(centre_twist, "centre twist"));
      if (polygon.size() < 3) return MakeError(ErrorCode::kInvalidArgument, where + "the swing polygon needs at least 3 vertices");
      double turn = 0;
      const glm::dvec3 c(0, 0, 1);
      for (size_t i = 0; i < polygon.size(); ++i) {
        const auto& a = polygon[i];
        const auto& b = polygon[(i + 1) % polygon.size()];
        BS_RETURN_IF_ERROR(sorted({a.twist_min, a.twist_max}, "vertex twist"));
        const double la = glm::length(a.direction), lb = glm::length(b.direction);
        if (!(la > 0) || !(lb > 0)) return MakeError(ErrorCode::kInvalidArgument, where + "zero polygon direction");
        const glm::dvec3 ua = a.direction / la, ub = b.direction / lb;
        const double ang = Angle(c, ua);
        if (ang < 1e-9 || ang > kPi - 1e-9)
          return MakeError(ErrorCode::kInvalidArgument, where + "polygon vertex " + std::to_string(i) + " lies on the twist axis");
        const double step = Wrap2Pi(Azimuth(ub) - Azimuth(ua));
        if (!(step > 1e-12 && step < kPi))
          return MakeError(ErrorCode::kInvalidArgument, where + "polygon vertices must turn counter-clockwise around +Z, less than pi apart (vertex " +
                                                            std::to_string(i) + ")");
        if (!(glm::dot(glm::cross(ua, ub), c) > 0))
          return MakeError(ErrorCode::kInvalidArgument, where + "edge " + std::to_string(i) + " does not keep +Z inside the polygon");
        turn += step;
      }
      if (std::abs(turn - 2 * kPi) > 1e-9)
        return MakeError(ErrorCode::kInvalidArgument, where + "the polygon must go once around +Z");
      return Status::Ok();
    }
  }
  return Status::Ok();
}

namespace {

// The polygon sector holding direction d (unit, not +Z): index i of the edge i..i+1.
size_t SectorOf(const std::vector<SwingPolygonVertex>& poly, const glm::dvec3& d) {
  const double az = Azimuth(d);
  for (size_t i = 0; i < poly.size(); ++i) {
    const double a0 = Azimuth(poly[i].direction);
    const double a1 = Azimuth(poly[(i + 1) % poly.size()].direction);
    if (Wrap2Pi(az - a0) <= Wrap2Pi(a1 - a0)) return i;
  }
  return poly.size() - 1;
}

}  // namespace

bool JointModel::SwingInside(const glm::dvec3& direction, double tolerance) const {
  const glm::dvec3 d = glm::normalize(direction);
  if (glm::length(glm::dvec3(d.x, d.y, 0.0)) < 1e-12) return d.z > 0;
  const size_t i = SectorOf(polygon, d);
  const glm::dvec3 a = glm::normalize(polygon[i].direction);
  const glm::dvec3 b = glm::normalize(polygon[(i + 1) % polygon.size()].direction);
  return glm::dot(glm::normalize(glm::cross(a, b)), d) >= -tolerance;
}

glm::dvec2 JointModel::TwistRangeAt(const glm::dvec3& direction) const {
  const glm::dvec3 c(0, 0, 1);
  const glm::dvec3 d = glm::normalize(direction);
  if (glm::length(glm::dvec3(d.x, d.y, 0.0)) < 1e-12) return centre_twist;
  const size_t i = SectorOf(polygon, d);
  const SwingPolygonVertex& va = polygon[i];
  const SwingPolygonVertex& vb = polygon[(i + 1) % polygon.size()];
  const glm::dvec3 a = glm::normalize(va.direction), b = glm::normalize(vb.direction);
  // boundary point p on edge a..b along the great circle from c through d
  const glm::dvec3 n = glm::cross(a, b), m = glm::cross(c, d);
  glm::dvec3 p = glm::cross(n, m);
  if (glm::length(p) < 1e-15) {
    p = a;
  } else {
    p = glm::normalize(p);
    if (glm::dot(p, a + b) < 0) p = -p;
  }
  const double edge = Angle(a, b);
  const double u = edge > 0 ? std::clamp(Angle(a, p) / edge, 0.0, 1.0) : 0.0;
  const double reach = Angle(c, p);
  const double f = reach > 0 ? std::clamp(Angle(c, d) / reach, 0.0, 1.0) : 1.0;
  const glm::dvec2 at_edge = Lerp({va.twist_min, va.twist_max}, {vb.twist_min, vb.twist_max}, u);
  return Lerp(centre_twist, at_edge, f);
}

namespace {

// Euler angles of the knee (ZXYr) and saddle (XYZr) families.
int OrderOf(char a, char b, char c) { return RotationOrderFromAxes(a, b, c, true).value(); }

glm::dvec2 KneeTwistRange(const std::vector<KneeTwistKey>& keys, double flexion) {
  if (flexion <= keys.front().flexion) return {keys.front().twist_min, keys.front().twist_max};
  if (flexion >= keys.back().flexion) return {keys.back().twist_min, keys.back().twist_max};
  for (size_t i = 1; i < keys.size(); ++i) {
    if (flexion <= keys[i].flexion) {
      const double t = (flexion - keys[i - 1].flexion) / (keys[i].flexion - keys[i - 1].flexion);
      return Lerp({keys[i - 1].twist_min, keys[i - 1].twist_max}, {keys[i].twist_min, keys[i].twist_max}, t);
    }
  }
  return {keys.back().twist_min, keys.back().twist_max};
}

glm::dvec2 SwingVector(const glm::dquat& swing) {
  const glm::dquat s = swing.w < 0 ? -swing : swing;
  const glm::dvec3 v(s.x, s.y, s.z);
  const double len = glm::length(v);
  if (len < 1e-15) return {0, 0};
  const double angle = 2.0 * std::atan2(len, s.w);
  return glm::dvec2(v.x, v.y) / len * angle;
}

glm::dquat FromSwingVector(glm::dvec2 s) {
  const double angle = glm::length(s);
  if (angle < 1e-15) return {1, 0, 0, 0};
  return glm::angleAxis(angle, glm::dvec3(s / angle, 0.0));
}

double WrapPi(double a) {
  a = std::fmod(a + kPi, 2 * kPi);
  if (a < 0) a += 2 * kPi;
  return a - kPi;
}

// The Euler triples of d in `order`: QuatToEuler's, and the other triple that gives the same
// rotation (a0 + pi, pi - a1 or -a1, a2 + pi), each wrapped to (-pi, pi].
std::vector<glm::dvec3> EulerTriples(const glm::dquat& d, int order) {
  const glm::dvec3 e = QuatToEuler(d, order);
  std::vector<glm::dvec3> out{e};
  for (const glm::dvec3& alt : {glm::dvec3(e[0] + kPi, kPi - e[1], e[2] + kPi), glm::dvec3(e[0] + kPi, -e[1], e[2] + kPi)}) {
    const glm::dvec3 w(WrapPi(alt[0]), WrapPi(alt[1]), WrapPi(alt[2]));
    if (std::abs(std::abs(glm::dot(EulerToQuat(w, order), d)) - 1.0) < 1e-12) {
      out.push_back(w);
      break;
    }
  }
  return out;
}

bool SameRotation(const glm::dquat& a, const glm::dquat& b, double tol) {
  return RotationAngle(glm::conjugate(a) * b) <= tol;
}

}  // namespace

bool JointModel::Contains(const glm::dquat& d_in, double tol) const {
  const glm::dquat d = glm::normalize(d_in);
  if (kind == JointKind::kEulerBox) {
    const std::string name = RotationOrderName(rotation_order);
    for (const glm::dvec3& e : EulerTriples(d, rotation_order)) {
      bool inside = true;
      for (int k = 0; k < 3; ++k) {
        const int axis = name[static_cast<size_t>(k)] - 'X';
        if (has_limit[static_cast<size_t>(axis)] && !In1(e[k], limit[static_cast<size_t>(axis)], tol)) inside = false;
      }
      if (inside) return true;
    }
    return false;
  }
  const glm::dquat q = glm::conjugate(frame) * d * frame;
  switch (kind) {
    case JointKind::kHinge:
    case JointKind::kPivot: {
      const int axis = kind == JointKind::kHinge ? 0 : 2;
      const double a = TwistAngle(q, axis);
      return In1(a, range, tol) && SameRotation(q, AxisQuat(axis, a), tol);
    }
    case JointKind::kKnee: {
      const glm::dvec3 e = QuatToEuler(q, OrderOf('Z', 'X', 'Y'));
      return std::abs(e[2]) <= tol && In1(e[1], range, tol) && In1(e[0], KneeTwistRange(knee_twist, e[1]), tol);
    }
    case JointKind::kSaddle: {
      const glm::dvec3 e = QuatToEuler(q, OrderOf('X', 'Y', 'Z'));
      return std::abs(e[2]) <= tol && In1(e[0], range, tol) && In1(e[1], range2, tol);
    }
    case JointKind::kSwingEllipse: {
      glm::dquat swing, twist;
      SwingTwist(q, {0, 0, 1}, &swing, &twist);
      const glm::dvec2 s = SwingVector(swing);
      const double r = std::hypot(s.x / ellipse_x, s.y / ellipse_y);
      return RotationAngle(twist) <= tol && r <= 1.0 + tol;
    }
    case JointKind::kBallSocket: {
      glm::dquat swing, twist;
      SwingTwist(q, {0, 0, 1}, &swing, &twist);
      const glm::dvec3 dir = swing * glm::dvec3(0, 0, 1);
      if (!SwingInside(dir, tol)) return false;
      return In1(TwistAngle(twist, 2), TwistRangeAt(dir), tol);
    }
    case JointKind::kEulerBox:
      break;
  }
  return true;
}

glm::dquat JointModel::Clamp(const glm::dquat& d_in) const {
  const glm::dquat d = glm::normalize(d_in);
  if (Contains(d, 0.0)) return d;
  if (kind == JointKind::kEulerBox) {
    // clamp each equivalent triple; keep the result nearest to d
    const std::string name = RotationOrderName(rotation_order);
    glm::dquat best = d;
    double best_dot = -1;
    for (glm::dvec3 e : EulerTriples(d, rotation_order)) {
      for (int k = 0; k < 3; ++k) {
        const size_t axis = static_cast<size_t>(name[static_cast<size_t>(k)] - 'X');
        if (has_limit[axis]) e[k] = Clamp1(e[k], limit[axis]);
      }
      const glm::dquat q = EulerToQuat(e, rotation_order);
      const double dot = std::abs(glm::dot(q, d));
      if (dot > best_dot) best_dot = dot, best = q;
    }
    return best;
  }
  const glm::dquat q = glm::conjugate(frame) * d * frame;
  glm::dquat r = q;
  switch (kind) {
    case JointKind::kHinge:
    case JointKind::kPivot: {
      const int axis = kind == JointKind::kHinge ? 0 : 2;
      r = AxisQuat(axis, Clamp1(TwistAngle(q, axis), range));
      break;
    }
    case JointKind::kKnee: {
      const int order = OrderOf('Z', 'X', 'Y');
      glm::dvec3 e = QuatToEuler(q, order);
      e[2] = 0;
      e[1] = Clamp1(e[1], range);
      e[0] = Clamp1(e[0], KneeTwistRange(knee_twist, e[1]));
      r = EulerToQuat(e, order);
      break;
    }
    case JointKind::kSaddle: {
      const int order = OrderOf('X', 'Y', 'Z');
      glm::dvec3 e = QuatToEuler(q, order);
      e[2] = 0;
      e[0] = Clamp1(e[0], range);
      e[1] = Clamp1(e[1], range2);
      r = EulerToQuat(e, order);
      break;
    }
    case JointKind::kSwingEllipse: {
      glm::dquat swing, twist;
      SwingTwist(q, {0, 0, 1}, &swing, &twist);
      glm::dvec2 s = SwingVector(swing);
      const double k = std::hypot(s.x / ellipse_x, s.y / ellipse_y);
      if (k > 1.0) s /= k;
      r = FromSwingVector(s);
      break;
    }
    case JointKind::kBallSocket: {
      glm::dquat swing, twist;
      SwingTwist(q, {0, 0, 1}, &swing, &twist);
      glm::dvec3 dir = swing * glm::dvec3(0, 0, 1);
      if (!SwingInside(dir, 0.0)) {
        glm::dvec3 best = glm::normalize(polygon[0].direction);
        for (size_t i = 0; i < polygon.size(); ++i) {
          const glm::dvec3 p = ClosestOnArc(glm::normalize(polygon[i].direction),
                                            glm::normalize(polygon[(i + 1) % polygon.size()].direction), dir);
          if (glm::dot(p, dir) > glm::dot(best, dir)) best = p;
        }
        dir = best;
        swing = Arc({0, 0, 1}, dir);
      }
      const double t = Clamp1(TwistAngle(twist, 2), TwistRangeAt(dir));
      r = swing * AxisQuat(2, t);
      break;
    }
    case JointKind::kEulerBox:
      break;
  }
  return glm::normalize(frame * r * glm::conjugate(frame));
}

size_t ClampMotion(const Skeleton& skeleton, const JointModels& models, Motion* motion) {
  using namespace codec;
  size_t changed = 0;
  for (Pose& pose : motion->frames) {
    for (size_t i = 0; i < skeleton.bones.size() && i < pose.size(); ++i) {
      const Bone& b = skeleton.bones[i];
      BoneValues& v = pose[i];
      const BoneValues before = v;
      const std::string name = RotationOrderName(b.rotation_order);
      for (int k = 0; k < 3; ++k) {
        const size_t axis = static_cast<size_t>(name[static_cast<size_t>(k)] - 'X');
        if (b.ik.has_rotation[axis]) v[static_cast<size_t>(kRa + k)] = Clamp1(v[static_cast<size_t>(kRa + k)], b.ik.rotation[axis]);
        if (b.ik.has_translation[static_cast<size_t>(k)])
          v[static_cast<size_t>(kTx + k)] = Clamp1(v[static_cast<size_t>(kTx + k)], b.ik.translation[static_cast<size_t>(k)]);
      }
      if (i < models.per_bone.size() && !models.per_bone[i].empty()) {
        const glm::dvec3 e0(v[kRa], v[kRb], v[kRc]);
        glm::dquat q = EulerToQuat(e0, b.rotation_order);
        bool moved = false;
        for (const JointModel& m : models.per_bone[i]) {
          if (!m.Contains(q, 1e-12)) {
            q = m.Clamp(q);
            moved = true;
          }
        }
        if (moved) {
          glm::dvec3 e = QuatToEuler(q, b.rotation_order);
          // keep the track's unwrapping: the multiple of 2 pi nearest the old angle
          for (int k = 0; k < 3; ++k) e[k] += 2 * kPi * std::round((e0[k] - e[k]) / (2 * kPi));
          v[kRa] = e[0], v[kRb] = e[1], v[kRc] = e[2];
        }
      }
      if (v != before) ++changed;
    }
  }
  return changed;
}

namespace {

Result<glm::dvec2> Pair(const nlohmann::json& j, const char* key, const std::string& where) {
  if (!j.contains(key) || !j[key].is_array() || j[key].size() != 2 || !j[key][0].is_number() || !j[key][1].is_number())
    return MakeError(ErrorCode::kInvalidArgument, where + "\"" + key + "\": expected [min, max]");
  return glm::dvec2(j[key][0].get<double>(), j[key][1].get<double>());
}

Result<std::vector<double>> Numbers(const nlohmann::json& j, size_t n, const std::string& where) {
  if (!j.is_array() || j.size() != n) return MakeError(ErrorCode::kInvalidArgument, where + "expected " + std::to_string(n) + " numbers");
  std::vector<double> out;
  for (const auto& x : j) {
    if (!x.is_number()) return MakeError(ErrorCode::kInvalidArgument, where + "expected numbers");
    out.push_back(x.get<double>());
  }
  return out;
}

}  // namespace

Result<JointModels> ParseJointModels(const std::string& json_text, const Skeleton& skeleton, const std::string& name) {
  nlohmann::json doc;
  try {
    doc = nlohmann::json::parse(json_text);
  } catch (const nlohmann::json::parse_error& e) {
    return MakeError(ErrorCode::kParse, name + ": byte " + std::to_string(e.byte) + ": not JSON (" + e.what() + ")");
  }
  if (!doc.is_object() || !doc.contains("joints") || !doc["joints"].is_array())
    return MakeError(ErrorCode::kParse, name + ": expected an object with a \"joints\" array");
  JointModels out;
  out.per_bone.resize(skeleton.bones.size());
  for (size_t n = 0; n < doc["joints"].size(); ++n) {
    const nlohmann::json& j = doc["joints"][n];
    const std::string where = name + ": joints[" + std::to_string(n) + "]: ";
    if (!j.is_object()) return MakeError(ErrorCode::kParse, where + "expected an object");
    int bone = -1;
    if (j.contains("bone") && j["bone"].is_string()) {
      bone = skeleton.IndexOfName(j["bone"].get<std::string>());
    } else if (j.contains("bone") && j["bone"].is_number_integer()) {
      bone = skeleton.IndexOfId(j["bone"].get<int>());
    } else {
      return MakeError(ErrorCode::kParse, where + "\"bone\": expected a bone name or boneID");
    }
    if (bone < 0) return MakeError(ErrorCode::kInvalidArgument, where + "the skeleton has no bone " + j["bone"].dump());
    const std::string kind = j.value("kind", "");
    JointModel m;
    if (j.contains("frame")) {
      BS_ASSIGN_OR_RETURN(std::vector<double> f, Numbers(j["frame"], 4, where + "\"frame\" (x y z angle): "));
      m.frame = AxisAngleToQuat({f[0], f[1], f[2], f[3]});
    }
    if (kind == "euler_box") {
      m.kind = JointKind::kEulerBox;
      m.rotation_order = skeleton.bones[static_cast<size_t>(bone)].rotation_order;
      const char* keys[3] = {"yaw", "pitch", "roll"};
      for (size_t k = 0; k < 3; ++k) {
        if (!j.contains(keys[k])) continue;
        BS_ASSIGN_OR_RETURN(m.limit[k], Pair(j, keys[k], where));
        m.has_limit[k] = true;
      }
    } else if (kind == "hinge" || kind == "pivot") {
      m.kind = kind == "hinge" ? JointKind::kHinge : JointKind::kPivot;
      BS_ASSIGN_OR_RETURN(m.range, Pair(j, "range", where));
    } else if (kind == "knee") {
      m.kind = JointKind::kKnee;
      BS_ASSIGN_OR_RETURN(m.range, Pair(j, "flexion", where));
      if (!j.contains("twist") || !j["twist"].is_array())
        return MakeError(ErrorCode::kParse, where + "\"twist\": expected [[flexion, min, max], ...]");
      for (const auto& k : j["twist"]) {
        BS_ASSIGN_OR_RETURN(std::vector<double> t, Numbers(k, 3, where + "\"twist\" key: "));
        m.knee_twist.push_back({t[0], t[1], t[2]});
      }
    } else if (kind == "swing_ellipse") {
      m.kind = JointKind::kSwingEllipse;
      BS_ASSIGN_OR_RETURN(glm::dvec2 e, Pair(j, "ellipse", where));
      m.ellipse_x = e.x, m.ellipse_y = e.y;
    } else if (kind == "saddle") {
      m.kind = JointKind::kSaddle;
      BS_ASSIGN_OR_RETURN(m.range, Pair(j, "x", where));
      BS_ASSIGN_OR_RETURN(m.range2, Pair(j, "y", where));
    } else if (kind == "ball_socket") {
      m.kind = JointKind::kBallSocket;
      BS_ASSIGN_OR_RETURN(m.centre_twist, Pair(j, "twist", where));
      if (!j.contains("polygon") || !j["polygon"].is_array())
        return MakeError(ErrorCode::kParse, where + "\"polygon\": expected [[x, y, z, twist_min, twist_max], ...]");
      for (const auto& k : j["polygon"]) {
        BS_ASSIGN_OR_RETURN(std::vector<double> t, Numbers(k, 5, where + "\"polygon\" vertex: "));
        m.polygon.push_back({{t[0], t[1], t[2]}, t[3], t[4]});
      }
    } else {
      return MakeError(ErrorCode::kInvalidArgument, where + "\"kind\": \"" + kind +
                                                        "\", expected euler_box, hinge, pivot, knee, swing_ellipse, saddle or ball_socket");
    }
    BS_RETURN_IF_ERROR(m.Validate().WithContext(where));
    out.per_bone[static_cast<size_t>(bone)].push_back(std::move(m));
  }
  return out;
}

Result<JointModels> ReadJointModels(const std::string& path, const Skeleton& skeleton) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return MakeError(ErrorCode::kIo, path + ": cannot open");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ParseJointModels(ss.str(), skeleton, path);
}

}  // namespace bonestream::scene
