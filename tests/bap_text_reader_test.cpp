// BapTextReader: the frame-by-frame .bap reader gives the frames, header and warnings of the
// whole-file parser on the project's clip and the VREng files (read from ../shared/data), reads
// a real pipe (popen) like a file, and reports a malformed line with its line number after
// delivering the frames before it.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <streambuf>

#include "bonestream/codec/bap_text.hpp"
#include "bonestream/codec/file_io.hpp"
#include "real_bap_files.hpp"

namespace bs = bonestream;
using namespace bonestream::codec;

namespace {

const std::string kWalk = std::string(BONESTREAM_SOURCE_DIR) + "/data/cmu_01_01_walk.bap";

// A stream buffer over a FILE* (here the read end of a pipe), refilled 1..7 bytes at a time so
// that line ends fall across refills.
class PipeBuf : public std::streambuf {
 public:
  explicit PipeBuf(FILE* f) : f_(f) {}

 protected:
  int_type underflow() override {
    if (gptr() < egptr()) return traits_type::to_int_type(*gptr());
    const size_t want = 1 + (calls_++ % 7);
    const size_t got = std::fread(buf_, 1, want, f_);
    if (got == 0) return traits_type::eof();
    setg(buf_, buf_, buf_ + got);
    return traits_type::to_int_type(*gptr());
  }

 private:
  FILE* f_;
  char buf_[8];
  size_t calls_ = 0;
};

struct Streamed {
  bs::Status status;
  AnimTextHeader header;
  std::vector<BapFrame> frames;
  std::vector<std::string> warnings;
};

Streamed ReadStreamed(std::istream* in, const std::string& name, TextReadOptions options = {}) {
  Streamed s;
  BapTextReader reader(in, name, options, &s.warnings);
  s.status = reader.ReadHeader();
  if (!s.status.ok()) return s;
  BapFrame f;
  for (;;) {
    auto got = reader.Next(&f);
    if (!got.ok()) {
      s.status = got.status();
      break;
    }
    if (!*got) break;
    s.frames.push_back(f);
  }
  s.header = reader.header();
  return s;
}

void ExpectSameAsWholeParse(const std::string& path, const Streamed& s) {
  std::vector<std::string> warnings;
  auto whole = ReadBapFile(path, {}, &warnings);
  ASSERT_TRUE(whole.ok()) << whole.error().message;
  ASSERT_TRUE(s.status.ok()) << s.status.error().message;
  EXPECT_EQ(s.header.version, whole->header.version) << path;
  EXPECT_EQ(s.header.name, whole->header.name) << path;
  EXPECT_EQ(s.header.fps, whole->header.fps) << path;
  EXPECT_EQ(s.header.declared_frames, whole->header.declared_frames) << path;
  EXPECT_EQ(s.header.mask_tokens, whole->header.mask_tokens) << path;
  EXPECT_EQ(s.warnings, warnings) << path;
  ASSERT_EQ(s.frames.size(), whole->frames.size()) << path;
  for (size_t i = 0; i < s.frames.size(); ++i) {
    ASSERT_EQ(s.frames[i].number, whole->frames[i].number) << path << " frame " << i;
    ASSERT_EQ(s.frames[i].mask, whole->frames[i].mask) << path << " frame " << i;
    ASSERT_EQ(s.frames[i].value, whole->frames[i].value) << path << " frame " << i;
  }
}

std::vector<std::string> SomeFiles() {
  std::vector<std::string> files{kWalk};
  const auto real = RealBapFiles();
  // every fourth VREng file (they include the 184 / 188-flag masks that are dropped)
  for (size_t i = 0; i < real.size(); i += 4) files.push_back(real[i]);
  return files;
}

}  // namespace

TEST(BapTextReader, FileReadFrameByFrameEqualsTheWholeFileParse) {
  const auto files = SomeFiles();
  ASSERT_GE(files.size(), 3u);
  for (const std::string& path : files) {
    std::ifstream in(path, std::ios::binary);
    ASSERT_TRUE(in) << path;
    const Streamed s = ReadStreamed(&in, path);
    ExpectSameAsWholeParse(path, s);
  }
  // the walk clip has frames (a reader that returned none would also "agree" on empty files)
  std::ifstream in(kWalk, std::ios::binary);
  EXPECT_GT(ReadStreamed(&in, kWalk).frames.size(), 100u);
}

TEST(BapTextReader, PipeEqualsFile) {
  for (const std::string& path : {kWalk, RealBapFiles().front()}) {
    FILE* pipe = popen(("cat '" + path + "'").c_str(), "r");
    ASSERT_NE(pipe, nullptr);
    PipeBuf buf(pipe);
    std::istream in(&buf);
    const Streamed s = ReadStreamed(&in, path);
    EXPECT_EQ(pclose(pipe), 0);
    ExpectSameAsWholeParse(path, s);
  }
}

TEST(BapTextReader, MalformedLineReportsItsNumberAfterTheFramesBeforeIt) {
  auto text = bs::ReadFileText(kWalk);
  ASSERT_TRUE(text.ok());
  // line 41 (a value line: two comments, the header on line 3, then mask / value pairs) gets a bad token
  std::istringstream lines(*text);
  std::string out, line;
  for (int n = 1; std::getline(lines, line); ++n) {
    if (n == 41) line += " 12x";
    out += line + "\r\n";  // CRLF line ends count one line each
  }
  std::istringstream in(out);
  const Streamed s = ReadStreamed(&in, "walk.bap");
  ASSERT_FALSE(s.status.ok());
  EXPECT_NE(s.status.error().message.find("walk.bap:41: "), std::string::npos) << s.status.error().message;
  EXPECT_EQ(s.frames.size(), 18u);  // the frames on lines 4..39 (two comment lines, then the header) came out first
  auto whole = ParseBapText(out, "walk.bap", {}, nullptr);
  ASSERT_FALSE(whole.ok());
  EXPECT_EQ(whole.error().message, s.status.error().message);
}

TEST(BapTextReader, StrictRejectsAWrongLengthMaskWithItsLine) {
  std::string mask;
  for (int i = 0; i < 184; ++i) mask += (i < 1 ? "1 " : "0 ");
  std::string good;
  for (int i = 0; i < 186; ++i) good += (i < 1 ? "1 " : "0 ");
  const std::string text = "3.1 x 30 2\n# comment\n" + good + "\n0 7\n" + mask + "\n1 8\n";
  std::istringstream lax(text);
  const Streamed s = ReadStreamed(&lax, "x.bap");
  ASSERT_TRUE(s.status.ok());
  ASSERT_EQ(s.frames.size(), 1u);
  EXPECT_EQ(s.frames[0].at(1), 7);
  ASSERT_EQ(s.warnings.size(), 1u);
  EXPECT_NE(s.warnings[0].find("x.bap:5: frame 1: mask line has 184 flags"), std::string::npos) << s.warnings[0];
  std::istringstream strict(text);
  const Streamed t = ReadStreamed(&strict, "x.bap", {.strict = true});
  ASSERT_FALSE(t.status.ok());
  EXPECT_NE(t.status.error().message.find("x.bap:5: "), std::string::npos);
}

TEST(BapTextReader, ADirectoryIsAReadErrorNotACrash) {
  const auto dir = std::filesystem::temp_directory_path() / ("bap_text_reader_dir_" + std::to_string(::getpid()) + ".bap");
  std::filesystem::create_directories(dir);
  auto bap = ReadBapFile(dir.string(), {}, nullptr);
  auto fap = ReadFapFile(dir.string(), {}, nullptr);
  std::filesystem::remove(dir);
  ASSERT_FALSE(bap.ok());
  EXPECT_EQ(bap.error().code, bs::ErrorCode::kIo);
  EXPECT_NE(bap.error().message.find(dir.string() + ": read failed"), std::string::npos) << bap.error().message;
  ASSERT_FALSE(fap.ok());
  EXPECT_EQ(fap.error().code, bs::ErrorCode::kIo);
}
