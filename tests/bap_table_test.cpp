// The BAP table against the fact sheet's raw tables (§7 group lists, §16.1/§16.2 BQP rows),
// typed in here independently of the table in codec/src/bap_table.cpp.
#include <gtest/gtest.h>

#include <set>

#include "bonestream/codec/bap_table.hpp"

using namespace bonestream::codec;

namespace {
// §16.1, active BQP, BAP 1..296
const int kActive[296] = {
    170, 170, 170, 170, 170, 170, 170, 256, 256, 170, 170, 256, 256, 170, 170, 256, 256, 256, 256, 256,
    256, 256, 256, 170, 170, 170, 170, 170, 170, 170, 170, 170, 170, 170, 170, 256, 256, 170, 170, 256,
    256, 170, 170, 170, 170, 256, 256, 170, 170, 170, 256, 256, 256, 170, 170, 170, 256, 256, 256, 170,
    170, 170, 256, 256, 256, 256, 256, 256, 256, 256, 256, 170, 170, 170, 256, 256, 256, 256, 256, 256,
    256, 256, 256, 256, 256, 256, 170, 170, 170, 256, 256, 256, 256, 256, 256, 256, 256, 256, 170, 170,
    170, 256, 256, 256, 256, 256, 256, 170, 170, 170, 256, 256, 256, 170, 170, 170, 256, 256, 256, 170,
    170, 170, 512, 512, 170, 170, 170, 170, 256, 256, 170, 170, 170, 170, 256, 256, 170, 170, 170, 170,
    256, 256, 170, 170, 170, 170, 256, 256, 170, 170, 170, 170, 256, 256, 170, 170, 170, 170, 256, 256,
    170, 170, 170, 170, 256, 256, 170, 170, 170, 170, 170, 170, 170, 170, 256, 256, 170, 170, 170, 170,
    2,   2,   2,   170, 170, 170};
// §16.2, standard BQP, BAP 1..186
const int kStandard[186] = {
    64,  64,  64,  128, 128, 128, 128, 256, 256, 128, 128, 256, 256, 128, 128, 256, 256, 256, 256, 256,
    256, 256, 256, 128, 128, 128, 128, 128, 128, 128, 128, 64,  64,  64,  64,  256, 256, 64,  64,  256,
    256, 128, 128, 128, 128, 256, 256, 128, 128, 128, 256, 256, 256, 128, 128, 128, 256, 256, 256, 128,
    128, 128, 256, 256, 256, 256, 256, 256, 256, 256, 256, 128, 128, 128, 256, 256, 256, 256, 256, 256,
    256, 256, 256, 256, 256, 256, 128, 128, 128, 256, 256, 256, 256, 256, 256, 256, 256, 256, 128, 128,
    128, 256, 256, 256, 256, 256, 256, 128, 128, 128, 256, 256, 256, 128, 128, 128, 256, 256, 256, 128,
    128, 128, 512, 512, 128, 128, 128, 128, 256, 256, 128, 128, 128, 128, 256, 256, 128, 128, 128, 128,
    256, 256, 128, 128, 128, 128, 256, 256, 128, 128, 128, 128, 256, 256, 128, 128, 128, 128, 256, 256,
    128, 128, 128, 128, 256, 256, 128, 128, 128, 128, 128, 128, 128, 128, 256, 256, 128, 128, 128, 128,
    64,  64,  64,  64,  64,  64};
}  // namespace

TEST(BapTable, StepsMatchTheRawTables) {
  for (int b = 1; b <= kNumBaps; ++b) {
    SCOPED_TRACE(b);
    EXPECT_EQ(Bap(b).number, b);
    EXPECT_EQ(Bap(b).bqp_active, b <= 186 ? kActive[b - 1] : 1);
    EXPECT_EQ(Bap(b).bqp_standard, b <= 186 ? kStandard[b - 1] : 1);
    EXPECT_EQ(BapStep(b, BqpTable::kActive), Bap(b).bqp_active);
  }
}

TEST(BapTable, GroupsInCodingOrder) {
  const int sizes[24] = {3, 4, 4, 6, 6, 5, 5, 7, 7, 12, 15, 18, 18, 12, 16, 16, 13, 13, 6, 22, 22, 22, 22, 22};
  std::set<int> seen;
  for (int g = 1; g <= kNumBapGroups; ++g) {
    auto grp = BapGroup(g);
    ASSERT_EQ(static_cast<int>(grp.size()), sizes[g - 1]) << g;
    for (size_t j = 0; j < grp.size(); ++j) {
      EXPECT_EQ(Bap(grp[j]).group, g);
      EXPECT_EQ(Bap(grp[j]).position, static_cast<int>(j));
      EXPECT_TRUE(seen.insert(grp[j]).second);
    }
  }
  EXPECT_EQ(seen.size(), 296u);
  // a few lists from §7
  auto eq = [](std::span<const int> s, std::vector<int> v) { return std::vector<int>(s.begin(), s.end()) == v; };
  EXPECT_TRUE(eq(BapGroup(2), {4, 6, 10, 14}));
  EXPECT_TRUE(eq(BapGroup(8), {24, 26, 28, 30, 40, 44, 46}));
  EXPECT_TRUE(eq(BapGroup(10), {48, 49, 50, 60, 61, 62, 87, 88, 89, 114, 115, 116}));
  EXPECT_TRUE(eq(BapGroup(17), {123, 127, 129, 135, 139, 141, 147, 151, 153, 159, 163, 165, 175}));
  EXPECT_TRUE(eq(BapGroup(19), {181, 182, 183, 184, 185, 186}));
  EXPECT_EQ(BapGroup(24).front(), 275);
  EXPECT_EQ(BapGroup(24).back(), 296);
}

TEST(BapTable, NamesJointsAxes) {
  EXPECT_EQ(Bap(1).name, "sacroiliac_tilt");
  EXPECT_EQ(Bap(38).joint, "l_elbow");
  EXPECT_EQ(Bap(38).axis, kBapRotNegX);
  EXPECT_EQ(Bap(181).axis, kBapTransY);
  EXPECT_EQ(Bap(182).axis, kBapTransX);
  EXPECT_EQ(Bap(183).axis, kBapTransZ);
  EXPECT_EQ(Bap(184).axis, kBapRotY);
  EXPECT_EQ(Bap(186).axis, kBapRotX);
  EXPECT_TRUE(Bap(181).is_translation());
  EXPECT_TRUE(Bap(184).is_rotation());
  EXPECT_EQ(Bap(99).joint, "vt10");
  EXPECT_EQ(Bap(200).joint, "");
  EXPECT_EQ(Bap(200).axis, kBapAxisNone);
  EXPECT_EQ(BapNumberOfName("r_wrist_twisting"), 47);
  EXPECT_EQ(BapNumberOfName("nope"), 0);
  for (int b = 1; b <= 186; ++b) EXPECT_FALSE(Bap(b).joint.empty()) << b;
}
