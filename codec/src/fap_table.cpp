#include "bonestream/codec/fap_table.hpp"

namespace bonestream::codec {

const std::array<FapDefaultRange, kNumFaps>& FapDefaultRanges() {
  static const std::array<FapDefaultRange, kNumFaps> table = [] {
    std::array<FapDefaultRange, kNumFaps> t{};
    struct Span {
      int first, last;
      int32_t intra, p;
    };
    // Fact sheet §16.3, by FAP array index.
    constexpr Span spans[] = {
        {2, 2, 1080, 360},   {3, 3, 600, 180},    {4, 4, 1860, 600},   {5, 8, 600, 180},   {9, 10, 1860, 600},
        {11, 13, 600, 180},  {14, 16, 1080, 360}, {17, 17, 420, 180},  {18, 19, 1080, 600}, {20, 21, 600, 240},
        {22, 23, 1200, 420}, {24, 25, 900, 300},  {26, 27, 600, 180},  {28, 29, 420, 120}, {30, 35, 900, 360},
        {36, 39, 900, 300},  {40, 41, 600, 180},  {42, 46, 1080, 420}, {47, 49, 1860, 600}, {50, 50, 600, 180},
        {51, 51, 1860, 600}, {52, 55, 600, 180},  {56, 57, 1860, 600}, {58, 59, 600, 180}, {60, 61, 540, 120},
        {62, 62, 680, 180},  {63, 63, 900, 180},  {64, 65, 900, 240},  {66, 67, 900, 300},
    };
    for (const Span& s : spans) {
      for (int i = s.first; i <= s.last; ++i) t[static_cast<size_t>(i)] = {s.intra, s.p};
    }
    return t;
  }();
  return table;
}

}  // namespace bonestream::codec
