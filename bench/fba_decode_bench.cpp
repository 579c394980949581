// FBA decoding speed: the whole-buffer FbaDecoder::Decode against the push decoder
// (FbaStreamDecoder) fed 4096, 64, 7 and 1 bytes at a time, on the streams the project's
// encoder makes of the VREng .bap files (all of them, concatenated as separate streams).
// Counters: planes/s and input MB/s. Figures: bench/RESULTS.md "FBA push decoder".
#include <benchmark/benchmark.h>

#include <algorithm>
#include <filesystem>

#include "bonestream/codec/bap_text.hpp"
#include "bonestream/codec/fba_stream.hpp"
#include "bonestream/codec/fba_stream_decoder.hpp"

using namespace bonestream::codec;

namespace {

const std::vector<std::vector<uint8_t>>& Streams() {
  static const std::vector<std::vector<uint8_t>> streams = [] {
    std::vector<std::vector<uint8_t>> out;
    std::vector<std::string> files;
    for (const auto& e : std::filesystem::recursive_directory_iterator(BONESTREAM_SHARED_DATA "/bap")) {
      if (e.is_regular_file() && e.path().extension() == ".bap") files.push_back(e.path().string());
    }
    std::sort(files.begin(), files.end());
    for (const auto& f : files) {
      auto t = ReadBapFile(f, {}, nullptr);
      if (!t.ok() || t->frames.empty()) continue;
      auto e = FbaEncoder().Encode(t->ToSequence());
      if (e.ok()) out.push_back(e->bytes);
    }
    return out;
  }();
  return streams;
}

void Count(benchmark::State& state, uint64_t planes, uint64_t bytes) {
  state.counters["planes/s"] = benchmark::Counter(static_cast<double>(planes), benchmark::Counter::kIsRate);
  state.counters["MB/s"] = benchmark::Counter(static_cast<double>(bytes) / 1e6, benchmark::Counter::kIsRate);
}

void BM_FbaWholeBuffer(benchmark::State& state) {
  uint64_t planes = 0, bytes = 0;
  for (auto _ : state) {
    for (const auto& s : Streams()) {
      auto d = FbaDecoder().Decode(s);
      planes += static_cast<uint64_t>(d->planes);
      bytes += s.size();
    }
  }
  Count(state, planes, bytes);
}
BENCHMARK(BM_FbaWholeBuffer)->Unit(benchmark::kMillisecond);

void BM_FbaPushed(benchmark::State& state) {
  const size_t chunk = static_cast<size_t>(state.range(0));
  uint64_t planes = 0, bytes = 0;
  BapFrame f;
  for (auto _ : state) {
    for (const auto& s : Streams()) {
      FbaStreamDecoder d;
      for (size_t at = 0; at <= s.size(); at += chunk) {
        if (at < s.size()) {
          (void)d.Send(s.data() + at, std::min(chunk, s.size() - at));
        } else {
          d.Flush();
        }
        while (*d.Receive(&f) == FbaReceive::kFrame) ++planes;
      }
      bytes += s.size();
    }
  }
  Count(state, planes, bytes);
}
BENCHMARK(BM_FbaPushed)->Arg(4096)->Arg(64)->Arg(7)->Arg(1)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
