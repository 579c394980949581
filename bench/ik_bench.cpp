// IK solves per second (scene::IkJob) for 2-, 3- and 5-bone chains, without and with SBBone
// limits, from the rest pose ("cold") and from the previous frame's solution ("warm", as when
// posing a stream frame after frame). Targets: 256 forward-kinematics positions of random
// poses inside the limits (reachable). Items = solves.
#include <cmath>
#include <random>
#include <vector>

#include <benchmark/benchmark.h>

#include "bonestream/scene/ik_job.hpp"
#include "bonestream/scene/rotation.hpp"

namespace bs = bonestream::scene;
namespace codec = bonestream::codec;

namespace {

struct Fixture {
  bs::Skeleton skeleton;
  std::vector<int> chain;
  std::vector<glm::dvec3> targets;
};

Fixture Make(int n, bool limited) {
  Fixture f;
  for (int i = 0; i <= n; ++i) {
    bs::Bone b;
    b.id = i;
    b.name = "b" + std::to_string(i);
    b.parent = i - 1;
    b.rest.translation = i == 0 ? glm::dvec3(0.0) : glm::dvec3(0.0, 1.0 / n, 0.02);
    b.ik.chain_position = i == 0 ? 1 : i == n ? 2 : 3;
    if (limited && i < n) {
      b.ik.has_rotation = {true, true, true};
      b.ik.rotation = {glm::dvec2(-0.3, 1.4), glm::dvec2(-0.6, 0.6), glm::dvec2(-0.5, 0.8)};
    }
    f.skeleton.bones.push_back(b);
    f.chain.push_back(i);
  }
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int t = 0; t < 256; ++t) {
    bs::Pose p = bs::RestPose(f.skeleton);
    for (int i = 0; i < n; ++i) {
      for (int k = 0; k < 3; ++k) {
        const glm::dvec2 r = limited ? f.skeleton.bones[static_cast<size_t>(i)].ik.rotation[static_cast<size_t>(k)] : glm::dvec2(-1, 1);
        p[static_cast<size_t>(i)][static_cast<size_t>(codec::kRa + k)] = r.x + (r.y - r.x) * u(rng);
      }
    }
    f.targets.push_back(bs::JointPositions(f.skeleton, p).back());
  }
  return f;
}

void BM_Ik(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const bool limited = state.range(1) != 0, warm = state.range(2) != 0;
  const Fixture f = Make(n, limited);
  const std::vector<bs::TransformFields> rest = bs::LocalFromPose(f.skeleton, bs::RestPose(f.skeleton));
  std::vector<bs::TransformFields> local = rest;
  bs::IkResult r;
  bs::IkJob job;
  job.skeleton = &f.skeleton;
  job.chain = f.chain;
  job.local = &local;
  job.result = &r;
  size_t t = 0, reached = 0, solves = 0, iterations = 0;
  for (auto _ : state) {
    if (!warm) local = rest;
    job.target = f.targets[t];
    t = (t + 1) % f.targets.size();
    if (!job.Run().ok()) state.SkipWithError("IkJob failed");
    reached += r.reached ? 1 : 0;
    iterations += static_cast<size_t>(r.iterations);
    ++solves;
    benchmark::DoNotOptimize(local.back().rotation);
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["reached_pct"] = solves ? 100.0 * static_cast<double>(reached) / static_cast<double>(solves) : 0.0;
  state.counters["iterations"] = solves ? static_cast<double>(iterations) / static_cast<double>(solves) : 0.0;
  state.SetLabel(std::to_string(n) + " bones, " + (limited ? "limited" : "free") + ", " + (warm ? "warm" : "cold"));
}

}  // namespace

BENCHMARK(BM_Ik)->ArgsProduct({{2, 3, 5}, {0, 1}, {0, 1}})->ArgNames({"bones", "limited", "warm"});

BENCHMARK_MAIN();
