// glTF animation sampling: tracks -> values at a time -> SB poses (deltas to the rest
// registration) -> a Motion at a frame rate; LoadGltfClip for the BBA encoder.
#include <algorithm>
#include <cmath>
#include <numbers>

#include "bonestream/scene/gltf_io.hpp"
#include "bonestream/scene/rotation.hpp"

namespace bonestream::scene {
namespace {

constexpr double kPi = std::numbers::pi;

int ComponentsOf(GltfPath p) { return p == GltfPath::kRotation ? 4 : 3; }

glm::dquat QuatFromXyzw(const double* v) { return glm::dquat(v[3], v[0], v[1], v[2]); }

glm::dquat NormalizedOrIdentity(const glm::dquat& q) {
  const double len = glm::length(q);
  if (!(len > 1e-300) || !std::isfinite(len)) return glm::dquat(1.0, 0.0, 0.0, 0.0);
  return q / len;
}

// Shortest-arc spherical interpolation between unit quaternions.
glm::dquat Slerp(glm::dquat a, glm::dquat b, double u) {
  double d = glm::dot(a, b);
  if (d < 0) {
    b = -b;
    d = -d;
  }
  if (d > 1.0 - 1e-12) return NormalizedOrIdentity(a * (1.0 - u) + b * u);
  const double theta = std::acos(std::min(d, 1.0));
  const double s = std::sin(theta);
  return a * (std::sin((1.0 - u) * theta) / s) + b * (std::sin(u * theta) / s);
}

double Wrap(double x, double reference) {
  return x + 2.0 * kPi * std::round((reference - x) / (2.0 * kPi));
}

double MaxAbsDiff(const glm::dmat3& a, const glm::dmat3& b) {
  double e = 0.0;
  for (int c = 0; c < 3; ++c)
    for (int r = 0; r < 3; ++r) e = std::max(e, std::abs(a[c][r] - b[c][r]));
  return e;
}

// The Euler triple of `q` in `order` closest to `prev` (both equivalent triples considered,
// each angle unwrapped by multiples of 2 pi towards `prev`).
glm::dvec3 ContinuousEuler(const glm::dquat& q, int order, const glm::dvec3& prev) {
  const glm::dvec3 e = QuatToEuler(q, order);
  const glm::dmat3 target = EulerToMatrix(e, order);
  std::vector<glm::dvec3> candidates = {e};
  for (const glm::dvec3& alt : {glm::dvec3(e.x + kPi, kPi - e.y, e.z + kPi), glm::dvec3(e.x + kPi, -e.y, e.z + kPi)}) {
    if (MaxAbsDiff(EulerToMatrix(alt, order), target) < 1e-9) candidates.push_back(alt);
  }
  glm::dvec3 best = e;
  double best_cost = 1e300;
  for (glm::dvec3 c : candidates) {
    for (int i = 0; i < 3; ++i) c[i] = Wrap(c[i], prev[i]);
    const double cost = std::abs(c.x - prev.x) + std::abs(c.y - prev.y) + std::abs(c.z - prev.z);
    if (cost < best_cost) {
      best_cost = cost;
      best = c;
    }
  }
  return best;
}

struct BoneTrs {
  glm::dvec3 t;
  glm::dquat r;
  glm::dvec3 s;
  bool has_t = false, has_r = false, has_s = false;
};

// Applies every track of `animation` at `time` to per-bone TRS values (rest where untouched).
Result<std::vector<BoneTrs>> SampleTrs(const SBSkinnedModel& model, const GltfAnimation& animation, double time) {
  std::vector<BoneTrs> trs(model.bones.size());
  for (size_t b = 0; b < model.bones.size(); ++b) {
    const SBBone& bone = model.bones[b];
    trs[b].t = bone.translation;
    trs[b].r = AxisAngleToQuat(bone.rotation);
    trs[b].s = bone.scale;
  }
  for (const GltfTrack& track : animation.tracks) {
    if (track.bone < 0 || static_cast<size_t>(track.bone) >= model.bones.size()) {
      return MakeError(ErrorCode::kInvalidArgument, "animation \"" + animation.name + "\": track names bone " +
                                                        std::to_string(track.bone) + " of a model with " +
                                                        std::to_string(model.bones.size()) + " bones");
    }
    BS_ASSIGN_OR_RETURN(std::vector<double> v, SampleGltfTrack(track, time));
    BoneTrs& x = trs[static_cast<size_t>(track.bone)];
    switch (track.path) {
      case GltfPath::kTranslation:
        x.t = {v[0], v[1], v[2]};
        x.has_t = true;
        break;
      case GltfPath::kRotation:
        x.r = QuatFromXyzw(v.data());
        x.has_r = true;
        break;
      case GltfPath::kScale:
        x.s = {v[0], v[1], v[2]};
        x.has_s = true;
        break;
    }
  }
  return trs;
}

// Pose values of bone `bone` from its sampled TRS; `prev` (may be null) steers the Euler
// branch for continuity.
codec::BoneValues ValuesOf(const SBBone& bone, const BoneTrs& x, const codec::BoneValues* prev) {
  codec::BoneValues v{};
  if (x.has_t) {
    for (int i = 0; i < 3; ++i) v[static_cast<size_t>(codec::kTx + i)] = x.t[i] - bone.translation[i];
  }
  if (x.has_s) {
    for (int i = 0; i < 3; ++i) v[static_cast<size_t>(codec::kSx + i)] = x.s[i] - bone.scale[i];
  }
  if (x.has_r) {
    const glm::dquat rest = AxisAngleToQuat(bone.rotation);
    const glm::dquat delta = NormalizedOrIdentity(glm::conjugate(rest) * x.r);
    glm::dvec3 e;
    if (prev) {
      e = ContinuousEuler(delta, bone.rotation_order,
                          glm::dvec3((*prev)[codec::kRa], (*prev)[codec::kRb], (*prev)[codec::kRc]));
    } else {
      e = QuatToEuler(delta, bone.rotation_order);
    }
    v[codec::kRa] = e.x;
    v[codec::kRb] = e.y;
    v[codec::kRc] = e.z;
  }
  return v;
}

}  // namespace

double GltfAnimation::Duration() const {
  double d = 0.0;
  for (const GltfTrack& t : tracks) {
    if (!t.times.empty()) d = std::max(d, t.times.back());
  }
  return d;
}

Result<std::vector<double>> SampleGltfTrack(const GltfTrack& track, double time) {
  const size_t comps = static_cast<size_t>(ComponentsOf(track.path));
  const bool cubic = track.interpolation == GltfInterpolation::kCubicSpline;
  const size_t per_key = cubic ? 3 : 1;
  const size_t n = track.times.size();
  if (n == 0 || track.values.size() != n * per_key * comps) {
    return MakeError(ErrorCode::kInvalidArgument, "glTF track of bone " + std::to_string(track.bone) + ": " +
                                                      std::to_string(track.values.size()) + " values for " +
                                                      std::to_string(n) + " keys of " + std::to_string(comps) +
                                                      " components" + (cubic ? " (cubic spline)" : ""));
  }
  for (size_t k = 1; k < n; ++k) {
    if (!(track.times[k] > track.times[k - 1]))
      return MakeError(ErrorCode::kInvalidArgument, "glTF track of bone " + std::to_string(track.bone) +
                                                        ": key times do not increase at key " + std::to_string(k));
  }
  // Element `which` (0 in-tangent, 1 value, 2 out-tangent for cubic; 0 otherwise) of key k.
  auto elem = [&](size_t k, size_t which) { return track.values.data() + (k * per_key + which) * comps; };
  const size_t value_slot = cubic ? 1 : 0;
  std::vector<double> out(comps);
  auto set_key = [&](size_t k) { std::copy(elem(k, value_slot), elem(k, value_slot) + comps, out.begin()); };

  if (!(time > track.times.front())) {
    set_key(0);
  } else if (time >= track.times.back()) {
    set_key(n - 1);
  } else {
    const size_t k = static_cast<size_t>(std::upper_bound(track.times.begin(), track.times.end(), time) -
                                         track.times.begin()) - 1;
    const double t0 = track.times[k], t1 = track.times[k + 1];
    const double dt = t1 - t0;
    const double u = (time - t0) / dt;
    switch (track.interpolation) {
      case GltfInterpolation::kStep:
        set_key(k);
        break;
      case GltfInterpolation::kLinear:
        if (track.path == GltfPath::kRotation) {
          const glm::dquat q = Slerp(NormalizedOrIdentity(QuatFromXyzw(elem(k, 0))),
                                     NormalizedOrIdentity(QuatFromXyzw(elem(k + 1, 0))), u);
          out = {q.x, q.y, q.z, q.w};
        } else {
          for (size_t c = 0; c < comps; ++c) out[c] = elem(k, 0)[c] * (1.0 - u) + elem(k + 1, 0)[c] * u;
        }
        break;
      case GltfInterpolation::kCubicSpline: {
        const double u2 = u * u, u3 = u2 * u;
        const double h00 = 2 * u3 - 3 * u2 + 1, h10 = u3 - 2 * u2 + u, h01 = -2 * u3 + 3 * u2, h11 = u3 - u2;
        for (size_t c = 0; c < comps; ++c) {
          out[c] = h00 * elem(k, 1)[c] + h10 * dt * elem(k, 2)[c] + h01 * elem(k + 1, 1)[c] + h11 * dt * elem(k + 1, 0)[c];
        }
        break;
      }
    }
  }
  if (track.path == GltfPath::kRotation) {
    const glm::dquat q = NormalizedOrIdentity(QuatFromXyzw(out.data()));
    out = {q.x, q.y, q.z, q.w};
  }
  return out;
}

Result<Pose> SampleGltfPose(const SBSkinnedModel& model, const GltfAnimation& animation, double time) {
  BS_ASSIGN_OR_RETURN(std::vector<BoneTrs> trs, SampleTrs(model, animation, time));
  Pose pose(model.bones.size());
  for (size_t b = 0; b < model.bones.size(); ++b) pose[b] = ValuesOf(model.bones[b], trs[b], nullptr);
  return pose;
}

Result<Motion> SampleGltfMotion(const SBSkinnedModel& model, const GltfAnimation& animation, double fps) {
  if (!(fps > 0) || !std::isfinite(fps) || fps > 10000) {
    return MakeError(ErrorCode::kInvalidArgument, "frame rate " + std::to_string(fps) + " is not in (0, 10000]");
  }
  const double duration = animation.Duration();
  const double frames_d = std::floor(duration * fps + 1e-6) + 1;
  if (frames_d > 10'000'000) {
    return MakeError(ErrorCode::kLimit, "animation \"" + animation.name + "\" would have " +
                                            std::to_string(frames_d) + " frames");
  }
  const size_t frames = static_cast<size_t>(frames_d);
  Motion motion;
  motion.frame_time = 1.0 / fps;
  motion.frames.reserve(frames);
  for (size_t f = 0; f < frames; ++f) {
    BS_ASSIGN_OR_RETURN(std::vector<BoneTrs> trs, SampleTrs(model, animation, static_cast<double>(f) / fps));
    Pose pose(model.bones.size());
    for (size_t b = 0; b < model.bones.size(); ++b) {
      pose[b] = ValuesOf(model.bones[b], trs[b], f > 0 ? &motion.frames[f - 1][b] : nullptr);
    }
    motion.frames.push_back(std::move(pose));
  }
  return motion;
}

std::vector<codec::BoneMask> GltfAnimatedMasks(const SBSkinnedModel& model, const GltfAnimation& animation) {
  std::vector<codec::BoneMask> masks(model.bones.size(), 0);
  for (const GltfTrack& t : animation.tracks) {
    if (t.bone < 0 || static_cast<size_t>(t.bone) >= masks.size()) continue;
    const int first = t.path == GltfPath::kTranslation ? codec::kTx : t.path == GltfPath::kRotation ? codec::kRa : codec::kSx;
    masks[static_cast<size_t>(t.bone)] |= static_cast<codec::BoneMask>(0x7u << first);
  }
  return masks;
}

Result<GltfClip> LoadGltfClip(const std::string& path, int animation_index, double fps) {
  BS_ASSIGN_OR_RETURN(GltfScene scene, ReadGltf(path));
  if (scene.animations.empty()) {
    return MakeError(ErrorCode::kUnsupported, path + ": has no animation");
  }
  if (animation_index < 0 || static_cast<size_t>(animation_index) >= scene.animations.size()) {
    return MakeError(ErrorCode::kInvalidArgument, path + ": animation " + std::to_string(animation_index) +
                                                      " does not exist (the file has " +
                                                      std::to_string(scene.animations.size()) + ", 0-based)");
  }
  const GltfAnimation& anim = scene.animations[static_cast<size_t>(animation_index)];
  GltfClip clip;
  clip.skeleton = SkeletonOf(scene.model);
  const std::vector<codec::BoneMask> masks = GltfAnimatedMasks(scene.model, anim);
  for (size_t b = 0; b < masks.size(); ++b) clip.skeleton.bones[b].animated = masks[b];
  BS_ASSIGN_OR_RETURN(clip.motion, SampleGltfMotion(scene.model, anim, fps));
  clip.name = anim.name;
  clip.duration = anim.Duration();
  clip.warnings = std::move(scene.warnings);
  return clip;
}

}  // namespace bonestream::scene
