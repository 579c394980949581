// The C API (bonestream/bonestream.h) against the C++ API it wraps: the FBA decoder fed 13
// bytes at a time gives the frames of FbaDecoder on real VREng-made streams; errors carry
// the C++ decoder's message and a negative status, never an exception; argument checks;
// clone independence; distinct handles decode concurrently, and one handle shared by two
// threads stays consistent. (The header as C99: examples/c_player.c, built in-tree with
// -std=c99 -Wpedantic -Werror, and by the installed_package_example test.)
#include <gtest/gtest.h>

#include <string>
#include <thread>
#include <vector>

#include "bonestream/bonestream.h"
#include "bonestream/codec/bap_text.hpp"
#include "bonestream/codec/fba_stream.hpp"

#include "real_bap_files.hpp"

using namespace bonestream::codec;

namespace {

std::vector<uint8_t> EncodeBap(const std::string& name) {
  auto t = ReadBapFile(kBapDir + "/" + name, {}, nullptr);
  EXPECT_TRUE(t.ok());
  auto e = FbaEncoder().Encode(t->ToSequence());
  EXPECT_TRUE(e.ok());
  return e->bytes;
}

// Decodes through the C API in chunks; returns the status that ended it.
bs_status DecodeC(bs_fba_decoder* d, const std::vector<uint8_t>& bytes, size_t chunk, std::vector<bs_fba_frame>* out) {
  bs_fba_frame f;
  bs_status s = BS_OK;
  for (size_t at = 0; at <= bytes.size(); at += chunk) {
    if (at < bytes.size()) {
      s = bs_fba_decoder_send(d, bytes.data() + at, std::min(chunk, bytes.size() - at));
    } else {
      s = bs_fba_decoder_flush(d);
    }
    if (s != BS_OK) return s;
    while ((s = bs_fba_decoder_receive(d, &f)) == BS_OK) out->push_back(f);
    if (s != BS_AGAIN) return s;
  }
  return s;
}

void ExpectSame(const std::vector<bs_fba_frame>& got, const FbaDecoded& want, const std::string& what) {
  ASSERT_EQ(got.size(), want.frames.size()) << what;
  for (size_t i = 0; i < got.size(); ++i) {
    const BapFrame& w = want.frames[i];
    EXPECT_EQ(got[i].number, w.number) << what << " frame " << i;
    EXPECT_EQ((got[i].flags & BS_FRAME_INTRA) != 0, want.plane_info[i].intra) << what << " frame " << i;
    EXPECT_EQ(got[i].skip, want.plane_info[i].skip);
    EXPECT_EQ(got[i].bits, want.plane_info[i].bits);
    EXPECT_TRUE(std::equal(w.mask.begin(), w.mask.end(), got[i].mask)) << what << " frame " << i;
    EXPECT_TRUE(std::equal(w.value.begin(), w.value.end(), got[i].value)) << what << " frame " << i;
  }
}

}  // namespace

TEST(CApi, FbaDecoderEqualsCppDecoderOnRealStreams) {
  for (const char* name : {"hi.bap", "vreng-2025/nak.bap", "bof.bap", "clap.bap", "1.bap"}) {
    const auto bytes = EncodeBap(name);
    auto want = FbaDecoder().Decode(bytes);
    ASSERT_TRUE(want.ok());
    bs_fba_decoder* d = nullptr;
    ASSERT_EQ(bs_fba_decoder_create(nullptr, &d), BS_OK);
    std::vector<bs_fba_frame> got;
    EXPECT_EQ(DecodeC(d, bytes, 13, &got), BS_END) << name << ": " << bs_fba_decoder_last_error(d);
    ExpectSame(got, *want, name);
    EXPECT_EQ(bs_fba_decoder_frames(d), static_cast<uint64_t>(want->planes));
    EXPECT_EQ(bs_fba_decoder_frame_rate(d), want->fps);
    EXPECT_STREQ(bs_fba_decoder_last_error(d), "");
    bs_fba_decoder_destroy(d);
  }
}

TEST(CApi, ErrorsAreStatusesWithTheDecodersMessage) {
  auto bytes = EncodeBap("clap.bap");
  bytes.resize(bytes.size() / 2);
  auto want = FbaDecoder().Decode(bytes);
  ASSERT_FALSE(want.ok());
  bs_fba_decoder* d = nullptr;
  ASSERT_EQ(bs_fba_decoder_create(nullptr, &d), BS_OK);
  std::vector<bs_fba_frame> got;
  const bs_status s = DecodeC(d, bytes, 5, &got);
  EXPECT_EQ(s, BS_ERR_TRUNCATED);
  EXPECT_EQ(std::string(bs_fba_decoder_last_error(d)), want.error().message);
  EXPECT_STREQ(bs_status_name(s), "truncated");
  bs_fba_frame f;
  EXPECT_EQ(bs_fba_decoder_receive(d, &f), BS_ERR_TRUNCATED);  // final
  EXPECT_EQ(bs_fba_decoder_send(d, bytes.data(), 1), BS_ERR_INVALID_ARGUMENT);  // after flush
  EXPECT_NE(std::string(bs_fba_decoder_last_error(d)).find("after Flush"), std::string::npos);
  EXPECT_EQ(bs_fba_decoder_reset(d), BS_OK);
  EXPECT_EQ(bs_fba_decoder_receive(d, &f), BS_AGAIN);
  EXPECT_EQ(bs_fba_decoder_receive(d, nullptr), BS_ERR_INVALID_ARGUMENT);
  bs_fba_decoder_destroy(d);
  // null handles and outputs
  EXPECT_EQ(bs_fba_decoder_create(nullptr, nullptr), BS_ERR_INVALID_ARGUMENT);
  EXPECT_EQ(bs_fba_decoder_send(nullptr, bytes.data(), 1), BS_ERR_INVALID_ARGUMENT);
  EXPECT_EQ(bs_fba_decoder_receive(nullptr, &f), BS_ERR_INVALID_ARGUMENT);
  EXPECT_EQ(bs_fba_decoder_flush(nullptr), BS_ERR_INVALID_ARGUMENT);
  EXPECT_EQ(bs_fba_decoder_frames(nullptr), 0u);
  bs_fba_decoder_destroy(nullptr);
  // a cap from the options
  bs_fba_decoder_options o{};
  o.max_frames = 3;
  ASSERT_EQ(bs_fba_decoder_create(&o, &d), BS_OK);
  got.clear();
  EXPECT_EQ(DecodeC(d, EncodeBap("hi.bap"), 4096, &got), BS_ERR_LIMIT);
  EXPECT_EQ(got.size(), 3u);
  bs_fba_decoder_destroy(d);
}

TEST(CApi, CloneDecodesIndependently) {
  const auto bytes = EncodeBap("vreng-2025/nak.bap");
  auto want = FbaDecoder().Decode(bytes);
  ASSERT_TRUE(want.ok());
  bs_fba_decoder* a = nullptr;
  ASSERT_EQ(bs_fba_decoder_create(nullptr, &a), BS_OK);
  const size_t half = bytes.size() / 2;
  std::vector<bs_fba_frame> got_a;
  bs_fba_frame f;
  ASSERT_EQ(bs_fba_decoder_send(a, bytes.data(), half), BS_OK);
  while (bs_fba_decoder_receive(a, &f) == BS_OK) got_a.push_back(f);
  bs_fba_decoder* b = nullptr;
  ASSERT_EQ(bs_fba_decoder_clone(a, &b), BS_OK);
  bs_fba_decoder_destroy(a);  // the clone owns its own state
  std::vector<uint8_t> rest(bytes.begin() + static_cast<std::ptrdiff_t>(half), bytes.end());
  std::vector<bs_fba_frame> got_b = got_a;
  EXPECT_EQ(DecodeC(b, rest, 64, &got_b), BS_END);
  ExpectSame(got_b, *want, "clone");
  bs_fba_decoder_destroy(b);
}

TEST(CApi, ThreadSafetyPerHandle) {
  const auto bytes = EncodeBap("bof.bap");
  auto want = FbaDecoder().Decode(bytes);
  ASSERT_TRUE(want.ok());
  // distinct handles at the same time
  std::vector<std::vector<bs_fba_frame>> got(4);
  std::vector<bs_status> end(4);
  std::vector<std::thread> threads;
  for (size_t t = 0; t < got.size(); ++t) {
    threads.emplace_back([&, t] {
      bs_fba_decoder* d = nullptr;
      if (bs_fba_decoder_create(nullptr, &d) != BS_OK) return;
      end[t] = DecodeC(d, bytes, 1 + t * 5, &got[t]);
      bs_fba_decoder_destroy(d);
    });
  }
  for (auto& th : threads) th.join();
  for (size_t t = 0; t < got.size(); ++t) {
    EXPECT_EQ(end[t], BS_END);
    ExpectSame(got[t], *want, "thread " + std::to_string(t));
  }
  // one handle: a sender thread and a receiver thread; every frame arrives once, in order
  bs_fba_decoder* d = nullptr;
  ASSERT_EQ(bs_fba_decoder_create(nullptr, &d), BS_OK);
  std::vector<bs_fba_frame> received;
  std::thread sender([&] {
    for (size_t at = 0; at < bytes.size(); at += 3) bs_fba_decoder_send(d, bytes.data() + at, std::min<size_t>(3, bytes.size() - at));
    bs_fba_decoder_flush(d);
  });
  bs_fba_frame f;
  for (;;) {
    const bs_status s = bs_fba_decoder_receive(d, &f);
    if (s == BS_OK) received.push_back(f);
    else if (s == BS_AGAIN) std::this_thread::yield();
    else break;
  }
  sender.join();
  ExpectSame(received, *want, "shared handle");
  bs_fba_decoder_destroy(d);
}
