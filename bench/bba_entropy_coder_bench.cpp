// Decode speed and rate of the predictive BBA stream with the FBA arithmetic coder and with
// the rANS profile (SPEC.md §10), beside the DCT mode, in one run. Clips: the full CMU 01_01
// (../shared/data/bvh/01_01.bvh, 120 fps) and the glTF Testwuson.glb (sampled at 30 fps;
// not used to tune the coder). Decoding: units in memory -> BbaDecoder::SendUnit ->
// ReceiveFrame into one reused frame (the streaming API a player runs; no allocation in the
// steady state). Counters: bone-samples/s (animated bones x frames), kbit/s of the access
// units, bits per coded value.
#include <benchmark/benchmark.h>

#include <cstdio>
#include <filesystem>
#include <map>

#include "bba_jobs.hpp"
#include "bonestream/codec/bba_decoder.hpp"

using namespace bonestream;
using namespace bonestream::tools;

namespace {

struct ClipInfo {
  const char* name;
  const char* path;
};
const ClipInfo kClips[] = {{"cmu_01_01", BONESTREAM_SHARED_DATA "/bvh/01_01.bvh"},
                           {"testwuson_glb", BONESTREAM_SHARED_DATA "/gltf/Testwuson.glb"}};

const SkeletalClip* Clip(int c) {
  static std::map<int, std::unique_ptr<SkeletalClip>> clips;
  auto it = clips.find(c);
  if (it != clips.end()) return it->second.get();
  std::unique_ptr<SkeletalClip> p;
  if (std::filesystem::exists(kClips[c].path)) {
    auto r = LoadSkeletalClip(kClips[c].path, 30.0);
    if (r.ok()) p = std::make_unique<SkeletalClip>(std::move(*r));
  }
  return (clips[c] = std::move(p)).get();
}

enum Variant { kFba = 0, kRans = 1, kDct = 2, kRansChained = 3 };
const char* kVariantNames[] = {"fba", "rans", "dct", "rans-chained"};

struct Coded {
  codec::BbaFile file;
  double stream_kbps = 0;
  double bits_per_value = 0;
  size_t bone_samples = 0;
};

// keyframes: 0 every frame; 1 key frames at 0.5 % of the skeleton height (the issue's
// setting: --keyframe-tolerance 0.13 on CMU 01_01, height 26.07; the decoder interpolates
// the dropped frames)
const Coded& Get(int clip, Variant v, int quant, int keyframes) {
  static std::map<std::tuple<int, int, int, int>, Coded> cache;
  auto key = std::make_tuple(clip, static_cast<int>(v), quant, keyframes);
  auto it = cache.find(key);
  if (it != cache.end()) return it->second;
  BbaEncodeSettings s;
  s.quant = quant;
  s.mode = v == kDct ? codec::BbaCodingMode::kDct : codec::BbaCodingMode::kPredictive;
  s.entropy_coder = v == kRans          ? codec::BbaEntropyCoder::kRans
                    : v == kRansChained ? codec::BbaEntropyCoder::kRansChained
                                        : codec::BbaEntropyCoder::kFba;
  if (keyframes) s.keyframe_tolerance = 0.005 * Clip(clip)->skeleton.Height();
  auto r = EncodeClipToBba(*Clip(clip), s);
  if (!r.ok()) {
    std::fprintf(stderr, "%s\n", r.error().ToString().c_str());
    std::exit(1);
  }
  Coded c;
  c.file = r->file;
  c.stream_kbps = r->stream_kbps;
  size_t animated = 0, values = 0;
  for (const auto& b : Clip(clip)->skeleton.bones) {
    animated += b.animated != 0;
    values += static_cast<size_t>(__builtin_popcount(b.animated));
  }
  c.bone_samples = animated * r->frames;
  c.bits_per_value = 8.0 * static_cast<double>(r->stream_bytes) / static_cast<double>(values * r->frames);
  return cache[key] = std::move(c);
}

// Arguments: clip, variant, Q, key frames (0 / 1).
void BM_DecodeStream(benchmark::State& state) {
  const int clip = static_cast<int>(state.range(0));
  if (!Clip(clip)) {
    state.SkipWithError("clip not found");
    return;
  }
  const Coded& c = Get(clip, static_cast<Variant>(state.range(1)), static_cast<int>(state.range(2)), static_cast<int>(state.range(3)));
  state.SetLabel(std::string(kClips[clip].name) + " " + kVariantNames[state.range(1)] + " Q" + std::to_string(state.range(2)) +
                 (state.range(3) ? " keyframes 0.5%" : ""));
  codec::BbaDecoder d;
  codec::BbaDecodedFrame frame;
  size_t frames = 0;
  for (auto _ : state) {
    (void)d.Init(c.file.header);
    for (const auto& u : c.file.units) {
      if (!d.SendUnit(u).ok()) {
        state.SkipWithError("decode error");
        return;
      }
      while (d.ReceiveFrame(&frame) == codec::BbaReceiveStatus::kFrame) ++frames;
    }
    benchmark::DoNotOptimize(frame.bones.data());
  }
  const double per_frame = static_cast<double>(c.bone_samples) / static_cast<double>(Clip(clip)->motion.frames.size());
  state.counters["bone_samples/s"] = benchmark::Counter(static_cast<double>(frames) * per_frame, benchmark::Counter::kIsRate);
  state.counters["kbit/s"] = c.stream_kbps;
  state.counters["bits/value"] = c.bits_per_value;
}

void Args(benchmark::internal::Benchmark* b) {
  for (int clip = 0; clip < 2; ++clip) {
    for (int q : {1, 8}) {
      b->Args({clip, kFba, q, 0});
      b->Args({clip, kRans, q, 0});
      b->Args({clip, kRansChained, q, 0});
    }
    b->Args({clip, kFba, 1, 1});
    b->Args({clip, kRans, 1, 1});
    b->Args({clip, kRansChained, 1, 1});
    b->Args({clip, kDct, 16, 0});
  }
}

}  // namespace

BENCHMARK(BM_DecodeStream)->Apply(Args)->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
