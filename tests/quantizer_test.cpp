// The FBA quantizer against fact sheet §8.3 / §21.7 and the bap_pred_scale table of §8.1.
#include "bonestream/codec/quantizer.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>

namespace bonestream::codec {
namespace {

TEST(QuantizerTest, HandComputedLevels) {
  // q = 0 is lossless
  EXPECT_EQ(FbaQuantize(12345, 0), 12345);
  EXPECT_EQ(FbaQuantize(-7, 0), -7);
  // q = 1 is the identity
  for (int64_t x = -50; x <= 50; ++x) EXPECT_EQ(FbaQuantize(x, 1), x);
  // q = 2: the first tie (x = 1) goes to 0, the next ones (3, 5) away from zero
  EXPECT_EQ(FbaQuantize(1, 2), 0);
  EXPECT_EQ(FbaQuantize(-1, 2), 0);
  EXPECT_EQ(FbaQuantize(2, 2), 1);
  EXPECT_EQ(FbaQuantize(3, 2), 2);
  EXPECT_EQ(FbaQuantize(-3, 2), -2);
  EXPECT_EQ(FbaQuantize(5, 2), 3);
  // q = 4: 2 -> 0, 6 (1.5) -> 2, 10 (2.5) -> 3, 3 -> 1, 5 -> 1
  EXPECT_EQ(FbaQuantize(2, 4), 0);
  EXPECT_EQ(FbaQuantize(3, 4), 1);
  EXPECT_EQ(FbaQuantize(5, 4), 1);
  EXPECT_EQ(FbaQuantize(6, 4), 2);
  EXPECT_EQ(FbaQuantize(-6, 4), -2);
  EXPECT_EQ(FbaQuantize(10, 4), 3);
  EXPECT_EQ(FbaQuantize(-10, 4), -3);
  // odd q = 5: no ties; 2 -> 0, 3 -> 1, 7 -> 1, 8 -> 2, 12 -> 2, 13 -> 3
  EXPECT_EQ(FbaQuantize(2, 5), 0);
  EXPECT_EQ(FbaQuantize(3, 5), 1);
  EXPECT_EQ(FbaQuantize(7, 5), 1);
  EXPECT_EQ(FbaQuantize(8, 5), 2);
  EXPECT_EQ(FbaQuantize(12, 5), 2);
  EXPECT_EQ(FbaQuantize(-13, 5), -3);
  EXPECT_EQ(FbaQuantize(0, 127), 0);
}

// Independent statement of the same rule: round x / q to the nearest integer, ties away from
// zero, except the first tie |x| = q / 2 which goes to 0.
int64_t Reference(int64_t x, int64_t q) {
  if (q == 0) return x;
  if (q % 2 == 0 && (x == q / 2 || x == -q / 2)) return 0;
  return static_cast<int64_t>(std::llround(static_cast<double>(x) / static_cast<double>(q)));
}

TEST(QuantizerTest, MatchesRoundingRuleExhaustively) {
  for (int64_t q = 1; q <= 300; ++q) {
    for (int64_t x = -2000; x <= 2000; ++x) {
      const int64_t l = FbaQuantize(x, q);
      ASSERT_EQ(l, Reference(x, q)) << "x=" << x << " q=" << q;
      // the reconstruction is within half a step, and the rule is odd-symmetric
      ASSERT_LE(std::abs(x - FbaDequantize(l, q)), q / 2 + (q % 2)) << "x=" << x << " q=" << q;
      ASSERT_EQ(FbaQuantize(-x, q), -l);
    }
  }
}

TEST(QuantizerTest, ExtremeValuesDoNotOverflow) {
  const int64_t mx = std::numeric_limits<int64_t>::max(), mn = std::numeric_limits<int64_t>::min();
  EXPECT_EQ(FbaQuantize(mx, 1), mx);
  EXPECT_EQ(FbaQuantize(mn, 1), mn);
  EXPECT_EQ(FbaQuantize(mn, 2), mn / 2);                 // -2^62 exactly
  EXPECT_EQ(FbaQuantize(mx, 2), mx / 2 + 1);             // (2^63 - 1) / 2 rounds up
  EXPECT_EQ(FbaQuantize(mn, 127), -((-(mn / 127)) + ((-(mn % 127)) * 2 >= 127 ? 1 : 0)));
  EXPECT_EQ(FbaQuantize(mx, mx), 1);
  EXPECT_EQ(FbaQuantize(mx / 2, mx), 0);
}

TEST(QuantizerTest, DequantAndScaleTable) {
  EXPECT_EQ(FbaDequantize(-7, 0), -7);
  EXPECT_EQ(FbaDequantize(-7, 3), -21);
  // fact sheet §8.1
  const int32_t table[32] = {0,  1,  2,  3,  5,  7,  9,  11, 14, 17,  20,  23,  27,  31,  35,  39,
                             43, 47, 52, 57, 62, 67, 72, 77, 82, 88, 94, 100, 106, 113, 120, 127};
  for (int q = 0; q <= kMaxQuant; ++q) {
    EXPECT_EQ(kBapPredScale[static_cast<size_t>(q)], table[q]) << q;
    EXPECT_EQ(RangeScaler(q), q == 0 ? 1 : table[q]);
  }
  // §9: the alphabet size with the widest ranges (31 * 60 = 1860 each way), Q = 0..31
  const int n[32] = {3721, 3721, 1861, 1241, 745, 531, 413, 339, 265, 219, 187, 161, 137, 121, 107, 95,
                     87,   79,   71,   65,   61,  55,  51,  49,  45,  43,  39,  37,  35,  33,  31,  29};
  for (int q = 0; q <= kMaxQuant; ++q) EXPECT_EQ(2 * (1860 / RangeScaler(q)) + 1, n[q]) << q;
}

}  // namespace
}  // namespace bonestream::codec
