// BBA encode and decode throughput on the full CMU clip (../shared/data/bvh/01_01.bvh:
// 31 animated joints, 120 fps, 2752 frames). Counters: bone-samples/s (animated bones x
// frames), values/s, and "x real time". BM_StreamDecode: the streaming path a player runs.
#include <benchmark/benchmark.h>

#include "bba_jobs.hpp"
#include "bonestream/codec/bba_container.hpp"
#include "bonestream/codec/bba_decoder.hpp"
#include "bonestream/codec/bba_demuxer.hpp"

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

// The streaming decode path (container v2 -> BbaDemuxer in 4 KiB chunks -> BbaDecoder -> one
// reused frame buffer), predictive (Q 1) and DCT (Q 16); and the container's fixed cost per unit.
const codec::BbaFile& Encoded(codec::BbaCodingMode mode) {
  static codec::BbaFile files[2];
  codec::BbaFile& f = files[mode == codec::BbaCodingMode::kDct];
  if (f.units.empty()) {
    BbaEncodeSettings s;
    s.mode = mode;
    s.quant = mode == codec::BbaCodingMode::kDct ? 16 : 1;
    auto r = EncodeClipToBba(Clip(), s);
    if (!r.ok()) std::exit(1);
    f = r->file;
  }
  return f;
}

void BM_StreamDecode(benchmark::State& state) {
  const auto mode = state.range(0) ? codec::BbaCodingMode::kDct : codec::BbaCodingMode::kPredictive;
  codec::BbaMuxer mux;
  std::vector<uint8_t> bytes;
  const codec::BbaFile& file = Encoded(mode);
  (void)mux.Start(file.header, file.model, &bytes);
  uint64_t payload = 0;
  for (const auto& u : file.units) {
    (void)mux.WriteUnit(u, &bytes);
    payload += u.bytes.size();
  }
  const uint64_t overhead = mux.unit_overhead_bytes();
  (void)mux.Finish(&bytes);
  codec::BbaDecodedFrame frame;
  size_t frames = 0;
  for (auto _ : state) {
    codec::BbaDemuxer demux;
    codec::BbaDecoder dec;
    frames = 0;
    for (size_t pos = 0; pos < bytes.size(); pos += 4096) {
      demux.Push(bytes.data() + pos, std::min<size_t>(4096, bytes.size() - pos));
      codec::BbaDemuxEvent ev;
      while (demux.Next(&ev) == codec::BbaDemuxStatus::kEvent) {
        if (ev.type == codec::BbaDemuxEventType::kHeader) (void)dec.Init(demux.header());
        if (ev.type == codec::BbaDemuxEventType::kUnit) (void)dec.SendUnit(ev.unit);
        while (dec.ReceiveFrame(&frame) == codec::BbaReceiveStatus::kFrame) ++frames;
      }
    }
    benchmark::DoNotOptimize(frame.bones.data());
  }
  const double it = static_cast<double>(state.iterations());
  state.counters["bone_samples/s"] = benchmark::Counter(static_cast<double>(frames * AnimatedBones()) * it, benchmark::Counter::kIsRate);
  state.counters["units"] = static_cast<double>(file.units.size());
  state.counters["overhead_bits/unit"] = 8.0 * static_cast<double>(overhead) / static_cast<double>(file.units.size());
  state.counters["overhead_%"] = 100.0 * static_cast<double>(overhead) / static_cast<double>(payload + overhead);
}

}  // namespace

BENCHMARK(BM_StreamDecode)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Encode)->Arg(1)->Arg(8)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Decode)->Arg(1)->Arg(8)->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
