// The MP4 / DASH paths of the tools, and mp4box.js (GPAC's JavaScript MP4 parser, npm
// `mp4box`, tests/js/check_mp4.js) reading every kind of MP4 file they write:
// * bap_encode BVH -> .mp4 -> bba_decode gives exactly the frames of BVH -> .bba -> bba_decode
//   (progressive moov first / last, fragmented, DCT, key-frame gaps);
// * bba_package -> init + segments: decoding from segment 1 and from a later segment;
// * mp4box.js: handler, sample entry, sample count, sync samples, durations, esds fields and
//   the DSI bytes equal what the .bba of the same encode holds; mp4box's own segmentation of
//   our .mp4 is read back by our demuxer.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "bonestream/codec/bba_container.hpp"
#include "bonestream/codec/file_io.hpp"
#include "bonestream/codec/mp4_demuxer.hpp"
#include "bonestream/codec/mp4_track.hpp"
#include "tool_test_support.hpp"

namespace {

namespace fs = std::filesystem;
using namespace bonestream;
using Mp4Tools = tool_test::ScratchTest;
using tool_test::RunTool;
using tool_test::RunToolCaptured;

const std::string kBvh = BONESTREAM_SOURCE_DIR "/data/cmu_01_01.bvh";
const std::string kJs = BONESTREAM_SOURCE_DIR "/tests/js";

std::string Slurp(const std::string& path) {
  auto r = ReadFileText(path);
  EXPECT_TRUE(r.ok()) << path;
  return r.ok() ? *r : std::string();
}

codec::BbaFile ReadBba(const std::string& path) {
  auto f = codec::ReadBbaFile(path);
  EXPECT_TRUE(f.ok()) << f.error().ToString();
  return f.ok() ? *f : codec::BbaFile{};
}

codec::BbaFile ReadMp4(const std::string& path) {
  auto bytes = ReadFileBytes(path);
  EXPECT_TRUE(bytes.ok());
  auto f = codec::ReadBbaFromMp4(bytes->data(), bytes->size(), path);
  EXPECT_TRUE(f.ok()) << f.error().ToString();
  return f.ok() ? *f : codec::BbaFile{};
}

void ExpectSameUnits(const codec::BbaFile& a, const codec::BbaFile& b) {
  EXPECT_EQ(codec::SerializeBbaHeader(a.header), codec::SerializeBbaHeader(b.header));
  EXPECT_EQ(a.model.bytes, b.model.bytes);
  ASSERT_EQ(a.units.size(), b.units.size());
  for (size_t i = 0; i < a.units.size(); ++i) {
    EXPECT_EQ(a.units[i].frame_number, b.units[i].frame_number);
    EXPECT_EQ(a.units[i].intra, b.units[i].intra);
    EXPECT_EQ(a.units[i].bytes, b.units[i].bytes);
  }
}

void Concat(const std::vector<std::string>& parts, const std::string& out) {
  std::ofstream o(out, std::ios::binary);
  for (const auto& p : parts) o << Slurp(p);
}

// mp4box.js (GPAC's JS parser, tests/js/check_mp4.js info) on `files`: one JSON document a file,
// in order (its log lines are skipped). A failure to run it is a test failure (empty result).
std::vector<nlohmann::json> Mp4BoxInfo(const std::vector<std::string>& files) {
  std::string args;
  for (const auto& f : files) args += " " + f;
  const auto run = tool_test::RunShellCaptured("node " + kJs + "/check_mp4.js info" + args + " 2>/dev/null");
  if (run.code != 0) {
    ADD_FAILURE() << "check_mp4.js exited " << run.code << ": " << run.out;
    return {};
  }
  std::vector<nlohmann::json> docs;
  std::istringstream lines(run.out);
  std::string line;
  while (std::getline(lines, line)) {
    if (!line.empty() && line[0] == '{') docs.push_back(nlohmann::json::parse(line));  // not a log line
  }
  EXPECT_EQ(docs.size(), files.size());
  return docs;
}

struct Variant {
  std::string name, options;
};
const std::vector<Variant>& Variants() {
  static const std::vector<Variant> v = {
      {"pred", ""},
      {"gaps", " --keyframe-tolerance 0.02"},
      {"dct", " --mode dct --q 12"},
  };
  return v;
}

}  // namespace

TEST_F(Mp4Tools, Mp4DecodesToTheFramesOfTheBba) {
  for (const auto& v : Variants()) {
    const std::string bba = Path(v.name + ".bba");
    ASSERT_EQ(RunTool("bap_encode " + kBvh + " -o " + bba + v.options), 0) << v.name;
    ASSERT_EQ(RunTool("bba_decode " + bba + " -o " + Path(v.name + "_bba.bvh")), 0);
    const std::string ref = Slurp(Path(v.name + "_bba.bvh"));
    ASSERT_FALSE(ref.empty());
    for (const std::string layout : {"", " --no-faststart", " --fragment 1", " --fragment 0.1"}) {
      const std::string mp4 = Path(v.name + std::to_string(layout.size()) + ".mp4");
      const auto enc = RunToolCaptured("bap_encode " + kBvh + " -o " + mp4 + v.options + layout);
      ASSERT_EQ(enc.code, 0) << enc.out;
      ExpectSameUnits(ReadBba(bba), ReadMp4(mp4));
      const std::string out = Path(v.name + "_mp4.bvh");
      const auto dec = RunToolCaptured("bba_decode " + mp4 + " -o " + out);
      ASSERT_EQ(dec.code, 0) << dec.out;
      EXPECT_EQ(Slurp(out), ref) << v.name << layout;
    }
  }
  // seek in an MP4: from the intra unit at or before the frame (intra every 120 frames: 120),
  // the frames of the whole decode from there on
  ASSERT_EQ(RunTool("bap_encode " + kBvh + " -o " + Path("s.mp4")), 0);
  ASSERT_EQ(RunTool("bba_decode " + Path("pred.bba") + " -o " + Path("a.json")), 0);
  ASSERT_EQ(RunTool("bba_decode " + Path("s.mp4") + " -o " + Path("b.json") + " --from-frame 200"), 0);
  const auto a = nlohmann::json::parse(Slurp(Path("a.json"))), b = nlohmann::json::parse(Slurp(Path("b.json")));
  ASSERT_EQ(b["frames"].size() + 120, a["frames"].size());
  for (size_t f = 0; f < b["frames"].size(); ++f) ASSERT_EQ(b["frames"][f], a["frames"][f + 120]) << f;
}

TEST_F(Mp4Tools, InfoPoseAndErrors) {
  ASSERT_EQ(RunTool("bap_encode " + kBvh + " -o " + Path("w.mp4")), 0);
  ASSERT_EQ(RunTool("bap_encode " + kBvh + " -o " + Path("w.bba")), 0);
  const auto info = RunToolCaptured("bba_info " + Path("w.mp4") + " --json");
  ASSERT_EQ(info.code, 0) << info.out;
  const auto j = nlohmann::json::parse(info.out);
  const auto jb = nlohmann::json::parse(RunToolCaptured("bba_info " + Path("w.bba") + " --json").out);
  EXPECT_EQ(j["container"], "mp4");
  EXPECT_EQ(j["bytes"], fs::file_size(Path("w.mp4")));
  EXPECT_EQ(j["summary"], jb["summary"]);
  EXPECT_EQ(j["units"], jb["units"]);
  // options of the MP4 writer only with an .mp4 output
  EXPECT_EQ(RunTool("bap_encode " + kBvh + " -o " + Path("x.bba") + " --fragment 2"), 2);
  EXPECT_EQ(RunTool("bap_encode " + kBvh + " -o " + Path("x.mp4") + " --fragment 2 --no-faststart"), 2);
  // damaged input: a clear error naming the file, no output
  std::string bytes = Slurp(Path("w.mp4"));
  bytes.resize(bytes.size() / 2);
  std::ofstream(Path("cut.mp4"), std::ios::binary) << bytes;
  const auto cut = RunToolCaptured("bba_decode " + Path("cut.mp4") + " -o " + Path("cut.bvh"));
  EXPECT_NE(cut.code, 0);
  EXPECT_NE(cut.out.find("cut.mp4: byte "), std::string::npos) << cut.out;
  EXPECT_NE(cut.out.find("the input ends"), std::string::npos) << cut.out;
  EXPECT_FALSE(fs::exists(Path("cut.bvh")));
  std::ofstream(Path("fake.mp4"), std::ios::binary) << Slurp(Path("w.bba"));
  const auto fake = RunToolCaptured("bba_info " + Path("fake.mp4"));
  EXPECT_NE(fake.code, 0);
  EXPECT_NE(fake.out.find("not an MP4 file"), std::string::npos) << fake.out;
}

TEST_F(Mp4Tools, DashPackageDecodesFromAnySegment) {
  ASSERT_EQ(RunTool("bap_encode " + kBvh + " -o " + Path("w.bba") + " --intra-period 60"), 0);
  ASSERT_EQ(RunTool("bba_decode " + Path("w.bba") + " -o " + Path("full.json")), 0);
  const auto pkg = RunToolCaptured("bba_package " + Path("w.bba") + " -o " + Path("dash") + " --segment 1");
  ASSERT_EQ(pkg.code, 0) << pkg.out;
  const std::string mpd = Slurp(Path("dash/stream.mpd"));
  EXPECT_NE(mpd.find("type=\"static\""), std::string::npos);
  EXPECT_NE(mpd.find("codecs=\"mp4s.05.07\""), std::string::npos);
  EXPECT_NE(mpd.find("mimeType=\"application/mp4\""), std::string::npos);
  // every segment the timeline lists exists, starts where the timeline says and at an intra unit
  std::regex s_re("<S t=\"(\\d+)\" d=\"(\\d+)\"( r=\"(\\d+)\")?/>");
  std::vector<uint64_t> starts;
  for (auto it = std::sregex_iterator(mpd.begin(), mpd.end(), s_re); it != std::sregex_iterator(); ++it) {
    uint64_t t = std::stoull((*it)[1]);
    const uint64_t d = std::stoull((*it)[2]);
    const int r = (*it)[4].matched ? std::stoi((*it)[4]) : 0;
    for (int k = 0; k <= r; ++k, t += d) starts.push_back(t);
  }
  ASSERT_GE(starts.size(), 3u);
  ASSERT_FALSE(fs::exists(Path("dash/seg-" + std::to_string(starts.size() + 1) + ".m4s")));
  const codec::BbaFile bba = ReadBba(Path("w.bba"));
  // the clip's BVH frame time (0.0083333 s) is no small ratio: timescale 120000, 1000 a frame
  const auto timing = codec::Mp4TimingFor(bba.header.frame_rate);
  ASSERT_TRUE(timing.ok());
  EXPECT_EQ(timing->frame_duration, 1000u);
  EXPECT_NE(mpd.find("timescale=\"" + std::to_string(timing->timescale) + "\""), std::string::npos);
  const uint64_t frame_ticks = timing->frame_duration;
  const auto full = nlohmann::json::parse(Slurp(Path("full.json")));
  for (size_t k : {size_t{0}, size_t{2}}) {
    std::vector<std::string> parts = {Path("dash/init.mp4")};
    for (size_t n = k + 1; n <= starts.size(); ++n) parts.push_back(Path("dash/seg-" + std::to_string(n) + ".m4s"));
    Concat(parts, Path("joined.mp4"));
    const codec::BbaFile got = ReadMp4(Path("joined.mp4"));
    ASSERT_FALSE(got.units.empty());
    EXPECT_TRUE(got.units.front().intra);
    EXPECT_EQ(uint64_t{got.units.front().frame_number} * frame_ticks, starts[k]);
    const auto dec = RunToolCaptured("bba_decode " + Path("joined.mp4") + " -o " + Path("part.json"));
    ASSERT_EQ(dec.code, 0) << dec.out;
    const auto part = nlohmann::json::parse(Slurp(Path("part.json")));
    const size_t first = starts[k] / frame_ticks;
    ASSERT_EQ(part["frames"].size() + first, full["frames"].size());
    for (size_t f = 0; f < part["frames"].size(); ++f) ASSERT_EQ(part["frames"][f], full["frames"][f + first]) << "frame " << f;
  }
  // the packager takes an .mp4 too, with the same result
  ASSERT_EQ(RunTool("bap_encode " + kBvh + " -o " + Path("w.mp4") + " --intra-period 60"), 0);
  ASSERT_EQ(RunTool("bba_package " + Path("w.mp4") + " -o " + Path("dash2") + " --segment 1"), 0);
  EXPECT_EQ(Slurp(Path("dash2/stream.mpd")), mpd);
  EXPECT_EQ(Slurp(Path("dash2/seg-2.m4s")), Slurp(Path("dash/seg-2.m4s")));
}

TEST_F(Mp4Tools, Mp4BoxJsReadsEveryFileTheToolsWrite) {
  if (std::system("command -v node >/dev/null 2>&1") != 0) {
    GTEST_SKIP() << "node is not installed: mp4box.js cannot run (scripts/install-deps.sh installs npm and node)";
  }
  ASSERT_TRUE(fs::exists(kJs + "/node_modules/mp4box")) << "node is installed but mp4box is not: run scripts/install-deps.sh (npm ci in tests/js)";
  struct File {
    std::string mp4, bba;
  };
  std::vector<File> files;
  for (const auto& v : Variants()) {
    const std::string bba = Path(v.name + ".bba");
    ASSERT_EQ(RunTool("bap_encode " + kBvh + " -o " + bba + v.options), 0);
    for (const std::string layout : {"", " --no-faststart", " --fragment 1"}) {
      const std::string mp4 = Path(v.name + std::to_string(layout.size()) + ".mp4");
      ASSERT_EQ(RunTool("bap_encode " + kBvh + " -o " + mp4 + v.options + layout), 0);
      files.push_back({mp4, bba});
    }
    ASSERT_EQ(RunTool("bba_package " + bba + " -o " + Path(v.name + "_dash")), 0);
    std::vector<std::string> parts = {Path(v.name + "_dash/init.mp4")};
    for (int n = 1; fs::exists(Path(v.name + "_dash/seg-" + std::to_string(n) + ".m4s")); ++n)
      parts.push_back(Path(v.name + "_dash/seg-" + std::to_string(n) + ".m4s"));
    Concat(parts, Path(v.name + "_dash.mp4"));
    files.push_back({Path(v.name + "_dash.mp4"), bba});
  }
  std::vector<std::string> names;
  for (const auto& f : files) names.push_back(f.mp4);
  const std::vector<nlohmann::json> docs = Mp4BoxInfo(names);
  ASSERT_EQ(docs.size(), files.size());
  for (size_t k = 0; k < docs.size(); ++k) {
    SCOPED_TRACE(files[k].mp4);
    const auto& doc = docs[k];
    const codec::BbaFile bba = ReadBba(files[k].bba);
    ASSERT_EQ(doc["tracks"].size(), 1u);
    const auto& t = doc["tracks"][0];
    EXPECT_EQ(t["handler"], "sdsm");
    EXPECT_EQ(t["sample_entry"], "mp4s");
    EXPECT_EQ(t["stream_type"], 3);
    EXPECT_EQ(t["object_type"], 5);
    // the DSI: the AFX object code, then the header bytes the .bba carries
    std::string dsi = "07";
    for (uint8_t b : codec::SerializeBbaHeader(bba.header)) {
      char hex[3];
      std::snprintf(hex, sizeof hex, "%02x", b);
      dsi += hex;
    }
    EXPECT_EQ(t["dsi"], dsi);
    ASSERT_EQ(t["samples"], bba.units.size());
    std::vector<size_t> sync;
    for (size_t i = 0; i < bba.units.size(); ++i) {
      if (bba.units[i].intra) sync.push_back(i);
    }
    EXPECT_EQ(t["sync"].get<std::vector<size_t>>(), sync);
    // the clip's frame time 0.0083333 s: timescale = round(1000 x rate), 1000 ticks a frame (SPEC)
    const uint32_t ts = t["timescale"];
    EXPECT_EQ(ts, static_cast<uint32_t>(std::lround(1000 * bba.header.frame_rate)));
    for (size_t i = 0; i < bba.units.size(); ++i) {
      EXPECT_EQ(t["dts"][i], uint64_t{bba.units[i].frame_number} * 1000) << i;
      EXPECT_EQ(t["sizes"][i], bba.units[i].bytes.size()) << i;
      if (i + 1 < bba.units.size()) {
        EXPECT_EQ(t["durations"][i], (bba.units[i + 1].frame_number - bba.units[i].frame_number) * 1000) << i;
      }
    }
    if (!t["fragmented"].get<bool>()) {
      EXPECT_EQ(t["meta_handler"], "bsmo");
      ASSERT_TRUE(t.contains("meta_items"));
      EXPECT_EQ(t["meta_items"][0]["content_type"], "application/x-bonestream-skeleton");
    }
  }
  // mp4box.js segments our progressive file (its segmentation API, 40 samples a segment, cut
  // at sync samples); our demuxer reads its init segment + media segments
  const auto seg = tool_test::RunShellCaptured("node " + kJs + "/check_mp4.js segment " + files[0].mp4 + " " + Path("by_mp4box.mp4") + " 40 2>/dev/null");
  ASSERT_EQ(seg.code, 0) << seg.out;
  EXPECT_GT(nlohmann::json::parse(seg.out.substr(seg.out.rfind("{\"segments\""))).at("segments").get<int>(), 1);
  auto bytes = ReadFileBytes(Path("by_mp4box.mp4"));
  ASSERT_TRUE(bytes.ok());
  auto back = codec::ReadBbaFromMp4(bytes->data(), bytes->size(), "by_mp4box.mp4");
  ASSERT_TRUE(back.ok()) << back.error().ToString();
  const codec::BbaFile orig = ReadBba(files[0].bba);
  ASSERT_EQ(back->units.size(), orig.units.size());
  for (size_t i = 0; i < orig.units.size(); ++i) {
    EXPECT_EQ(back->units[i].frame_number, orig.units[i].frame_number);
    EXPECT_EQ(back->units[i].intra, orig.units[i].intra);
    EXPECT_EQ(back->units[i].bytes, orig.units[i].bytes);
  }
  const auto dec = RunToolCaptured("bba_decode " + Path("by_mp4box.mp4") + " -o " + Path("by_mp4box.bvh"));
  ASSERT_EQ(dec.code, 0) << dec.out;
  ASSERT_EQ(RunTool("bba_decode " + files[0].bba + " -o " + Path("ref.bvh")), 0);
  EXPECT_EQ(Slurp(Path("by_mp4box.bvh")), Slurp(Path("ref.bvh")));
}

// FBA tracks (SPEC-FBA §10): bap_encode .bap -> .mp4 (progressive, moov last, fragmented),
// .fba -> .mp4, bba_package .fba; mp4box.js reads each: handler vide, entry mp4v, streamType 4,
// OTI 0x20, the DSI, one sample per plane of the .fba (bba_info --json), sync = intra planes,
// durations from the frame numbers; bba_decode of every file = bba_decode of the .fba.
TEST_F(Mp4Tools, FbaTracksReadByMp4BoxJsAndDecoded) {
  const std::string bap = BONESTREAM_SOURCE_DIR "/data/cmu_01_01_walk.bap";
  ASSERT_EQ(RunTool("bap_encode " + bap + " -o " + Path("w.fba") + " --intra-period 25"), 0);
  ASSERT_EQ(RunTool("bba_decode " + Path("w.fba") + " -o " + Path("ref.json")), 0);
  const std::string ref = Slurp(Path("ref.json"));
  const auto info = RunToolCaptured("bba_info " + Path("w.fba") + " --json");
  ASSERT_EQ(info.code, 0) << info.out;
  const auto planes = nlohmann::json::parse(info.out.substr(info.out.find('{')))["planes"];
  ASSERT_GT(planes.size(), 100u);
  std::vector<std::string> files;
  for (const std::string layout : {"", " --no-faststart", " --fragment 1"}) {
    files.push_back(Path("w" + std::to_string(files.size()) + ".mp4"));
    ASSERT_EQ(RunTool("bap_encode " + bap + " -o " + files.back() + " --intra-period 25" + layout), 0);
  }
  files.push_back(Path("remux.mp4"));
  ASSERT_EQ(RunTool("bap_encode " + Path("w.fba") + " -o " + files.back()), 0);
  ASSERT_EQ(RunTool("bba_package " + Path("w.fba") + " -o " + Path("dash") + " --segment 1"), 0);
  EXPECT_NE(Slurp(Path("dash/stream.mpd")).find("codecs=\"mp4v.20\""), std::string::npos);
  std::vector<std::string> parts = {Path("dash/init.mp4")};
  for (int n = 1; fs::exists(Path("dash/seg-" + std::to_string(n) + ".m4s")); ++n) parts.push_back(Path("dash/seg-" + std::to_string(n) + ".m4s"));
  ASSERT_GT(parts.size(), 3u);  // an intra plane every 25 frames, segments of >= 1 s
  Concat(parts, Path("dash.mp4"));
  files.push_back(Path("dash.mp4"));
  // a join at a later segment: the frames of the full decode from that segment's first (intra) plane on
  Concat({parts[0], parts[3]}, Path("late.mp4"));
  {
    const auto dec = RunToolCaptured("bba_decode " + Path("late.mp4") + " -o " + Path("late.json"));
    ASSERT_EQ(dec.code, 0) << dec.out;
    const auto late = nlohmann::json::parse(Slurp(Path("late.json")))["frames"];
    const auto full = nlohmann::json::parse(ref)["frames"];
    ASSERT_FALSE(late.empty());
    const int first = late[0]["frame"];
    EXPECT_GT(first, 0);
    for (size_t i = 0; i < late.size(); ++i) ASSERT_EQ(late[i], full[static_cast<size_t>(first) + i]) << i;
  }
  for (const auto& f : files) {
    SCOPED_TRACE(f);
    const auto dec = RunToolCaptured("bba_decode " + f + " -o " + Path("got.json"));
    ASSERT_EQ(dec.code, 0) << dec.out;
    EXPECT_EQ(Slurp(Path("got.json")), ref);
    const auto i = RunToolCaptured("bba_info " + f + " --json");
    ASSERT_EQ(i.code, 0) << i.out;
    EXPECT_EQ(nlohmann::json::parse(i.out.substr(i.out.find('{')))["container"], "mp4");
  }
  if (std::system("command -v node >/dev/null 2>&1") != 0) {
    GTEST_SKIP() << "node is not installed: mp4box.js cannot run (scripts/install-deps.sh installs npm and node)";
  }
  ASSERT_TRUE(fs::exists(kJs + "/node_modules/mp4box")) << "node is installed but mp4box is not: run scripts/install-deps.sh (npm ci in tests/js)";
  const std::vector<nlohmann::json> docs = Mp4BoxInfo(files);
  ASSERT_EQ(docs.size(), files.size());
  for (size_t k = 0; k < docs.size(); ++k) {
    SCOPED_TRACE(files[k]);
    const auto& doc = docs[k];
    ASSERT_EQ(doc["tracks"].size(), 1u);
    const auto& t = doc["tracks"][0];
    EXPECT_EQ(t["handler"], "vide");
    EXPECT_EQ(t["sample_entry"], "mp4v");
    EXPECT_EQ(t["stream_type"], 4);
    EXPECT_EQ(t["object_type"], 0x20);
    EXPECT_EQ(t["dsi"], "000001ba7f");  // fba_object start code + next_start_code() stuffing
    EXPECT_EQ(t["timescale"], 30);       // the clip's 30 fps: one tick a frame
    ASSERT_EQ(t["samples"], planes.size());
    std::vector<size_t> sync;
    for (size_t p = 0; p < planes.size(); ++p) {
      if (planes[p]["intra"].get<bool>()) sync.push_back(p);
      EXPECT_EQ(t["dts"][p], planes[p]["frame"]) << p;
      if (p + 1 < planes.size()) {
        EXPECT_EQ(t["durations"][p], planes[p + 1]["frame"].get<int>() - planes[p]["frame"].get<int>()) << p;
      }
    }
    EXPECT_EQ(t["sync"].get<std::vector<size_t>>(), sync);
    EXPECT_EQ(t["durations"][planes.size() - 1], 1);
  }
}
