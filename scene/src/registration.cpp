// Bind poses in the SB rest fields; stream values across registrations (registration.hpp).
#include "bonestream/scene/registration.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <glm/gtc/quaternion.hpp>

#include "bonestream/scene/rotation.hpp"

namespace bonestream::scene {
namespace {

double MaxAbs(const glm::dmat3& a) {
  double m = 0.0;
  for (int c = 0; c < 3; ++c) {
    for (int r = 0; r < 3; ++r) m = std::max(m, std::abs(a[c][r]));
  }
  return m;
}

// Eigenvectors (columns of v) and eigenvalues of a symmetric 3x3 matrix, cyclic Jacobi.
void SymmetricEigen(glm::dmat3 a, glm::dmat3& v, glm::dvec3& values) {
  v = glm::dmat3(1.0);
  for (int sweep = 0; sweep < 60; ++sweep) {
    const double off = std::abs(a[1][0]) + std::abs(a[2][0]) + std::abs(a[2][1]);
    if (off == 0.0 || off < 1e-300) break;
    for (int p = 0; p < 2; ++p) {
      for (int q = p + 1; q < 3; ++q) {
        const double apq = a[q][p];
        if (apq == 0.0) continue;
        const double theta = (a[q][q] - a[p][p]) / (2.0 * apq);
        const double t = (theta >= 0 ? 1.0 : -1.0) / (std::abs(theta) + std::sqrt(theta * theta + 1.0));
        const double c = 1.0 / std::sqrt(t * t + 1.0), s = t * c;
        glm::dmat3 j(1.0);  // rotation in the p-q plane
        j[p][p] = c;
        j[q][q] = c;
        j[q][p] = s;
        j[p][q] = -s;
        a = glm::transpose(j) * a * j;
        a[q][p] = a[p][q] = 0.0;
        v = v * j;
      }
    }
  }
  values = {a[0][0], a[1][1], a[2][2]};
}

glm::dvec4 AxisAngle(const glm::dmat3& rotation) {
  return QuatToAxisAngle(glm::normalize(glm::quat_cast(rotation)));
}

}  // namespace

Result<TransformFields> DecomposeTransform(const glm::dmat4& m) {
  for (int c = 0; c < 4; ++c) {
    for (int r = 0; r < 4; ++r) {
      if (!std::isfinite(m[c][r])) return MakeError(ErrorCode::kCorrupt, "transform: a matrix entry is not finite");
    }
  }
  // Products of affine matrices leave rounding in the last row; more than that is projective.
  if (std::abs(m[0][3]) > 1e-9 || std::abs(m[1][3]) > 1e-9 || std::abs(m[2][3]) > 1e-9 || std::abs(m[3][3] - 1.0) > 1e-9) {
    return MakeError(ErrorCode::kCorrupt, "transform: the last row is not 0 0 0 1 (not an affine matrix)");
  }
  glm::dmat3 l(m);
  const double det = glm::determinant(l);
  const double size = MaxAbs(l);
  if (!(std::abs(det) > 1e-12 * size * size * size)) {
    return MakeError(ErrorCode::kCorrupt, "transform: the 3x3 part is singular (determinant " + std::to_string(det) + ")");
  }
  const double sign = det < 0 ? -1.0 : 1.0;
  l *= sign;
  // Polar decomposition by Newton's iteration Q <- (Q + Q^-T) / 2 (quadratic convergence).
  glm::dmat3 q = l;
  for (int k = 0; k < 100; ++k) {
    const glm::dmat3 next = 0.5 * (q + glm::transpose(glm::inverse(q)));
    const double change = MaxAbs(next - q);
    q = next;
    if (change <= 1e-16) break;
  }
  glm::dmat3 p = glm::transpose(q) * l;
  p = 0.5 * (p + glm::transpose(p));
  glm::dmat3 so(1.0);
  glm::dvec3 s{p[0][0], p[1][1], p[2][2]};
  const double off = std::abs(p[1][0]) + std::abs(p[2][0]) + std::abs(p[2][1]);
  if (off > 1e-15 * (std::abs(s.x) + std::abs(s.y) + std::abs(s.z))) {
    SymmetricEigen(p, so, s);
    if (glm::determinant(so) < 0) {
      so[2] = -so[2];
    }
  }
  TransformFields t;
  t.translation = glm::dvec3(m[3]);
  t.rotation = AxisAngleToQuat(AxisAngle(q));
  t.scale = sign * s;
  t.scale_orientation = AxisAngleToQuat(AxisAngle(so));
  return t;
}

BindPoseResult BindPoseModel(const SBSkinnedModel& model) {
  BindPoseResult out;
  out.model = model;
  bool any = false;
  for (const SBBone& b : model.bones) any = any || b.inverse_registration.has_value();
  if (!any) return out;
  const Skeleton skel = SkeletonOf(model);
  const std::vector<glm::dmat4> rest = WorldTransforms(skel, RestPose(skel));
  // The skin's size, for the translation tolerance.
  double size = 1.0;
  if (!model.skin_coord.empty()) {
    glm::dvec3 lo(std::numeric_limits<double>::infinity()), hi(-std::numeric_limits<double>::infinity());
    for (const auto& v : model.skin_coord) {
      lo = glm::min(lo, v);
      hi = glm::max(hi, v);
    }
    size = std::max(1e-12, glm::length(hi - lo));
  }
  const size_t n = model.bones.size();
  std::vector<glm::dmat4> effective(n, glm::dmat4(1.0));
  std::vector<bool> kept(n, true);
  for (size_t i = 0; i < n; ++i) {
    SBBone& b = out.model.bones[i];
    const int parent = b.parent >= 0 && b.parent < static_cast<int>(i) ? b.parent : -1;
    const bool parent_kept = parent < 0 || kept[static_cast<size_t>(parent)];
    const glm::dmat4 parent_world = parent < 0 ? glm::dmat4(1.0) : effective[static_cast<size_t>(parent)];
    glm::dmat4 target = rest[i];
    bool same = true;
    if (b.inverse_registration) {
      const glm::dmat4 k = rest[i] * *b.inverse_registration;
      const double lin = MaxAbs(glm::dmat3(k) - glm::dmat3(1.0)), trans = glm::length(glm::dvec3(k[3])) / size;
      out.rest_to_bind = std::max({out.rest_to_bind, lin, trans});
      same = lin <= 1e-12 && trans <= 1e-12;
      target = glm::inverse(*b.inverse_registration);
    }
    b.inverse_registration.reset();
    if (parent_kept && same) {
      effective[i] = rest[i];
      continue;
    }
    auto fields = DecomposeTransform(glm::inverse(parent_world) * target);
    if (!fields.ok()) {
      out.warnings.push_back("SBBone " + b.name + " (boneID " + std::to_string(b.bone_id) +
                             "): the bind pose cannot be written as rest fields (" + fields.error().message +
                             "); its rest pose is kept");
      effective[i] = parent_world * ComposeTransform(BoneTransformFields(b));
      continue;
    }
    kept[i] = false;
    ++out.rewritten_bones;
    b.translation = fields->translation;
    b.center = glm::dvec3(0.0);
    b.rotation = QuatToAxisAngle(fields->rotation);
    b.scale = fields->scale;
    b.scale_orientation = QuatToAxisAngle(fields->scale_orientation);
    effective[i] = parent_world * ComposeTransform(BoneTransformFields(b));
  }
  return out;
}

bool SameRegistration(const Bone& a, const Bone& b) {
  return a.rotation_order == b.rotation_order && a.rest.translation == b.rest.translation &&
         a.rest.center == b.rest.center && a.rest.rotation == b.rest.rotation && a.rest.scale == b.rest.scale &&
         a.rest.scale_orientation == b.rest.scale_orientation;
}

codec::BoneValues RebaseBoneValues(const Bone& from, const codec::BoneValues& values, const Bone& to) {
  using namespace codec;
  const TransformFields f = AnimatedFields(from, values);
  BoneValues v{};
  const glm::dvec3 t = f.translation - to.rest.translation;
  const glm::dvec3 r = QuatToEuler(glm::inverse(to.rest.rotation) * f.rotation, to.rotation_order);
  const glm::dvec3 s = f.scale - to.rest.scale;
  const glm::dvec4 so = QuatToAxisAngle(glm::inverse(to.rest.scale_orientation) * f.scale_orientation);
  const glm::dvec3 c = f.center - to.rest.center;
  for (int k = 0; k < 3; ++k) {
    v[static_cast<size_t>(kTx + k)] = t[k];
    v[static_cast<size_t>(kRa + k)] = r[k];
    v[static_cast<size_t>(kSx + k)] = s[k];
    v[static_cast<size_t>(kCx + k)] = c[k];
  }
  for (int k = 0; k < 4; ++k) v[static_cast<size_t>(kSoX + k)] = so[k];
  return v;
}

}  // namespace bonestream::scene
