// .bap / .fap text I/O: every real VREng file (checked against ../shared/data INVENTORY.tsv,
// written independently by script), the malformed-mask handling, comments, CRLF, tabs, and
// write -> read round trips.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "bonestream/codec/bap_text.hpp"
#include "bonestream/codec/file_io.hpp"

#include <random>

namespace bs = bonestream;
using namespace bonestream::codec;

namespace {

struct InventoryRow {
  std::string version;
  int frames = 0;
  std::string mask_len;
  std::string active;
  long max_abs = 0;
};

std::map<std::string, InventoryRow> ReadInventory(const std::string& path) {
  std::map<std::string, InventoryRow> rows;
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);  // column names
  while (std::getline(in, line)) {
    std::vector<std::string> cols;
    std::stringstream ss(line);
    std::string c;
    while (std::getline(ss, c, '\t')) cols.push_back(c);
    if (cols.size() < 10) continue;
    InventoryRow r;
    r.version = cols[2];
    r.frames = std::atoi(cols[6].c_str());
    r.mask_len = cols[7];
    r.active = cols[8];
    r.max_abs = std::atol(cols[9].c_str());
    rows[cols[0]] = r;
  }
  return rows;
}

std::vector<std::filesystem::path> DataFiles(const std::string& dir) {
  std::vector<std::filesystem::path> files;
  for (const auto& e : std::filesystem::recursive_directory_iterator(dir)) {
    if (!e.is_regular_file()) continue;
    const std::string name = e.path().filename().string();
    if (name == "SOURCE.md" || name == "INVENTORY.tsv") continue;
    files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  return files;
}

const std::string kBapDir = std::string(BONESTREAM_SHARED_DATA) + "/bap";
const std::string kFapDir = std::string(BONESTREAM_SHARED_DATA) + "/fap";

std::string Rel(const std::filesystem::path& p, const std::string& dir) {
  return std::filesystem::relative(p, dir).generic_string();
}

}  // namespace

TEST(BapText, EveryRealBapFileParsesAsTheInventorySays) {
  const auto inv = ReadInventory(kBapDir + "/INVENTORY.tsv");
  const auto files = DataFiles(kBapDir);
  ASSERT_GE(files.size(), 170u);
  int malformed = 0;
  for (const auto& path : files) {
    const std::string rel = Rel(path, kBapDir);
    SCOPED_TRACE(rel);
    auto it = inv.find(rel);
    ASSERT_NE(it, inv.end()) << "not in INVENTORY.tsv";
    const InventoryRow& row = it->second;
    std::vector<std::string> warnings;
    auto r = ReadBapFile(path.string(), {}, &warnings);
    ASSERT_TRUE(r.ok()) << r.error().ToString();
    EXPECT_EQ(r->header.version, row.version);
    int dropped = 0;
    for (const std::string& w : warnings) dropped += w.find("frame dropped") != std::string::npos ? 1 : 0;
    if (row.mask_len == "184/186/188") {
      ++malformed;
      // frame 0 has 188 flags, frame 1 has 184: both dropped, with file:line and counts
      EXPECT_EQ(dropped, 2);
      ASSERT_EQ(r->frames.size(), static_cast<size_t>(row.frames - 2));
      EXPECT_EQ(r->frames.front().number, 2);
      bool saw188 = false, saw184 = false;
      for (const std::string& w : warnings) {
        if (w.find("frame dropped") == std::string::npos) continue;
        EXPECT_NE(w.find(path.string() + ":"), std::string::npos) << w;
        EXPECT_NE(w.find("expected 186"), std::string::npos) << w;
        saw188 = saw188 || w.find("has 188 flags") != std::string::npos;
        saw184 = saw184 || w.find("has 184 flags") != std::string::npos;
      }
      EXPECT_TRUE(saw188 && saw184);
      // strict rejects with the same message
      auto strict = ReadBapFile(path.string(), {.strict = true}, nullptr);
      ASSERT_FALSE(strict.ok());
      EXPECT_NE(strict.error().message.find("has 188 flags, expected 186"), std::string::npos) << strict.error().message;
      continue;
    }
    if (row.mask_len == "188") {  // reset.bap.old: its only frame has 188 flags
      EXPECT_EQ(dropped, 1);
      EXPECT_TRUE(r->frames.empty());
      continue;
    }
    EXPECT_EQ(dropped, 0);
    ASSERT_EQ(r->frames.size(), static_cast<size_t>(row.frames));
    EXPECT_EQ(r->header.mask_tokens, std::atoi(row.mask_len.c_str()));
    long max_abs = 0;
    std::array<bool, kNumBaps + 1> active{};
    for (size_t i = 0; i < r->frames.size(); ++i) {
      const BapFrame& f = r->frames[i];
      EXPECT_EQ(f.number, static_cast<int>(i));  // consecutive from 0
      for (int b = 1; b <= kNumBaps; ++b) {
        if (!f.has(b)) continue;
        active[static_cast<size_t>(b)] = true;
        max_abs = std::max(max_abs, std::labs(static_cast<long>(f.at(b))));
      }
    }
    EXPECT_EQ(max_abs, row.max_abs);
    int n_active = 0, first = 0, last = 0;
    for (int b = 1; b <= kNumBaps; ++b) {
      if (!active[static_cast<size_t>(b)]) continue;
      ++n_active;
      if (!first) first = b;
      last = b;
    }
    // "N params (a..b)" rows give the count and the extremes
    int n = 0, a = 0, z = 0;
    if (std::sscanf(row.active.c_str(), "%d params (%d..%d)", &n, &a, &z) == 3) {
      EXPECT_EQ(n_active, n);
      EXPECT_EQ(first, a);
      EXPECT_EQ(last, z);
    }
  }
  EXPECT_EQ(malformed, 76);
}

TEST(BapText, EveryRealFapFileParses) {
  const auto inv = ReadInventory(kFapDir + "/INVENTORY.tsv");
  const auto files = DataFiles(kFapDir);
  ASSERT_GE(files.size(), 20u);
  for (const auto& path : files) {
    const std::string rel = Rel(path, kFapDir);
    SCOPED_TRACE(rel);
    auto it = inv.find(rel);
    ASSERT_NE(it, inv.end());
    std::vector<std::string> warnings;
    auto r = ReadFapFile(path.string(), {}, &warnings);
    ASSERT_TRUE(r.ok()) << r.error().ToString();
    EXPECT_TRUE(warnings.empty());
    ASSERT_EQ(r->frames.size(), static_cast<size_t>(it->second.frames));
    long max_abs = 0;
    for (const FapFrame& f : r->frames) {
      for (int i = 2; i < kNumFaps; ++i) {
        if (f.mask[static_cast<size_t>(i)]) max_abs = std::max(max_abs, std::labs(static_cast<long>(f.value[static_cast<size_t>(i)])));
      }
    }
    EXPECT_EQ(max_abs, it->second.max_abs);
  }
}

TEST(BapText, JagFapHasCrlfAndTabs) {
  auto r = ReadFapFile(kFapDir + "/jag.fap", {}, nullptr);
  ASSERT_TRUE(r.ok()) << r.error().ToString();
  EXPECT_EQ(r->header.version, "2.0");
  EXPECT_EQ(r->frames.size(), 169u);
  int set = 0;
  for (uint8_t m : r->frames[0].mask) set += m;
  EXPECT_EQ(set, 66);
}

TEST(BapText, HandWrittenFileWithCommentsCrlfTabs) {
  std::string mask(186 * 2, ' ');
  for (int i = 0; i < 186; ++i) mask[static_cast<size_t>(2 * i)] = (i == 3 || i == 185) ? '1' : '0';
  std::string mask_tab = mask;
  std::replace(mask_tab.begin(), mask_tab.end(), ' ', '\t');
  const std::string text = "# a comment\r\n3.1 my anim 10 2\r\n#between\r\n" + mask + "\r\n0 100 -200\r\n" + mask_tab +
                           "\t\r\n  1\t101 -201 \r\n";
  auto r = ParseBapText(text, "hand.bap", {}, nullptr);
  ASSERT_TRUE(r.ok()) << r.error().ToString();
  EXPECT_EQ(r->header.name, "my anim");
  EXPECT_EQ(r->header.fps, 10.0);
  ASSERT_EQ(r->frames.size(), 2u);
  EXPECT_EQ(r->frames[0].at(4), 100);
  EXPECT_EQ(r->frames[0].at(186), -200);
  EXPECT_EQ(r->frames[1].number, 1);
  EXPECT_EQ(r->frames[1].at(4), 101);
  EXPECT_EQ(r->frames[1].at(186), -201);
  EXPECT_EQ(r->frames[1].CountSet(), 2);
}

TEST(BapText, Version32Accepts296And186Masks) {
  std::ostringstream t;
  t << "3.2 x 15 2\n";
  for (int i = 1; i <= 296; ++i) t << (i == 200 ? "1 " : "0 ");
  t << "\n0 7\n";
  for (int i = 1; i <= 186; ++i) t << (i == 33 ? "1 " : "0 ");
  t << "\n1 9\n";
  auto r = ParseBapText(t.str(), "v32.bap", {}, nullptr);
  ASSERT_TRUE(r.ok()) << r.error().ToString();
  ASSERT_EQ(r->frames.size(), 2u);
  EXPECT_EQ(r->frames[0].at(200), 7);
  EXPECT_TRUE(r->frames[1].has(33));
  EXPECT_FALSE(r->frames[1].has(200));
  // 296 tokens in a 3.1 file: dropped with the counts in the message
  std::string s = t.str();
  s.replace(0, 3, "3.1");
  std::vector<std::string> w;
  auto r31 = ParseBapText(s, "v31.bap", {}, &w);
  ASSERT_TRUE(r31.ok());
  EXPECT_EQ(r31->frames.size(), 1u);
  ASSERT_FALSE(w.empty());
  EXPECT_NE(w[0].find("v31.bap:2: frame 0: mask line has 296 flags, expected 186 (version 3.1); frame dropped"), std::string::npos)
      << w[0];
}

TEST(BapText, ErrorsNameFileAndLine) {
  std::string mask;
  for (int i = 0; i < 186; ++i) mask += (i < 2 ? "1 " : "0 ");
  struct Case {
    std::string text, needle;
  } cases[] = {
      {"", "empty"},
      {"3.1 x 10\n", "x.bap:1: expected a header"},
      {"2.1 x 10 1\n", "expected a BAP version"},
      {"3.1 x 10 1\n" + mask + "\n0 5\n", "x.bap:3: frame 0: expected 2 value(s) for the mask of line 2, found 1"},
      {"3.1 x 10 1\n" + mask + "\n0 5 6 7\n", "found 3"},
      {"3.1 x 10 1\n" + mask + "\n", "x.bap:2: expected a value line"},
      {"3.1 x 10 1\n" + mask + "\n0 5 abc\n", "x.bap:3: expected an integer value at token 3"},
      {"3.1 x 10 1\n" + mask + "\n0 5 99999999999\n", "expected an integer"},
      {"3.1 x 10 2\n" + mask + "\n1 5 6\n" + mask + "\n1 5 6\n", "x.bap:5: frame number 1 does not follow frame 1"},
      {"3.1 x 10 1\n2 " + mask.substr(2) + "\n0 5\n", "x.bap:2: expected a mask flag 0 or 1 at token 1"},
      {"3.1 x -3 1\n", "expected a frame rate"},
  };
  for (const Case& c : cases) {
    auto r = ParseBapText(c.text, "x.bap", {}, nullptr);
    ASSERT_FALSE(r.ok()) << c.needle;
    EXPECT_EQ(r.error().code, bs::ErrorCode::kParse);
    EXPECT_NE(r.error().message.find(c.needle), std::string::npos) << r.error().message << " / " << c.needle;
  }
}

TEST(BapText, WriteReadRoundTripOfRealFiles) {
  for (const char* name : {"hi.bap", "bof.bap", "vreng-2025/hi.bap", "asseoir.bap", "35.bap"}) {
    SCOPED_TRACE(name);
    auto a = ReadBapFile(kBapDir + "/" + name, {}, nullptr);
    ASSERT_TRUE(a.ok());
    const std::string text = FormatBapText(*a);
    auto b = ParseBapText(text, "written.bap", {.strict = true}, nullptr);
    ASSERT_TRUE(b.ok()) << b.error().ToString();
    EXPECT_EQ(a->frames, b->frames);
    EXPECT_EQ(a->header.fps, b->header.fps);
    EXPECT_EQ(b->header.declared_frames, static_cast<int>(a->frames.size()));
  }
  for (const char* name : {"jag.fap", "eyes.fap", "anger.fap"}) {
    auto a = ReadFapFile(kFapDir + "/" + name, {}, nullptr);
    ASSERT_TRUE(a.ok());
    auto b = ParseFapText(FormatFapText(*a), "w.fap", {.strict = true}, nullptr);
    ASSERT_TRUE(b.ok()) << b.error().ToString();
    EXPECT_EQ(a->frames, b->frames);
  }
}

TEST(BapText, FapVisemeAndExpressionCarryFourAndSixValues) {
  std::string mask;
  for (int i = 0; i < 68; ++i) mask += (i < 3 ? "1 " : "0 ");
  const std::string text = "2.1 f 10 1\n" + mask + "\n0 1 2 30 1 3 40 5 50 1 0 -7\n";
  auto r = ParseFapText(text, "f.fap", {}, nullptr);
  ASSERT_TRUE(r.ok()) << r.error().ToString();
  const FapFrame& f = r->frames[0];
  EXPECT_EQ(f.viseme, (std::array<int32_t, 4>{1, 2, 30, 1}));
  EXPECT_EQ(f.expression, (std::array<int32_t, 6>{3, 40, 5, 50, 1, 0}));
  EXPECT_EQ(f.value[2], -7);
  auto back = ParseFapText(FormatFapText(*r), "g.fap", {}, nullptr);
  ASSERT_TRUE(back.ok());
  EXPECT_EQ(back->frames, r->frames);
}

TEST(BapText, MutatedFilesNeverCrash) {
  auto text = bs::ReadFileText(kBapDir + "/vreng-2025/hi.bap");
  ASSERT_TRUE(text.ok());
  std::mt19937 rng(9);
  const char alphabet[] = "0123456789 -\t\r\n#x.";
  int errors = 0;
  for (int t = 0; t < 300; ++t) {
    std::string s = *text;
    const int edits = 1 + t % 8;
    for (int e = 0; e < edits; ++e) {
      const size_t pos = rng() % s.size();
      switch (rng() % 3) {
        case 0: s[pos] = alphabet[rng() % (sizeof alphabet - 1)]; break;
        case 1: s.erase(pos, 1 + rng() % 20); break;
        default: s.insert(pos, 1, alphabet[rng() % (sizeof alphabet - 1)]); break;
      }
      if (s.empty()) s = "3";
    }
    std::vector<std::string> w;
    auto r = ParseBapText(s, "m.bap", {}, &w);
    if (!r.ok()) {
      ++errors;
      EXPECT_EQ(r.error().message.rfind("m.bap", 0), 0u) << r.error().message;  // names the file
    }
  }
  EXPECT_GT(errors, 0);
}
