// The IK solver job (ik_job.hpp).
#include "bonestream/scene/ik_job.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>

#include <glm/gtc/quaternion.hpp>

#include "bonestream/scene/rotation.hpp"

namespace bonestream::scene {

std::vector<glm::dmat4> WorldFromLocal(const Skeleton& s, const std::vector<TransformFields>& local) {
  std::vector<glm::dmat4> world(s.bones.size(), glm::dmat4(1.0));
  for (size_t i = 0; i < s.bones.size() && i < local.size(); ++i) {
    const glm::dmat4 m = ComposeTransform(local[i]);
    const int p = s.bones[i].parent;
    world[i] = p >= 0 && p < static_cast<int>(i) ? world[static_cast<size_t>(p)] * m : m;
  }
  return world;
}

std::vector<TransformFields> LocalFromPose(const Skeleton& s, const Pose& pose) {
  static const codec::BoneValues kZero{};
  std::vector<TransformFields> local(s.bones.size());
  for (size_t i = 0; i < s.bones.size(); ++i) local[i] = AnimatedFields(s.bones[i], i < pose.size() ? pose[i] : kZero);
  return local;
}

codec::BoneValues PoseValuesOf(const Bone& b, const TransformFields& t, const codec::BoneValues& base) {
  using namespace codec;
  BoneValues v = base;
  const glm::dvec3 d = t.translation - b.rest.translation;
  v[kTx] = d.x, v[kTy] = d.y, v[kTz] = d.z;
  glm::dvec3 e = QuatToEuler(glm::conjugate(b.rest.rotation) * t.rotation, b.rotation_order);
  const double two_pi = 2 * std::numbers::pi;
  for (int k = 0; k < 3; ++k) {
    const double old = base[static_cast<size_t>(kRa + k)];
    e[k] += two_pi * std::round((old - e[k]) / two_pi);
  }
  v[kRa] = e[0], v[kRb] = e[1], v[kRc] = e[2];
  return v;
}

void WriteIkTargets(const Skeleton& s, const std::vector<IkChain>& chains, Motion* motion) {
  for (Pose& p : motion->frames) {
    const std::vector<glm::dvec3> joints = JointPositions(s, p);
    for (const IkChain& c : chains) {
      const size_t end = static_cast<size_t>(c.bones.back());
      if (end >= p.size()) continue;
      for (int k = 0; k < 3; ++k) p[end][static_cast<size_t>(codec::kTx + k)] = joints[end][k];
    }
  }
}

Result<std::vector<IkChain>> FindIkChains(const Skeleton& s) {
  std::vector<std::string> problems;
  std::vector<IkChain> chains = FindIkChains(s, &problems);
  if (!problems.empty()) return MakeError(ErrorCode::kInvalidArgument, problems.front());
  return chains;
}

std::vector<IkChain> FindIkChains(const Skeleton& s, std::vector<std::string>* skipped) {
  std::vector<IkChain> chains;
  std::vector<int> owner(s.bones.size(), -1);
  auto name = [&](int i) { return "bone " + std::to_string(s.bones[static_cast<size_t>(i)].id) + " \"" + s.bones[static_cast<size_t>(i)].name + "\""; };
  for (size_t e = 0; e < s.bones.size(); ++e) {
    if (s.bones[e].ik.chain_position != 2) continue;
    std::vector<int> up{static_cast<int>(e)};
    int p = s.bones[e].parent;
    std::string problem;
    while (problem.empty()) {
      if (p < 0) {
        problem = "IK: the chain of end effector " + name(static_cast<int>(e)) +
                  " reaches the skeleton root without a chain root (ikChainPosition 1)";
        break;
      }
      const int code = s.bones[static_cast<size_t>(p)].ik.chain_position;
      if (code != 1 && code != 3) {
        problem = "IK: the chain of end effector " + name(static_cast<int>(e)) + " meets " + name(p) + " with ikChainPosition " +
                  std::to_string(code) + ", expected 3 (middle) or 1 (root)";
        break;
      }
      up.push_back(p);
      if (code == 1) break;
      p = s.bones[static_cast<size_t>(p)].parent;
    }
    for (size_t k = 0; problem.empty() && k < up.size(); ++k) {
      const int b = up[k];
      if (owner[static_cast<size_t>(b)] >= 0)
        problem = "IK: " + name(b) + " is in two chains (end effectors " +
                  name(chains[static_cast<size_t>(owner[static_cast<size_t>(b)])].bones.back()) + " and " + name(static_cast<int>(e)) + ")";
    }
    if (!problem.empty()) {
      skipped->push_back(problem + "; the chain is posed without IK");
      continue;
    }
    IkChain c;
    c.bones.assign(up.rbegin(), up.rend());
    for (int b : c.bones) owner[static_cast<size_t>(b)] = static_cast<int>(chains.size());
    chains.push_back(std::move(c));
  }
  for (size_t i = 0; i < s.bones.size(); ++i) {
    const int code = s.bones[i].ik.chain_position;
    if ((code == 1 || code == 3) && owner[i] < 0)
      skipped->push_back("IK: " + name(static_cast<int>(i)) + " has ikChainPosition " + std::to_string(code) +
                         " but no end effector (2) below it uses it");
  }
  std::stable_sort(chains.begin(), chains.end(), [](const IkChain& a, const IkChain& b) { return a.bones.front() < b.bones.front(); });
  return chains;
}

Status IkJob::Validate() const {
  if (!skeleton || !local) return MakeError(ErrorCode::kInvalidArgument, "IkJob: skeleton and local are required");
  const Skeleton& s = *skeleton;
  if (local->size() != s.bones.size())
    return MakeError(ErrorCode::kInvalidArgument, "IkJob: local pose of " + std::to_string(local->size()) + " bones, the skeleton has " +
                                                      std::to_string(s.bones.size()));
  if (chain.size() < 2) return MakeError(ErrorCode::kInvalidArgument, "IkJob: a chain needs a root and an end effector");
  for (size_t i = 0; i < chain.size(); ++i) {
    if (chain[i] < 0 || chain[i] >= static_cast<int>(s.bones.size()))
      return MakeError(ErrorCode::kOutOfRange, "IkJob: chain entry " + std::to_string(i) + " is not a bone index");
    const Bone& b = s.bones[static_cast<size_t>(chain[i])];
    if (i > 0 && b.parent != chain[i - 1])
      return MakeError(ErrorCode::kInvalidArgument, "IkJob: chain bone \"" + b.name + "\" is not a child of the previous chain bone");
    const int want = i == 0 ? 1 : i + 1 == chain.size() ? 2 : 3;
    if (b.ik.chain_position != want)
      return MakeError(ErrorCode::kInvalidArgument, "IkJob: chain bone \"" + b.name + "\" has ikChainPosition " +
                                                        std::to_string(b.ik.chain_position) + ", expected " + std::to_string(want));
  }
  if (!std::isfinite(target.x) || !std::isfinite(target.y) || !std::isfinite(target.z))
    return MakeError(ErrorCode::kInvalidArgument, "IkJob: the target is not finite");
  if (!(tolerance > 0) || max_iterations < 1) return MakeError(ErrorCode::kInvalidArgument, "IkJob: tolerance > 0 and max_iterations >= 1");
  if (models) {
    for (int b : chain) {
      if (static_cast<size_t>(b) >= models->per_bone.size()) continue;
      for (const JointModel& m : models->per_bone[static_cast<size_t>(b)])
        BS_RETURN_IF_ERROR(m.Validate().WithContext("IkJob: bone \"" + s.bones[static_cast<size_t>(b)].name + "\": "));
    }
  }
  return Status::Ok();
}

namespace {

constexpr double kTwoPi = 2 * std::numbers::pi;

struct Dof {
  int joint = 0;  // chain position
  int kind = 0;   // 0..2: Euler angle k; 3..5: translation axis k - 3
  bool bounded = false;
  double lo = 0, hi = 0;
};

struct State {
  std::vector<glm::dvec3> euler;  // per chain entry (unused for the end)
  std::vector<glm::dvec3> trans;  // translation delta per chain entry
};

class Solver {
 public:
  explicit Solver(const IkJob& job) : job_(job), s_(*job.skeleton), n_(job.chain.size()) {
    const std::vector<TransformFields>& local = *job.local;
    // world of the root's parent
    parent_world_ = glm::dmat4(1.0);
    std::vector<int> up;
    for (int p = s_.bones[static_cast<size_t>(job.chain[0])].parent; p >= 0; p = s_.bones[static_cast<size_t>(p)].parent) up.push_back(p);
    for (auto it = up.rbegin(); it != up.rend(); ++it) parent_world_ = parent_world_ * ComposeTransform(local[static_cast<size_t>(*it)]);
    parent_affine_ = {glm::dmat3(parent_world_), glm::dvec3(parent_world_[3])};
    base_.resize(n_);
    fixed_.resize(n_);
    state_.euler.resize(n_, glm::dvec3(0.0));
    state_.trans.resize(n_, glm::dvec3(0.0));
    models_.resize(n_);
    order_names_.resize(n_);
    for (size_t j = 0; j < n_; ++j) {
      const int bi = job.chain[j];
      const Bone& b = s_.bones[static_cast<size_t>(bi)];
      base_[j] = local[static_cast<size_t>(bi)];
      {
        // K = C^-1 * (C * SR * S * SR^-1 * C^-1)
        TransformFields k = base_[j];
        k.translation = glm::dvec3(0.0);
        k.rotation = glm::dquat(1, 0, 0, 0);
        glm::dmat4 km = ComposeTransform(k);
        km[3] -= glm::dvec4(k.center, 0.0);
        fixed_[j] = {glm::dmat3(km), glm::dvec3(km[3])};
      }
      state_.trans[j] = base_[j].translation - b.rest.translation;
      order_names_[j] = RotationOrderName(b.rotation_order);
      if (j + 1 < n_) {
        state_.euler[j] = QuatToEuler(glm::conjugate(b.rest.rotation) * base_[j].rotation, b.rotation_order);
        const std::string order = RotationOrderName(b.rotation_order);
        for (int k = 0; k < 3; ++k) {
          Dof d;
          d.joint = static_cast<int>(j), d.kind = k;
          const size_t axis = static_cast<size_t>(order[static_cast<size_t>(k)] - 'X');
          d.bounded = b.ik.has_rotation[axis];
          if (d.bounded) d.lo = b.ik.rotation[axis].x, d.hi = b.ik.rotation[axis].y;
          dofs_.push_back(d);
        }
        if (job.models && static_cast<size_t>(bi) < job.models->per_bone.size())
          for (const JointModel& m : job.models->per_bone[static_cast<size_t>(bi)]) models_[j].push_back(&m);
      }
      if (j > 0) {
        for (int k = 0; k < 3; ++k) {
          if (!b.ik.has_translation[static_cast<size_t>(k)]) continue;
          Dof d;
          d.joint = static_cast<int>(j), d.kind = 3 + k, d.bounded = true;
          d.lo = b.ik.translation[static_cast<size_t>(k)].x, d.hi = b.ik.translation[static_cast<size_t>(k)].y;
          dofs_.push_back(d);
          has_translation_dofs_ = true;
        }
      }
    }
    Project(&state_);
  }

  void Solve(IkResult* out) {
    out->chain_length = ChainLength(state_);
    const double tol = job_.tolerance * std::max(out->chain_length, 1e-300);
    State best = state_;
    double best_d = Distance(state_);
    out->method = IkMethod::kNone;
    auto consider = [&](const State& st, IkMethod m) {
      const double d = Distance(st);
      if (d < best_d - 1e-15) {
        best_d = d, best = st, out->method = m;
      }
    };
    bool analytic = false;
    const State start = state_;
    if (best_d > tol && n_ == 3 && !has_translation_dofs_) {
      State a = state_;
      if (TwoBone(&a)) {
        const bool inside = Inside(a);
        Project(&a);
        if (inside) {
          // exact: the target, or the stretched pose toward an unreachable one
          best = a, best_d = Distance(a), out->method = IkMethod::kTwoBone;
          analytic = true;
        } else {
          state_ = a;  // start the iterative method from the clamped analytic pose
        }
      }
    }
    if (best_d > tol && !analytic) {
      State st = state_;
      Dls(&st, tol, &out->iterations);
      consider(st, IkMethod::kDampedLeastSquares);
      if (Distance(st) > tol) {
        State c = best;
        Ccd(&c, tol, &out->iterations);
        Dls(&c, tol, &out->iterations);
        consider(c, IkMethod::kCcd);
      }
      // still away (a local minimum at a limit, or out of reach): deterministic restarts from
      // the start pose, the rest pose and two spread poses
      for (int restart = 0; restart < 4 && best_d > tol; ++restart) {
        State r = start;
        if (restart > 0) {
          for (size_t j = 0; j + 1 < n_; ++j) {
            const double sign = (j % 2 == 0) == (restart == 2) ? 1.0 : -1.0;
            r.euler[j] = restart == 1 ? glm::dvec3(0.0) : glm::dvec3(0.5 * sign, -0.4 * sign, 0.3 * sign);
          }
          Project(&r);
        }
        Dls(&r, tol, &out->iterations);
        consider(r, IkMethod::kDampedLeastSquares);
      }
    }
    state_ = best;
    out->distance = best_d;
    out->reached = best_d <= tol;
    Write();
  }

 private:
  TransformFields Fields(const State& st, size_t j) const {
    const Bone& b = s_.bones[static_cast<size_t>(job_.chain[j])];
    TransformFields t = base_[j];
    if (j + 1 < n_) t.rotation = b.rest.rotation * EulerToQuat(st.euler[j], b.rotation_order);
    if (j > 0) {
      for (int k = 0; k < 3; ++k)
        if (b.ik.has_translation[static_cast<size_t>(k)]) t.translation[k] = b.rest.translation[k] + st.trans[j][k];
    }
    return t;
  }

  // An affine map (linear part, translation): the chain's forward kinematics without 4x4
  // products. local_j = Translate(T + C) * R * K_j with K_j = SR * S * SR^-1 * C^-1 fixed.
  struct Affine {
    glm::dmat3 l{1.0};
    glm::dvec3 t{0.0};
    Affine operator*(const Affine& b) const { return {l * b.l, t + l * b.t}; }
  };

  Affine Local(const State& st, size_t j) const {
    const TransformFields f = Fields(st, j);
    const glm::dmat3 r = glm::mat3_cast(f.rotation);
    return {r * fixed_[j].l, f.translation + f.center + r * fixed_[j].t};
  }

  // World matrices of the chain entries.
  void Chain(const State& st, std::vector<glm::dmat4>* w) const {
    w->resize(n_);
    Affine m = parent_affine_;
    for (size_t j = 0; j < n_; ++j) {
      m = m * Local(st, j);
      glm::dmat4 x(m.l);
      x[3] = glm::dvec4(m.t, 1.0);
      (*w)[j] = x;
    }
  }

  glm::dvec3 End(const State& st) const {
    Affine m = parent_affine_;
    for (size_t j = 0; j < n_; ++j) m = m * Local(st, j);
    return m.t;
  }

  double Distance(const State& st) const { return glm::length(job_.target - End(st)); }

  // Rotation pivot of entry j in world: parent world * (translation + center).
  glm::dvec3 Pivot(const std::vector<glm::dmat4>& w, const State& st, size_t j) const {
    const glm::dmat4& p = j == 0 ? parent_world_ : w[j - 1];
    const TransformFields t = Fields(st, j);
    return glm::dvec3(p * glm::dvec4(t.translation + t.center, 1.0));
  }

  double ChainLength(const State& st) const {
    std::vector<glm::dmat4> w;
    Chain(st, &w);
    double len = 0;
    glm::dvec3 prev = Pivot(w, st, 0);
    for (size_t j = 1; j < n_; ++j) {
      const glm::dvec3 p = j + 1 < n_ ? Pivot(w, st, j) : glm::dvec3(w[n_ - 1][3]);
      len += glm::length(p - prev);
      prev = p;
    }
    return len;
  }

  double Get(const State& st, const Dof& d) const {
    return d.kind < 3 ? st.euler[static_cast<size_t>(d.joint)][d.kind] : st.trans[static_cast<size_t>(d.joint)][d.kind - 3];
  }
  static void Set(State* st, const Dof& d, double v) {
    if (d.kind < 3) {
      st->euler[static_cast<size_t>(d.joint)][d.kind] = v;
    } else {
      st->trans[static_cast<size_t>(d.joint)][d.kind - 3] = v;
    }
  }

  void ClampBox(State* st) const {
    for (const Dof& d : dofs_)
      if (d.bounded) Set(st, d, std::clamp(Get(*st, d), d.lo, d.hi));
  }

  // Box limits, then the joint models (twice, for bones that have both).
  void Project(State* st) const {
    ClampBox(st);
    for (int round = 0; round < 2; ++round) {
      bool any = false;
      for (size_t j = 0; j + 1 < n_; ++j) {
        if (models_[j].empty()) continue;
        const int order = s_.bones[static_cast<size_t>(job_.chain[j])].rotation_order;
        glm::dquat q = EulerToQuat(st->euler[j], order);
        bool moved = false;
        for (const JointModel* m : models_[j]) {
          if (!m->Contains(q, 0.0)) {
            q = m->Clamp(q);
            moved = true;
          }
        }
        if (!moved) continue;
        glm::dvec3 e = QuatToEuler(q, order);
        for (int k = 0; k < 3; ++k) e[k] += kTwoPi * std::round((st->euler[j][k] - e[k]) / kTwoPi);
        st->euler[j] = e;
        any = true;
      }
      if (!any) break;
      ClampBox(st);
    }
  }

  bool Inside(const State& st) const {
    for (const Dof& d : dofs_) {
      const double v = Get(st, d);
      if (d.bounded && (v < d.lo - 1e-12 || v > d.hi + 1e-12)) return false;
    }
    for (size_t j = 0; j + 1 < n_; ++j) {
      if (models_[j].empty()) continue;
      const glm::dquat q = EulerToQuat(st.euler[j], s_.bones[static_cast<size_t>(job_.chain[j])].rotation_order);
      for (const JointModel* m : models_[j])
        if (!m->Contains(q, 1e-9)) return false;
    }
    return true;
  }

  // Applies a world-space rotation `r` (about the entry's pivot) to chain entry j.
  void RotateWorld(State* st, size_t j, const glm::dquat& r, const std::vector<glm::dmat4>& w) const {
    const glm::dmat4& p = j == 0 ? parent_world_ : w[j - 1];
    glm::dmat3 pl = glm::dmat3(p);
    // remove a uniform scale so that the parent's linear part is a rotation
    const double sc = std::cbrt(std::abs(glm::determinant(pl)));
    if (sc > 0) pl /= sc;
    const glm::dquat pq = glm::normalize(glm::quat_cast(pl));
    const glm::dquat local_r = glm::conjugate(pq) * r * pq;
    const Bone& b = s_.bones[static_cast<size_t>(job_.chain[j])];
    const glm::dquat rot = b.rest.rotation * EulerToQuat(st->euler[j], b.rotation_order);
    glm::dvec3 e = QuatToEuler(glm::conjugate(b.rest.rotation) * glm::normalize(local_r * rot), b.rotation_order);
    for (int k = 0; k < 3; ++k) e[k] += kTwoPi * std::round((st->euler[j][k] - e[k]) / kTwoPi);
    st->euler[j] = e;
  }

  static glm::dquat Arc(const glm::dvec3& from, const glm::dvec3& to) {
    const double la = glm::length(from), lb = glm::length(to);
    if (la < 1e-300 || lb < 1e-300) return {1, 0, 0, 0};
    const glm::dvec3 a = from / la, b = to / lb;
    const double d = glm::dot(a, b);
    if (d < -1.0 + 1e-15) {
      const glm::dvec3 p = std::abs(a.x) < 0.9 ? glm::cross(a, glm::dvec3(1, 0, 0)) : glm::cross(a, glm::dvec3(0, 1, 0));
      return glm::angleAxis(std::numbers::pi, glm::normalize(p));
    }
    const glm::dvec3 c = glm::cross(a, b);
    return glm::normalize(glm::dquat(1.0 + d, c.x, c.y, c.z));
  }

  // The analytic two-bone solution (root A, middle B, end C).
  bool TwoBone(State* st) const {
    std::vector<glm::dmat4> w;
    Chain(*st, &w);
    const glm::dvec3 a = Pivot(w, *st, 0), b = Pivot(w, *st, 1), c = glm::dvec3(w[2][3]);
    const glm::dvec3 t = job_.target;
    const double l1 = glm::length(b - a), l2 = glm::length(c - b);
    if (l1 < 1e-300 || l2 < 1e-300) return false;
    const double d = std::clamp(glm::length(t - a), std::abs(l1 - l2), l1 + l2);
    const double beta0 = std::acos(std::clamp(glm::dot(glm::normalize(a - b), glm::normalize(c - b)), -1.0, 1.0));
    const double beta = std::acos(std::clamp((l1 * l1 + l2 * l2 - d * d) / (2 * l1 * l2), -1.0, 1.0));
    glm::dvec3 n = glm::cross(c - b, a - b);
    if (glm::length(n) < 1e-12 * l1 * l2) {
      // straight chain: bend toward the target, or about B's own X axis
      n = glm::cross(c - b, t - a);
      if (glm::length(n) < 1e-12 * l2 * std::max(glm::length(t - a), 1e-300)) n = glm::cross(c - b, glm::dvec3(w[1][0]));
      if (glm::length(n) < 1e-12) n = glm::cross(c - b, glm::dvec3(w[1][1]));
      if (glm::length(n) < 1e-300) return false;
    }
    n = glm::normalize(n);
    RotateWorld(st, 1, glm::angleAxis(beta0 - beta, n), w);
    Chain(*st, &w);
    const glm::dvec3 c1 = glm::dvec3(w[2][3]);
    RotateWorld(st, 0, Arc(c1 - a, t - a), w);
    return true;
  }

  // d(end position) / d(dof), exact: a rotation angle of joint j turns about the axis v
  // (in the parent's frame P, through the pivot): J = P_lin * (v x P_lin^-1 (end - pivot));
  // a translation along axis k moves by P_lin * e_k.
  void Jacobian(const State& st, std::vector<glm::dvec3>* J) const {
    std::vector<glm::dmat4> w;
    Chain(st, &w);
    const glm::dvec3 end = glm::dvec3(w[n_ - 1][3]);
    size_t cached = n_;
    glm::dmat3 pl(1.0);
    glm::dvec3 arm(0.0);  // P_lin^-1 (end - pivot)
    for (size_t k = 0; k < dofs_.size(); ++k) {
      const Dof& d = dofs_[k];
      const size_t j = static_cast<size_t>(d.joint);
      if (cached != j) {
        cached = j;
        pl = glm::dmat3(j == 0 ? parent_world_ : w[j - 1]);
        arm = glm::inverse(pl) * (end - Pivot(w, st, j));
      }
      if (d.kind >= 3) {
        glm::dvec3 ax(0.0);
        ax[d.kind - 3] = 1.0;
        (*J)[k] = pl * ax;
        continue;
      }
      const Bone& b = s_.bones[static_cast<size_t>(job_.chain[j])];
      const std::string& name = order_names_[j];
      const glm::dvec3 a = st.euler[j];
      const bool rotating = name[3] == 'r';
      glm::dvec3 partial_angles(0.0);
      if (rotating) {
        for (int i = 0; i < d.kind; ++i) partial_angles[i] = a[i];
      } else {
        for (int i = d.kind + 1; i < 3; ++i) partial_angles[i] = a[i];
      }
      glm::dvec3 axis(0.0);
      axis[name[static_cast<size_t>(d.kind)] - 'X'] = 1.0;
      const glm::dvec3 v = b.rest.rotation * (EulerToQuat(partial_angles, b.rotation_order) * axis);
      (*J)[k] = pl * glm::cross(v, arm);
    }
  }

  // Levenberg-Marquardt on the DOFs.
  void Dls(State* st, double tol, int* iterations) const {
    const size_t m = dofs_.size();
    if (m == 0) return;
    double err = Distance(*st);
    const double len = std::max(ChainLength(*st), 1e-300);
    double lambda = 1e-3 * len;
    std::vector<glm::dvec3> J(m);
    std::vector<bool> frozen(m);
    int stall = 0;
    for (int it = 0; it < job_.max_iterations && err > tol; ++it) {
      ++*iterations;
      const glm::dvec3 e = job_.target - End(*st);
      Jacobian(*st, &J);
      for (size_t k = 0; k < m; ++k) {
        const Dof& d = dofs_[k];
        const double g = glm::dot(J[k], e);
        const double v = Get(*st, d);
        frozen[k] = d.bounded && ((v <= d.lo + 1e-12 && g < 0) || (v >= d.hi - 1e-12 && g > 0));
      }
      bool accepted = false;
      for (int tries = 0; tries < 12 && !accepted; ++tries) {
        glm::dmat3 A(0.0);
        for (size_t k = 0; k < m; ++k)
          if (!frozen[k]) A += glm::outerProduct(J[k], J[k]);
        A += glm::dmat3(lambda * lambda);
        const glm::dvec3 y = glm::inverse(A) * e;
        State nst = *st;
        for (size_t k = 0; k < m; ++k)
          if (!frozen[k]) Set(&nst, dofs_[k], Get(*st, dofs_[k]) + glm::dot(J[k], y));
        Project(&nst);
        const double nerr = Distance(nst);
        if (nerr < err) {
          stall = (err - nerr) < 1e-12 * len ? stall + 1 : 0;
          *st = nst;
          err = nerr;
          lambda = std::max(lambda * 0.5, 1e-9 * len);
          accepted = true;
        } else {
          lambda *= 4;
        }
      }
      if (!accepted || stall >= 5) break;
    }
  }

  // Cyclic coordinate descent: each rotating joint, end to root, turns the end toward the
  // target about its pivot, then projects onto the limits.
  void Ccd(State* st, double tol, int* iterations) const {
    std::vector<glm::dmat4> w;
    for (int sweep = 0; sweep < 32; ++sweep) {
      ++*iterations;
      for (size_t jj = n_ - 1; jj-- > 0;) {
        Chain(*st, &w);
        const glm::dvec3 p = Pivot(w, *st, jj), c = glm::dvec3(w[n_ - 1][3]);
        RotateWorld(st, jj, Arc(c - p, job_.target - p), w);
        Project(st);
      }
      if (Distance(*st) <= tol) break;
    }
  }

  void Write() const {
    std::vector<TransformFields>& local = *job_.local;
    for (size_t j = 0; j < n_; ++j) local[static_cast<size_t>(job_.chain[j])] = Fields(state_, j);
  }

  const IkJob& job_;
  const Skeleton& s_;
  size_t n_;
  glm::dmat4 parent_world_{1.0};
  Affine parent_affine_;
  std::vector<Affine> fixed_;
  std::vector<TransformFields> base_;
  State state_;
  std::vector<Dof> dofs_;
  std::vector<std::vector<const JointModel*>> models_;
  bool has_translation_dofs_ = false;
  std::vector<std::string> order_names_;
};

}  // namespace

Status IkJob::Run() const {
  BS_RETURN_IF_ERROR(Validate());
  Solver solver(*this);
  IkResult r;
  solver.Solve(&r);
  if (result) *result = r;
  return Status::Ok();
}

}  // namespace bonestream::scene
