// bba_recv http://... against an nginx this test starts itself on loopback: a .bba served by
// nginx decodes to what bba_decode gives for the file; a missing file is an I/O error naming
// the URL. Exit code 77 (ctest: skipped) when nginx is not installed.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "nginx_server.hpp"
#include "test_process.hpp"

using namespace transport_test;

namespace {
NginxServer* g_nginx = nullptr;
std::string Bin(const std::string& tool) { return std::string(BONESTREAM_BIN_DIR) + "/" + tool; }
}  // namespace

TEST(HttpNginx, BbaServedByNginxDecodesLikeTheFile) {
  const std::string clip = std::string(BONESTREAM_SOURCE_DIR) + "/data/cmu_01_01.bvh";
  const std::string served = g_nginx->Root() + "/walk.bba";
  const std::string tmp = g_nginx->Root() + "/../";
  ASSERT_EQ(RunCommand(Bin("bap_encode") + " " + clip + " -o " + served + " -q"), 0);
  ASSERT_EQ(RunCommand(Bin("bba_decode") + " " + served + " -o " + tmp + "file.json -q"), 0);
  ASSERT_EQ(RunCommand(Bin("bba_recv") + " " + g_nginx->Url("walk.bba") + " -o " + tmp + "http.json -q"), 0);
  const std::string a = ReadText(tmp + "file.json"), b = ReadText(tmp + "http.json");
  EXPECT_GT(a.size(), 1000u);
  EXPECT_EQ(a, b);
  EXPECT_EQ(RunCommand(Bin("bba_recv") + " " + g_nginx->Url("missing.bba") + " -o " + tmp + "m.json 2> " + tmp + "m.err"), 3);
  EXPECT_NE(ReadText(tmp + "m.err").find("missing.bba"), std::string::npos) << ReadText(tmp + "m.err");
  EXPECT_NE(ReadText(tmp + "m.err").find("404"), std::string::npos) << ReadText(tmp + "m.err");
  EXPECT_FALSE(std::filesystem::exists(tmp + "m.json"));
  EXPECT_EQ(RunCommand(Bin("bba_recv") + " " + g_nginx->Url("walk.bba") + " -o " + tmp + "x.json --frames 5 2>/dev/null"), 2);
}

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  if (FindNginx().empty()) {
    std::printf("SKIP: nginx is not installed (Debian package nginx, scripts/install-deps.sh): http_nginx_test needs it\n");
    return kSkipReturnCode;
  }
  NginxServer nginx;
  std::string why;
  if (!nginx.Start(&why)) {
    std::fprintf(stderr, "http_nginx_test: cannot start nginx: %s\n", why.c_str());
    return 1;
  }
  g_nginx = &nginx;
  return RUN_ALL_TESTS();
}
