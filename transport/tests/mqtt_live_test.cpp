// bba_live -> mosquitto -> bba_recv on loopback, with a broker this test starts itself:
// a receiver from the start decodes exactly what bba_decode gives for the .bba of the same
// clip; a late joiner starts at the retained intra unit, holds it up to the next intra unit and
// is exact from there; through a
// relay that drops 5 % of the unit messages every frame is exact or marked concealed.
// Exit code 77 (ctest: skipped) when mosquitto is not installed.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>
#include <thread>

#include <nlohmann/json.hpp>

#include "lossy_relay.hpp"
#include "mosquitto_broker.hpp"
#include "test_process.hpp"

using namespace transport_test;

namespace {

MosquittoBroker* g_broker = nullptr;

std::string Bin(const std::string& tool) { return std::string(BONESTREAM_BIN_DIR) + "/" + tool; }
std::string Clip() { return std::string(BONESTREAM_SOURCE_DIR) + "/data/cmu_01_01.bvh"; }

nlohmann::json ReadJson(const std::string& path) {
  const std::string text = ReadText(path);
  EXPECT_FALSE(text.empty()) << path;
  return text.empty() ? nlohmann::json::object() : nlohmann::json::parse(text);
}

// Waits (at most 10 s) until `path` holds `text` (a background tool's stderr).
bool WaitForText(const std::string& path, const std::string& text) {
  for (int i = 0; i < 1000; ++i) {
    if (ReadText(path).find(text) != std::string::npos) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return false;
}

class MqttLive : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("mqtt_live_" + std::to_string(getpid()) + "_" + ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::string Path(const std::string& n) const { return (dir_ / n).string(); }

  // The reference: the clip through the same live encoder into a .bba, decoded by bba_decode.
  nlohmann::json Reference() {
    EXPECT_EQ(RunCommand(Bin("bap_encode") + " " + Clip() + " -o " + Path("ref.bba") + " --latency low -q"), 0);
    EXPECT_EQ(RunCommand(Bin("bba_decode") + " " + Path("ref.bba") + " -o " + Path("ref.json") + " -q"), 0);
    return ReadJson(Path("ref.json"));
  }
  // Starts bba_recv in the background on `topic` and waits until it has subscribed.
  void StartReceiver(ChildProcess* p, const std::string& topic, const std::string& extra = "") {
    ASSERT_TRUE(p->StartShell(Bin("bba_recv") + " " + g_broker->Url(topic) + " -o " + Path("recv.json") + " --stats " +
                              Path("recv_stats.json") + " --timeout 20 " + extra + " 2> " + Path("recv.err")));
    ASSERT_TRUE(WaitForText(Path("recv.err"), "subscribed")) << ReadText(Path("recv.err"));
  }
  std::filesystem::path dir_;
};

// Every frame of `recv` equals the reference frame of the same number, or is listed as
// concealed; frame numbers are consecutive; a concealed run ends at an intra frame (a
// multiple of 120: one second at 120 fps). Returns the number of exact frames.
size_t CheckAgainst(const nlohmann::json& recv, const nlohmann::json& ref) {
  const auto& numbers = recv["frame_numbers"];
  const std::set<uint32_t> concealed(recv["concealed"].begin(), recv["concealed"].end());
  EXPECT_EQ(numbers.size(), recv["frames"].size());
  size_t exact = 0;
  bool after_concealed = false;
  for (size_t i = 0; i < numbers.size(); ++i) {
    const uint32_t f = numbers[i];
    if (i > 0) {
      EXPECT_EQ(f, numbers[i - 1].get<uint32_t>() + 1);
    }
    if (concealed.count(f)) {
      after_concealed = true;
      continue;
    }
    if (after_concealed) {
      EXPECT_EQ(f % 120, 0u) << "concealment ends at frame " << f;
    }
    after_concealed = false;
    EXPECT_EQ(recv["frames"][i], ref["frames"][f]) << "frame " << f;
    ++exact;
  }
  return exact;
}

}  // namespace

TEST_F(MqttLive, ReceiverFromTheStartDecodesWhatBbaDecodeGives) {
  const nlohmann::json ref = Reference();
  ChildProcess recv;
  StartReceiver(&recv, "t/start");
  EXPECT_EQ(RunCommand(Bin("bba_live") + " " + Clip() + " --mqtt " + g_broker->Url("t/start") + " --rate 4 -q --record " + Path("sent.bba")), 0);
  ASSERT_EQ(recv.Wait(60000), 0) << ReadText(Path("recv.err"));
  const nlohmann::json got = ReadJson(Path("recv.json"));
  ASSERT_EQ(got["frames"].size(), 600u);
  EXPECT_EQ(got["frames"], ref["frames"]);
  EXPECT_EQ(got["bones"], ref["bones"]);
  EXPECT_EQ(got["frame_numbers"].front(), 0);
  EXPECT_TRUE(got["concealed"].empty());
  // what bba_live recorded is the same stream
  EXPECT_EQ(RunCommand(Bin("bba_decode") + " " + Path("sent.bba") + " -o " + Path("sent.json") + " -q"), 0);
  EXPECT_EQ(ReadJson(Path("sent.json"))["frames"], ref["frames"]);
  const nlohmann::json stats = ReadJson(Path("recv_stats.json"));
  EXPECT_EQ(stats["units_lost"], 0);
  EXPECT_EQ(stats["latency"]["count"], 599);  // every frame but the one of the join message
  EXPECT_GT(stats["wire_bytes"].get<double>(), stats["unit_bytes"].get<double>());
}

// The fast profile's coder live (entropy_coder 2, states chained within each intra period at
// --latency normal, explicit in every unit at low): the same levels as the FBA coder, so the
// receiver's frames are the FBA reference's, exactly (SPEC.md §10: only the bits differ).
TEST_F(MqttLive, RansStreamsGiveTheFramesOfTheFbaStream) {
  const nlohmann::json ref = Reference();
  for (const char* latency : {"normal", "low"}) {
    const std::string topic = std::string("t/rans_") + latency;
    for (const char* f : {"recv.err", "recv.json"}) std::filesystem::remove(Path(f));  // not the last run's
    ChildProcess recv;
    StartReceiver(&recv, topic);
    EXPECT_EQ(RunCommand(Bin("bba_live") + " " + Clip() + " --mqtt " + g_broker->Url(topic) + " --rate 4 -q --entropy-coder rans --latency " +
                         latency + " --record " + Path("rans.bba")),
              0);
    ASSERT_EQ(recv.Wait(60000), 0) << ReadText(Path("recv.err"));
    const nlohmann::json got = ReadJson(Path("recv.json"));
    EXPECT_EQ(got["frames"], ref["frames"]) << latency;
    EXPECT_TRUE(got["concealed"].empty()) << latency;
    EXPECT_EQ(RunCommand(Bin("bba_info") + " " + Path("rans.bba") + " | grep -q 'states chained'"), 0) << latency;
  }
  EXPECT_EQ(RunCommand(Bin("bba_live") + " " + Clip() + " --mqtt " + g_broker->Url("x") + " --mode dct --latency normal --entropy-coder rans 2>/dev/null"), 2);
}

TEST_F(MqttLive, LateJoinerStartsAtTheRetainedIntraUnit) {
  const nlohmann::json ref = Reference();
  ChildProcess live;
  ASSERT_TRUE(live.StartShell(Bin("bba_live") + " " + Clip() + " --mqtt " + g_broker->Url("t/late") + " -q 2> " + Path("live.err")));
  std::this_thread::sleep_for(std::chrono::milliseconds(1700));  // 5 s clip: join after ~1.7 s
  ChildProcess recv;
  StartReceiver(&recv, "t/late");
  ASSERT_EQ(live.Wait(60000), 0) << ReadText(Path("live.err"));
  ASSERT_EQ(recv.Wait(60000), 0) << ReadText(Path("recv.err"));
  const nlohmann::json got = ReadJson(Path("recv.json"));
  const uint32_t first = got["frame_numbers"].front();
  EXPECT_GT(first, 0u);
  EXPECT_EQ(first % 120, 0u);
  EXPECT_EQ(got["frame_numbers"].back(), 599);
  // the join frame at once, held (concealed, listed as join gap) up to the next intra unit on
  // the live topic, exact from there; not a loss (exit 0)
  const size_t held = got["join_gap"].size();
  EXPECT_EQ(got["concealed"], got["join_gap"]);
  EXPECT_LT(held, 120u);
  if (held > 0) {
    EXPECT_EQ(got["join_gap"].front(), first + 1);
    EXPECT_EQ((got["join_gap"].back().get<uint32_t>() + 1) % 120, 0u);
  }
  EXPECT_EQ(CheckAgainst(got, ref), 600u - first - held);
  const nlohmann::json stats = ReadJson(Path("recv_stats.json"));
  EXPECT_EQ(stats["join_frame"], first);
  EXPECT_EQ(stats["units_lost"], 0);
  EXPECT_EQ(stats["join_gap_frames"], held);
}

TEST_F(MqttLive, LossyRelayFramesAreExactOrConcealed) {
  const nlohmann::json ref = Reference();
  LossyRelay relay;
  ASSERT_TRUE(relay.Start(g_broker->port(), "t/src", "t/lossy", 0.05, 5));
  ChildProcess recv;
  StartReceiver(&recv, "t/lossy");
  EXPECT_EQ(RunCommand(Bin("bba_live") + " " + Clip() + " --mqtt " + g_broker->Url("t/src") + " --rate 4 -q"), 0);
  EXPECT_EQ(recv.Wait(60000), 4) << ReadText(Path("recv.err"));  // exit 4: concealed
  relay.Stop();
  EXPECT_GT(relay.dropped(), 5u);
  const nlohmann::json got = ReadJson(Path("recv.json"));
  EXPECT_EQ(got["frame_numbers"].front(), 0);
  EXPECT_FALSE(got["concealed"].empty());
  const size_t exact = CheckAgainst(got, ref);
  EXPECT_EQ(exact + got["concealed"].size(), got["frames"].size());
  EXPECT_GT(exact, 0u);  // (5 % of 120 units per intra period: most periods lose a unit)
  EXPECT_NE(ReadText(Path("recv.err")).find("lost: concealed"), std::string::npos);
  EXPECT_EQ(ReadJson(Path("recv_stats.json"))["units_lost"], relay.dropped());
}

TEST_F(MqttLive, BvhFramesFromStandardInput) {
  const nlohmann::json ref = Reference();
  ChildProcess recv;
  StartReceiver(&recv, "t/stdin");
  EXPECT_EQ(RunCommand("cat " + Clip() + " | " + Bin("bba_live") + " - --mqtt " + g_broker->Url("t/stdin") + " -q"), 0);
  ASSERT_EQ(recv.Wait(60000), 0) << ReadText(Path("recv.err"));
  EXPECT_EQ(ReadJson(Path("recv.json"))["frames"], ref["frames"]);
}

TEST_F(MqttLive, ReceiverWithoutStreamAndPublisherWithoutBroker) {
  // no publisher: bba_recv gives up after --timeout, exit 3, no output file
  EXPECT_EQ(RunCommand(Bin("bba_recv") + " " + g_broker->Url("t/none") + " -o " + Path("none.json") + " --timeout 0.5 2> " + Path("none.err")), 3);
  EXPECT_NE(ReadText(Path("none.err")).find("no stream within 0.5 s"), std::string::npos) << ReadText(Path("none.err"));
  EXPECT_FALSE(std::filesystem::exists(Path("none.json")));
  // a port nobody listens on
  const int closed = FreeLoopbackPort();
  EXPECT_EQ(RunCommand(Bin("bba_live") + " " + Clip() + " --mqtt mqtt://127.0.0.1:" + std::to_string(closed) + "/x 2> " + Path("c.err")), 3);
  EXPECT_NE(ReadText(Path("c.err")).find("cannot connect"), std::string::npos) << ReadText(Path("c.err"));
  EXPECT_EQ(RunCommand(Bin("bba_live") + " " + Clip() + " --mqtt http://127.0.0.1/x 2>/dev/null"), 2);
  EXPECT_EQ(RunCommand(Bin("bba_live") + " " + Clip() + " --mqtt " + g_broker->Url("x") + " --mode dct 2>/dev/null"), 2);
}

TEST_F(MqttLive, HelpVersionAndUsageLikeTheOtherTools) {
  for (const std::string tool : {"bba_live", "bba_recv"}) {
    EXPECT_EQ(RunCommand(Bin(tool) + " --help > " + Path("help.txt") + " 2>&1"), 0);
    const std::string help = ReadText(Path("help.txt"));
    EXPECT_NE(help.find("Usage: " + tool), std::string::npos) << help;
    EXPECT_NE(help.find("Examples:"), std::string::npos) << help;
    EXPECT_NE(help.find("mqtt://"), std::string::npos) << help;
    EXPECT_EQ(RunCommand(Bin(tool) + " --version > " + Path("v.txt")), 0);
    EXPECT_NE(ReadText(Path("v.txt")).find(tool + " (bonestream) 0."), std::string::npos);
    EXPECT_EQ(RunCommand(Bin(tool) + " 2>/dev/null"), 2);  // no arguments: the usage, exit 2
  }
  // options that would do nothing are refused, naming the option
  EXPECT_EQ(RunCommand(Bin("bba_live") + " - --mqtt " + g_broker->Url("x") + " --rate 2 < /dev/null 2> " + Path("r.err")), 2);
  EXPECT_NE(ReadText(Path("r.err")).find("--rate"), std::string::npos) << ReadText(Path("r.err"));
  EXPECT_EQ(RunCommand(Bin("bba_recv") + " " + g_broker->Url("x") + " -o " + Path("o.json") + " --precision 3 2> " + Path("p.err")), 2);
  EXPECT_NE(ReadText(Path("p.err")).find("--precision"), std::string::npos) << ReadText(Path("p.err"));
  // a BVH on standard input that stops inside its header
  EXPECT_EQ(RunCommand("head -c 300 " + Clip() + " | " + Bin("bba_live") + " - --mqtt " + g_broker->Url("x") + " 2> " + Path("h.err")), 1);
  EXPECT_NE(ReadText(Path("h.err")).find("standard input"), std::string::npos) << ReadText(Path("h.err"));
}

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  return RunWithBroker("mqtt_live_test", [](MosquittoBroker& broker) {
    g_broker = &broker;
    return RUN_ALL_TESTS();
  });
}
