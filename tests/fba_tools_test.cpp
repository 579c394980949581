// The FBA paths of the tools (bap_encode .bap -> .fba/.bba, bba_decode .fba -> .bap/.bvh/
// .json, bba_info .fba), run as programs, and the .bap -> .bba transcoding: the decoded BBA
// stream reproduces the joint rotations of the BAP frames.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <unistd.h>

#include <glm/gtc/quaternion.hpp>
#include <nlohmann/json.hpp>

#include "bonestream/codec/bap_text.hpp"
#include "bonestream/codec/file_io.hpp"
#include "bonestream/codec/fba_stream.hpp"
#include "bonestream/scene/bvh.hpp"
#include "bonestream/scene/hanim_body.hpp"
#include "fba_jobs.hpp"

namespace fs = std::filesystem;
using namespace bonestream;

namespace {

const std::string kBin = BONESTREAM_BIN_DIR;
const std::string kHi = std::string(BONESTREAM_SHARED_DATA) + "/bap/vreng-2025/hi.bap";

class FbaTools : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("bs_fba_tools_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string P(const std::string& name) const { return (dir_ / name).string(); }
  // Runs a tool; returns its exit code, stderr in err_.
  int Run(const std::string& args) {
    const std::string err = P("stderr.txt");
    const int rc = std::system((kBin + "/" + args + " 2> " + err).c_str());
    std::ifstream in(err);
    std::stringstream ss;
    ss << in.rdbuf();
    err_ = ss.str();
    return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
  }
  nlohmann::json Json(const std::string& path) {
    std::ifstream in(path);
    return nlohmann::json::parse(in);
  }
  fs::path dir_;
  std::string err_;
};

}  // namespace

TEST_F(FbaTools, EncodeDecodeInfoRoundTrip) {
  ASSERT_EQ(Run("bap_encode " + kHi + " -o " + P("hi.fba") + " --q 2 --stats " + P("s.json") + " --recon " + P("r.bap")), 0) << err_;
  const auto s = Json(P("s.json"));
  for (const char* k : {"frames", "fps", "duration_s", "bytes", "kbps", "max_err", "mean_err"}) EXPECT_TRUE(s.contains(k)) << k;
  EXPECT_EQ(s["frames"], 49);
  EXPECT_EQ(s["fps"], 15.0);
  EXPECT_EQ(s["bytes"].get<size_t>(), fs::file_size(P("hi.fba")));
  EXPECT_NEAR(s["kbps"].get<double>(), fs::file_size(P("hi.fba")) * 8.0 / (49.0 / 15.0) / 1000.0, 1e-9);
  EXPECT_LE(s["max_err"].get<double>(), 256.0 * 2 / 2);  // BQP <= 256, scale 2 at q 2
  // the decoder's .bap equals the encoder's --recon
  ASSERT_EQ(Run("bba_decode " + P("hi.fba") + " -o " + P("d.bap") + " --stats " + P("d.json")), 0) << err_;
  auto recon = codec::ReadBapFile(P("r.bap"), {.strict = true}, nullptr);
  auto decoded = codec::ReadBapFile(P("d.bap"), {.strict = true}, nullptr);
  ASSERT_TRUE(recon.ok() && decoded.ok());
  EXPECT_EQ(recon->frames, decoded->frames);
  EXPECT_EQ(Json(P("d.json"))["frames"], 49);
  // JSON and BVH outputs
  ASSERT_EQ(Run("bba_decode " + P("hi.fba") + " -o " + P("d.json")), 0) << err_;
  const auto dj = Json(P("d.json"));
  ASSERT_EQ(dj["frames"].size(), 49u);
  EXPECT_EQ(dj["frames"][10]["baps"]["38"].get<int>(), decoded->frames[10].at(38));
  ASSERT_EQ(Run("bba_decode " + P("hi.fba") + " -o " + P("d.bvh")), 0) << err_;
  auto bvh = scene::ReadBvh(P("d.bvh"));
  ASSERT_TRUE(bvh.ok()) << bvh.error().ToString();
  EXPECT_EQ(bvh->motion.frames.size(), 49u);
  EXPECT_EQ(bvh->skeleton.IndexOfName("r_elbow") >= 0, true);
  // info
  ASSERT_EQ(Run("bba_info " + P("hi.fba") + " --json > " + P("info.json")), 0) << err_;
  const auto info = Json(P("info.json"));
  EXPECT_EQ(info["frames"], 49);
  EXPECT_EQ(info["q"], 2);
  EXPECT_EQ(info["baps"].size(), 20u);
  EXPECT_EQ(info["planes"].size(), 49u);
}

TEST_F(FbaTools, MalformedMasksWarnOrFailWithStrict) {
  const std::string in = std::string(BONESTREAM_SHARED_DATA) + "/bap/35.bap";
  EXPECT_EQ(Run("bap_encode " + in + " -o " + P("a.fba") + " --strict"), 1);
  EXPECT_NE(err_.find("35.bap:2: frame 0: mask line has 188 flags, expected 186"), std::string::npos) << err_;
  EXPECT_FALSE(fs::exists(P("a.fba")));
  EXPECT_EQ(Run("bap_encode " + in + " -o " + P("a.fba")), 0) << err_;
  EXPECT_NE(err_.find("warning: " + in + ":4: frame 1: mask line has 184 flags"), std::string::npos) << err_;
  EXPECT_TRUE(fs::exists(P("a.fba")));
}

TEST_F(FbaTools, BadInputsFailCleanly) {
  // q 0 cannot carry +-pi
  EXPECT_EQ(Run("bap_encode " + std::string(BONESTREAM_SHARED_DATA) + "/bap/1.bap -o " + P("q0.fba") + " --q 0"), 1);
  EXPECT_NE(err_.find("bap_quant 0"), std::string::npos) << err_;
  EXPECT_FALSE(fs::exists(P("q0.fba")));
  // a truncated stream: error, no output
  ASSERT_EQ(Run("bap_encode " + kHi + " -o " + P("hi.fba")), 0);
  auto bytes = ReadFileBytes(P("hi.fba"));
  ASSERT_TRUE(bytes.ok());
  bytes->resize(bytes->size() / 2);
  ASSERT_TRUE(WriteFileAtomic(P("cut.fba"), *bytes).ok());
  EXPECT_EQ(Run("bba_decode " + P("cut.fba") + " -o " + P("cut.bap")), 1);
  EXPECT_FALSE(fs::exists(P("cut.bap")));
  EXPECT_EQ(Run("bba_info " + P("cut.fba")), 1);
  // .fba from a non-.bap input
  EXPECT_EQ(Run("bap_encode " + std::string(BONESTREAM_SHARED_DATA) + "/bvh/01_01.bvh -o " + P("x.fba")), 2);
}

TEST_F(FbaTools, BapToBbaTool) {
  ASSERT_EQ(Run("bap_encode " + kHi + " -o " + P("hi.bba") + " --stats " + P("s.json") + " --recon " + P("r.bap")), 0) << err_;
  const auto s = Json(P("s.json"));
  EXPECT_EQ(s["frames"], 49);
  EXPECT_LT(s["max_err"].get<double>(), 0.005);  // metres
  auto r = codec::ReadBapFile(P("r.bap"), {.strict = true}, nullptr);
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(r->frames.size(), 49u);
}

// The BBA stream of a .bap file reproduces its joint rotations (in-process).
TEST(FbaTranscode, BbaReproducesTheBapJointRotations) {
  for (const std::string name : {"vreng-2025/hi.bap", "bof.bap", "clap.bap"}) {
    SCOPED_TRACE(name);
    const std::string path = std::string(BONESTREAM_SHARED_DATA) + "/bap/" + name;
    auto clip = tools::LoadBapClip(path, false, nullptr);
    ASSERT_TRUE(clip.ok()) << clip.error().ToString();
    auto report = tools::EncodeClipToBba(*clip, tools::BbaEncodeSettings{});
    ASSERT_TRUE(report.ok()) << report.error().ToString();
    auto decoded = tools::DecodeBbaToClip(report->file);
    ASSERT_TRUE(decoded.ok()) << decoded.error().ToString();
    ASSERT_EQ(decoded->motion.frames.size(), clip->motion.frames.size());
    ASSERT_EQ(decoded->skeleton.bones.size(), clip->skeleton.bones.size());
    double worst = 0;
    for (size_t f = 0; f < clip->motion.frames.size(); ++f) {
      const auto a = scene::WorldRotations(clip->skeleton, clip->motion.frames[f]);
      const auto b = scene::WorldRotations(decoded->skeleton, decoded->motion.frames[f]);
      for (size_t j = 0; j < a.size(); ++j) {
        const double d = std::min(1.0, std::abs(glm::dot(a[j], b[j])));
        worst = std::max(worst, 2 * std::acos(d));
      }
    }
    EXPECT_LT(worst, 2e-3) << "radians";
  }
}
