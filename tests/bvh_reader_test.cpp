// The frame-by-frame BVH reader and writer (bvh_reader.hpp, bvh_writer.hpp): on the real CMU
// files a FILE read in 64 KiB chunks (tokens cut at chunk boundaries) gives the same skeleton,
// frames, decimals and warnings as the text parsed in one piece; the writer row by row gives
// FormatBvh's bytes; a bad row is reported with its line number, as the whole-file reader
// reports it, after the frames before it were handed out.
#include <gtest/gtest.h>

#include <cstdio>
#include <string>
#include <vector>

#include "bonestream/codec/file_io.hpp"
#include "bonestream/scene/bvh.hpp"
#include "bonestream/scene/bvh_reader.hpp"
#include "bonestream/scene/bvh_writer.hpp"

using namespace bonestream;
using namespace bonestream::scene;

namespace {

const std::vector<std::string> kRealBvh = {BONESTREAM_SOURCE_DIR "/data/cmu_01_01.bvh", BONESTREAM_SHARED_DATA "/bvh/01_01.bvh"};

struct Streamed {
  Skeleton skeleton;
  Motion motion;
  int decimals = 0;
  std::vector<std::string> warnings;
};

Result<Streamed> ReadStreamed(std::FILE* in, const std::string& name) {
  BS_ASSIGN_OR_RETURN(BvhReader reader, BvhReader::Open(in, name));
  Streamed s;
  s.skeleton = reader.skeleton();
  s.motion.frame_time = reader.frame_time();
  Pose pose;
  for (;;) {
    BS_ASSIGN_OR_RETURN(const bool more, reader.Next(&pose));
    if (!more) break;
    s.motion.frames.push_back(pose);
  }
  EXPECT_EQ(reader.frames_read(), reader.declared_frames());
  s.decimals = reader.decimals();
  s.warnings = reader.warnings();
  return s;
}

TEST(BvhReader, FileInChunksEqualsTheWholeTextOnRealFiles) {
  for (const std::string& path : kRealBvh) {
    SCOPED_TRACE(path);
    auto text = ReadFileText(path);
    ASSERT_TRUE(text.ok()) << path;
    ASSERT_GT(text->size(), 65536u * 2);  // several chunk boundaries
    auto whole = ParseBvh(*text, path);
    ASSERT_TRUE(whole.ok()) << whole.error().message;
    std::FILE* in = std::fopen(path.c_str(), "rb");
    ASSERT_NE(in, nullptr);
    auto streamed = ReadStreamed(in, path);
    std::fclose(in);
    ASSERT_TRUE(streamed.ok()) << streamed.error().message;
    ASSERT_EQ(streamed->skeleton.bones.size(), whole->skeleton.bones.size());
    for (size_t j = 0; j < whole->skeleton.bones.size(); ++j) {
      const Bone& a = whole->skeleton.bones[j];
      const Bone& b = streamed->skeleton.bones[j];
      EXPECT_EQ(a.name, b.name);
      EXPECT_EQ(a.parent, b.parent);
      EXPECT_EQ(a.rotation_order, b.rotation_order);
      EXPECT_EQ(a.animated, b.animated);
      EXPECT_EQ(a.channels, b.channels);
      EXPECT_EQ(a.rest.translation, b.rest.translation);
    }
    EXPECT_EQ(streamed->motion.frame_time, whole->motion.frame_time);
    ASSERT_EQ(streamed->motion.frames.size(), whole->motion.frames.size());
    EXPECT_GT(whole->motion.frames.size(), 100u);
    for (size_t f = 0; f < whole->motion.frames.size(); ++f) {
      ASSERT_EQ(streamed->motion.frames[f], whole->motion.frames[f]) << "frame " << f;
    }
    EXPECT_EQ(streamed->decimals, whole->decimals);
    EXPECT_EQ(streamed->warnings, whole->warnings);
    // the last data row of the text, read by hand: the root's first channel (Xposition)
    const size_t last = text->find_last_not_of("\r\n");
    const size_t row = text->rfind('\n', last) + 1;
    EXPECT_DOUBLE_EQ(streamed->motion.frames.back()[0][codec::kTx], std::stod(text->substr(row, text->find(' ', row) - row)));
  }
}

TEST(BvhWriter, RowByRowEqualsFormatBvh) {
  auto bvh = ReadBvh(kRealBvh[0]);
  ASSERT_TRUE(bvh.ok()) << bvh.error().message;
  for (int decimals : {2, 6}) {
    const BvhWriter writer(bvh->skeleton, decimals);
    std::string rows;
    for (const Pose& p : bvh->motion.frames) writer.AppendFrame(p, &rows);
    EXPECT_EQ(writer.Header(bvh->motion.frames.size(), bvh->motion.frame_time) + rows,
              FormatBvh(bvh->skeleton, bvh->motion, decimals));
  }
  // and what it writes reads back as the same motion (6 decimals: within 1e-6 of a degree)
  const std::string text = FormatBvh(bvh->skeleton, bvh->motion, 6);
  auto back = ParseBvh(text, "rewritten");
  ASSERT_TRUE(back.ok()) << back.error().message;
  ASSERT_EQ(back->motion.frames.size(), bvh->motion.frames.size());
  for (size_t j = 0; j < bvh->skeleton.bones.size(); ++j) {
    for (size_t c = 0; c < 6; ++c) EXPECT_NEAR(back->motion.frames[7][j][c], bvh->motion.frames[7][j][c], 1e-6);
  }
}

TEST(BvhReader, ABadRowIsReportedWithItsLineAfterTheFramesBeforeIt) {
  auto text = ReadFileText(kRealBvh[0]);
  ASSERT_TRUE(text.ok());
  // replace the first value of the 200th data row by a word
  const size_t motion = text->find("Frame Time:");
  size_t pos = text->find('\n', motion) + 1;
  int line = 1;
  for (size_t i = 0; i < pos; ++i) line += (*text)[i] == '\n';
  for (int r = 0; r < 200; ++r) pos = text->find('\n', pos) + 1;
  line += 200;
  std::string bad = *text;
  bad.replace(pos, bad.find(' ', pos) - pos, "x1.5");
  const std::string expected = "bad.bvh:" + std::to_string(line) + ": frame 200 value 1 \"x1.5\": expected a number";
  auto whole = ParseBvh(bad, "bad.bvh");
  ASSERT_FALSE(whole.ok());
  EXPECT_EQ(whole.error().message, expected);
  std::FILE* in = fmemopen(bad.data(), bad.size(), "rb");
  ASSERT_NE(in, nullptr);
  auto reader = BvhReader::Open(in, "bad.bvh");
  ASSERT_TRUE(reader.ok()) << reader.error().message;
  Pose pose;
  size_t frames = 0;
  Result<bool> more = true;
  while ((more = reader->Next(&pose)).ok() && *more) ++frames;
  std::fclose(in);
  EXPECT_EQ(frames, 200u);
  ASSERT_FALSE(more.ok());
  EXPECT_EQ(more.error().message, expected);
}

TEST(BvhReader, HeaderErrorsAndShortFilesNameTheirLine) {
  const std::string text = "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 0\n  CHANNELS 3 Xposition Yposition Zposition\n}\n"
                           "MOTION\nFrames: 3\nFrame Time: 0.1\n1 2 3\n4 5 6\n";
  std::string copy = text;
  std::FILE* in = fmemopen(copy.data(), copy.size(), "rb");
  auto reader = BvhReader::Open(in, "short.bvh");
  ASSERT_TRUE(reader.ok()) << reader.error().message;
  EXPECT_EQ(reader->declared_frames(), 3u);
  Pose pose;
  ASSERT_TRUE(*reader->Next(&pose));
  EXPECT_EQ(pose[0][codec::kTx], 1.0);
  ASSERT_TRUE(*reader->Next(&pose));
  EXPECT_EQ(pose[0][codec::kTz], 6.0);
  auto third = reader->Next(&pose);
  std::fclose(in);
  ASSERT_FALSE(third.ok());
  EXPECT_EQ(third.error().message, "short.bvh:11: expected 3 frames (\"Frames:\" at line 8), found 2 data rows");
  EXPECT_EQ(ParseBvh(text, "short.bvh").error().message, third.error().message);
  auto broken = BvhReader::Open(std::string_view("HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0\n}\n"), "h.bvh");
  ASSERT_FALSE(broken.ok());
  EXPECT_EQ(broken.error().message, "h.bvh:5: OFFSET value 3 \"}\": expected a number");
}

}  // namespace
