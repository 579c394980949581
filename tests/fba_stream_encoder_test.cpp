// The frame-by-frame FBA encoder (codec::FbaStreamEncoder, issue 9 item 7) and bap_encode's
// .bap paths on it: frames pushed one at a time come out run by run (the encoder holds at
// most one intra period of frames), the stream decodes to the reconstruction it reports,
// its error figures equal tools::CompareBaps on that reconstruction; every real VREng .bap
// file round-trips; standard input ("-") gives the bytes and stats of the file, for .fba
// and .bba output; the dropped VREng frames (mask lines of 184/188 flags) are warned about
// the same way; the streaming .bap -> .bba equals the whole-clip one.
#include <gtest/gtest.h>

#include <algorithm>
#include <random>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "bonestream/codec/bap_text.hpp"
#include "bonestream/codec/fba_stream.hpp"
#include "bonestream/codec/fba_stream_encoder.hpp"
#include "fba_jobs.hpp"
#include "real_bap_files.hpp"
#include "tool_test_support.hpp"

using namespace bonestream;
using namespace tool_test;

namespace {

const std::string kWalk = BONESTREAM_SOURCE_DIR "/data/cmu_01_01_walk.bap";

std::vector<codec::BapFrame> ReadFrames(const std::string& path) {
  auto t = codec::ReadBapFile(path, {}, nullptr);
  EXPECT_TRUE(t.ok()) << path;
  return t.ok() ? t->frames : std::vector<codec::BapFrame>{};
}

// walk.bap's 120 frames played `times` times, renumbered (a longer clip, as the bench makes).
std::vector<codec::BapFrame> Repeated(int times) {
  const std::vector<codec::BapFrame> walk = ReadFrames(kWalk);
  std::vector<codec::BapFrame> out;
  for (int r = 0; r < times; ++r) {
    for (codec::BapFrame f : walk) {
      f.number = static_cast<int>(out.size());
      out.push_back(f);
    }
  }
  return out;
}

struct Pushed {
  std::vector<uint8_t> bytes;
  std::vector<codec::BapFrame> recon;
  size_t max_held = 0;
  size_t bytes_before_finish = 0;
  codec::FbaEncodeStats stats;
  codec::FbaEncodeError error;
};

Pushed Push(const codec::FbaEncodeOptions& o, const std::vector<codec::BapFrame>& frames, double fps) {
  Pushed p;
  codec::FbaStreamEncoder enc(o);
  std::array<uint8_t, codec::kNumBaps> all{};
  for (const auto& f : frames) {
    for (size_t k = 0; k < all.size(); ++k) all[k] = static_cast<uint8_t>(all[k] | f.mask[k]);
  }
  EXPECT_TRUE(enc.Start(fps, &all).ok());
  for (const auto& f : frames) {
    const Status st = enc.PushFrame(f, &p.bytes, &p.recon);
    EXPECT_TRUE(st.ok()) << st.error().message;
    p.max_held = std::max(p.max_held, enc.held_frames());
  }
  p.bytes_before_finish = p.bytes.size();
  const Status st = enc.Finish(&p.bytes, &p.recon);
  EXPECT_TRUE(st.ok()) << st.error().message;
  p.stats = enc.stats();
  p.error = enc.error();
  return p;
}

void ExpectDecodesToRecon(const Pushed& p) {
  auto d = codec::FbaDecoder().Decode(p.bytes);
  ASSERT_TRUE(d.ok()) << d.error().message;
  ASSERT_EQ(d->frames.size(), p.recon.size());
  for (size_t i = 0; i < p.recon.size(); ++i) ASSERT_EQ(d->frames[i], p.recon[i]) << "frame " << i;
  EXPECT_EQ(static_cast<int>(d->plane_info.size()), p.stats.planes);
  EXPECT_EQ(d->intra_frames, p.stats.intra_frames);
}

TEST(FbaStreamEncoder, HoldsOneIntraPeriodAndStreamsAsItGoes) {
  const std::vector<codec::BapFrame> frames = Repeated(10);  // 1200 frames
  for (const bool dct : {false, true}) {
    SCOPED_TRACE(dct ? "dct" : "predictive");
    codec::FbaEncodeOptions o;
    o.quant = 2;
    o.intra_period = 30;
    o.dct = dct;
    const Pushed p = Push(o, frames, 30);
    // one intra period (predictive), one DCT segment of at most 16 frames
    EXPECT_LE(p.max_held, dct ? 16u : 30u);
    EXPECT_GE(p.max_held, dct ? 16u : 30u);
    // everything but the last intra period (of 40) and 1 kbit was written before Finish
    EXPECT_LT(p.bytes.size() - p.bytes_before_finish, p.bytes.size() / 40 + 200);
    ExpectDecodesToRecon(p);
    EXPECT_EQ(p.stats.intra_frames, 40);  // 1200 / 30
    // the whole-clip API is the same encoder
    auto whole = codec::FbaEncoder(o).Encode(codec::BapSequence{30, frames});
    ASSERT_TRUE(whole.ok());
    EXPECT_EQ(whole->bytes, p.bytes);
    // the error figures, against a second implementation
    const tools::BapError e = tools::CompareBaps(frames, p.recon);
    EXPECT_EQ(p.error.max_err, e.max_err);
    EXPECT_EQ(static_cast<long>(p.error.values), e.values);
    EXPECT_DOUBLE_EQ(p.error.sum_err / static_cast<double>(p.error.values), e.mean_err);
  }
}

TEST(FbaStreamEncoder, WithoutAnIntraPeriodARunLastsUntilTheMaskChanges) {
  const std::vector<codec::BapFrame> frames = Repeated(3);
  const Pushed p = Push({}, frames, 30);
  EXPECT_EQ(p.max_held, frames.size());  // one run: nothing can be coded before its end
  EXPECT_EQ(p.bytes_before_finish, 4u);  // the object start code only
  ExpectDecodesToRecon(p);
}

TEST(FbaStreamEncoder, EveryRealBapFileRoundTrips) {
  std::vector<std::string> files = RealBapFiles();
  files.push_back(kWalk);
  int coded = 0;
  for (const std::string& path : files) {
    SCOPED_TRACE(path);
    auto t = codec::ReadBapFile(path, {}, nullptr);
    ASSERT_TRUE(t.ok()) << t.error().message;
    if (t->frames.empty()) continue;
    codec::FbaEncodeOptions a, b, c;
    b.union_mask = true;
    c.dct = true;
    c.quant = 4;
    for (const auto* o : {&a, &b, &c}) {
      const Pushed p = Push(*o, t->frames, t->header.fps);
      ExpectDecodesToRecon(p);
      // real data never needs the rewind guard or a plane start code (so the bytes are those
      // of the whole-clip encoder of before, which applied them clip-wide)
      EXPECT_EQ(p.stats.intra_rewind_guard, 0);
      EXPECT_EQ(p.stats.plane_start_codes, 0);
      EXPECT_EQ(p.error.max_err, tools::CompareBaps(t->frames, p.recon).max_err);
      ++coded;
    }
  }
  EXPECT_GE(coded, 3 * 30);
}

// The 14-bit rewind guard, run by run (SPEC-FBA §5.5): a clip whose P plane's segment ends in
// a zero run that the look-ahead would continue to 22 inside the next P plane (found by a
// deterministic search: trial 82590 of this generator). The run is cut there: that frame is
// coded intra, no hazard is left, and the stream decodes to the reconstruction.
TEST(FbaStreamEncoder, RewindGuardCutsTheRun) {
  std::mt19937 rng(7);
  for (int t = 0; t <= 82590; ++t) {
    codec::BapSequence s;
    s.fps = 10;
    const int nb = 1 + static_cast<int>(rng() % 3);
    const int b[3] = {1 + static_cast<int>(rng() % 186), 1 + static_cast<int>(rng() % 186), 1 + static_cast<int>(rng() % 186)};
    int v[3] = {0, 0, 0};
    const int nf = 4 + static_cast<int>(rng() % 30);
    for (int f = 0; f < nf; ++f) {
      codec::BapFrame fr;
      fr.number = f;
      for (int i = 0; i < nb; ++i) {
        fr.set(b[i], v[i]);
        v[i] += (rng() % 2 ? 1 : -1) * static_cast<int>(rng() % 3000);
        v[i] = std::clamp(v[i], -300000, 300000);
      }
      s.frames.push_back(fr);
    }
    codec::FbaEncodeOptions o;
    o.quant = static_cast<int>(rng() % 4) + 1;
    if (t < 82590) continue;
    const Pushed p = Push(o, s.frames, s.fps);
    EXPECT_EQ(p.stats.intra_rewind_guard, 1);
    EXPECT_EQ(p.stats.intra_frames, 2);  // the first frame and the one the guard forced
    EXPECT_EQ(p.stats.rewind_hazards_left, 0);
    ExpectDecodesToRecon(p);
    EXPECT_EQ(p.error.max_err, tools::CompareBaps(s.frames, p.recon).max_err);
  }
}

TEST(FbaStreamEncoder, RejectsFramesOutOfOrderAndFinishWithoutFrames) {
  codec::FbaStreamEncoder enc;
  ASSERT_TRUE(enc.Start(30).ok());
  std::vector<uint8_t> bytes;
  EXPECT_FALSE(enc.Finish(&bytes).ok());
  codec::FbaStreamEncoder enc2;
  ASSERT_TRUE(enc2.Start(30).ok());
  codec::BapFrame f;
  f.number = 5;
  f.set(1, 100);
  ASSERT_TRUE(enc2.PushFrame(f, &bytes).ok());
  const Status st = enc2.PushFrame(f, &bytes);
  ASSERT_FALSE(st.ok());
  EXPECT_NE(st.error().message.find("frame numbers must increase: frame 5 follows frame 5"), std::string::npos);
}

class BapStreamTools : public ScratchTest {};

TEST_F(BapStreamTools, StandardInputGivesTheFilesFbaAndStats) {
  // t5_tilt.bap has mask lines of 188 and 184 flags (frames 0 and 1): dropped with a warning
  for (const std::string& in : {kWalk, kBapDir + "/t5_tilt.bap"}) {
    for (const std::string& opts : {std::string(""), std::string(" --mode dct --q 4"), std::string(" --q 2 --intra-period 7")}) {
      SCOPED_TRACE(in + opts);
      const auto file = RunToolCaptured("bap_encode " + in + " -o " + Path("a.fba") + " --stats " + Path("a.json") + opts + " -y");
      const auto pipe = RunShellCaptured(Bin("bap_encode") + " - -o " + Path("b.fba") + " --stats " + Path("b.json") + opts +
                                         " -y < " + in);
      ASSERT_EQ(file.code, 0) << file.out;
      ASSERT_EQ(pipe.code, 0) << pipe.out;
      EXPECT_EQ(FileText(Path("a.fba")), FileText(Path("b.fba")));
      EXPECT_EQ(FileText(Path("a.json")), FileText(Path("b.json")));
      if (in != kWalk) {
        EXPECT_NE(file.out.find("t5_tilt.bap:2: frame 0: mask line has 188 flags, expected 186"), std::string::npos) << file.out;
        EXPECT_NE(pipe.out.find("standard input:2: frame 0: mask line has 188 flags, expected 186"), std::string::npos) << pipe.out;
        EXPECT_NE(pipe.out.find("standard input:4: frame 1: mask line has 184 flags"), std::string::npos) << pipe.out;
      }
    }
  }
  // to standard output as well
  ASSERT_EQ(Shell(Bin("bap_encode") + " - -o - --format fba < " + kWalk + " > " + Path("c.fba")), 0);
  ASSERT_EQ(RunTool("bap_encode " + kWalk + " -o " + Path("d.fba") + " -y"), 0);
  EXPECT_EQ(FileText(Path("c.fba")), FileText(Path("d.fba")));
}

TEST_F(BapStreamTools, UnionMaskNeedsAFile) {
  const auto r = RunShellCaptured(Bin("bap_encode") + " - -o " + Path("u.fba") + " --union-mask < " + kWalk);
  EXPECT_NE(r.code, 0);
  EXPECT_NE(r.out.find("--union-mask needs the mask of the whole clip"), std::string::npos) << r.out;
  EXPECT_FALSE(std::filesystem::exists(Path("u.fba")));
  ASSERT_EQ(RunTool("bap_encode " + kWalk + " -o " + Path("v.fba") + " --union-mask"), 0);
}

TEST_F(BapStreamTools, BapToBbaStreamedEqualsTheWholeClip) {
  // a file streams (bvh_stream_encode with the .bap frame source); standard input without
  // --latency and --recon take the whole-clip path: the same stream and stats
  for (const std::string& in : {kWalk, kBapDir + "/t5_tilt.bap"}) {
    for (const std::string& opts : {std::string(""), std::string(" --q 0"), std::string(" --mode dct --q 8 --intra-period 20")}) {
      SCOPED_TRACE(in + opts);
      ASSERT_EQ(RunTool("bap_encode " + in + " -o " + Path("a.bba") + " --stats " + Path("a.json") + opts), 0);
      ASSERT_EQ(Shell(Bin("bap_encode") + " - -o " + Path("b.bba") + " --stats " + Path("b.json") + opts + " < " + in), 0);
      ASSERT_EQ(RunTool("bap_encode " + in + " -o " + Path("c.bba") + " --recon " + Path("c.bap") + opts), 0);
      const std::string a = FileText(Path("a.bba"));
      EXPECT_GT(a.size(), 500u);
      EXPECT_EQ(a, FileText(Path("b.bba")));
      EXPECT_EQ(a, FileText(Path("c.bba")));
      EXPECT_EQ(FileText(Path("a.json")), FileText(Path("b.json")));
    }
  }
}

TEST_F(BapStreamTools, BapToBbaLiveFromAPipe) {
  // standard input, one pass: every component a BAP drives is animated (a file is read first
  // for the ones it sets); the same poses within the same error as the live encode of the file
  ASSERT_EQ(Shell("cat " + kWalk + " | " + Bin("bap_encode") + " - -o - --format bba --latency low --q 2 --stats " + Path("p.json") +
                  " | " + Bin("bba_decode") + " - -o " + Path("p.bvh")),
            0);
  ASSERT_EQ(RunTool("bap_encode " + kWalk + " -o " + Path("f.bba") + " --latency low --q 2 --stats " + Path("f.json")), 0);
  EXPECT_NE(FileText(Path("p.bvh")).find("Frames: 120"), std::string::npos);
  const auto p = nlohmann::json::parse(FileText(Path("p.json")));
  const auto f = nlohmann::json::parse(FileText(Path("f.json")));
  EXPECT_EQ(p["frames"], 120);
  EXPECT_DOUBLE_EQ(p["max_err"].get<double>(), f["max_err"].get<double>());
  EXPECT_DOUBLE_EQ(p["mean_err"].get<double>(), f["mean_err"].get<double>());
}

}  // namespace
