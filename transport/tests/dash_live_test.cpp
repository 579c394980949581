// Live DASH without a server (the folder is read directly; the nginx path is http_nginx_test):
// a publisher (LivePublisher -> DashLiveSink -> DashLiveWriter) plays the CMU clip on a
// simulated clock, receivers join at different times and follow the SegmentTemplate; every
// frame equals the encoder's reconstruction from the join point on; a segment that is not
// there (404) is a loss concealed up to the next segment's intra unit; the MPD is dynamic,
// its window moves and old segments leave the folder; capture times are the publisher's.
// Also the MPD reader on MPDs of another shape, and its refusals.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>
#include <vector>

#include "bonestream/transport/dash_live_receiver.hpp"
#include "bonestream/transport/dash_live_writer.hpp"
#include "bonestream/transport/dash_mpd_reader.hpp"
#include "bonestream/transport/live_publisher.hpp"
#include "bonestream/codec/mp4_track.hpp"
#include "live_clip.hpp"
#include "mp4_io.hpp"
#include "live_reference.hpp"

using namespace bonestream;
using namespace bonestream::transport;
using namespace transport_test;

namespace {

std::string ReadFile(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// The folder as a server would serve it; names in `missing` answer 404 (a lost segment).
class DirFetcher : public DashFetcher {
 public:
  explicit DirFetcher(std::filesystem::path dir) : dir_(std::move(dir)) {}
  Result<std::vector<uint8_t>> Fetch(const std::string& name, bool* found) override {
    ++requests;
    const auto p = dir_ / name;
    *found = !missing.count(name) && std::filesystem::exists(p);
    if (!*found) return std::vector<uint8_t>{};
    const std::string s = ReadFile(p);
    bytes_ += s.size();
    return std::vector<uint8_t>(s.begin(), s.end());
  }
  uint64_t wire_bytes() const override { return bytes_; }
  std::set<std::string> missing;
  int requests = 0;

 private:
  std::filesystem::path dir_;
  uint64_t bytes_ = 0;
};

struct Joiner {
  uint32_t join_at_frame = 0;  // publisher frame at which it starts
  std::unique_ptr<DirFetcher> fetcher;
  std::unique_ptr<DashLiveReceiver> rx;
  std::vector<FrameDigest> frames;
  std::vector<int64_t> capture_error_us;  // info.capture_us - the capture time the publisher gave
  std::vector<double> latency_s;          // decoded (simulated clock) - capture
};

class DashLive : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("dash_live_" + std::to_string(getpid()) + "_" + ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::remove_all(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  uint64_t CaptureUs(uint32_t frame) const { return t0_ + static_cast<uint64_t>(std::llround(frame * 1e6 / clip_.header.frame_rate)); }

  // Steps a receiver at `now` until nothing more is due, and takes its frames.
  void Step(Joiner& j, uint64_t now) {
    for (int i = 0; i < 50; ++i) {
      auto wait = j.rx->Step(now);
      ASSERT_TRUE(wait.ok()) << wait.error().message;
      codec::BbaDecodedFrame f;
      LiveFrameInfo info;
      while (j.rx->ReceiveFrame(&f, &info)) {
        j.frames.push_back(DigestOf(f));
        j.capture_error_us.push_back(static_cast<int64_t>(info.capture_us) - static_cast<int64_t>(CaptureUs(f.frame_number)));
        j.latency_s.push_back(static_cast<double>(now - info.capture_us) / 1e6);
      }
      if (*wait > 0 || j.rx->ended()) break;
    }
  }

  // Plays `frames` frames in simulated real time; receivers start at their frames and are
  // stepped every 10 ms of stream time, then until they end.
  void Play(std::vector<Joiner>& joiners, uint32_t frames, const DashLiveOptions& options,
            const std::function<void(uint32_t frame)>& each_frame = nullptr) {
    clip_ = LoadLiveClip();
    ASSERT_FALSE(clip_.frames.empty());
    DashLiveWriter writer;
    DashLiveSink sink(&writer);
    codec::BbaEncoderOptions encoder_options;
    encoder_options.latency = codec::BbaLatency::kLow;  // bba_live's default: every unit out with its frame
    LivePublisher publisher(encoder_options);
    publisher.set_unit_observer([&](const codec::BbaAccessUnit& u, uint32_t) { units_.push_back(u); });
    ASSERT_TRUE(publisher.Start(clip_.header, clip_.model, &sink).ok());
    ASSERT_TRUE(writer.Start(dir_.string(), publisher.header(), clip_.model, options).ok());
    for (auto& j : joiners) {
      j.fetcher = std::make_unique<DirFetcher>(dir_);
      j.fetcher->missing = missing_;
      j.rx = std::make_unique<DashLiveReceiver>(j.fetcher.get(), "live.mpd");
    }
    for (uint32_t k = 0; k < frames; ++k) {
      codec::BbaSourceFrame f = clip_.frames[k % clip_.frames.size()];
      f.frame_number = k;
      ASSERT_TRUE(publisher.PushFrame(f, CaptureUs(k)).ok());
      for (auto& j : joiners)
        if (k >= j.join_at_frame) Step(j, CaptureUs(k) + 1000);
      if (each_frame) each_frame(k);
    }
    sink.set_end_frame(frames);
    ASSERT_TRUE(publisher.Finish(CaptureUs(frames)).ok());
    for (int t = 0; t < 100; ++t)
      for (auto& j : joiners)
        if (!j.rx->ended()) Step(j, CaptureUs(frames) + 1000 + static_cast<uint64_t>(t) * 100000);
    for (auto& j : joiners) EXPECT_TRUE(j.rx->ended());
    stats_ = writer.stats();
  }

  std::filesystem::path dir_;
  LiveClip clip_;
  uint64_t t0_ = 1797907200123456ull;  // 2026-12-22T02:40:00.123456Z
  std::vector<codec::BbaAccessUnit> units_;
  std::set<std::string> missing_;
  DashLiveStats stats_;
};

}  // namespace

TEST_F(DashLive, JoinersAtDifferentTimesGetTheReconstructionFromTheNewestSegment) {
  std::vector<Joiner> joiners(3);
  joiners[0].join_at_frame = 0;    // before the first segment exists: waits for the MPD
  joiners[1].join_at_frame = 250;  // newest segment then: frames 120..239
  joiners[2].join_at_frame = 490;  // frames 360..479
  DashLiveOptions options;
  options.segment_seconds = 1.0;
  options.time_shift_buffer_s = 2.0;
  // an MPD left by an earlier stream: removed at Start (or receiver 0 would follow it to an
  // init segment that is not there, an error)
  std::filesystem::create_directories(dir_);
  std::ofstream(dir_ / "live.mpd") << "<MPD type='static'><Period><AdaptationSet><Representation id='a'>"
                                      "<SegmentTemplate media='old-$Number$.m4s' initialization='old-init.mp4'>"
                                      "<SegmentTimeline><S t='0' d='1'/></SegmentTimeline></SegmentTemplate></Representation></AdaptationSet></Period></MPD>";
  Play(joiners, 600, options, [&](uint32_t k) {
    if (k != 550) return;
    // mid-stream: the MPD as a receiver reads it
    auto mpd = ParseDashMpd(ReadFile(dir_ / "live.mpd"));
    ASSERT_TRUE(mpd.ok()) << mpd.error().message;
    EXPECT_TRUE(mpd->dynamic);
    EXPECT_TRUE(mpd->has_minimum_update_period);
    EXPECT_FALSE(mpd->ended());
    EXPECT_EQ(mpd->availability_start_us, t0_ / 1000 * 1000);  // ms precision in the MPD
    EXPECT_EQ(mpd->time_shift_buffer_s, 2.0);
    EXPECT_EQ(mpd->minimum_update_period_s, 1.0);
    EXPECT_EQ(mpd->media, "seg-$Number$.m4s");
    EXPECT_EQ(mpd->initialization, "init.mp4");
    EXPECT_EQ(mpd->timescale, 120000u);
    // segments 1..4 written (frames 0..479); the window holds the last 2 s: 2, 3, 4
    ASSERT_EQ(mpd->segments.size(), 3u);
    EXPECT_EQ(mpd->start_number, 2u);
    for (size_t i = 0; i < mpd->segments.size(); ++i) {
      EXPECT_EQ(mpd->segments[i].number, 2 + i);
      EXPECT_EQ(mpd->segments[i].start, (1 + i) * 120000);
      EXPECT_EQ(mpd->segments[i].duration, 120000u);
    }
    // files: init, the MPD, the listed segments and the one that left the MPD last time
    std::set<std::string> names;
    for (const auto& e : std::filesystem::directory_iterator(dir_)) names.insert(e.path().filename().string());
    EXPECT_EQ(names, (std::set<std::string>{"init.mp4", "live.mpd", "seg-1.m4s", "seg-2.m4s", "seg-3.m4s", "seg-4.m4s"}));
  });
  const Reference ref = MakeReference(joiners[0].rx->header(), units_);
  const uint32_t expect_first[] = {0, 120, 360};
  for (size_t i = 0; i < joiners.size(); ++i) {
    const auto& j = joiners[i];
    const std::string who = "receiver joining at frame " + std::to_string(j.join_at_frame);
    const CheckReport c = CheckFrames(who, j.frames, ref);
    EXPECT_EQ(c.first, expect_first[i]) << who;
    EXPECT_EQ(c.last, 599u) << who;
    EXPECT_EQ(c.concealed, 0u) << who;
    EXPECT_EQ(j.rx->stats().segments_lost, 0u) << who;
    EXPECT_EQ(j.rx->stats().join_frame, expect_first[i]) << who;
    // capture time from availabilityStartTime + media time = the time the publisher gave the
    // frame (to the MPD's millisecond); latency within one segment and the polling step
    for (int64_t e : j.capture_error_us) EXPECT_LE(std::llabs(e), 1000) << who;
    for (double l : j.latency_s) {
      EXPECT_GE(l, 0.0) << who;
      EXPECT_LE(l, (i == 0 ? 1.0 : 2.0) + 0.05) << who;  // a late joiner starts one segment back
    }
  }
  // the final MPD: no more updates, the presentation's length, the last 2 s (segments 3..5) in
  // the window; segment 1 removed, segment 2 (out of the MPD at the last segment) stays until a
  // next segment would have removed it
  auto mpd = ParseDashMpd(ReadFile(dir_ / "live.mpd"));
  ASSERT_TRUE(mpd.ok());
  EXPECT_TRUE(mpd->ended());
  EXPECT_EQ(mpd->media_presentation_duration_s, 5.0);
  EXPECT_EQ(mpd->start_number, 3u);
  EXPECT_EQ(mpd->segments.back().number, 5u);
  EXPECT_EQ(stats_.segments, 5u);
  EXPECT_EQ(stats_.segments_removed, 1u);
  EXPECT_TRUE(std::filesystem::exists(dir_ / "seg-2.m4s"));
  EXPECT_FALSE(std::filesystem::exists(dir_ / "seg-1.m4s"));
  for (const auto& e : std::filesystem::directory_iterator(dir_)) EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos);
}

TEST_F(DashLive, MissingSegmentIsConcealedUpToTheNextSegmentsIntraUnit) {
  std::vector<Joiner> joiners(1);
  missing_ = {"seg-3.m4s"};  // frames 240..359 never reach this receiver
  DashLiveOptions options;
  Play(joiners, 600, options);
  const Reference ref = MakeReference(joiners[0].rx->header(), units_);
  const CheckReport c = CheckFrames("receiver", joiners[0].frames, ref);
  EXPECT_EQ(c.first, 0u);
  EXPECT_EQ(c.last, 599u);
  EXPECT_EQ(c.concealed, 120u);
  EXPECT_EQ(c.exact, 480u);
  EXPECT_EQ(joiners[0].rx->stats().segments_lost, 1u);
  EXPECT_EQ(joiners[0].rx->stats().segments, 4u);
  for (const auto& f : joiners[0].frames) EXPECT_EQ(f.concealed, f.frame_number >= 240 && f.frame_number < 360) << f.frame_number;
}

TEST_F(DashLive, StaticMpdOfBbaPackageIsReadFromItsFirstSegment) {
  // bba_package's presentation of a whole encode: a static MPD; the receiver starts at segment 1
  clip_ = LoadLiveClip();
  codec::BbaEncoderOptions eo;
  eo.latency = codec::BbaLatency::kLow;
  LivePublisher publisher(eo);
  MemorySink sink;
  publisher.set_unit_observer([&](const codec::BbaAccessUnit& u, uint32_t) { units_.push_back(u); });
  ASSERT_TRUE(publisher.Start(clip_.header, clip_.model, &sink).ok());
  for (const auto& f : clip_.frames) ASSERT_TRUE(publisher.PushFrame(f, 0).ok());
  ASSERT_TRUE(publisher.Finish(0).ok());
  codec::BbaFile file;
  file.header = publisher.header();
  file.model = clip_.model;
  file.units = units_;
  auto package = tools::PackageDash(file, 600, 1.0);
  ASSERT_TRUE(package.ok()) << package.error().message;
  std::filesystem::create_directories(dir_);
  std::ofstream(dir_ / tools::kDashMpdName) << package->mpd;
  std::ofstream(dir_ / tools::kDashInitName, std::ios::binary).write(reinterpret_cast<const char*>(package->init.data()), static_cast<std::streamsize>(package->init.size()));
  for (size_t k = 0; k < package->segments.size(); ++k)
    std::ofstream(dir_ / tools::DashSegmentName(k + 1), std::ios::binary)
        .write(reinterpret_cast<const char*>(package->segments[k].data()), static_cast<std::streamsize>(package->segments[k].size()));
  DirFetcher fetcher(dir_);
  DashLiveReceiver rx(&fetcher, tools::kDashMpdName);
  std::vector<FrameDigest> frames;
  codec::BbaDecodedFrame f;
  LiveFrameInfo info;
  for (int i = 0; i < 100 && !rx.ended(); ++i) {
    auto w = rx.Step(1);
    ASSERT_TRUE(w.ok()) << w.error().message;
    while (rx.ReceiveFrame(&f, &info)) {
      frames.push_back(DigestOf(f));
      EXPECT_EQ(info.capture_us, 0u);
    }
  }
  EXPECT_TRUE(rx.ended());
  const auto r = CheckFrames("static", frames, MakeReference(publisher.header(), units_));
  EXPECT_EQ(r.first, 0u);
  EXPECT_EQ(r.exact, 600u);
}

TEST(DashMpdReader, ReadsAnotherPackagersShape) {
  // SegmentTemplate on the AdaptationSet, $RepresentationID$ and a zero-padded $Number$, an
  // S without @t continuing the previous one, single quotes, a static MPD
  const std::string xml =
      "<?xml version='1.0'?>\n<MPD xmlns='urn:mpeg:dash:schema:mpd:2011' type='static' mediaPresentationDuration='PT1M0.5S'>"
      "<Period><AdaptationSet mimeType='application/mp4'>"
      "<SegmentTemplate timescale='1000' initialization='$RepresentationID$/init.mp4' media='$RepresentationID$/s$Number%05d$.m4s' startNumber='7'>"
      "<SegmentTimeline><S t='500' d='2000' r='2'/><S d='1500'/></SegmentTimeline></SegmentTemplate>"
      "<Representation id='anim' codecs='mp4s.05.07' bandwidth='1000'/></AdaptationSet></Period></MPD>";
  auto m = ParseDashMpd(xml);
  ASSERT_TRUE(m.ok()) << m.error().message;
  EXPECT_FALSE(m->dynamic);
  EXPECT_TRUE(m->ended());
  EXPECT_DOUBLE_EQ(m->media_presentation_duration_s, 60.5);
  EXPECT_EQ(m->initialization, "anim/init.mp4");
  EXPECT_EQ(m->MediaName(8), "anim/s00008.m4s");
  ASSERT_EQ(m->segments.size(), 4u);
  EXPECT_EQ(m->segments[0].number, 7u);
  EXPECT_EQ(m->segments[0].start, 500u);
  EXPECT_EQ(m->segments[2].start, 4500u);
  EXPECT_EQ(m->segments[3].number, 10u);
  EXPECT_EQ(m->segments[3].start, 6500u);
  EXPECT_EQ(m->segments[3].duration, 1500u);
}

TEST(DashMpdReader, RefusesWhatItCannotFollow) {
  EXPECT_FALSE(ParseDashMpd("<html></html>").ok());
  auto e = ParseDashMpd("<MPD type='dynamic'><Period><AdaptationSet><Representation id='a'><SegmentTemplate media='x.m4s' initialization='i'/>");
  ASSERT_FALSE(e.ok());
  EXPECT_NE(e.error().message.find("availabilityStartTime"), std::string::npos);
  e = ParseDashMpd("<MPD><Period><AdaptationSet><Representation id='a'><SegmentTemplate media='x.m4s' initialization='i'>"
                   "<SegmentTimeline/></SegmentTemplate>");
  ASSERT_FALSE(e.ok());
  EXPECT_NE(e.error().message.find("$Number$"), std::string::npos) << e.error().message;
  e = ParseDashMpd("<MPD><Period><AdaptationSet><Representation id='a'><SegmentTemplate media='$Number$' initialization='i'>"
                   "<SegmentTimeline><S t='x' d='1'/></SegmentTimeline></SegmentTemplate>");
  ASSERT_FALSE(e.ok());
  EXPECT_NE(e.error().message.find("S@t"), std::string::npos) << e.error().message;
}

TEST(DashMpdReader, IsoTimesAndDurations) {
  EXPECT_EQ(*ParseIsoDateTime("1970-01-01T00:00:01Z"), 1000000u);
  EXPECT_EQ(*ParseIsoDateTime("2000-03-01T00:00:00Z"), 951868800000000ull);  // date -u -d 2000-03-01 +%s
  EXPECT_EQ(*ParseIsoDateTime("2026-12-22T02:40:00.250Z"), 1797907200250000ull);  // date -u -d 2026-12-22T02:40:00 +%s
  EXPECT_EQ(FormatIsoDateTime(951868800123456ull), "2000-03-01T00:00:00.123Z");
  EXPECT_FALSE(ParseIsoDateTime("2026-12-22 02:40").ok());
  EXPECT_FALSE(ParseIsoDateTime("2026-12-22T02:40:00+01:00").ok());
  EXPECT_DOUBLE_EQ(*ParseIsoDuration("PT1H2M3.5S"), 3723.5);
  EXPECT_DOUBLE_EQ(*ParseIsoDuration("P1DT2S"), 86402.0);
  EXPECT_FALSE(ParseIsoDuration("1.5").ok());
  EXPECT_FALSE(ParseIsoDuration("PT5X").ok());
}
