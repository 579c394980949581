// The live soak (bounded, loopback only, stops by itself): one publisher plays the CMU clip
// (120 fps, looped) in real time for --seconds through a broker this program starts; --receivers
// receivers join at random times (fixed seed) during the first 80 % of it, every other one
// through a relay that drops 5 % of the unit messages. Every receiver's frames must equal the
// encoder's reconstruction from its join point on (or be marked concealed, on the lossy topic).
// Prints the measurements (latency capture -> decoded frame, bytes on the wire against the
// stream's own bytes, time to first frame) as JSON; --json FILE writes them too.
//   live_soak --seconds 10 --receivers 10            (ctest live_soak_bounded, make test)
//   live_soak --seconds 60 --receivers 50 [--latency normal]   (make soak)
// Exit code 77 (ctest: skipped) when mosquitto is not installed.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <mutex>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "bonestream/transport/live_publisher.hpp"
#include "bonestream/transport/mqtt_live.hpp"
#include "live_clip.hpp"
#include "live_reference.hpp"
#include "lossy_relay.hpp"
#include "mosquitto_broker.hpp"

using namespace bonestream;
using namespace bonestream::transport;
using namespace transport_test;
using Clock = std::chrono::steady_clock;

namespace {

struct SoakOptions {
  double seconds = 10;
  int receivers = 10;
  codec::BbaLatency latency = codec::BbaLatency::kLow;
  std::string json_path;
};
SoakOptions g_options;
MosquittoBroker* g_broker = nullptr;

double Ms(Clock::duration d) { return std::chrono::duration<double, std::milli>(d).count(); }

struct ReceiverResult {
  bool lossy = false;
  double join_at_s = 0;
  std::vector<FrameDigest> frames;
  std::vector<double> latency_ms;
  double first_frame_ms = -1;  // from connecting to the first decoded frame
  uint64_t wire_bytes = 0, unit_bytes = 0, units_lost = 0;
  std::string error;
};

void RunReceiver(const std::string& topic, Clock::time_point start, ReceiverResult* r) {
  std::this_thread::sleep_until(start + std::chrono::duration<double>(r->join_at_s));
  const auto t0 = Clock::now();
  auto opened = MqttLiveReceiver::Open({"127.0.0.1", g_broker->port(), topic}, "");
  if (!opened.ok()) {
    r->error = opened.error().message;
    return;
  }
  MqttLiveReceiver& live = **opened;
  codec::BbaDecodedFrame f;
  LiveFrameInfo info;
  auto idle = Clock::now();
  while (true) {
    auto polled = live.Poll(100);
    if (polled.ok() && *polled) idle = Clock::now();
    if (!polled.ok()) r->error = polled.error().message;
    if (Ms(Clock::now() - idle) > 15000) {
      r->error = "no message for 15 s";
      break;
    }
    while (live.receiver().ReceiveFrame(&f, &info)) {
      const uint64_t now = WallClockMicros();
      if (r->first_frame_ms < 0) r->first_frame_ms = Ms(Clock::now() - t0);
      if (info.capture_us > 0 && now >= info.capture_us) r->latency_ms.push_back(static_cast<double>(now - info.capture_us) / 1000.0);
      r->frames.push_back(DigestOf(f));
    }
    if (live.receiver().ended()) break;
  }
  r->wire_bytes = live.client().received_wire_bytes();
  r->unit_bytes = live.receiver().stats().unit_bytes;
  r->units_lost = live.receiver().stats().units_lost;
  live.client().Disconnect();
}

nlohmann::json Summary(std::vector<double> v) {
  if (v.empty()) return {{"count", 0}};
  std::sort(v.begin(), v.end());
  double sum = 0;
  for (double x : v) sum += x;
  auto q = [&](double p) { return v[std::min(v.size() - 1, static_cast<size_t>(p * static_cast<double>(v.size())))]; };
  return {{"count", v.size()}, {"mean", sum / static_cast<double>(v.size())}, {"p50", q(0.5)}, {"p95", q(0.95)}, {"max", v.back()}};
}

}  // namespace

TEST(LiveSoak, EveryReceiverGetsTheReconstructionFromItsJoinPoint) {
  const LiveClip clip = LoadLiveClip();
  ASSERT_FALSE(clip.frames.empty());
  LossyRelay relay;
  ASSERT_TRUE(relay.Start(g_broker->port(), "soak/src", "soak/lossy", 0.05, 1234));
  auto client = MqttClient::Connect("127.0.0.1", g_broker->port(), "soak-publisher");
  ASSERT_TRUE(client.ok()) << client.error().message;
  MqttLiveSink sink(client->get(), "soak/src");
  codec::BbaEncoderOptions encoder_options;
  encoder_options.latency = g_options.latency;
  LivePublisher publisher(encoder_options);
  std::vector<codec::BbaAccessUnit> units;
  std::mutex units_mutex;
  publisher.set_unit_observer([&](const codec::BbaAccessUnit& u, uint32_t) {
    std::lock_guard<std::mutex> lock(units_mutex);
    units.push_back(u);
  });
  ASSERT_TRUE(publisher.Start(clip.header, clip.model, &sink).ok());

  const double fps = clip.header.frame_rate;
  const uint32_t total = static_cast<uint32_t>(g_options.seconds * fps);
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> join(0.0, 0.8 * g_options.seconds);
  std::vector<ReceiverResult> results(static_cast<size_t>(g_options.receivers));
  for (size_t i = 0; i < results.size(); ++i) {
    results[i].lossy = i % 2 == 1;
    results[i].join_at_s = i < 2 ? 0.0 : join(rng);  // two at the start (one clean, one lossy)
  }
  const auto start = Clock::now() + std::chrono::milliseconds(500);  // the first receivers subscribe before frame 0
  std::vector<std::thread> threads;
  for (auto& r : results) threads.emplace_back(RunReceiver, r.lossy ? "soak/lossy" : "soak/src", start - std::chrono::milliseconds(400), &r);
  std::this_thread::sleep_until(start);
  for (uint32_t k = 0; k < total; ++k) {
    std::this_thread::sleep_until(start + std::chrono::duration<double>(static_cast<double>(k) / fps));
    const auto& src = clip.frames[k % clip.frames.size()];
    codec::BbaSourceFrame frame = src;
    frame.frame_number = k;
    ASSERT_TRUE(publisher.PushFrame(frame, WallClockMicros()).ok());
  }
  ASSERT_TRUE(publisher.Finish(WallClockMicros()).ok());
  for (auto& t : threads) t.join();
  const uint64_t published_wire = (*client)->sent_wire_bytes();
  (*client)->Disconnect();
  relay.Stop();

  const Reference ref = MakeReference(publisher.header(), units);
  const uint32_t last_frame = total - 1;
  std::vector<double> latency, ttff_late;
  double wire = 0, stream = 0;
  size_t exact = 0, concealed = 0;
  for (size_t i = 0; i < results.size(); ++i) {
    const auto& r = results[i];
    const std::string who = "receiver " + std::to_string(i) + (r.lossy ? " (lossy)" : "") + " joining at " + std::to_string(r.join_at_s) + " s";
    EXPECT_TRUE(r.error.empty()) << who << ": " << r.error;
    const CheckReport c = CheckFrames(who, r.frames, ref);
    exact += c.exact;
    concealed += c.concealed;
    if (!r.lossy) {
      EXPECT_EQ(c.concealed, 0u) << who;
      EXPECT_EQ(r.units_lost, 0u) << who;
      EXPECT_EQ(c.last, last_frame) << who;
      latency.insert(latency.end(), r.latency_ms.begin(), r.latency_ms.end());
      const double span_s = static_cast<double>(c.last - c.first + 1) / fps;
      wire += static_cast<double>(r.wire_bytes) / span_s;
      stream += static_cast<double>(r.unit_bytes) / span_s;
    }
    if (r.join_at_s > 0) ttff_late.push_back(r.first_frame_ms);
  }
  const LivePublisherStats& ps = publisher.stats();
  // what one receiver's connection carries per second for the unit messages alone (MQTT
  // PUBLISH packets on "soak/src"), against the units' own bytes
  uint64_t unit_wire = 0;
  for (const auto& u : units) unit_wire += MqttPublishPacketBytes(std::string("soak/src").size(), kLiveUnitHeadSize + u.bytes.size(), 0);
  const nlohmann::json out = {
      {"latency_mode", g_options.latency == codec::BbaLatency::kLow ? "low" : "normal"},
      {"seconds", g_options.seconds},
      {"receivers", g_options.receivers},
      {"frames_published", total},
      {"relay_dropped_units", relay.dropped()},
      {"frames_checked_exact", exact},
      {"frames_concealed", concealed},
      {"latency_ms", Summary(latency)},
      {"time_to_first_frame_ms_late_joiners", Summary(ttff_late)},
      {"stream_bytes_per_s", static_cast<double>(ps.unit_bytes) / g_options.seconds},
      {"unit_messages_wire_bytes_per_s", static_cast<double>(unit_wire) / g_options.seconds},
      {"receiver_wire_bytes_per_s", results.size() > 0 ? wire / static_cast<double>((results.size() + 1) / 2) : 0.0},
      {"receiver_stream_bytes_per_s", results.size() > 0 ? stream / static_cast<double>((results.size() + 1) / 2) : 0.0},
      {"publisher_wire_bytes_per_s", static_cast<double>(published_wire) / g_options.seconds},
      {"join_message_bytes_per_s", static_cast<double>(ps.join_messages_bytes) / g_options.seconds}};
  std::printf("%s\n", out.dump(2).c_str());
  if (!g_options.json_path.empty()) std::ofstream(g_options.json_path) << out.dump(2) << "\n";
  EXPECT_GT(relay.dropped(), 0u);
}

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> std::string { return i + 1 < argc ? argv[++i] : ""; };
    if (a == "--seconds") g_options.seconds = std::atof(next().c_str());
    else if (a == "--receivers") g_options.receivers = std::atoi(next().c_str());
    else if (a == "--latency") g_options.latency = next() == "normal" ? codec::BbaLatency::kNormal : codec::BbaLatency::kLow;
    else if (a == "--json") g_options.json_path = next();
    else {
      std::fprintf(stderr, "live_soak: unknown argument %s (--seconds S --receivers N --latency low|normal --json FILE)\n", a.c_str());
      return 2;
    }
  }
  if (g_options.seconds <= 0 || g_options.seconds > 600 || g_options.receivers < 2 || g_options.receivers > 200) {
    std::fprintf(stderr, "live_soak: --seconds 0..600 and --receivers 2..200\n");
    return 2;
  }
  return RunWithBroker("live_soak", [](MosquittoBroker& broker) {
    g_broker = &broker;
    return RUN_ALL_TESTS();
  });
}
