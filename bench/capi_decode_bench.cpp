// The native side of the WASM comparison (wasm/bench/run.sh): .bba files given on the command
// line decoded through the C API exactly as js/bonestream.mjs drives it — 64 KiB pushes into
// bs_demuxer, every unit into bs_bba_decoder, every frame received and its bones read.
//   capi_decode_bench [benchmark flags] FILE.bba...
// Counter bone_samples/s = frames x bones of the stream's ID set per second.
#include <benchmark/benchmark.h>

#include <cstdio>
#include <string>
#include <vector>

#include "bonestream/bonestream.h"
#include "bonestream/codec/file_io.hpp"

namespace {

void DecodeFile(benchmark::State& state, std::vector<uint8_t> bytes) {
  size_t frames = 0, bones = 0;
  double sink = 0;
  for (auto _ : state) {
    bs_demuxer* dmx = nullptr;
    bs_bba_decoder* dec = nullptr;
    bs_bba_frame* frame = nullptr;
    (void)bs_demuxer_create(0, &dmx);
    (void)bs_bba_frame_create(&frame);
    frames = 0;
    bs_event ev;
    auto drain = [&] {
      while (bs_demuxer_next(dmx, &ev) == BS_OK) {
        if (ev.type == BS_EVENT_HEADER && dec == nullptr) (void)bs_bba_decoder_create(dmx, nullptr, &dec);
        if (ev.type == BS_EVENT_UNIT && dec != nullptr) (void)bs_bba_decoder_send_unit(dec, &ev);
        while (dec != nullptr && bs_bba_decoder_receive(dec, frame) == BS_OK) {
          ++frames;
          sink += bs_bba_frame_bone(frame, 0)[0];
        }
      }
    };
    for (size_t pos = 0; pos < bytes.size(); pos += 65536) {
      (void)bs_demuxer_push(dmx, bytes.data() + pos, std::min<size_t>(65536, bytes.size() - pos));
      drain();
    }
    (void)bs_demuxer_push_end(dmx);
    drain();
    if (dec != nullptr && bs_bba_decoder_flush(dec) == BS_OK)
      while (bs_bba_decoder_receive(dec, frame) == BS_OK) ++frames;
    bones = dec != nullptr ? bs_bba_decoder_bone_count(dec) : 0;
    bs_bba_decoder_destroy(dec);
    bs_bba_frame_destroy(frame);
    bs_demuxer_destroy(dmx);
  }
  benchmark::DoNotOptimize(sink);
  state.counters["bone_samples/s"] =
      benchmark::Counter(static_cast<double>(frames * bones) * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["frames"] = static_cast<double>(frames);
  state.counters["bones"] = static_cast<double>(bones);
}

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (argc < 2) {
    std::fprintf(stderr, "usage: capi_decode_bench [benchmark flags] FILE.bba...\n");
    return 2;
  }
  for (int i = 1; i < argc; ++i) {
    auto bytes = bonestream::ReadFileBytes(argv[i]);
    if (!bytes.ok()) {
      std::fprintf(stderr, "capi_decode_bench: %s\n", bytes.error().message.c_str());
      return 1;
    }
    const std::string path = argv[i];
    benchmark::RegisterBenchmark(("CApiDecode/" + path.substr(path.find_last_of('/') + 1)).c_str(), DecodeFile, *bytes)
        ->Unit(benchmark::kMillisecond);
  }
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
