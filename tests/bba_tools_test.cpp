// The BBA tools as a user runs them: bap_encode, bba_decode, bba_info.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <nlohmann/json.hpp>

#include "tool_test_support.hpp"

namespace fs = std::filesystem;

namespace {

using tool_test::ToolRun;
ToolRun Exec(const std::string& args) { return tool_test::RunToolCaptured(args); }

fs::path Tmp(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("bonestream_tools_test_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return dir / name;
}

const std::string kClip = BONESTREAM_SOURCE_DIR "/data/cmu_01_01.bvh";

void WriteText(const fs::path& p, const std::string& s) { std::ofstream(p) << s; }

}  // namespace

TEST(BbaTools, HelpOnEveryTool) {
  for (const char* tool : {"bap_encode", "bba_decode", "bba_info"}) {
    const ToolRun r = Exec(std::string(tool) + " --help");
    EXPECT_EQ(r.code, 0) << tool;
    EXPECT_NE(r.out.find("Usage"), std::string::npos) << tool;
  }
}

TEST(BbaTools, EncodeDecodeInfo) {
  const fs::path bba = Tmp("walk.bba"), stats = Tmp("walk.json"), bvh = Tmp("walk.bvh"), dstats = Tmp("dec.json");
  ToolRun r = Exec("bap_encode " + kClip + " -o " + bba.string() + " --q 1 --stats " + stats.string());
  ASSERT_EQ(r.code, 0) << r.out;
  nlohmann::json s = nlohmann::json::parse(std::ifstream(stats));
  for (const char* key : {"frames", "fps", "duration_s", "bytes", "kbps", "max_err", "mean_err", "err_pct_height"}) {
    EXPECT_TRUE(s.contains(key)) << key;
  }
  EXPECT_EQ(s["frames"].get<int>(), 600);
  EXPECT_NEAR(s["fps"].get<double>(), 120.0, 0.01);
  EXPECT_EQ(s["bytes"].get<size_t>(), fs::file_size(bba));
  EXPECT_NEAR(s["kbps"].get<double>(), 8.0 * static_cast<double>(fs::file_size(bba)) / s["duration_s"].get<double>() / 1000, 1e-6);
  EXPECT_LT(s["err_pct_height"].get<double>(), 0.05);

  r = Exec("bba_decode " + bba.string() + " -o " + bvh.string() + " --stats " + dstats.string());
  ASSERT_EQ(r.code, 0) << r.out;
  std::ifstream a(kClip), b(bvh);
  std::string la, lb;
  // the hierarchy part is the same text up to number formatting: same tokens that are not numbers
  while (std::getline(a, la) && la.rfind("MOTION", 0) != 0) {
    ASSERT_TRUE(static_cast<bool>(std::getline(b, lb)));
    std::istringstream ta(la), tb(lb);
    std::string x, y;
    while (ta >> x) {
      ASSERT_TRUE(static_cast<bool>(tb >> y)) << la << " | " << lb;
      char* end = nullptr;
      const double vx = std::strtod(x.c_str(), &end);
      if (*end == '\0') EXPECT_NEAR(vx, std::strtod(y.c_str(), nullptr), 1e-9);
      else EXPECT_EQ(x, y);
    }
  }
  nlohmann::json d = nlohmann::json::parse(std::ifstream(dstats));
  EXPECT_EQ(d["frames"].get<int>(), 600);

  r = Exec("bba_info " + bba.string() + " --json > " + Tmp("info.json").string());
  ASSERT_EQ(r.code, 0) << r.out;
  nlohmann::json info = nlohmann::json::parse(std::ifstream(Tmp("info.json")));
  EXPECT_EQ(info["summary"]["frames"].get<int>(), 600);
  EXPECT_EQ(info["summary"]["intra_units"].get<int>(), 5);
  EXPECT_EQ(info["model"]["skeleton"].size(), 38u);
  EXPECT_EQ(info["header"]["q"].get<int>(), 1);
  r = Exec("bba_info " + bba.string());
  EXPECT_EQ(r.code, 0);
  EXPECT_NE(r.out.find("predictive mode, Q 1"), std::string::npos) << r.out;
}

TEST(BbaTools, MalformedBvhFailsWithTheLineAndNoOutput) {
  std::ifstream in(kClip);
  std::stringstream ss;
  ss << in.rdbuf();
  std::string text = ss.str();
  const auto pos = text.find("CHANNELS 3 Zrotation Yrotation Xrotation");
  text.replace(pos, 10, "CHANNELS 4");  // wrong channel count on line 9
  const fs::path bad = Tmp("bad.bvh"), out = Tmp("bad.bba");
  WriteText(bad, text);
  fs::remove(out);
  const ToolRun r = Exec("bap_encode " + bad.string() + " -o " + out.string());
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_NE(r.out.find("bad.bvh:9"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(out));
  for (const auto& e : fs::directory_iterator(out.parent_path())) EXPECT_EQ(e.path().string().find(".tmp."), std::string::npos);
}

TEST(BbaTools, ExtraRowsWarnAndLoad) {
  std::ifstream in(kClip);
  std::stringstream ss;
  ss << in.rdbuf();
  std::string text = ss.str();
  const auto last = text.rfind('\n', text.size() - 2);
  text += text.substr(last + 1);  // one more data row than Frames: says
  const fs::path extra = Tmp("extra.bvh"), out = Tmp("extra.bba"), stats = Tmp("extra.json");
  WriteText(extra, text);
  const ToolRun r = Exec("bap_encode " + extra.string() + " -o " + out.string() + " --stats " + stats.string());
  EXPECT_EQ(r.code, 0) << r.out;
  EXPECT_NE(r.out.find("warning"), std::string::npos) << r.out;
  EXPECT_EQ(nlohmann::json::parse(std::ifstream(stats))["frames"].get<int>(), 600);
}

TEST(BbaTools, DamagedStreamFailsCleanly) {
  const fs::path bba = Tmp("dmg.bba"), cut = Tmp("cut.bba"), out = Tmp("cut.bvh");
  ASSERT_EQ(Exec("bap_encode " + kClip + " -o " + bba.string()).code, 0);
  std::ifstream in(bba, std::ios::binary);
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  WriteText(cut, bytes.substr(0, bytes.size() / 2));
  fs::remove(out);
  // --strict: the cut is an error and nothing is written; without it the intact half is
  // recovered (exit code 4, tests/bba_stream_tools_test.cpp)
  ToolRun r = Exec("bba_decode " + cut.string() + " -o " + out.string() + " --strict");
  EXPECT_EQ(r.code, 1) << r.out;
  EXPECT_NE(r.out.find("cut.bba"), std::string::npos) << r.out;
  EXPECT_FALSE(fs::exists(out));
  r = Exec("bba_decode " + cut.string() + " -o " + out.string());
  EXPECT_EQ(r.code, 4) << r.out;
  EXPECT_TRUE(fs::exists(out));
  r = Exec("bba_info " + cut.string());
  EXPECT_EQ(r.code, 1);
  r = Exec("bap_encode " + kClip + " -o " + out.string() + " --q 40");
  EXPECT_NE(r.code, 0);
}
