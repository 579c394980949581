// bap_encode IN.fap -o OUT.fba and bba_decode IN.fba -o OUT.fap on every VREng .fap file:
// the written .fap equals the encoder's --recon file and is within half a quantization step
// of the source; wrong output kinds are refused with a message and no output file.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>

#include "bonestream/codec/bap_text.hpp"
#include "bonestream/codec/fap_table.hpp"
#include "bonestream/codec/file_io.hpp"
#include "real_bap_files.hpp"
#include "tool_test_support.hpp"

using namespace bonestream::codec;

namespace {

class FapTools : public tool_test::ScratchTest {};

}  // namespace

TEST_F(FapTools, EncodeDecodeEveryVrengFapFile) {
  const auto files = RealFapFiles();
  ASSERT_GE(files.size(), 20u);
  for (const std::string& in : files) {
    const int q = 3;
    auto run = tool_test::RunToolCaptured("bap_encode " + in + " -o " + Path("a.fba") + " --q " + std::to_string(q) + " --recon " +
                                          Path("r.fap"));
    ASSERT_EQ(run.code, 0) << in << ": " << run.out;
    run = tool_test::RunToolCaptured("bba_decode " + Path("a.fba") + " -o " + Path("d.fap"));
    ASSERT_EQ(run.code, 0) << in << ": " << run.out;
    auto src = ReadFapFile(in, {}, nullptr);
    auto dec = ReadFapFile(Path("d.fap"), {}, nullptr);
    auto rec = ReadFapFile(Path("r.fap"), {}, nullptr);
    ASSERT_TRUE(src.ok() && dec.ok() && rec.ok()) << in;
    EXPECT_TRUE(dec->frames == rec->frames) << in;
    EXPECT_NEAR(dec->header.fps, src->header.fps, 1.0 / 16);
    size_t k = dec->frames.size() - src->frames.size();  // a placeholder frame 0 when the file starts later
    ASSERT_LE(k, 1u) << in;
    for (const FapFrame& f : src->frames) {
      const FapFrame& g = dec->frames[k++];
      ASSERT_EQ(f.number, g.number);
      ASSERT_TRUE(f.mask == g.mask);
      for (int i = 2; i < kNumFaps; ++i) {
        const size_t u = static_cast<size_t>(i);
        if (f.mask[u]) {
          EXPECT_LE(2 * std::abs(f.value[u] - g.value[u]), FapStep(i, q)) << in;
        }
      }
    }
  }
}

TEST_F(FapTools, WrongOutputKindsAreRefused) {
  const std::string in = std::string(BONESTREAM_SHARED_DATA) + "/fap/eyes.fap";
  auto run = tool_test::RunToolCaptured("bap_encode " + in + " -o " + Path("a.bba"));
  EXPECT_NE(run.code, 0);
  EXPECT_NE(run.out.find("a .fap file is encoded to an .fba stream"), std::string::npos) << run.out;
  EXPECT_FALSE(std::filesystem::exists(Path("a.bba")));
  run = tool_test::RunToolCaptured("bap_encode " + in + " -o " + Path("a.fba") + " --mode dct");
  EXPECT_NE(run.code, 0);
  EXPECT_NE(run.out.find("FAP data is coded in predictive mode only"), std::string::npos) << run.out;
  EXPECT_FALSE(std::filesystem::exists(Path("a.fba")));
  ASSERT_EQ(tool_test::RunTool("bap_encode " + in + " -o " + Path("a.fba")), 0);
  run = tool_test::RunToolCaptured("bba_decode " + Path("a.fba") + " -o " + Path("a.bap"));
  EXPECT_NE(run.code, 0);
  EXPECT_NE(run.out.find("carries only FAPs"), std::string::npos) << run.out;
  EXPECT_FALSE(std::filesystem::exists(Path("a.bap")));
  // a BAP-only stream has no face data for a .fap file
  ASSERT_EQ(tool_test::RunTool("bap_encode " + std::string(BONESTREAM_SHARED_DATA) + "/bap/vreng-2025/hi.bap -o " + Path("b.fba")), 0);
  run = tool_test::RunToolCaptured("bba_decode " + Path("b.fba") + " -o " + Path("b.fap"));
  EXPECT_NE(run.code, 0);
  EXPECT_NE(run.out.find("carries no FAPs"), std::string::npos) << run.out;
  EXPECT_FALSE(std::filesystem::exists(Path("b.fap")));
  // JSON output carries the FAPs
  ASSERT_EQ(tool_test::RunTool("bba_decode " + Path("a.fba") + " -o " + Path("a.json")), 0);
  auto text = bonestream::ReadFileText(Path("a.json"));
  ASSERT_TRUE(text.ok());
  EXPECT_NE(text->find("\"faps\""), std::string::npos);
}

TEST_F(FapTools, InfoNamesTheFaps) {
  ASSERT_EQ(tool_test::RunTool("bap_encode " + std::string(BONESTREAM_SHARED_DATA) + "/fap/jag.fap -o " + Path("j.fba") + " --q 2"), 0);
  auto run = tool_test::RunToolCaptured("bba_info " + Path("j.fba"));
  ASSERT_EQ(run.code, 0) << run.out;
  EXPECT_NE(run.out.find("MPEG-4 FBA (FAP)"), std::string::npos) << run.out;
  EXPECT_NE(run.out.find("fap_quant 2, 66 FAPs used: 3 4 5"), std::string::npos) << run.out;  // jag.fap masks FAPs 3..68
}
