// The FBA push decoder (FbaStreamDecoder): fed 1, 7 and 4096 bytes at a time it yields
// exactly the frames and plane records of the whole-buffer decode, on the stream the
// project's encoder makes of every real VREng .bap file (predictive; DCT and union-mask on
// a subset); frames come out as soon as their plane is complete (before the end code
// arrives); a copy taken mid-stream decodes independently; truncated and damaged streams
// give the whole-buffer decoder's error (with its bit offset) after every intact frame.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>

#include "bonestream/codec/bap_text.hpp"
#include "bonestream/codec/fba_stream.hpp"
#include "bonestream/codec/fba_stream_decoder.hpp"

#include "real_bap_files.hpp"

using namespace bonestream;
using namespace bonestream::codec;

namespace {

struct Pushed {
  std::vector<BapFrame> frames;
  std::vector<FbaPlaneInfo> info;
  std::vector<size_t> sent_when_received;  // bytes sent when each frame came out
  std::optional<Error> error;
  FbaStreamDecoder decoder;
};

// Feeds `bytes` in chunks of `chunk`, receiving after every chunk, then flushes.
Pushed Push(const std::vector<uint8_t>& bytes, size_t chunk, FbaDecodeOptions options = {}) {
  Pushed p;
  p.decoder = FbaStreamDecoder(options);
  BapFrame f;
  FbaPlaneInfo info;
  auto drain = [&]() {
    for (;;) {
      auto r = p.decoder.Receive(&f, &info);
      if (!r.ok()) {
        p.error = r.error();
        return false;
      }
      if (*r != FbaReceive::kFrame) return *r == FbaReceive::kAgain;
      p.frames.push_back(f);
      p.info.push_back(info);
      p.sent_when_received.push_back(p.decoder.bytes_sent());
    }
  };
  for (size_t at = 0; at < bytes.size(); at += chunk) {
    EXPECT_TRUE(p.decoder.Send(bytes.data() + at, std::min(chunk, bytes.size() - at)).ok());
    if (!drain()) return p;
  }
  p.decoder.Flush();
  drain();
  return p;
}

bool SameInfo(const std::vector<FbaPlaneInfo>& a, const std::vector<FbaPlaneInfo>& b) {
  if (a.size() != b.size()) return false;
  for (size_t i = 0; i < a.size(); ++i) {
    if (a[i].number != b[i].number || a[i].intra != b[i].intra || a[i].start_code != b[i].start_code ||
        a[i].skip != b[i].skip || a[i].baps != b[i].baps || a[i].dct_segment != b[i].dct_segment || a[i].bits != b[i].bits) {
      return false;
    }
  }
  return true;
}

void ExpectSameAsWhole(const std::vector<uint8_t>& bytes, const std::string& what) {
  auto whole = FbaDecoder().Decode(bytes);
  ASSERT_TRUE(whole.ok()) << what << ": " << whole.error().ToString();
  for (size_t chunk : {size_t{1}, size_t{7}, size_t{4096}}) {
    Pushed p = Push(bytes, chunk);
    ASSERT_FALSE(p.error) << what << " chunk " << chunk << ": " << p.error->ToString();
    EXPECT_TRUE(p.frames == whole->frames) << what << " chunk " << chunk;
    EXPECT_TRUE(SameInfo(p.info, whole->plane_info)) << what << " chunk " << chunk;
    EXPECT_TRUE(p.decoder.ended()) << what;
    EXPECT_EQ(p.decoder.planes(), whole->planes);
    EXPECT_EQ(p.decoder.intra_frames(), whole->intra_frames);
    EXPECT_EQ(p.decoder.fps(), whole->fps);
    EXPECT_EQ(p.decoder.quant(), whole->quant);
    EXPECT_EQ(p.decoder.coding_type(), whole->coding_type);
    EXPECT_EQ(p.decoder.dct_segments(), whole->dct_segments);
    if (chunk == 1 && !p.frames.empty()) {
      // every frame before the last came out before the end code had arrived
      EXPECT_LT(p.sent_when_received[p.frames.size() - 1], bytes.size()) << what;
    }
  }
}

}  // namespace

TEST(FbaStreamDecoder, EveryRealFileByteByByteEqualsWholeDecode) {
  int files = 0, dct = 0;
  for (const std::string& path : RealBapFiles()) {
    auto t = ReadBapFile(path, {}, nullptr);
    ASSERT_TRUE(t.ok()) << t.error().ToString();
    if (t->frames.empty()) continue;  // reset.bap.old: its only frame is malformed
    auto e = FbaEncoder().Encode(t->ToSequence());
    ASSERT_TRUE(e.ok()) << path << ": " << e.error().ToString();
    ExpectSameAsWhole(e->bytes, path);
    if (files % 8 == 0) {  // the other syntax paths on every 8th file
      FbaEncodeOptions dct_options;
      dct_options.quant = 4;
      dct_options.dct = true;
      auto d = FbaEncoder(dct_options).Encode(t->ToSequence());
      ASSERT_TRUE(d.ok()) << path << ": " << d.error().ToString();
      ExpectSameAsWhole(d->bytes, path + " (dct)");
      FbaEncodeOptions union_options;
      union_options.quant = 2;
      union_options.intra_period = 10;
      union_options.union_mask = true;
      auto u = FbaEncoder(union_options).Encode(t->ToSequence());
      ASSERT_TRUE(u.ok()) << path << ": " << u.error().ToString();
      ExpectSameAsWhole(u->bytes, path + " (union mask, intra period 10)");
      ++dct;
    }
    ++files;
  }
  EXPECT_GE(files, 170);
  EXPECT_GE(dct, 20);
}

TEST(FbaStreamDecoder, FramesComeOutAsTheirPlaneCompletes) {
  auto t = ReadBapFile(kBapDir + "/hi.bap", {}, nullptr);
  ASSERT_TRUE(t.ok());
  auto e = FbaEncoder().Encode(t->ToSequence());
  ASSERT_TRUE(e.ok());
  auto whole = FbaDecoder().Decode(e->bytes);
  ASSERT_TRUE(whole.ok());
  ASSERT_GT(whole->frames.size(), 10u);
  // Plane k ends at bit sum(bits[0..k]) + 32 (start code); the arithmetic decoder reads at
  // most 16 bits beyond, and the start-code look-ahead of the next plane 32 bits beyond the
  // next byte boundary: frame k is out by then, and not before its own bits are in.
  Pushed p = Push(e->bytes, 1);
  ASSERT_EQ(p.frames.size(), whole->frames.size());
  uint64_t end_bits = 32;
  for (size_t k = 0; k < p.frames.size(); ++k) {
    end_bits += whole->plane_info[k].bits;
    EXPECT_GE(p.sent_when_received[k] * 8, end_bits) << "frame " << k;
    EXPECT_LE(p.sent_when_received[k] * 8, end_bits + 8 + 32 + 8) << "frame " << k;
  }
  // nothing buffered beyond one plane and a chunk once the decoder has compacted
  EXPECT_LT(p.decoder.buffered_bytes(), 4096u + 64u);
}

TEST(FbaStreamDecoder, CopyDecodesIndependently) {
  auto t = ReadBapFile(kBapDir + "/vreng-2025/nak.bap", {}, nullptr);
  ASSERT_TRUE(t.ok());
  auto e = FbaEncoder().Encode(t->ToSequence());
  ASSERT_TRUE(e.ok());
  auto whole = FbaDecoder().Decode(e->bytes);
  ASSERT_TRUE(whole.ok());
  const size_t half = e->bytes.size() / 2;
  FbaStreamDecoder a;
  ASSERT_TRUE(a.Send(e->bytes.data(), half).ok());
  std::vector<BapFrame> got_a;
  BapFrame f;
  while (*a.Receive(&f) == FbaReceive::kFrame) got_a.push_back(f);
  ASSERT_GT(got_a.size(), 2u);
  FbaStreamDecoder b = a;  // a copy in the middle of a plane's bytes
  std::vector<BapFrame> got_b = got_a;
  // a gets a corrupted rest; b the real rest: b must not see a's state
  std::vector<uint8_t> bad(e->bytes.begin() + static_cast<std::ptrdiff_t>(half), e->bytes.end());
  for (auto& x : bad) x = static_cast<uint8_t>(~x);
  ASSERT_TRUE(a.Send(bad).ok());
  a.Flush();
  for (;;) {
    auto r = a.Receive(&f);
    if (!r.ok() || *r != FbaReceive::kFrame) break;
  }
  ASSERT_TRUE(b.Send(e->bytes.data() + half, e->bytes.size() - half).ok());
  b.Flush();
  for (;;) {
    auto r = b.Receive(&f);
    ASSERT_TRUE(r.ok()) << r.error().ToString();
    if (*r != FbaReceive::kFrame) break;
    got_b.push_back(f);
  }
  EXPECT_TRUE(got_b == whole->frames);
}

TEST(FbaStreamDecoder, TruncatedAndDamagedStreamsReportTheWholeDecodersError) {
  auto t = ReadBapFile(kBapDir + "/clap.bap", {}, nullptr);
  ASSERT_TRUE(t.ok());
  auto e = FbaEncoder().Encode(t->ToSequence());
  ASSERT_TRUE(e.ok());
  auto whole = FbaDecoder().Decode(e->bytes);
  ASSERT_TRUE(whole.ok());
  const size_t n = e->bytes.size();
  for (size_t cut : {size_t{0}, size_t{3}, size_t{5}, n / 3, n / 2, n - 5, n - 1}) {
    std::vector<uint8_t> part(e->bytes.begin(), e->bytes.begin() + static_cast<std::ptrdiff_t>(cut));
    auto w = FbaDecoder().Decode(part);
    ASSERT_FALSE(w.ok()) << "cut " << cut;
    Pushed p = Push(part, 7);
    ASSERT_TRUE(p.error.has_value()) << "cut " << cut;
    EXPECT_EQ(p.error->ToString(), w.error().ToString()) << "cut " << cut;
    // every frame received is the clean decode's frame
    ASSERT_LE(p.frames.size(), whole->frames.size());
    EXPECT_TRUE(std::equal(p.frames.begin(), p.frames.end(), whole->frames.begin())) << "cut " << cut;
    if (cut == n - 1) {
      EXPECT_GE(p.frames.size() + 1, whole->frames.size());
    }
  }
  int damaged_errors = 0;
  for (size_t at : {size_t{1}, size_t{6}, n / 4, n / 2}) {
    std::vector<uint8_t> bad = e->bytes;
    bad[at] ^= 0x5A;
    auto w = FbaDecoder().Decode(bad);
    Pushed p = Push(bad, 1);
    if (w.ok()) {  // a flip can decode to other values; then both agree on them
      EXPECT_FALSE(p.error.has_value());
      EXPECT_TRUE(p.frames == w->frames);
      continue;
    }
    ++damaged_errors;
    ASSERT_TRUE(p.error.has_value()) << at;
    EXPECT_EQ(p.error->ToString(), w.error().ToString()) << at;
    EXPECT_EQ(p.error->message.rfind("bit ", 0), 0u) << p.error->message;  // names the bit offset
    // the error is final
    BapFrame f;
    auto again = p.decoder.Receive(&f);
    ASSERT_FALSE(again.ok());
    EXPECT_EQ(again.error().ToString(), w.error().ToString());
  }
  EXPECT_GE(damaged_errors, 2);
}

TEST(FbaStreamDecoder, SendReceiveContract) {
  auto t = ReadBapFile(kBapDir + "/hi.bap", {}, nullptr);
  ASSERT_TRUE(t.ok());
  auto e = FbaEncoder().Encode(t->ToSequence());
  ASSERT_TRUE(e.ok());
  FbaStreamDecoder d;
  BapFrame f;
  EXPECT_EQ(*d.Receive(&f), FbaReceive::kAgain);  // nothing sent yet
  ASSERT_TRUE(d.Send(e->bytes.data(), 3).ok());
  EXPECT_EQ(*d.Receive(&f), FbaReceive::kAgain);  // not even the start code
  std::vector<uint8_t> with_tail = e->bytes;
  with_tail.insert(with_tail.end(), {1, 2, 3, 4, 5});
  ASSERT_TRUE(d.Send(with_tail.data() + 3, with_tail.size() - 3).ok());
  int frames = 0;
  Result<FbaReceive> r = FbaReceive::kAgain;
  while ((r = d.Receive(&f)).ok() && *r == FbaReceive::kFrame) ++frames;
  ASSERT_TRUE(r.ok());
  EXPECT_EQ(*r, FbaReceive::kEndOfStream);  // the end code ends the stream without Flush
  EXPECT_EQ(frames, FbaDecoder().Decode(e->bytes)->planes);
  EXPECT_EQ(d.ignored_bytes(), 5u);
  ASSERT_TRUE(d.Send(with_tail.data(), 2).ok());  // after the end: counted, ignored
  EXPECT_EQ(d.ignored_bytes(), 7u);
  d.Flush();
  EXPECT_FALSE(d.Send(with_tail.data(), 1).ok());  // after Flush: refused
  EXPECT_EQ(*d.Receive(&f), FbaReceive::kEndOfStream);
  d.Reset();
  ASSERT_TRUE(d.Send(e->bytes).ok());
  EXPECT_EQ(*d.Receive(&f), FbaReceive::kFrame);
  EXPECT_EQ(f.number, 0);
  EXPECT_FALSE(d.Receive(nullptr).ok());
}
