// bba_recv http://... against an nginx this test starts itself on loopback: a .bba served by
// nginx decodes to what bba_decode gives for the file; a missing file is an I/O error naming
// the URL; bba_decode http://…/X.bba and X.mp4 decode like the files (a .bba with
// --from-frame through range requests: fewer bytes); live DASH (bba_live --dash into the served folder, bba_recv http://…/live.mpd):
// receivers joining at different times decode the stream sent from their join segment on,
// the MPD read through nginx is a well-formed dynamic MPD. Exit code 77 (ctest: skipped) when
// nginx is not installed.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <thread>

#include <nlohmann/json.hpp>

#include "bonestream/transport/dash_mpd_reader.hpp"
#include "bonestream/transport/http_source.hpp"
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

namespace {
nlohmann::json ReadJson(const std::string& path) {
  const std::string text = ReadText(path);
  EXPECT_FALSE(text.empty()) << path;
  return text.empty() ? nlohmann::json::object() : nlohmann::json::parse(text);
}
bool WaitForFile(const std::string& path, int ms) {
  for (int i = 0; i < ms / 10; ++i) {
    if (std::filesystem::exists(path)) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return false;
}
}  // namespace

TEST(HttpNginx, BbaDecodeReadsUrlsWithRangeRequestsForFromFrame) {
  const std::string clip = std::string(BONESTREAM_SOURCE_DIR) + "/data/cmu_01_01.bvh";
  const std::string tmp = g_nginx->Root() + "/../";
  const std::string bba = g_nginx->Root() + "/d.bba", mp4 = g_nginx->Root() + "/d.mp4";
  ASSERT_EQ(RunCommand(Bin("bap_encode") + " " + clip + " -o " + bba + " -q"), 0);
  ASSERT_EQ(RunCommand(Bin("bap_encode") + " " + clip + " -o " + mp4 + " -q"), 0);
  const auto size = std::filesystem::file_size(bba);
  // (three cases, not the product: ASan CI time)
  for (const auto& [file, from] : std::vector<std::pair<std::string, std::string>>{{"d.bba", "0"}, {"d.bba", "500"}, {"d.mp4", "300"}}) {
    {
      const std::string opt = from == "0" ? "" : " --from-frame " + from;
      ASSERT_EQ(RunCommand(Bin("bba_decode") + " " + g_nginx->Root() + "/" + file + " -o " + tmp + "f.json -q" + opt), 0);
      ASSERT_EQ(RunCommand(Bin("bba_decode") + " " + g_nginx->Url(file) + " -o " + tmp + "u.json -q --stats " + tmp + "u_stats.json" + opt), 0)
          << file << opt;
      EXPECT_EQ(ReadText(tmp + "f.json"), ReadText(tmp + "u.json")) << file << opt;
      const auto bytes = ReadJson(tmp + "u_stats.json")["bytes"].get<uint64_t>();
      // a .bba from frame 500 (its last intra period) needs the END, the INDEX, the start and
      // the last period: well under the file
      if (file == "d.bba" && from == "500") {
        EXPECT_LT(bytes, size / 2) << "bytes fetched for --from-frame 500";
      }
      if (from == "0") {
        EXPECT_EQ(bytes, std::filesystem::file_size(g_nginx->Root() + "/" + file)) << file;
      }
    }
  }
  // an MPD is bba_recv's
  EXPECT_EQ(RunCommand(Bin("bba_decode") + " " + g_nginx->Url("x/live.mpd") + " -o " + tmp + "m.json 2> " + tmp + "m.err"), 2);
  EXPECT_NE(ReadText(tmp + "m.err").find("bba_recv"), std::string::npos) << ReadText(tmp + "m.err");
  // 404: exit 3 naming the URL, no output
  EXPECT_EQ(RunCommand(Bin("bba_decode") + " " + g_nginx->Url("none.bba") + " -o " + tmp + "n.json 2> " + tmp + "n.err"), 3);
  EXPECT_NE(ReadText(tmp + "n.err").find("none.bba"), std::string::npos) << ReadText(tmp + "n.err");
  EXPECT_FALSE(std::filesystem::exists(tmp + "n.json"));
}

TEST(HttpNginx, LiveDashJoinersDecodeTheStreamFromTheirSegment) {
  const std::string clip = std::string(BONESTREAM_SOURCE_DIR) + "/data/cmu_01_01.bvh";
  const std::string tmp = g_nginx->Root() + "/../";
  const std::string live_dir = g_nginx->Root() + "/live/walk";
  const std::string mpd_url = g_nginx->Url("live/walk/live.mpd");
  // 3 s of the clip in real time, 0.5 s intra period = segment, 1.5 s kept
  ChildProcess live;
  ASSERT_TRUE(live.StartShell(Bin("bba_live") + " " + clip + " --dash " + live_dir + " --frames 360 --intra-period 60 --segment 0.5 --buffer 1.5 -q" +
                              " --record " + tmp + "sent.bba --stats " + tmp + "live_stats.json 2> " + tmp + "live.err"));
  ChildProcess early, late;
  ASSERT_TRUE(early.StartShell(Bin("bba_recv") + " " + mpd_url + " -o " + tmp + "early.json --stats " + tmp + "early_stats.json --timeout 10 2> " + tmp + "early.err"));
  ASSERT_TRUE(WaitForFile(live_dir + "/live.mpd", 5000)) << ReadText(tmp + "live.err");
  std::this_thread::sleep_for(std::chrono::milliseconds(1300));
  // mid-stream, through nginx: a dynamic MPD with the fields a DASH client needs
  auto got = bonestream::transport::HttpFetch(mpd_url);
  ASSERT_TRUE(got.ok()) << got.error().message;
  ASSERT_EQ(got->status, 200);
  const std::string xml(got->body.begin(), got->body.end());
  if (access("/usr/bin/xmllint", X_OK) == 0) {  // a second, independent XML parser
    std::ofstream(tmp + "mid.mpd") << xml;
    EXPECT_EQ(RunCommand("/usr/bin/xmllint --noout " + tmp + "mid.mpd"), 0) << xml;
    EXPECT_EQ(RunCommand("test \"$(/usr/bin/xmllint --xpath 'string(/*[local-name()=\"MPD\"]/@type)' " + tmp + "mid.mpd)\" = dynamic"), 0);
  } else {
    std::printf("note: xmllint not installed: the MPD is checked by our reader only\n");
  }
  auto mpd = bonestream::transport::ParseDashMpd(xml);
  ASSERT_TRUE(mpd.ok()) << mpd.error().message;
  EXPECT_TRUE(mpd->dynamic);
  EXPECT_TRUE(mpd->has_minimum_update_period);
  EXPECT_GT(mpd->availability_start_us, 0u);
  EXPECT_DOUBLE_EQ(mpd->time_shift_buffer_s, 1.5);
  EXPECT_EQ(mpd->media, "seg-$Number$.m4s");
  EXPECT_NE(xml.find("codecs=\"mp4s.05.07\""), std::string::npos);
  ASSERT_FALSE(mpd->segments.empty());
  for (size_t i = 1; i < mpd->segments.size(); ++i) EXPECT_EQ(mpd->segments[i].start, mpd->segments[i - 1].start + mpd->segments[i - 1].duration);
  // every listed segment is there, whole (nginx serves the renamed file)
  for (const auto& s : mpd->segments) {
    auto seg = bonestream::transport::HttpFetch(g_nginx->Url("live/walk/" + mpd->MediaName(s.number)));
    ASSERT_TRUE(seg.ok());
    EXPECT_TRUE(seg->status == 200 || s.number == mpd->segments.front().number) << s.number;  // the oldest may just have gone
  }
  ASSERT_TRUE(late.StartShell(Bin("bba_recv") + " " + mpd_url + " -o " + tmp + "late.json --stats " + tmp + "late_stats.json --timeout 10 2> " + tmp + "late.err"));
  ASSERT_EQ(live.Wait(30000), 0) << ReadText(tmp + "live.err");
  ASSERT_EQ(early.Wait(30000), 0) << ReadText(tmp + "early.err");
  ASSERT_EQ(late.Wait(30000), 0) << ReadText(tmp + "late.err");
  // the reference: what bba_live sent, decoded from the start by bba_decode
  ASSERT_EQ(RunCommand(Bin("bba_decode") + " " + tmp + "sent.bba -o " + tmp + "sent.json -q"), 0);
  const nlohmann::json ref = ReadJson(tmp + "sent.json");
  ASSERT_EQ(ref["frames"].size(), 360u);
  uint32_t first[2] = {0, 0};
  int who = 0;
  for (const std::string name : {"early", "late"}) {
    const nlohmann::json r = ReadJson(tmp + name + ".json");
    const nlohmann::json st = ReadJson(tmp + name + "_stats.json");
    const auto& numbers = r["frame_numbers"];
    ASSERT_FALSE(numbers.empty()) << name;
    first[who++] = numbers.front();
    EXPECT_EQ(numbers.front().get<uint32_t>() % 60, 0u) << name << ": starts at a segment (intra) boundary";
    EXPECT_EQ(numbers.back(), 359) << name;
    EXPECT_TRUE(r["concealed"].empty()) << name;
    for (size_t i = 0; i < numbers.size(); ++i) {
      ASSERT_EQ(numbers[i], numbers.front().get<uint32_t>() + i) << name;
      ASSERT_EQ(r["frames"][i], ref["frames"][numbers[i].get<size_t>()]) << name << ": frame " << numbers[i];
    }
    EXPECT_EQ(r["bones"], ref["bones"]) << name;
    EXPECT_EQ(st["transport"], "dash");
    EXPECT_EQ(st["segments_lost"], 0);
    EXPECT_EQ(st["latency"]["count"], numbers.size()) << name;
    EXPECT_GE(st["latency"]["p50_ms"].get<double>(), 0.0) << name;
    EXPECT_LT(st["latency"]["p50_ms"].get<double>(), 1500.0) << name;  // 0.5 s segments
    EXPECT_GT(st["wire_bytes"].get<double>(), st["unit_bytes"].get<double>()) << name;
  }
  EXPECT_EQ(first[0], 0u);
  EXPECT_GT(first[1], 0u);
  // the folder keeps the window (1.5 s = 3 segments, + the one just out of it): old ones are gone
  size_t segments = 0;
  for (const auto& e : std::filesystem::directory_iterator(live_dir)) segments += e.path().extension() == ".m4s";
  EXPECT_LE(segments, 5u);
  EXPECT_FALSE(std::filesystem::exists(live_dir + "/seg-1.m4s"));
  // usage: one destination; DASH options only with --dash
  EXPECT_EQ(RunCommand(Bin("bba_live") + " " + clip + " 2> " + tmp + "u.err"), 2);
  EXPECT_NE(ReadText(tmp + "u.err").find("--dash"), std::string::npos) << ReadText(tmp + "u.err");
  EXPECT_EQ(RunCommand(Bin("bba_live") + " " + clip + " --dash " + tmp + "x --mqtt mqtt://127.0.0.1:1/x 2>/dev/null"), 2);
  EXPECT_EQ(RunCommand(Bin("bba_live") + " " + clip + " --mqtt mqtt://127.0.0.1:1/x --segment 2 2> " + tmp + "s.err"), 2);
  EXPECT_NE(ReadText(tmp + "s.err").find("--segment"), std::string::npos) << ReadText(tmp + "s.err");
  // no such stream: exit 3 naming the URL
  EXPECT_EQ(RunCommand(Bin("bba_recv") + " " + g_nginx->Url("live/none/live.mpd") + " -o " + tmp + "none.json --timeout 1 2> " + tmp + "none.err"), 3);
  EXPECT_NE(ReadText(tmp + "none.err").find("live/none/live.mpd"), std::string::npos) << ReadText(tmp + "none.err");
  EXPECT_FALSE(std::filesystem::exists(tmp + "none.json"));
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
