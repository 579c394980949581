// The rANS profile as a user selects it: bap_encode --entropy-coder rans, bba_info and
// bba_decode on the result (same BVH as the default coder's), refusal with --mode dct.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "tool_test_support.hpp"

namespace {

using tool_test::RunToolCaptured;

std::string Slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

class BbaRansTool : public tool_test::ScratchTest {};

TEST_F(BbaRansTool, EncodeInfoDecodeGiveTheDefaultCodersMotion) {
  const std::string src = BONESTREAM_SOURCE_DIR "/data/cmu_01_01.bvh";
  auto r = RunToolCaptured("bap_encode " + src + " -o " + Path("fba.bba") + " --q 4");
  ASSERT_EQ(r.code, 0) << r.out;
  r = RunToolCaptured("bap_encode " + src + " -o " + Path("rans.bba") + " --q 4 --entropy-coder rans");
  ASSERT_EQ(r.code, 0) << r.out;
  r = RunToolCaptured("bba_info " + Path("rans.bba"));
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("rANS entropy coder"), std::string::npos) << r.out;
  r = RunToolCaptured("bba_info " + Path("fba.bba") + " --json");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("\"entropy_coder\": \"fba\""), std::string::npos) << r.out;
  ASSERT_EQ(RunToolCaptured("bba_decode " + Path("fba.bba") + " -o " + Path("fba.bvh")).code, 0);
  ASSERT_EQ(RunToolCaptured("bba_decode " + Path("rans.bba") + " -o " + Path("rans.bvh")).code, 0);
  const std::string a = Slurp(Path("fba.bvh"));
  EXPECT_GT(a.size(), 10000u);
  EXPECT_EQ(a, Slurp(Path("rans.bvh")));
}

// rans writes entropy_coder 2 (chained states), rans1 entropy_coder 1: bba_info names them,
// both decode to the same motion, the chained file is the smaller.
TEST_F(BbaRansTool, RansIsChainedStatesAndRans1ExplicitStates) {
  const std::string src = BONESTREAM_SOURCE_DIR "/data/cmu_01_01.bvh";
  for (const char* c : {"rans", "rans1"}) {
    auto r = RunToolCaptured("bap_encode " + src + " -o " + Path(std::string(c) + ".bba") + " --q 4 --entropy-coder " + c);
    ASSERT_EQ(r.code, 0) << r.out;
    ASSERT_EQ(RunToolCaptured("bba_decode " + Path(std::string(c) + ".bba") + " -o " + Path(std::string(c) + ".bvh")).code, 0);
  }
  auto r = RunToolCaptured("bba_info " + Path("rans.bba") + " --json");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("\"entropy_coder\": \"rans-chained\""), std::string::npos) << r.out;
  r = RunToolCaptured("bba_info " + Path("rans1.bba") + " --json");
  ASSERT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("\"entropy_coder\": \"rans\""), std::string::npos) << r.out;
  EXPECT_EQ(Slurp(Path("rans.bvh")), Slurp(Path("rans1.bvh")));
  EXPECT_LT(Slurp(Path("rans.bba")).size(), Slurp(Path("rans1.bba")).size());
}

TEST_F(BbaRansTool, DctModeRefusesTheRansCoder) {
  const auto r = RunToolCaptured("bap_encode " BONESTREAM_SOURCE_DIR "/data/cmu_01_01.bvh -o " + Path("x.bba") +
                                 " --mode dct --entropy-coder rans");
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.out.find("--entropy-coder"), std::string::npos) << r.out;
  EXPECT_FALSE(std::ifstream(Path("x.bba")).good());
}

}  // namespace
