// The fast entropy coder (rANS, SPEC.md §10.2): hand-computed model updates and streams, a
// reference decoder written here from the SPEC text (two 64-bit states selected by the value
// number, linear symbol search, floor division), round trips of random symbols and value
// boundaries over every context pattern, and truncated / damaged segments.
#include "bonestream/codec/rans_coder.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <random>
#include <vector>

namespace bonestream::codec {
namespace {

// ---- reference (SPEC.md §10.2, written from the text) ----
struct RefModel {
  int64_t c[17];
  RefModel() {
    for (int i = 0; i <= 16; ++i) c[i] = 2048 * i;
  }
  void Update(int s) {
    for (int i = 1; i <= 15; ++i) {
      const int64_t t = i <= s ? i : 32768 - 16 + i;
      c[i] += static_cast<int64_t>(std::floor(static_cast<double>(t - c[i]) / 16.0));
    }
  }
};

// SPEC §10.2: states X[0] (the segment's bytes 0..3, big-endian) and X[1] (bytes 4..7);
// the symbols of value j use X[j mod 2]; every renormalization reads the one byte sequence.
struct RefDecoder {
  const std::vector<uint8_t>& d;
  size_t p = 0;
  uint64_t xs[2] = {0, 0};
  uint64_t value = 0;  // j
  bool past_end = false;
  explicit RefDecoder(const std::vector<uint8_t>& data) : d(data) {
    for (int k = 0; k < 2; ++k) {
      for (int i = 0; i < 4; ++i) xs[k] = xs[k] * 256 + Byte();
    }
  }
  uint64_t& X() { return xs[value % 2]; }
  void NextValue() { ++value; }
  uint64_t Byte() {
    if (p < d.size()) return d[p++];
    past_end = true;
    return 0;
  }
  void Renorm() {
    uint64_t& x = X();
    while (x < (uint64_t{1} << 23)) x = x * 256 + Byte();
  }
  // the symbol s with C[s] <= slot < C[s+1], by linear search
  int Get(RefModel& m) {
    uint64_t& x = X();
    const uint64_t slot = x % 32768;
    int s = 0;
    while (!(static_cast<uint64_t>(m.c[s]) <= slot && slot < static_cast<uint64_t>(m.c[s + 1]))) ++s;
    x = static_cast<uint64_t>(m.c[s + 1] - m.c[s]) * (x / 32768) + slot - static_cast<uint64_t>(m.c[s]);
    Renorm();
    m.Update(s);
    return s;
  }
  uint32_t GetRaw(int n) {  // a symbol of frequency 2^(15-n) starting at v * 2^(15-n)
    const uint64_t f = uint64_t{1} << (15 - n);
    uint64_t& x = X();
    const uint64_t slot = x % 32768;
    const uint64_t v = slot / f;
    x = f * (x / 32768) + slot - v * f;
    Renorm();
    return static_cast<uint32_t>(v);
  }
};

TEST(RansModel, UpdateMatchesHandComputedValues) {
  RansModel m;
  EXPECT_EQ(m.cdf[0], 0);
  EXPECT_EQ(m.cdf[8], 16384);
  EXPECT_EQ(m.cdf[16], 32768);
  m.Update(0);
  // i = 1 <= s? no (s = 0): every i moves up toward 32752 + i
  EXPECT_EQ(m.cdf[1], 2048 + (32753 - 2048) / 16);          // 3967
  EXPECT_EQ(m.cdf[2], 4096 + (32754 - 4096) / 16);          // 5887
  m.Reset();
  m.Update(3);
  EXPECT_EQ(m.cdf[1], 2048 - 128);  // 2048 + floor((1 - 2048) / 16) = 2048 - 128
  EXPECT_EQ(m.cdf[3], 6144 - 384);  // floor(-6141 / 16) = -384
  EXPECT_EQ(m.cdf[4], 8192 + (32756 - 8192) / 16);  // 9727
  EXPECT_EQ(m.Find(0), 0);
  EXPECT_EQ(m.Find(m.cdf[3] - 1u), 2);
  EXPECT_EQ(m.Find(m.cdf[3]), 3);
  EXPECT_EQ(m.Find(32767), 15);
}

TEST(RansModel, IntervalsStayPositiveUnderAnySequence) {
  std::mt19937 rng(7);
  RansModel m;
  RefModel ref;
  for (int n = 0; n < 200000; ++n) {
    // long runs of one symbol drive the others to their minimum of 1
    const int s = n < 100000 ? 15 : (n < 150000 ? 0 : static_cast<int>(rng() % 16));
    m.Update(s);
    ref.Update(s);
    for (int i = 0; i < 16; ++i) ASSERT_GE(m.cdf[i + 1] - m.cdf[i], 1) << n;
    for (int i = 0; i <= 16; ++i) ASSERT_EQ(m.cdf[i], ref.c[i]) << n << " " << i;
  }
}

TEST(RansCoder, RawSymbolStreamIsTheHandComputedBytes) {
  // From x = 2^23: an 8-bit raw symbol 0xAB (f = 128, start = 0xAB * 128): x >= 2^16 * 128
  // emits byte 00 and leaves 2^15; x = (2^15 / 128) * 2^15 + 0xAB * 128 = 0x805580. Value 0:
  // state 0 (the first 4 bytes); state 1 untouched at 2^23 (the next 4); then the byte 00.
  RansEncoder e;
  e.PutRaw(0xAB, 8);
  std::vector<uint8_t> out;
  e.Finish(&out);
  EXPECT_EQ(out, (std::vector<uint8_t>{0x00, 0x80, 0x55, 0x80, 0x00, 0x80, 0x00, 0x00, 0x00}));
  RansDecoder d;
  ASSERT_TRUE(d.Start(out.data(), out.size()));
  EXPECT_EQ(d.GetRaw(8), 0xABu);
  EXPECT_EQ(d.Finish(), RansDecoder::End::kOk);
  // the same symbol as value 1: state 1 carries it
  RansEncoder second;
  second.NextValue();
  second.PutRaw(0xAB, 8);
  out.clear();
  second.Finish(&out);
  EXPECT_EQ(out, (std::vector<uint8_t>{0x00, 0x80, 0x00, 0x00, 0x00, 0x80, 0x55, 0x80, 0x00}));
  // value 0 = 0xAB, value 1 = 0xCD (0x806680 in state 1): coded backwards, value 1's byte 00
  // is output first, so it is read last
  RansEncoder two;
  two.PutRaw(0xAB, 8);
  two.NextValue();
  two.PutRaw(0xCD, 8);
  out.clear();
  two.Finish(&out);
  EXPECT_EQ(out, (std::vector<uint8_t>{0x00, 0x80, 0x55, 0x80, 0x00, 0x80, 0x66, 0x80, 0x00, 0x00}));
  ASSERT_TRUE(d.Start(out.data(), out.size()));
  EXPECT_EQ(d.GetRaw(8), 0xABu);
  d.NextValue();
  EXPECT_EQ(d.GetRaw(8), 0xCDu);
  EXPECT_EQ(d.Finish(), RansDecoder::End::kOk);
  // no symbol at all: the two states alone
  RansEncoder empty;
  std::vector<uint8_t> eight;
  empty.Finish(&eight);
  EXPECT_EQ(eight, (std::vector<uint8_t>{0x00, 0x80, 0x00, 0x00, 0x00, 0x80, 0x00, 0x00}));
}

struct Op {
  int kind;  // 0 adaptive (model index), 1 raw, 2 wide
  int model_or_bits;
  uint64_t value;
  bool next_value;  // the last symbol of its value: the next op starts the next value
};

std::vector<Op> RandomOps(std::mt19937_64& rng, size_t n, int models, int pattern) {
  std::vector<Op> ops;
  std::geometric_distribution<int> geo(pattern == 0 ? 0.5 : 0.05);
  for (size_t i = 0; i < n; ++i) {
    const int kind = static_cast<int>(rng() % 5) < 3 ? 0 : static_cast<int>(rng() % 2) + 1;
    if (kind == 0) {
      // pattern 0: skewed symbols in a round-robin of contexts; 1: near-uniform, random
      // contexts; 2: one symbol only (the extremes of the model)
      const int model = pattern == 0 ? static_cast<int>(i % static_cast<size_t>(models)) : static_cast<int>(rng() % static_cast<uint64_t>(models));
      const int s = pattern == 2 ? (model % 2 ? 15 : 0) : std::min(geo(rng), 15);
      ops.push_back({0, model, static_cast<uint64_t>(s), false});
    } else if (kind == 1) {
      const int bits = static_cast<int>(rng() % 15) + 1;
      ops.push_back({1, bits, rng() & ((uint64_t{1} << bits) - 1), false});
    } else {
      const int bits = static_cast<int>(rng() % 65);
      ops.push_back({2, bits, bits == 64 ? rng() : rng() & ((uint64_t{1} << bits) - 1), false});
    }
    // values of 1 to about 4 symbols (as tokens with their raw bits); a few empty values
    // (an intra value of 0 bits) between them
    ops.back().next_value = rng() % 5 < 2;
    if (rng() % 50 == 0) ops.push_back({2, 0, 0, true});
  }
  return ops;
}

std::vector<uint8_t> EncodeOps(const std::vector<Op>& ops, int models) {
  std::vector<RansModel> m(static_cast<size_t>(models));
  RansEncoder e;
  for (const Op& op : ops) {
    if (op.kind == 0) e.Put(static_cast<int>(op.value), m[static_cast<size_t>(op.model_or_bits)]);
    if (op.kind == 1) e.PutRaw(static_cast<uint32_t>(op.value), op.model_or_bits);
    if (op.kind == 2) e.PutWide(op.value, op.model_or_bits);
    if (op.next_value) e.NextValue();
  }
  std::vector<uint8_t> out;
  e.Finish(&out);
  return out;
}

TEST(RansCoder, RandomSymbolsRoundTripBitExactAgainstTheReference) {
  std::mt19937_64 rng(2026);
  for (int pattern = 0; pattern < 3; ++pattern) {
    for (int trial = 0; trial < 20; ++trial) {
      const int models = 1 + static_cast<int>(rng() % 40);
      const auto ops = RandomOps(rng, 1 + rng() % 3000, models, pattern);
      const auto bytes = EncodeOps(ops, models);
      std::vector<RansModel> m(static_cast<size_t>(models));
      std::vector<RefModel> rm(static_cast<size_t>(models));
      RansDecoder d;
      ASSERT_TRUE(d.Start(bytes.data(), bytes.size()));
      RefDecoder ref(bytes);
      for (size_t i = 0; i < ops.size(); ++i) {
        const Op& op = ops[i];
        uint64_t got = 0, want_ref = 0;
        if (op.kind == 0) {
          got = static_cast<uint64_t>(d.Get(m[static_cast<size_t>(op.model_or_bits)]));
          want_ref = static_cast<uint64_t>(ref.Get(rm[static_cast<size_t>(op.model_or_bits)]));
        } else if (op.kind == 1) {
          got = d.GetRaw(op.model_or_bits);
          want_ref = ref.GetRaw(op.model_or_bits);
        } else {
          got = d.GetWide(op.model_or_bits);
          for (int n = op.model_or_bits; n > 0;) {
            const int chunk = (n - 1) % 15 + 1;
            n -= chunk;
            want_ref = (want_ref << chunk) | ref.GetRaw(chunk);
          }
        }
        if (op.next_value) {
          d.NextValue();
          ref.NextValue();
        }
        ASSERT_EQ(got, op.value) << "pattern " << pattern << " trial " << trial << " op " << i;
        ASSERT_EQ(want_ref, op.value) << "reference, op " << i;
      }
      EXPECT_EQ(d.Finish(), RansDecoder::End::kOk);
      EXPECT_EQ(ref.xs[0], uint64_t{1} << 23);
      EXPECT_EQ(ref.xs[1], uint64_t{1} << 23);
      EXPECT_EQ(ref.p, bytes.size());
      EXPECT_FALSE(ref.past_end);
    }
  }
}

TEST(RansCoder, SkewedSymbolsCostLittle) {
  // 10000 zeros from one model: the adapted model gives symbol 0 about (32768 - 15) / 32768,
  // so the segment is a few bytes beyond the 8 of the two states.
  RansModel m;
  RansEncoder e;
  for (int i = 0; i < 10000; ++i) e.Put(0, m);
  std::vector<uint8_t> out;
  e.Finish(&out);
  EXPECT_LT(out.size(), 8u + 40u);
}

std::vector<uint8_t> Cut(const std::vector<uint8_t>& bytes, size_t n) {
  // a copy of exactly n bytes: any read beyond would be caught by ASan
  return std::vector<uint8_t>(bytes.begin(), bytes.begin() + static_cast<std::ptrdiff_t>(n));
}

RansDecoder::End DecodeOps(const std::vector<Op>& ops, int models, const std::vector<uint8_t>& data) {
  std::vector<RansModel> m(static_cast<size_t>(models));
  RansDecoder d;
  if (!d.Start(data.data(), data.size())) return RansDecoder::End::kBadState;
  for (const Op& op : ops) {
    if (op.kind == 0) d.Get(m[static_cast<size_t>(op.model_or_bits)]);
    if (op.kind == 1) d.GetRaw(op.model_or_bits);
    if (op.kind == 2) d.GetWide(op.model_or_bits);
    if (op.next_value) d.NextValue();
  }
  return d.Finish();
}

TEST(RansCoder, TruncatedSegmentsAreReportedNeverReadPastTheEnd) {
  std::mt19937_64 rng(99);
  const int models = 8;
  const auto ops = RandomOps(rng, 400, models, 0);
  const auto bytes = EncodeOps(ops, models);
  ASSERT_EQ(DecodeOps(ops, models, bytes), RansDecoder::End::kOk);
  for (size_t n = 0; n < bytes.size(); ++n) EXPECT_NE(DecodeOps(ops, models, Cut(bytes, n)), RansDecoder::End::kOk) << n;
  std::vector<uint8_t> longer = bytes;
  longer.push_back(0);
  EXPECT_EQ(DecodeOps(ops, models, longer), RansDecoder::End::kTrailing);
}

// The fast calls (GetFast / GetRawFast whenever fast_ok(), on a zero-padded copy: the
// decoder's value loop) give the symbols, final state, end status and consumed count of the
// checked calls on the bare segment: whole, cut at every length, and with trailing data.
struct DecodeResult {
  std::vector<uint64_t> symbols;
  RansDecoder::End end;
  size_t consumed;
  bool operator==(const DecodeResult&) const = default;
};
DecodeResult DecodeOpsWith(const std::vector<Op>& ops, int models, const std::vector<uint8_t>& data, bool fast) {
  std::vector<RansModel> m(static_cast<size_t>(models));
  std::vector<uint8_t> padded = data;
  padded.resize(data.size() + 32, 0);
  const uint8_t* base = fast ? padded.data() : data.data();
  RansDecoder d;
  DecodeResult r;
  if (!(fast ? d.Start(base, data.size(), padded.size()) : d.Start(base, data.size()))) return {{}, RansDecoder::End::kBadState, 0};
  for (const Op& op : ops) {
    const bool f = fast && d.fast_ok();
    if (op.kind == 0) r.symbols.push_back(static_cast<uint64_t>(f ? d.GetFast(m[static_cast<size_t>(op.model_or_bits)]) : d.Get(m[static_cast<size_t>(op.model_or_bits)])));
    if (op.kind == 1) r.symbols.push_back(f ? d.GetRawFast(op.model_or_bits) : d.GetRaw(op.model_or_bits));
    if (op.kind == 2) r.symbols.push_back(d.GetWide(op.model_or_bits));
    if (op.next_value) d.NextValue();
  }
  r.end = d.Finish();
  r.consumed = d.consumed(base);
  return r;
}

TEST(RansCoder, FastCallsOnAPaddedCopyDecodeAsTheCheckedCalls) {
  std::mt19937_64 rng(7);
  const int models = 8;
  for (int pattern = 0; pattern < 2; ++pattern) {
    const auto ops = RandomOps(rng, 300, models, pattern);
    const auto bytes = EncodeOps(ops, models);
    const DecodeResult whole = DecodeOpsWith(ops, models, bytes, false);
    ASSERT_EQ(whole.end, RansDecoder::End::kOk);
    EXPECT_EQ(DecodeOpsWith(ops, models, bytes, true), whole);
    for (size_t n = kRansHeadBytes; n < bytes.size(); ++n) {
      const DecodeResult want = DecodeOpsWith(ops, models, Cut(bytes, n), false);
      EXPECT_NE(want.end, RansDecoder::End::kOk);
      EXPECT_EQ(DecodeOpsWith(ops, models, Cut(bytes, n), true), want) << n;
    }
    std::vector<uint8_t> longer = bytes;
    longer.push_back(7);
    EXPECT_EQ(DecodeOpsWith(ops, models, longer, true), DecodeOpsWith(ops, models, longer, false));
  }
}

// The decoder's value loop reads the raw bits of token 0 as GetRawFast(0) (no branch): zero
// raw bits must give 0 and change nothing, anywhere in a segment, checked or fast.
TEST(RansCoder, ZeroRawBitsGiveZeroAndLeaveTheDecodeUnchanged) {
  std::mt19937_64 rng(5);
  const int models = 8;
  const auto ops = RandomOps(rng, 300, models, 0);
  const auto bytes = EncodeOps(ops, models);
  const DecodeResult want = DecodeOpsWith(ops, models, bytes, true);
  ASSERT_EQ(want.end, RansDecoder::End::kOk);
  std::vector<uint8_t> padded = bytes;
  padded.resize(bytes.size() + 32, 0);
  std::vector<RansModel> m(static_cast<size_t>(models));
  RansDecoder d;
  ASSERT_TRUE(d.Start(padded.data(), bytes.size(), padded.size()));
  DecodeResult got;
  for (const Op& op : ops) {
    const bool f = d.fast_ok();
    EXPECT_EQ(f ? d.GetRawFast(0) : d.GetRaw(0), 0u);
    if (op.kind == 0) got.symbols.push_back(static_cast<uint64_t>(f ? d.GetFast(m[static_cast<size_t>(op.model_or_bits)]) : d.Get(m[static_cast<size_t>(op.model_or_bits)])));
    if (op.kind == 1) got.symbols.push_back(f ? d.GetRawFast(op.model_or_bits) : d.GetRaw(op.model_or_bits));
    if (op.kind == 2) got.symbols.push_back(d.GetWide(op.model_or_bits));
    EXPECT_EQ(d.GetRaw(0), 0u);
    if (op.next_value) d.NextValue();
  }
  got.end = d.Finish();
  got.consumed = d.consumed(padded.data());
  EXPECT_EQ(got, want);
}

// The value loop's GetTokenAndRawFast (a token, then `token` raw bits unless it is the
// escape 15, both renormalizations from one 8-byte read) against the checked calls Get then
// GetRaw on the bare segment: symbols, end status and consumed bytes, for segments of
// value-shaped symbols (token k of a skewed or near-uniform distribution over several
// models, its k raw bits, an escape's 5 raw bits), whole, cut at every length and with
// trailing data.
TEST(RansCoder, TokenAndRawInOneStepDecodesAsGetThenGetRaw) {
  std::mt19937_64 rng(11);
  const int models = 6;
  for (int pattern = 0; pattern < 3; ++pattern) {
    std::geometric_distribution<int> geo(pattern == 0 ? 0.3 : 0.08);
    std::vector<int> tokens, model_of;
    std::vector<uint32_t> raws;
    std::vector<RansModel> em(static_cast<size_t>(models));
    RansEncoder e;
    for (int i = 0; i < 400; ++i) {
      const int model = pattern == 1 ? static_cast<int>(rng() % models) : i % models;
      const int token = pattern == 2 ? (i % 7 == 0 ? 15 : 14) : std::min(geo(rng), 15);
      const int bits = token == 15 ? 5 : token;
      const uint32_t raw = bits == 0 ? 0 : static_cast<uint32_t>(rng() & ((1u << bits) - 1));
      e.Put(token, em[static_cast<size_t>(model)]);
      if (bits > 0) e.PutRaw(raw, bits);
      e.NextValue();
      tokens.push_back(token);
      model_of.push_back(model);
      raws.push_back(raw);
    }
    std::vector<uint8_t> bytes;
    e.Finish(&bytes);
    auto decode = [&](const std::vector<uint8_t>& data, bool fast) {
      std::vector<RansModel> m(static_cast<size_t>(models));
      std::vector<uint8_t> padded = data;
      padded.resize(data.size() + 32, 0);
      const uint8_t* base = fast ? padded.data() : data.data();
      RansDecoder d;
      DecodeResult r;
      if (!(fast ? d.Start(base, data.size(), padded.size()) : d.Start(base, data.size()))) return DecodeResult{{}, RansDecoder::End::kBadState, 0};
      for (size_t i = 0; i < tokens.size(); ++i) {
        RansModel& model = m[static_cast<size_t>(model_of[i])];
        int token;
        uint32_t raw = 0;
        if (fast && d.fast_ok()) {
          token = d.GetTokenAndRawFast(model, 15, &raw);
          if (token == 15) raw = d.GetRaw(5);
        } else {
          token = d.Get(model);
          raw = d.GetRaw(token == 15 ? 5 : token);
        }
        r.symbols.push_back(static_cast<uint64_t>(token) << 32 | raw);
        d.NextValue();
      }
      r.end = d.Finish();
      r.consumed = d.consumed(base);
      return r;
    };
    const DecodeResult whole = decode(bytes, false);
    ASSERT_EQ(whole.end, RansDecoder::End::kOk) << pattern;
    for (size_t i = 0; i < tokens.size(); ++i) {
      ASSERT_EQ(whole.symbols[i], static_cast<uint64_t>(tokens[i]) << 32 | raws[i]) << pattern << " " << i;
    }
    EXPECT_EQ(decode(bytes, true), whole) << pattern;
    for (size_t n = kRansHeadBytes; n < bytes.size(); ++n) EXPECT_EQ(decode(Cut(bytes, n), true), decode(Cut(bytes, n), false)) << n;
    std::vector<uint8_t> longer = bytes;
    longer.push_back(9);
    EXPECT_EQ(decode(longer, true), decode(longer, false));
  }
}

TEST(RansCoder, DamageInAdaptiveSymbolsIsCaughtByTheFinalState) {
  // Raw bits are stored as they are (a flipped raw bit is another valid value); a flip under
  // adaptive symbols changes the state for good, so the final-state check catches it.
  std::mt19937_64 rng(98);
  const int models = 4;
  std::vector<Op> ops;
  for (int i = 0; i < 1500; ++i) {
    ops.push_back({0, i % models, static_cast<uint64_t>(std::min<int>(static_cast<int>(rng() % 8), 15)), i % 3 == 2});
  }
  const auto bytes = EncodeOps(ops, models);
  int detected = 0;
  for (size_t i = 0; i < bytes.size(); ++i) {
    std::vector<uint8_t> bad = bytes;
    bad[i] ^= static_cast<uint8_t>(1u << (i % 8));
    detected += DecodeOps(ops, models, bad) != RansDecoder::End::kOk;
  }
  EXPECT_GE(detected * 100, static_cast<int>(bytes.size()) * 99) << detected << " of " << bytes.size();
}


// Chained states (SPEC.md §10.2, entropy_coder 2): segments coded last first, each from the
// next one's initial states, decode one after the other from the carried states; cut at
// value boundaries of even index, the chain is byte for byte the single segment of all the
// symbols (the same rANS stream, cut where each unit's symbols end).
TEST(RansCoder, ChainedSegmentsAreOneStreamCutAtUnitBoundaries) {
  std::mt19937 rng(91);
  constexpr int kUnits = 5;
  std::vector<std::vector<std::pair<int, int>>> units(kUnits);  // (symbol, raw bits) per value
  for (auto& u : units) {
    const int values = 2 * static_cast<int>(rng() % 40);  // even (0 too): lanes line up
    for (int v = 0; v < values; ++v) u.push_back({static_cast<int>(rng() % 16), static_cast<int>(rng() % 16)});
  }
  auto record = [](RansEncoder& e, RansModel& m, const std::vector<std::pair<int, int>>& values) {
    for (const auto& [s, raw] : values) {
      e.Put(s, m);
      e.PutRaw(static_cast<uint32_t>(raw), 4);
      e.NextValue();
    }
  };
  // the whole stream as one segment
  RansModel whole_model;
  RansEncoder whole;
  for (const auto& u : units) record(whole, whole_model, u);
  std::vector<uint8_t> single;
  whole.Finish(&single);
  // the chain: models forward, segments backward
  RansModel m;
  std::vector<RansEncoder> enc(kUnits);
  for (int k = 0; k < kUnits; ++k) record(enc[static_cast<size_t>(k)], m, units[static_cast<size_t>(k)]);
  std::vector<std::vector<uint8_t>> seg(kUnits);
  uint32_t states[kRansStates] = {kRansLow, kRansLow};
  for (int k = kUnits; k-- > 0;) enc[static_cast<size_t>(k)].FinishChained(states, k == 0, &seg[static_cast<size_t>(k)]);
  std::vector<uint8_t> joined;
  for (const auto& s : seg) joined.insert(joined.end(), s.begin(), s.end());
  EXPECT_EQ(joined, single);
  // decoding unit by unit from the carried states
  RansModel dm;
  uint32_t carry[kRansStates];
  for (int k = 0; k < kUnits; ++k) {
    const auto& s = seg[static_cast<size_t>(k)];
    RansDecoder d;
    if (k == 0) {
      ASSERT_TRUE(d.Start(s.data(), s.size()));
    } else {
      d.StartChained(s.data(), s.size(), s.size(), carry);
    }
    for (const auto& [sym, raw] : units[static_cast<size_t>(k)]) {
      ASSERT_EQ(d.Get(dm), sym) << k;
      ASSERT_EQ(d.GetRaw(4), static_cast<uint32_t>(raw)) << k;
      d.NextValue();
    }
    if (k + 1 < kUnits) {
      ASSERT_EQ(d.FinishCarry(units[static_cast<size_t>(k)].size(), carry), RansDecoder::End::kOk) << k;
    } else {
      EXPECT_EQ(d.Finish(), RansDecoder::End::kOk);
    }
  }
}

}  // namespace
}  // namespace bonestream::codec
