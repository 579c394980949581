// The IK solver job on hand-built chains of 2, 3 and 5 bones, with and without SBBone limits
// and joint models: reachable targets (made by forward kinematics of poses inside the limits,
// so they are reachable by construction) are reached within 1e-4 of the chain length, every
// limit holds after every solve of a target sequence, unreachable targets give the stretched
// pose, and the yaw / pitch / roll limits bind the rotations about X / Y / Z.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "bonestream/scene/ik_job.hpp"
#include "bonestream/scene/joint_limits.hpp"
#include "bonestream/scene/rotation.hpp"

using namespace bonestream;
using namespace bonestream::scene;

namespace {

constexpr double kPi = std::numbers::pi;

// A placed base bone (not in the chain), then `n` rotating chain bones along +Y of length
// `len` each, then the end effector. Bone indices: 0 base, 1 root, 2..n middles, n+1 end.
Skeleton MakeChain(int n, double len, int order = 0) {
  Skeleton s;
  Bone base;
  base.id = 100;
  base.name = "base";
  base.rest.translation = {0.5, 1.0, -0.25};
  base.rest.rotation = glm::angleAxis(0.3, glm::normalize(glm::dvec3(1, 2, 3)));
  s.bones.push_back(base);
  for (int i = 0; i <= n; ++i) {
    Bone b;
    b.id = i;
    b.name = "b" + std::to_string(i);
    b.parent = i;  // the previous bone (base for i = 0)
    b.rest.translation = i == 0 ? glm::dvec3(0.1, 0.2, 0.0) : glm::dvec3(0.0, len, 0.0);
    b.rotation_order = order;
    b.ik.chain_position = i == 0 ? 1 : i == n ? 2 : 3;
    s.bones.push_back(b);
  }
  return s;
}

std::vector<int> ChainOf(const Skeleton& s) {
  std::vector<int> c;
  for (size_t i = 1; i < s.bones.size(); ++i) c.push_back(static_cast<int>(i));
  return c;
}

void SetRotLimit(Bone* b, int axis, double lo, double hi) {
  b->ik.has_rotation[static_cast<size_t>(axis)] = true;
  b->ik.rotation[static_cast<size_t>(axis)] = {lo, hi};
}

// Deterministic pseudo-random numbers in [0, 1).
struct Lcg {
  uint64_t s = 12345;
  double Next() {
    s = s * 6364136223846793005ULL + 1442695040888963407ULL;
    return static_cast<double>(s >> 11) / 9007199254740992.0;
  }
};

// A pose with random rotations inside every limit (unlimited axes in [-1, 1] rad).
Pose RandomPose(const Skeleton& s, Lcg* rng) {
  Pose p = RestPose(s);
  for (size_t i = 1; i + 1 < s.bones.size(); ++i) {
    const Bone& b = s.bones[i];
    const std::string order = RotationOrderName(b.rotation_order);
    for (int k = 0; k < 3; ++k) {
      const size_t axis = static_cast<size_t>(order[static_cast<size_t>(k)] - 'X');
      double lo = -1.0, hi = 1.0;
      if (b.ik.has_rotation[axis]) lo = b.ik.rotation[axis].x, hi = b.ik.rotation[axis].y;
      p[i][static_cast<size_t>(codec::kRa + k)] = lo + (hi - lo) * rng->Next();
    }
  }
  return p;
}

// Every SBBone limit of the chain bones holds in `local` (Euler angles of the delta rotation).
void ExpectLimits(const Skeleton& s, const std::vector<TransformFields>& local, const std::string& what) {
  for (size_t i = 1; i < s.bones.size(); ++i) {
    const Bone& b = s.bones[i];
    const glm::dvec3 e = QuatToEuler(glm::conjugate(b.rest.rotation) * local[i].rotation, b.rotation_order);
    const std::string order = RotationOrderName(b.rotation_order);
    for (int k = 0; k < 3; ++k) {
      const size_t axis = static_cast<size_t>(order[static_cast<size_t>(k)] - 'X');
      if (!b.ik.has_rotation[axis]) continue;
      EXPECT_GE(e[k], b.ik.rotation[axis].x - 1e-9) << what << " bone " << i << " axis " << axis;
      EXPECT_LE(e[k], b.ik.rotation[axis].y + 1e-9) << what << " bone " << i << " axis " << axis;
    }
    const glm::dvec3 d = local[i].translation - b.rest.translation;
    for (int k = 0; k < 3; ++k) {
      if (b.ik.has_translation[static_cast<size_t>(k)]) {
        EXPECT_GE(d[k], b.ik.translation[static_cast<size_t>(k)].x - 1e-12) << what;
        EXPECT_LE(d[k], b.ik.translation[static_cast<size_t>(k)].y + 1e-12) << what;
      } else {
        EXPECT_EQ(d[k], 0.0) << what << " bone " << i << " translated on a fixed axis";
      }
    }
  }
}

glm::dvec3 EndOf(const Skeleton& s, const std::vector<TransformFields>& local) {
  return glm::dvec3(WorldFromLocal(s, local).back()[3]);
}

// Runs the job on the whole chain of a MakeChain skeleton.
IkResult Solve(const Skeleton& s, std::vector<TransformFields>* local, const glm::dvec3& target,
               const JointModels* models = nullptr) {
  IkJob job;
  job.skeleton = &s;
  job.chain = ChainOf(s);
  job.local = local;
  job.target = target;
  job.models = models;
  IkResult r;
  job.result = &r;
  EXPECT_TRUE(job.Run().ok());
  return r;
}

// Solves a sequence of FK-made targets, each frame starting from the previous solution.
void SolveSequence(const Skeleton& s, int frames, IkMethod expect_method, const JointModels* models = nullptr) {
  Lcg rng;
  std::vector<TransformFields> local = LocalFromPose(s, RestPose(s));
  const double length = s.bones.size() > 2 ? glm::length(s.bones[2].rest.translation) * static_cast<double>(s.bones.size() - 2) : 0;
  int used_expected = 0;
  for (int f = 0; f < frames; ++f) {
    const Pose goal = RandomPose(s, &rng);
    const glm::dvec3 target = EndOf(s, LocalFromPose(s, goal));
    const IkResult r = Solve(s, &local, target, models);
    EXPECT_NEAR(r.chain_length, length, 1e-9);
    EXPECT_TRUE(r.reached) << "frame " << f << " distance " << r.distance;
    EXPECT_LE(glm::distance(EndOf(s, local), target), 1e-4 * length) << "frame " << f;
    EXPECT_NEAR(glm::distance(EndOf(s, local), target), r.distance, 1e-12);
    ExpectLimits(s, local, "frame " + std::to_string(f));
    if (r.method == expect_method) ++used_expected;
    // bone lengths are kept (no translation freedom)
    const auto w = WorldFromLocal(s, local);
    for (size_t i = 2; i < s.bones.size(); ++i)
      EXPECT_NEAR(glm::distance(glm::dvec3(w[i][3]), glm::dvec3(w[i - 1][3])), glm::length(s.bones[i].rest.translation), 1e-9);
  }
  EXPECT_GT(used_expected, 0);
}

}  // namespace

TEST(IkJob, TwoBoneAnalyticReachesEveryReachableTarget) { SolveSequence(MakeChain(2, 0.4), 40, IkMethod::kTwoBone); }
TEST(IkJob, ThreeBoneReachesEveryReachableTarget) { SolveSequence(MakeChain(3, 0.3), 40, IkMethod::kDampedLeastSquares); }
TEST(IkJob, FiveBoneReachesEveryReachableTarget) { SolveSequence(MakeChain(5, 0.2, 1), 40, IkMethod::kDampedLeastSquares); }

TEST(IkJob, LimitedChainsReachTargetsInsideTheirLimitsAndRespectEveryLimit) {
  for (int n : {2, 3, 5}) {
    Skeleton s = MakeChain(n, 0.25, n == 3 ? 13 : 0);
    for (size_t i = 1; i + 1 < s.bones.size(); ++i) {
      SetRotLimit(&s.bones[i], 0, -0.2 * static_cast<double>(i), 1.2);  // yaw about X
      SetRotLimit(&s.bones[i], 1, -0.4, 0.3);                           // pitch about Y
      if (i % 2 == 0) SetRotLimit(&s.bones[i], 2, -0.1, 0.5);           // roll about Z
    }
    SCOPED_TRACE("chain of " + std::to_string(n));
    SolveSequence(s, 25, n == 2 ? IkMethod::kTwoBone : IkMethod::kDampedLeastSquares);
  }
}

TEST(IkJob, UnreachableTargetStretchesTheChainTowardIt) {
  for (int n : {2, 3, 5}) {
    const Skeleton s = MakeChain(n, 0.3);
    std::vector<TransformFields> local = LocalFromPose(s, RestPose(s));
    const glm::dvec3 root = glm::dvec3(WorldFromLocal(s, local)[1][3]);
    const glm::dvec3 dir = glm::normalize(glm::dvec3(1, -0.5, 2));
    const double reach = 0.3 * n;
    const IkResult r = Solve(s, &local, root + dir * (3 * reach));
    EXPECT_FALSE(r.reached);
    const glm::dvec3 end = EndOf(s, local);
    // on the ray toward the target at full reach
    EXPECT_LT(glm::distance(end, root + dir * reach), 1e-4 * reach) << n;
    EXPECT_NEAR(r.distance, 2 * reach, 1e-4 * reach);
  }
}

TEST(IkJob, LimitBoundTargetGivesTheClosestPoseAtTheLimit) {
  // Root fixed (every angle [0, 0]); the middle bone is a hinge about X with [0, pi/4]. The
  // target needs a 90 degree bend: the closest reachable pose is the hinge at pi/4.
  Skeleton s = MakeChain(2, 0.5);
  for (int k = 0; k < 3; ++k) SetRotLimit(&s.bones[1], k, 0, 0);
  SetRotLimit(&s.bones[2], 0, 0, kPi / 4);
  SetRotLimit(&s.bones[2], 1, 0, 0);
  SetRotLimit(&s.bones[2], 2, 0, 0);
  std::vector<TransformFields> local = LocalFromPose(s, RestPose(s));
  Pose bent = RestPose(s);
  bent[2][codec::kRa] = kPi / 2;
  const glm::dvec3 target = EndOf(s, LocalFromPose(s, bent));
  const IkResult r = Solve(s, &local, target);
  const glm::dvec3 e = QuatToEuler(local[2].rotation, 0);
  EXPECT_NEAR(e.x, kPi / 4, 1e-6);
  EXPECT_NEAR(e.y, 0, 1e-12);
  EXPECT_NEAR(e.z, 0, 1e-12);
  // distance between the 90 and 45 degree positions of a 0.5 segment: 2 * 0.5 * sin(pi / 8)
  EXPECT_NEAR(r.distance, 2 * 0.5 * std::sin(kPi / 8), 1e-6);
  EXPECT_FALSE(r.reached);
}

TEST(IkJob, YawPitchRollLimitsBindRotationsAboutXYZ) {
  // Each axis alone left free (the other two [0, 0]), for an XYZs and a ZYXr bone: the solved
  // rotations are about that axis only, whatever the Euler order's component positions.
  for (int order : {0, 1}) {
    for (int free_axis = 0; free_axis < 3; ++free_axis) {
      Skeleton s = MakeChain(2, 0.5, order);
      for (size_t i = 1; i <= 2; ++i)
        for (int k = 0; k < 3; ++k)
          if (k != free_axis) SetRotLimit(&s.bones[i], k, 0, 0);
      std::vector<TransformFields> local = LocalFromPose(s, RestPose(s));
      const auto w = WorldFromLocal(s, local);
      // a target reachable by rotating the root about its free axis (in world)
      const glm::dvec3 root = glm::dvec3(w[1][3]);
      glm::dvec3 axis(0.0);
      axis[free_axis] = 1.0;
      const glm::dvec3 world_axis = glm::dmat3(w[0]) * axis;
      const glm::dvec3 target = root + glm::angleAxis(0.7, world_axis) * (glm::dvec3(w[3][3]) - root) * 0.9;
      Solve(s, &local, target);
      for (size_t i = 1; i <= 2; ++i) {
        const glm::dquat d = local[i].rotation;
        for (int k = 0; k < 3; ++k)
          if (k != free_axis) {
            EXPECT_NEAR(d[k], 0.0, 1e-9) << "order " << order << " free " << free_axis << " bone " << i;
          }
      }
      ExpectLimits(s, local, "axis test");
    }
  }
}

TEST(IkJob, TranslationLimitsStretchWithinTheirRange) {
  Skeleton s = MakeChain(2, 0.5);
  s.bones[3].ik.has_translation[1] = true;
  s.bones[3].ik.translation[1] = {0.0, 0.5};  // the end may slide out by up to 0.5 along Y
  const glm::dvec3 root = glm::dvec3(WorldFromLocal(s, LocalFromPose(s, RestPose(s)))[1][3]);
  const glm::dvec3 dir = glm::normalize(glm::dvec3(0.2, 1, 0.3));
  for (double extra : {0.3, 0.8}) {
    std::vector<TransformFields> local = LocalFromPose(s, RestPose(s));
    const IkResult r = Solve(s, &local, root + dir * (1.0 + extra));
    ExpectLimits(s, local, "stretch");
    EXPECT_NEAR(r.distance, std::max(0.0, extra - 0.5), 1e-4) << extra;
    // 0.3 out needs at least 0.3 of slide (any bend only shortens); 0.8 needs the full 0.5
    EXPECT_GE(local[3].translation.y - 0.5, std::min(extra, 0.5) - 1e-4) << extra;
  }
}

TEST(IkJob, JointModelsHoldInEveryFrame) {
  Skeleton s = MakeChain(3, 0.3);
  JointModels models;
  models.per_bone.resize(s.bones.size());
  JointModel hinge;
  hinge.kind = JointKind::kHinge;
  hinge.range = {0.0, 2.0};
  models.per_bone[2].push_back(hinge);
  JointModel ball;
  ball.kind = JointKind::kBallSocket;
  ball.frame = glm::angleAxis(-kPi / 2, glm::dvec3(1, 0, 0));  // joint Z = bone +Y
  ball.centre_twist = {-0.3, 0.3};
  for (int k = 0; k < 4; ++k) {
    const double az = kPi / 2 * k;
    ball.polygon.push_back({glm::dvec3(std::sin(0.8) * std::cos(az), std::sin(0.8) * std::sin(az), std::cos(0.8)), -0.1, 0.1});
  }
  ASSERT_TRUE(ball.Validate().ok());
  models.per_bone[1].push_back(ball);
  std::vector<TransformFields> local = LocalFromPose(s, RestPose(s));
  const glm::dvec3 root = glm::dvec3(WorldFromLocal(s, local)[1][3]);
  for (int f = 0; f < 20; ++f) {
    const double a = 0.3 * f;
    const glm::dvec3 target = root + glm::dvec3(0.4 * std::cos(a), 0.5 + 0.2 * std::sin(a), 0.3 * std::sin(2 * a));
    Solve(s, &local, target, &models);
    EXPECT_TRUE(hinge.Contains(local[2].rotation, 1e-9)) << f;
    EXPECT_TRUE(ball.Contains(local[1].rotation, 1e-9)) << f;
  }
}

TEST(IkJob, IsDeterministic) {
  const Skeleton s = MakeChain(5, 0.2);
  auto solve = [&] {
    std::vector<TransformFields> local = LocalFromPose(s, RestPose(s));
    Solve(s, &local, {0.9, 1.7, 0.2});
    return local;
  };
  const auto a = solve(), b = solve();
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].rotation, b[i].rotation);
    EXPECT_EQ(a[i].translation, b[i].translation);
  }
}

TEST(IkJob, ValidateRejectsBadChains) {
  Skeleton s = MakeChain(2, 0.5);
  std::vector<TransformFields> local = LocalFromPose(s, RestPose(s));
  IkJob job;
  job.skeleton = &s;
  job.local = &local;
  job.chain = {1, 3};  // 3 is not a child of 1
  EXPECT_FALSE(job.Validate().ok());
  job.chain = {2, 3};  // 2 is a middle bone, not a root
  EXPECT_FALSE(job.Validate().ok());
  job.chain = ChainOf(s);
  job.target = {std::nan(""), 0, 0};
  EXPECT_FALSE(job.Validate().ok());
  job.target = {0, 0, 0};
  EXPECT_TRUE(job.Validate().ok());
  std::vector<TransformFields> short_local(2);
  job.local = &short_local;
  EXPECT_FALSE(job.Validate().ok());
}

TEST(IkJob, FindIkChainsFollowsTheChainCodes) {
  Skeleton s = MakeChain(3, 0.5);
  auto c = FindIkChains(s);
  ASSERT_TRUE(c.ok()) << c.error().ToString();
  ASSERT_EQ(c->size(), 1u);
  EXPECT_EQ(c->front().bones, (std::vector<int>{1, 2, 3, 4}));
  s.bones[2].ik.chain_position = 0;  // breaks the chain between end and root
  auto bad = FindIkChains(s);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("ikChainPosition 0"), std::string::npos) << bad.error().message;
  s.bones[2].ik.chain_position = 3;
  s.bones[4].ik.chain_position = 0;  // root and middles without an end
  EXPECT_FALSE(FindIkChains(s).ok());
}
