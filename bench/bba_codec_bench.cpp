// BBA encode and decode throughput on the full CMU clip (../shared/data/bvh/01_01.bvh:
// 31 animated joints, 120 fps, 2752 frames). Counters: bone-samples/s (animated bones x
// frames), values/s, and "x real time".
#include <benchmark/benchmark.h>

#include "bba_jobs.hpp"
#include "bonestream/codec/bba_container.hpp"

using namespace bonestream;
using namespace bonestream::tools;

namespace {

const SkeletalClip& Clip() {
  static const SkeletalClip clip = [] {
    auto c = LoadSkeletalClip(BONESTREAM_SHARED_DATA "/bvh/01_01.bvh");
    if (!c.ok()) {
      std::fprintf(stderr, "%s\n", c.error().ToString().c_str());
      std::exit(1);
    }
    return *c;
  }();
  return clip;
}

size_t AnimatedBones() {
  size_t n = 0;
  for (const auto& b : Clip().skeleton.bones) n += b.animated != 0;
  return n;
}

struct Prepared {
  codec::BbaHeader header;
  std::vector<codec::BbaSourceFrame> frames;
};

Prepared Prepare(int quant) {
  BbaEncodeSettings s;
  s.quant = quant;
  auto h = MakeBbaHeader(Clip(), s);
  Prepared p{*h, {}};
  codec::BbaFrameMask mask;
  for (size_t j = 0; j < Clip().skeleton.bones.size(); ++j) {
    if (Clip().skeleton.bones[j].animated) mask.bones.push_back({static_cast<uint16_t>(j), Clip().skeleton.bones[j].animated});
  }
  for (size_t f = 0; f < Clip().motion.frames.size(); ++f) {
    p.frames.push_back({static_cast<uint32_t>(f), mask, Clip().motion.frames[f], {}, false});
  }
  return p;
}

void SetCounters(benchmark::State& state) {
  const double frames = static_cast<double>(Clip().motion.frames.size());
  const double it = static_cast<double>(state.iterations());
  state.counters["bone_samples/s"] = benchmark::Counter(frames * static_cast<double>(AnimatedBones()) * it, benchmark::Counter::kIsRate);
  state.counters["frames/s"] = benchmark::Counter(frames * it, benchmark::Counter::kIsRate);
  state.counters["x_realtime"] = benchmark::Counter(frames * Clip().motion.frame_time * it, benchmark::Counter::kIsRate);
}

void BM_Encode(benchmark::State& state) {
  Prepared p = Prepare(static_cast<int>(state.range(0)));
  for (auto _ : state) {
    codec::BbaHeader h = p.header;
    auto units = codec::BbaEncoder().Encode(&h, p.frames);
    benchmark::DoNotOptimize(units);
  }
  SetCounters(state);
}

void BM_Decode(benchmark::State& state) {
  Prepared p = Prepare(static_cast<int>(state.range(0)));
  codec::BbaHeader h = p.header;
  auto units = codec::BbaEncoder().Encode(&h, p.frames);
  std::vector<codec::BbaDecodedFrame> out;
  out.reserve(p.frames.size());
  for (auto _ : state) {
    codec::BbaDecoder d;
    (void)d.Init(h);
    out.clear();
    for (const auto& u : *units) (void)DecodeUnitInto(d, u, &out);
    benchmark::DoNotOptimize(out.data());
  }
  SetCounters(state);
}

}  // namespace

BENCHMARK(BM_Encode)->Arg(1)->Arg(8)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Decode)->Arg(1)->Arg(8)->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
