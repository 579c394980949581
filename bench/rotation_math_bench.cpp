// SPEC.md §6.6.8's Sin, Cos (as SinCos), Acos, Atan2 (codec/src/rotation_math.hpp, inlined)
// beside the C library's sin, sincos (sin + cos), acos, atan2, on the arguments the BBA
// interpolation passes them: slerp angles in [0, π/2], Euler half-angles in [−π/2, π/2],
// quaternion dot products in [0, 1), rotation-matrix entries in [−1, 1]. Throughput over
// 4096 independent arguments per iteration (items/s = calls/s).
#include <benchmark/benchmark.h>

#include <cmath>
#include <random>
#include <vector>

#include "../codec/src/rotation_math.hpp"

namespace rm = bonestream::codec::rotation_math;

namespace {

constexpr size_t kN = 4096;

std::vector<double> Uniform(double lo, double hi, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(lo, hi);
  std::vector<double> v(kN);
  for (double& x : v) x = u(rng);
  return v;
}

template <class F>
void Run1(benchmark::State& state, const std::vector<double>& a, F f) {
  for (auto _ : state) {
    double s = 0;
    for (double x : a) s += f(x);
    benchmark::DoNotOptimize(s);
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()) * static_cast<int64_t>(kN));
}

template <class F>
void Run2(benchmark::State& state, const std::vector<double>& a, const std::vector<double>& b, F f) {
  for (auto _ : state) {
    double s = 0;
    for (size_t i = 0; i < kN; ++i) s += f(a[i], b[i]);
    benchmark::DoNotOptimize(s);
  }
  state.SetItemsProcessed(static_cast<int64_t>(state.iterations()) * static_cast<int64_t>(kN));
}

const std::vector<double> kSlerpAngles = Uniform(0.0, 1.5707963267948966, 1);
const std::vector<double> kHalfAngles = Uniform(-1.5707963267948966, 1.5707963267948966, 2);
const std::vector<double> kDots = Uniform(0.0, 1.0 - 1e-12, 3);
const std::vector<double> kEntriesY = Uniform(-1.0, 1.0, 4), kEntriesX = Uniform(-1.0, 1.0, 5);

void BM_Sin_Libm(benchmark::State& s) { Run1(s, kSlerpAngles, [](double x) { return std::sin(x); }); }
void BM_Sin_Spec(benchmark::State& s) { Run1(s, kSlerpAngles, [](double x) { return rm::Sin(x); }); }
void BM_SinCos_Libm(benchmark::State& s) { Run1(s, kHalfAngles, [](double x) { return std::sin(x) + std::cos(x); }); }
void BM_SinCos_Spec(benchmark::State& s) {
  Run1(s, kHalfAngles, [](double x) {
    double sn, cs;
    rm::SinCos(x, &sn, &cs);
    return sn + cs;
  });
}
void BM_Acos_Libm(benchmark::State& s) { Run1(s, kDots, [](double x) { return std::acos(x); }); }
void BM_Acos_Spec(benchmark::State& s) { Run1(s, kDots, [](double x) { return rm::Acos(x); }); }
void BM_Atan2_Libm(benchmark::State& s) { Run2(s, kEntriesY, kEntriesX, [](double y, double x) { return std::atan2(y, x); }); }
void BM_Atan2_Spec(benchmark::State& s) { Run2(s, kEntriesY, kEntriesX, [](double y, double x) { return rm::Atan2(y, x); }); }

BENCHMARK(BM_Sin_Libm);
BENCHMARK(BM_Sin_Spec);
BENCHMARK(BM_SinCos_Libm);
BENCHMARK(BM_SinCos_Spec);
BENCHMARK(BM_Acos_Libm);
BENCHMARK(BM_Acos_Spec);
BENCHMARK(BM_Atan2_Libm);
BENCHMARK(BM_Atan2_Spec);

}  // namespace

BENCHMARK_MAIN();
