// Skinning throughput: LBS and DQS over the SoA layout with 4 influences per vertex, positions
// only and positions + normals, beside a memcpy of the bytes the kernel reads (positions,
// bone indices and weights: 36 bytes a vertex) as the yardstick. Items = vertices.
#include <cstring>
#include <random>
#include <vector>

#include <benchmark/benchmark.h>
#include <glm/gtc/matrix_transform.hpp>
#include <glm/gtc/quaternion.hpp>

#include "bonestream/scene/skinning.hpp"

namespace bs = bonestream::scene;

namespace {

constexpr size_t kBones = 64;

struct Fixture {
  bs::SkinBinding binding;
  std::vector<float> lbs, dqs;
};

const Fixture& Get(size_t n, bool normals) {
  static std::vector<std::pair<std::pair<size_t, bool>, Fixture>> cache;
  for (auto& [key, f] : cache) {
    if (key.first == n && key.second == normals) return f;
  }
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> d(-1, 1), w(0.05, 1);
  std::uniform_int_distribution<int> bone(0, kBones - 1);
  std::vector<glm::dvec3> pos(n), nrm;
  bs::SkinWeights weights(n);
  for (size_t v = 0; v < n; ++v) {
    pos[v] = {d(rng), d(rng), d(rng)};
    if (normals) nrm.push_back(glm::normalize(glm::dvec3(d(rng), d(rng), 1.0)));
    // 4 distinct, clustered bones (as in a real mesh: neighbours share bones)
    const int b0 = static_cast<int>((v / 256) % (kBones - 4));
    for (int k = 0; k < 4; ++k) weights[v].push_back({b0 + k, w(rng)});
  }
  std::vector<glm::dmat4> K;
  for (size_t j = 0; j < kBones; ++j) {
    K.push_back(glm::translate(glm::dmat4(1.0), glm::dvec3(d(rng), d(rng), d(rng))) *
                glm::mat4_cast(glm::angleAxis(d(rng), glm::normalize(glm::dvec3(d(rng), d(rng), 1.0)))));
  }
  Fixture f;
  f.binding = std::move(bs::BindSkin(pos, nrm, weights, kBones).value());
  f.lbs = bs::MakeLbsPalette(K);
  f.dqs = bs::MakeDqsPalette(K);
  cache.emplace_back(std::make_pair(n, normals), std::move(f));
  return cache.back().second;
}

void BM_Lbs(benchmark::State& state) {
  const Fixture& f = Get(static_cast<size_t>(state.range(0)), state.range(1) != 0);
  bs::SkinOutput out;
  for (auto _ : state) {
    bs::SkinLbs(f.binding, f.lbs.data(), out);
    benchmark::DoNotOptimize(out.x.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()) * state.range(0));
}

void BM_Dqs(benchmark::State& state) {
  const Fixture& f = Get(static_cast<size_t>(state.range(0)), state.range(1) != 0);
  bs::SkinOutput out;
  for (auto _ : state) {
    bs::SkinDqs(f.binding, f.dqs.data(), out);
    benchmark::DoNotOptimize(out.x.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()) * state.range(0));
}

void BM_MemcpySameBytes(benchmark::State& state) {
  const size_t n = static_cast<size_t>(state.range(0));
  const size_t bytes = n * (3 * sizeof(float) + 4 * sizeof(uint16_t) + 4 * sizeof(float));
  std::vector<char> src(bytes, 1), dst(bytes);
  for (auto _ : state) {
    std::memcpy(dst.data(), src.data(), bytes);
    benchmark::DoNotOptimize(dst.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()) * state.range(0));
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations()) * static_cast<int64_t>(bytes));
}

}  // namespace

// args: vertices, normals (0/1)
BENCHMARK(BM_Lbs)->Args({10000, 0})->Args({1000000, 0})->Args({10000, 1})->Args({1000000, 1});
BENCHMARK(BM_Dqs)->Args({10000, 0})->Args({1000000, 0})->Args({10000, 1})->Args({1000000, 1});
BENCHMARK(BM_MemcpySameBytes)->Arg(10000)->Arg(1000000);
BENCHMARK_MAIN();
