// The live soak (bounded, loopback only, stops by itself): one publisher plays the CMU clip
// (120 fps, looped) in real time for --seconds through a broker this program starts; --receivers
// receivers join at random times (fixed seed) during the first 80 % of it, every other one
// through a relay that drops 5 % of the unit messages. Every receiver's frames must equal the
// encoder's reconstruction from its join point on (or be marked concealed, on the lossy topic).
// Prints the measurements (latency capture -> decoded frame, bytes on the wire against the
// stream's own bytes, time to first frame) as JSON; --json FILE writes them too.
//   live_soak --seconds 10 --receivers 10            (ctest live_soak_bounded, make test)
//   live_soak --seconds 60 --receivers 50 [--latency normal]   (make soak)
// --transport dash: the same through an nginx this program starts on loopback: the publisher
// writes live DASH into the served folder (DashLiveWriter, 1 s segments), receivers follow
// the MPD over HTTP (DashLiveReceiver, libcurl); every other one loses 5 % of the segments
// (a fetcher that answers 404 for them, fixed seed), which it conceals up to the next
// segment's intra unit.
//   live_soak --transport dash --seconds 60 --receivers 50       (make soak)
// Exit code 77 (ctest: skipped) when mosquitto (nginx for dash) is not installed.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <mutex>
#include <random>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "bonestream/transport/dash_http_fetcher.hpp"
#include "bonestream/transport/dash_live_writer.hpp"
#include "bonestream/transport/live_publisher.hpp"
#include "bonestream/transport/mqtt_live.hpp"
#include "live_clip.hpp"
#include "live_reference.hpp"
#include "lossy_relay.hpp"
#include "mosquitto_broker.hpp"
#include "nginx_server.hpp"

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
  std::string transport = "mqtt";
};
SoakOptions g_options;
MosquittoBroker* g_broker = nullptr;
NginxServer* g_nginx = nullptr;

double Ms(Clock::duration d) { return std::chrono::duration<double, std::milli>(d).count(); }

struct ReceiverResult {
  bool lossy = false;
  double join_at_s = 0;
  std::vector<FrameDigest> frames;
  std::vector<double> latency_ms;
  double first_frame_ms = -1;  // from connecting to the first decoded frame
  double first_live_ms = -1;   // ... to the first exact frame after the join frame (MQTT: after the join gap)
  size_t join_gap_frames = 0;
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
      if (r->first_live_ms < 0 && !f.concealed && !r->frames.empty()) r->first_live_ms = Ms(Clock::now() - t0);
      if (info.capture_us > 0 && now >= info.capture_us) r->latency_ms.push_back(static_cast<double>(now - info.capture_us) / 1000.0);
      r->join_gap_frames += info.join_gap;
      r->frames.push_back(DigestOf(f));
    }
    if (live.receiver().ended()) break;
  }
  r->wire_bytes = live.client().received_wire_bytes();
  r->unit_bytes = live.receiver().stats().unit_bytes;
  r->units_lost = live.receiver().stats().units_lost;
  live.client().Disconnect();
}

// HTTP, except that the segments whose name hashes below `loss` (with the seed) answer 404.
class LossyDashFetcher : public DashFetcher {
 public:
  LossyDashFetcher(const std::string& mpd_url, double loss, uint64_t seed) : http_(mpd_url), loss_(loss), seed_(seed) {}
  Result<std::vector<uint8_t>> Fetch(const std::string& name, bool* found) override {
    if (loss_ > 0 && name.size() > 4 && name.compare(name.size() - 4, 4, ".m4s") == 0) {
      uint64_t h = 1469598103934665603ull ^ seed_;
      for (char c : name) h = (h ^ static_cast<unsigned char>(c)) * 1099511628211ull;
      h ^= h >> 29;
      h *= 0xbf58476d1ce4e5b9ull;
      h ^= h >> 32;
      if (static_cast<double>(h % 1000000) < loss_ * 1e6) {
        *found = false;
        dropped.insert(name);
        return std::vector<uint8_t>{};
      }
    }
    return http_.Fetch(name, found);
  }
  uint64_t wire_bytes() const override { return http_.wire_bytes(); }
  std::set<std::string> dropped;  // segments withheld (asked for, maybe more than once)

 private:
  HttpDashFetcher http_;
  double loss_;
  uint64_t seed_;
};

struct DashReceiverResult : ReceiverResult {
  uint64_t segments_lost = 0, mpd_fetches = 0, not_found = 0, dropped = 0;
};

void RunDashReceiver(const std::string& mpd_url, uint64_t seed, Clock::time_point start, DashReceiverResult* r) {
  std::this_thread::sleep_until(start + std::chrono::duration<double>(r->join_at_s));
  const auto t0 = Clock::now();
  LossyDashFetcher fetcher(mpd_url, r->lossy ? 0.05 : 0.0, seed);
  DashLiveReceiver rx(&fetcher, "live.mpd");
  codec::BbaDecodedFrame f;
  LiveFrameInfo info;
  auto progress = Clock::now();
  uint64_t seen = 0;
  while (!rx.ended()) {
    auto wait = rx.Step(WallClockMicros());
    if (!wait.ok()) {
      r->error = wait.error().message;
      break;
    }
    while (rx.ReceiveFrame(&f, &info)) {
      const uint64_t now = WallClockMicros();
      if (r->first_frame_ms < 0) r->first_frame_ms = Ms(Clock::now() - t0);
      if (info.capture_us > 0 && now >= info.capture_us) r->latency_ms.push_back(static_cast<double>(now - info.capture_us) / 1000.0);
      r->frames.push_back(DigestOf(f));
    }
    if (rx.stats().segments + rx.stats().segments_lost != seen) {
      seen = rx.stats().segments + rx.stats().segments_lost;
      progress = Clock::now();
    } else if (Ms(Clock::now() - progress) > 15000) {
      r->error = "no segment for 15 s";
      break;
    }
    if (*wait > 0) std::this_thread::sleep_for(std::chrono::duration<double>(std::min(*wait, 0.1)));
  }
  r->wire_bytes = fetcher.wire_bytes();
  r->unit_bytes = rx.stats().unit_bytes;
  r->segments_lost = rx.stats().segments_lost;
  r->units_lost = rx.stats().segments_lost;
  r->mpd_fetches = rx.stats().mpd_fetches;
  r->not_found = rx.stats().not_found;
  r->dropped = fetcher.dropped.size();
}

nlohmann::json Summary(std::vector<double> v) {
  if (v.empty()) return {{"count", 0}};
  std::sort(v.begin(), v.end());
  double sum = 0;
  for (double x : v) sum += x;
  auto q = [&](double p) { return v[std::min(v.size() - 1, static_cast<size_t>(p * static_cast<double>(v.size())))]; };
  return {{"count", v.size()}, {"mean", sum / static_cast<double>(v.size())}, {"p50", q(0.5)}, {"p95", q(0.95)}, {"max", v.back()}};
}

// The soak's publisher: the live encoder at --latency, every access unit it sends recorded
// (the reference the receivers' frames are checked against).
struct RecordingPublisher {
  static codec::BbaEncoderOptions Options() {
    codec::BbaEncoderOptions o;
    o.latency = g_options.latency;
    return o;
  }
  RecordingPublisher() : publisher(Options()) {
    publisher.set_unit_observer([this](const codec::BbaAccessUnit& u, uint32_t) {
      std::lock_guard<std::mutex> lock(units_mutex);
      units.push_back(u);
    });
  }
  std::vector<codec::BbaAccessUnit> units;  // before the publisher: it outlives its observer
  std::mutex units_mutex;
  LivePublisher publisher;
};

}  // namespace

TEST(LiveSoak, EveryReceiverGetsTheReconstructionFromItsJoinPoint) {
  if (g_options.transport != "mqtt") GTEST_SKIP() << "--transport " << g_options.transport;
  const LiveClip clip = LoadLiveClip();
  ASSERT_FALSE(clip.frames.empty());
  LossyRelay relay;
  ASSERT_TRUE(relay.Start(g_broker->port(), "soak/src", "soak/lossy", 0.05, 1234));
  auto client = MqttClient::Connect("127.0.0.1", g_broker->port(), "soak-publisher");
  ASSERT_TRUE(client.ok()) << client.error().message;
  MqttLiveSink sink(client->get(), "soak/src");
  RecordingPublisher recording;
  LivePublisher& publisher = recording.publisher;
  std::vector<codec::BbaAccessUnit>& units = recording.units;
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
  std::vector<double> latency, ttff_late, ttlf_late;
  double wire = 0, stream = 0;
  size_t exact = 0, concealed = 0, held = 0;
  for (size_t i = 0; i < results.size(); ++i) {
    const auto& r = results[i];
    const std::string who = "receiver " + std::to_string(i) + (r.lossy ? " (lossy)" : "") + " joining at " + std::to_string(r.join_at_s) + " s";
    EXPECT_TRUE(r.error.empty()) << who << ": " << r.error;
    const CheckReport c = CheckFrames(who, r.frames, ref);
    exact += c.exact;
    concealed += c.concealed;
    held += r.join_gap_frames;
    if (!r.lossy) {
      EXPECT_EQ(c.concealed, r.join_gap_frames) << who << ": concealed only in the join gap";
      EXPECT_LT(r.join_gap_frames, static_cast<size_t>(fps)) << who << ": held for less than an intra period";
      EXPECT_EQ(r.units_lost, 0u) << who;
      EXPECT_EQ(c.last, last_frame) << who;
      latency.insert(latency.end(), r.latency_ms.begin(), r.latency_ms.end());
      const double span_s = static_cast<double>(c.last - c.first + 1) / fps;
      wire += static_cast<double>(r.wire_bytes) / span_s;
      stream += static_cast<double>(r.unit_bytes) / span_s;
    }
    if (r.join_at_s > 0) ttff_late.push_back(r.first_frame_ms);
    if (r.join_at_s > 0 && !r.lossy) ttlf_late.push_back(r.first_live_ms);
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
      {"frames_held_in_join_gap", held},
      {"latency_ms", Summary(latency)},
      {"time_to_first_frame_ms_late_joiners", Summary(ttff_late)},
      {"time_to_first_live_exact_frame_ms_late_clean_joiners", Summary(ttlf_late)},
      {"stream_bytes_per_s", static_cast<double>(ps.unit_bytes) / g_options.seconds},
      {"unit_messages_wire_bytes_per_s", static_cast<double>(unit_wire) / g_options.seconds},
      {"receiver_wire_bytes_per_s", results.size() > 0 ? wire / static_cast<double>((results.size() + 1) / 2) : 0.0},
      {"receiver_stream_bytes_per_s", results.size() > 0 ? stream / static_cast<double>((results.size() + 1) / 2) : 0.0},
      {"publisher_wire_bytes_per_s", static_cast<double>(published_wire) / g_options.seconds},
      {"join_message_bytes_per_s", static_cast<double>(ps.join_messages_bytes) / g_options.seconds},
      {"publisher_wire_vs_stream", static_cast<double>(published_wire) / static_cast<double>(std::max<uint64_t>(1, ps.unit_bytes))}};
  std::printf("%s\n", out.dump(2).c_str());
  if (!g_options.json_path.empty()) std::ofstream(g_options.json_path) << out.dump(2) << "\n";
  EXPECT_GT(relay.dropped(), 0u);
}

TEST(LiveSoak, DashEveryReceiverGetsTheReconstructionFromItsJoinSegment) {
  if (g_options.transport != "dash") GTEST_SKIP() << "--transport " << g_options.transport;
  const LiveClip clip = LoadLiveClip();
  ASSERT_FALSE(clip.frames.empty());
  DashLiveWriter writer;
  DashLiveSink sink(&writer);
  RecordingPublisher recording;
  LivePublisher& publisher = recording.publisher;
  std::vector<codec::BbaAccessUnit>& units = recording.units;
  ASSERT_TRUE(publisher.Start(clip.header, clip.model, &sink).ok());
  DashLiveOptions dash;
  dash.segment_seconds = 1.0;
  dash.time_shift_buffer_s = 10.0;
  ASSERT_TRUE(writer.Start(g_nginx->Root() + "/soak", publisher.header(), clip.model, dash).ok());
  const std::string mpd_url = g_nginx->Url("soak/live.mpd");

  const double fps = clip.header.frame_rate;
  const uint32_t total = static_cast<uint32_t>(g_options.seconds * fps);
  std::mt19937 rng(42);
  // after the first segment (1 s): a receiver before it would only wait for the MPD
  std::uniform_real_distribution<double> join(1.2, std::max(1.3, 0.8 * g_options.seconds));
  std::vector<DashReceiverResult> results(static_cast<size_t>(g_options.receivers));
  for (size_t i = 0; i < results.size(); ++i) {
    results[i].lossy = i % 2 == 1;
    results[i].join_at_s = i < 2 ? 0.0 : join(rng);
  }
  const auto start = Clock::now() + std::chrono::milliseconds(500);
  std::vector<std::thread> threads;
  for (size_t i = 0; i < results.size(); ++i) threads.emplace_back(RunDashReceiver, mpd_url, 1000 + i, start, &results[i]);
  std::this_thread::sleep_until(start);
  for (uint32_t k = 0; k < total; ++k) {
    std::this_thread::sleep_until(start + std::chrono::duration<double>(static_cast<double>(k) / fps));
    codec::BbaSourceFrame frame = clip.frames[k % clip.frames.size()];
    frame.frame_number = k;
    ASSERT_TRUE(publisher.PushFrame(frame, WallClockMicros()).ok());
  }
  sink.set_end_frame(total);
  ASSERT_TRUE(publisher.Finish(WallClockMicros()).ok());
  for (auto& t : threads) t.join();

  const Reference ref = MakeReference(publisher.header(), units);
  std::vector<double> latency, ttff_late;
  double wire = 0, stream = 0;
  size_t exact = 0, concealed = 0, clean = 0;
  uint64_t lost = 0, mpd_fetches = 0, not_found = 0;
  for (size_t i = 0; i < results.size(); ++i) {
    const auto& r = results[i];
    const std::string who = "receiver " + std::to_string(i) + (r.lossy ? " (lossy)" : "") + " joining at " + std::to_string(r.join_at_s) + " s";
    EXPECT_TRUE(r.error.empty()) << who << ": " << r.error;
    const CheckReport c = CheckFrames(who, r.frames, ref);
    exact += c.exact;
    concealed += c.concealed;
    lost += r.segments_lost;
    EXPECT_EQ(c.last, total - 1) << who;
    EXPECT_EQ(r.segments_lost, r.dropped) << who;  // lost = exactly the segments withheld
    if (!r.lossy) {
      EXPECT_EQ(c.concealed, 0u) << who;
      latency.insert(latency.end(), r.latency_ms.begin(), r.latency_ms.end());
      const double span_s = static_cast<double>(c.last - c.first + 1) / fps;
      wire += static_cast<double>(r.wire_bytes) / span_s;
      stream += static_cast<double>(r.unit_bytes) / span_s;
      mpd_fetches += r.mpd_fetches;
      not_found += r.not_found;
      ++clean;
    }
    if (r.join_at_s > 0) ttff_late.push_back(r.first_frame_ms);
  }
  const DashLiveStats& ws = writer.stats();
  const nlohmann::json out = {
      {"transport", "dash"},
      {"latency_mode", g_options.latency == codec::BbaLatency::kLow ? "low" : "normal"},
      {"seconds", g_options.seconds},
      {"receivers", g_options.receivers},
      {"frames_published", total},
      {"segments", ws.segments},
      {"segments_lost_lossy", lost},
      {"frames_checked_exact", exact},
      {"frames_concealed", concealed},
      {"latency_ms", Summary(latency)},
      {"time_to_first_frame_ms_late_joiners", Summary(ttff_late)},
      {"stream_bytes_per_s", static_cast<double>(ws.unit_bytes) / g_options.seconds},
      {"publisher_written_bytes_per_s", static_cast<double>(ws.segment_bytes + ws.init_bytes + ws.mpd_writes * ws.mpd_bytes) / g_options.seconds},
      {"receiver_wire_bytes_per_s", clean ? wire / static_cast<double>(clean) : 0.0},
      {"receiver_stream_bytes_per_s", clean ? stream / static_cast<double>(clean) : 0.0},
      {"receiver_mpd_fetches_per_s", clean ? static_cast<double>(mpd_fetches) / static_cast<double>(clean) / g_options.seconds : 0.0},
      {"receiver_404_per_s", clean ? static_cast<double>(not_found) / static_cast<double>(clean) / g_options.seconds : 0.0}};
  std::printf("%s\n", out.dump(2).c_str());
  if (!g_options.json_path.empty()) std::ofstream(g_options.json_path) << out.dump(2) << "\n";
  if (g_options.receivers >= 4) {
    EXPECT_GT(lost, 0u);
  }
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
    else if (a == "--transport") g_options.transport = next();
    else {
      std::fprintf(stderr, "live_soak: unknown argument %s (--seconds S --receivers N --latency low|normal --transport mqtt|dash --json FILE)\n", a.c_str());
      return 2;
    }
  }
  if (g_options.seconds <= 0 || g_options.seconds > 600 || g_options.receivers < 2 || g_options.receivers > 200) {
    std::fprintf(stderr, "live_soak: --seconds 0..600 and --receivers 2..200\n");
    return 2;
  }
  if (g_options.transport != "mqtt" && g_options.transport != "dash") {
    std::fprintf(stderr, "live_soak: --transport mqtt or dash\n");
    return 2;
  }
  if (g_options.transport == "dash") {
    if (FindNginx().empty()) {
      std::printf("SKIP: nginx is not installed (Debian package nginx, scripts/install-deps.sh): live_soak --transport dash needs it\n");
      return kSkipReturnCode;
    }
    NginxServer nginx;
    std::string why;
    if (!nginx.Start(&why)) {
      std::fprintf(stderr, "live_soak: cannot start nginx: %s\n", why.c_str());
      return 1;
    }
    g_nginx = &nginx;
    return RUN_ALL_TESTS();
  }
  return RunWithBroker("live_soak", [](MosquittoBroker& broker) {
    g_broker = &broker;
    return RUN_ALL_TESTS();
  });
}
