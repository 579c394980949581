// The FBA adaptive arithmetic coder, reviewed from outside: a reference frequency model and a
// reference encoder written here from fact sheet §10 (bit-exact comparison), adversarial
// round trips, segments separated by fixed-length fields (the 14-bit rewind), stuffing, a
// segment at the end of the buffer, and truncated / bit-flipped streams.
#include "bonestream/codec/arith_coder.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <random>
#include <utility>
#include <string>
#include <vector>

namespace bonestream::codec {
namespace {

// ---- reference model (fact sheet §10.2 / §10.3) ----
// Plain frequency counts with a Fenwick tree for the suffix sums C[j] (a different data
// structure from FrequencyModel's descending cumulative array).
struct RefModel {
  std::vector<uint32_t> f;
  std::vector<uint32_t> tree;  // Fenwick tree over f, 1-based
  explicit RefModel(int n) : f(static_cast<size_t>(n), 1u) { Rebuild(); }
  int size() const { return static_cast<int>(f.size()); }
  void Rebuild() {  // linear-time construction
    tree.assign(f.size() + 1, 0u);
    for (size_t i = 1; i < tree.size(); ++i) {
      tree[i] += f[i - 1];
      const size_t parent = i + (i & (~i + 1));
      if (parent < tree.size()) tree[parent] += tree[i];
    }
  }
  void Add(size_t i, uint32_t v) {
    for (size_t k = i + 1; k < tree.size(); k += k & (~k + 1)) tree[k] += v;
  }
  uint32_t Prefix(size_t count) const {  // f[0] + ... + f[count - 1]
    uint32_t sum = 0;
    for (size_t k = count; k > 0; k -= k & (~k + 1)) sum += tree[k];
    return sum;
  }
  uint32_t Cum(int j) const { return Prefix(f.size()) - Prefix(static_cast<size_t>(j)); }  // sum of f[j..n-1]
  void Update(int s) {
    if (Cum(0) >= 16383) {  // §10.3 says "equals"; the same for n < 16383 (see the header)
      for (uint32_t& x : f) x = (x + 1) / 2;
      Rebuild();
    }
    ++f[static_cast<size_t>(s)];
    Add(static_cast<size_t>(s), 1u);
  }
};

// ---- reference encoder (fact sheet §10.4 - §10.6), raw bits as 0/1 ----
struct RefEncoder {
  std::vector<int> bits;
  uint32_t low = 0, high = 65535, pending = 0;
  int zero_run = 0;
  int stuffed = 0;

  void Coded(int b) {
    if (zero_run == 22) {
      bits.push_back(1);
      ++stuffed;
      zero_run = 0;
    }
    bits.push_back(b);
    zero_run = b ? 0 : zero_run + 1;
  }
  void WithFollow(int b) {
    Coded(b);
    for (; pending > 0; --pending) Coded(!b);
  }
  void Interval(uint32_t c_hi, uint32_t c_lo, uint32_t total) {
    const uint32_t range = high - low + 1;
    high = low - 1 + range * c_hi / total;
    low = low + range * c_lo / total;
    for (;;) {
      if (high < 32768) {
        WithFollow(0);
      } else if (low >= 32768) {
        WithFollow(1);
        low -= 32768;
        high -= 32768;
      } else if (low >= 16384 && high < 49152) {
        ++pending;
        low -= 16384;
        high -= 16384;
      } else {
        break;
      }
      low *= 2;
      high = 2 * high + 1;
    }
  }
  void Flush() {
    ++pending;
    WithFollow(low < 16384 ? 0 : 1);
    low = 0;
    high = 65535;
    zero_run = 0;
  }
  void Fixed(uint32_t v, int n) {
    for (int i = n - 1; i >= 0; --i) bits.push_back(static_cast<int>((v >> i) & 1u));
  }
  // The uniform-alphabet symbol whose interval holds the middle of the register range.
  uint32_t CenterSymbol(uint32_t n) const {
    const uint32_t range = high - low + 1;
    const int64_t k = (static_cast<int64_t>(32768) - low) * n / range;  // C[s+1] near the middle
    const int64_t guess = static_cast<int64_t>(n) - 1 - k;
    for (int64_t s = std::max<int64_t>(0, guess - 3); s <= std::min<int64_t>(n - 1, guess + 3); ++s) {
      const uint32_t su = static_cast<uint32_t>(s);
      const uint32_t lo = low + range * (n - su - 1) / n, hi = low - 1 + range * (n - su) / n;
      if (lo <= 32768 && 32768 <= hi) return su;
    }
    return static_cast<uint32_t>(std::clamp<int64_t>(guess, 0, n - 1));
  }
  // A uniform (alphabet, symbol) next to the middle after which a flush would end the
  // segment in the longest run of zeros (pending bits resolved as 1 then 0 0 0 ...).
  std::pair<uint32_t, uint32_t> LongTailSymbol() const {
    std::pair<uint32_t, uint32_t> best{2, 0};
    int best_z = -1;
    for (uint32_t n = 16383; n > 2000; n -= 151) {
      const uint32_t c = CenterSymbol(n);
      for (int d = -3; d <= 3; ++d) {
        const int64_t s = static_cast<int64_t>(c) + d;
        if (s < 0 || s >= static_cast<int64_t>(n)) continue;
        RefEncoder t;
        t.low = low;
        t.high = high;
        t.pending = pending;
        t.zero_run = zero_run;
        t.Interval(n - static_cast<uint32_t>(s), n - static_cast<uint32_t>(s) - 1, n);
        t.Flush();
        const int z = t.TrailingZeros();
        if (z > best_z && z < static_cast<int>(t.bits.size())) {
          best_z = z;
          best = {n, static_cast<uint32_t>(s)};
        }
      }
    }
    return best;
  }
  int TrailingZeros() const {
    int z = 0;
    for (auto it = bits.rbegin(); it != bits.rend() && *it == 0; ++it) ++z;
    return z;
  }
};

std::vector<int> Bits(const BitWriter& w) {
  std::vector<int> b;
  for (uint64_t i = 0; i < w.bit_count(); ++i) b.push_back((w.bytes()[i / 8] >> (7 - i % 8)) & 1);
  return b;
}

// ---- a coded "stream": segments of symbols, each followed by a fixed-length field ----
struct Op {
  int model;       // index into Plan::model_sizes, or -1 for EncodeUniform
  uint32_t n;      // uniform alphabet size
  uint32_t symbol;
};
struct Segment {
  std::vector<Op> ops;
  uint32_t field = 0;
  int field_bits = 0;
};
struct Plan {
  std::vector<int> model_sizes;
  std::vector<Segment> segments;
};

struct Encoded {
  std::vector<uint8_t> bytes;
  uint64_t bit_count = 0;
  std::vector<uint64_t> segment_end;  // bit position right after each segment's flush
  RefEncoder ref;
  std::vector<int> trailing_zeros;  // of each segment's coded bits
  std::vector<uint32_t> model_cum_sum;  // checksum of the final models
};

Encoded Encode(const Plan& p) {
  Encoded e;
  BitWriter w;
  ArithEncoder enc(&w);
  std::vector<FrequencyModel> m;
  std::vector<RefModel> rm;
  for (int n : p.model_sizes) {
    m.emplace_back(n);
    rm.emplace_back(n);
  }
  for (const Segment& s : p.segments) {
    for (const Op& op : s.ops) {
      if (op.model >= 0) {
        FrequencyModel& fm = m[static_cast<size_t>(op.model)];
        RefModel& r = rm[static_cast<size_t>(op.model)];
        const int sym = static_cast<int>(op.symbol);
        enc.EncodeSymbol(sym, fm);
        e.ref.Interval(r.Cum(sym), r.Cum(sym + 1), r.Cum(0));
        fm.Update(sym);
        r.Update(sym);
      } else {
        enc.EncodeUniform(op.symbol, op.n);
        e.ref.Interval(op.n - op.symbol, op.n - op.symbol - 1, op.n);
      }
    }
    enc.Flush();
    e.ref.Flush();
    e.trailing_zeros.push_back(e.ref.TrailingZeros());
    e.segment_end.push_back(w.bit_count());
    w.WriteBits(s.field, s.field_bits);
    e.ref.Fixed(s.field, s.field_bits);
  }
  e.bit_count = w.bit_count();
  e.bytes = w.bytes();
  EXPECT_EQ(Bits(w), e.ref.bits) << "the encoder differs from the fact-sheet reference";
  return e;
}

struct DecodeOutcome {
  Status status;
  int wrong = 0;  // symbols or fields that differ from the plan
  std::vector<uint64_t> segment_end;
  uint64_t end_position = 0;
};

DecodeOutcome Decode(const Plan& p, const uint8_t* data, size_t size) {
  DecodeOutcome out;
  BitReader r(data, size);
  ArithDecoder dec(&r);
  std::vector<FrequencyModel> m;
  for (int n : p.model_sizes) m.emplace_back(n);
  auto fail = [&out](const Error& e) {
    out.status = e;
    return out;
  };
  for (const Segment& s : p.segments) {
    Status st = dec.StartSegment();
    if (!st.ok()) return fail(st.error());
    for (const Op& op : s.ops) {
      if (op.model >= 0) {
        FrequencyModel& fm = m[static_cast<size_t>(op.model)];
        Result<int> v = dec.DecodeSymbol(fm);
        if (!v.ok()) return fail(v.error());
        if (*v < 0 || *v >= fm.size()) return fail(MakeError(ErrorCode::kCorrupt, "symbol outside the model"));
        out.wrong += static_cast<uint32_t>(*v) != op.symbol ? 1 : 0;
        fm.Update(*v);
      } else {
        Result<uint32_t> v = dec.DecodeUniform(op.n);
        if (!v.ok()) return fail(v.error());
        if (*v >= op.n) return fail(MakeError(ErrorCode::kCorrupt, "uniform symbol outside the alphabet"));
        out.wrong += *v != op.symbol ? 1 : 0;
      }
    }
    st = dec.EndSegment();
    if (!st.ok()) return fail(st.error());
    out.segment_end.push_back(r.position());
    Result<uint32_t> f = r.ReadBits(s.field_bits);
    if (!f.ok()) return fail(f.error());
    out.wrong += *f != s.field ? 1 : 0;
  }
  out.end_position = r.position();
  return out;
}

void ExpectRoundTrip(const Plan& p, const Encoded& e) {
  const DecodeOutcome d = Decode(p, e.bytes.data(), e.bytes.size());
  ASSERT_TRUE(d.status.ok()) << d.status.error().ToString();
  EXPECT_EQ(d.wrong, 0);
  EXPECT_EQ(d.segment_end, e.segment_end);
  EXPECT_EQ(d.end_position, e.bit_count);
}

int MaxZeroRun(const std::vector<int>& bits, size_t from, size_t to) {
  int run = 0, best = 0;
  for (size_t i = from; i < to; ++i) {
    run = bits[i] ? 0 : run + 1;
    best = std::max(best, run);
  }
  return best;
}

// ---- tests ----

TEST(FrequencyModelTest, InitialStateIsUniform) {
  for (int n : {1, 2, 5, 3721, kArithMaxSymbols}) {
    FrequencyModel m(n);
    EXPECT_EQ(m.size(), n);
    EXPECT_EQ(m.total(), static_cast<uint32_t>(n));
    for (int j = 0; j <= n; ++j) ASSERT_EQ(m.cum(j), static_cast<uint32_t>(n - j));
  }
}

TEST(FrequencyModelTest, UpdatesMatchTheReferenceModel) {
  std::mt19937_64 rng(123);
  for (int n : {1, 2, 3, 17, 3721, kArithMaxSymbols}) {
    FrequencyModel m(n);
    RefModel r(n);
    // n = 16383 rescales on every update (its total cannot drop below 16383): fewer
    const int updates = n == kArithMaxSymbols ? 1000 : n > 1000 ? 30000 : 60000;
    const int favourite = static_cast<int>(rng() % static_cast<uint64_t>(n));
    for (int t = 0; t < updates; ++t) {
      // skewed: mostly one symbol, so the total hits 16383 again and again
      const int s = (rng() % 10 < 8) ? favourite : static_cast<int>(rng() % static_cast<uint64_t>(n));
      m.Update(s);
      r.Update(s);
      ASSERT_LE(m.total(), n == kArithMaxSymbols ? 16384u : 16383u);
      const bool check_all = n < 100 || t % 499 == 0 || t == updates - 1;
      if (check_all) {
        for (int j = 0; j <= n; ++j) ASSERT_EQ(m.cum(j), r.Cum(j)) << "n=" << n << " t=" << t << " j=" << j;
      } else {
        ASSERT_EQ(m.total(), r.Cum(0));
      }
    }
  }
}

TEST(ArithCoderTest, LongRunsForceRescalesAndStuffing) {
  Plan p;
  p.model_sizes = {2, 3721, 16383};
  Segment s;
  for (int i = 0; i < 6000; ++i) s.ops.push_back({0, 0, 1});     // bottom symbol: zeros
  for (int i = 0; i < 6000; ++i) s.ops.push_back({0, 0, 0});     // top symbol: ones
  for (int i = 0; i < 16000; ++i) s.ops.push_back({1, 0, 3720});  // rescales at 16383
  for (int i = 0; i < 800; ++i) s.ops.push_back({2, 0, 16382});
  for (int i = 0; i < 500; ++i) s.ops.push_back({-1, 16383, 16382});  // uniform bottom: 14 zeros each
  s.field = 0x2A;
  s.field_bits = 7;
  p.segments.push_back(s);
  const Encoded e = Encode(p);
  ExpectRoundTrip(p, e);
  EXPECT_GT(e.ref.stuffed, 100);  // long zero runs really were stuffed
  EXPECT_LE(MaxZeroRun(e.ref.bits, 0, e.segment_end[0]), 22);
}

TEST(ArithCoderTest, LargestAdaptiveAlphabetOverManyUpdates) {
  // n = 16383 starts at the maximal total; halving cannot lower it, and without a bound
  // the total would grow by one per symbol (past the 16385-wide smallest range after 2
  // updates, past 2^16 after ~50000) and symbols would get empty intervals.
  std::mt19937_64 rng(17);
  FrequencyModel m(kArithMaxSymbols);
  for (int i = 0; i < 100; ++i) {
    m.Update(static_cast<int>(rng() % 16383));
    ASSERT_LE(m.total(), 16384u);
  }
  Plan p;
  p.model_sizes = {kArithMaxSymbols};
  Segment s;
  for (int i = 0; i < 1000; ++i) {
    s.ops.push_back({0, 0, (i % 4 == 0) ? static_cast<uint32_t>(rng() % 16383) : static_cast<uint32_t>(i % 5)});
  }
  p.segments.push_back(s);
  const Encoded e = Encode(p);
  ExpectRoundTrip(p, e);
}

TEST(ArithCoderTest, AlternatingExtremes) {
  Plan p;
  p.model_sizes = {2, 3721, 16383};
  Segment s;
  for (int i = 0; i < 5000; ++i) {
    s.ops.push_back({1, 0, (i % 2) ? 3720u : 0u});
    if (i < 1000) s.ops.push_back({2, 0, (i % 2) ? 0u : 16382u});
    s.ops.push_back({0, 0, static_cast<uint32_t>(i % 2)});
    s.ops.push_back({-1, 16383, (i % 2) ? 16382u : 0u});
  }
  s.field_bits = 0;
  p.segments.push_back(s);
  const Encoded e = Encode(p);
  ExpectRoundTrip(p, e);
}

TEST(ArithCoderTest, UniformRandomSymbolsAllAlphabetSizes) {
  std::mt19937_64 rng(99);
  Plan p;
  p.model_sizes = {1, 2, 3, 3721, 16383};
  Segment s;
  for (int i = 0; i < 10000; ++i) {
    const int m = static_cast<int>(rng() % (i < 3000 ? 6 : 5)) - 1;  // the 16383 model: first 3000
    if (m < 0) {
      const uint32_t n = 1 + static_cast<uint32_t>(rng() % 16383);
      s.ops.push_back({-1, n, static_cast<uint32_t>(rng() % n)});
    } else {
      const int n = p.model_sizes[static_cast<size_t>(m)];
      s.ops.push_back({m, 0, static_cast<uint32_t>(rng() % static_cast<uint64_t>(n))});
    }
  }
  s.field = 1;
  s.field_bits = 1;
  p.segments.push_back(s);
  const Encoded e = Encode(p);
  ExpectRoundTrip(p, e);
  // an alphabet of one symbol costs nothing
  Plan one;
  one.model_sizes = {1};
  Segment s1;
  for (int i = 0; i < 30000; ++i) s1.ops.push_back({0, 0, 0});
  for (int i = 0; i < 100; ++i) s1.ops.push_back({-1, 1, 0});
  one.segments.push_back(s1);
  const Encoded e1 = Encode(one);
  EXPECT_EQ(e1.bit_count, 2u);  // the flush alone
  ExpectRoundTrip(one, e1);
}

// Segments back to back with fixed-length fields between them, some of them empty, some
// ending in long zero runs followed by fields built to look like (or not like) stuffing.
Plan ManySegments(uint64_t seed, int count, int* long_tails) {
  std::mt19937_64 rng(seed);
  Plan p;
  p.model_sizes = {2, 5, 3721};
  RefEncoder probe;  // tracks the coder state to steer symbols
  std::vector<RefModel> rm;
  for (int n : p.model_sizes) rm.emplace_back(n);
  *long_tails = 0;
  for (int k = 0; k < count; ++k) {
    Segment s;
    const int style = static_cast<int>(rng() % 4);
    const int len = static_cast<int>(rng() % 12);
    for (int i = 0; i < len; ++i) {
      Op op;
      if (style == 0) {  // adaptive random
        op.model = static_cast<int>(rng() % 3);
        op.n = 0;
        op.symbol = static_cast<uint32_t>(rng() % static_cast<uint64_t>(p.model_sizes[static_cast<size_t>(op.model)]));
      } else if (style == 1) {  // the bottom symbol (zeros)
        op = {0, 0, 1};
      } else {  // uniform, steered to the middle of the range: many pending bits
        op.model = -1;
        op.n = 16383;
        if (i == len - 1 && i > 0) {
          const auto [n, sym] = probe.LongTailSymbol();
          op.n = n;
          op.symbol = sym;
        } else {
          op.symbol = (style == 2 || i % 3 == 0) ? probe.CenterSymbol(op.n) : static_cast<uint32_t>(rng() % op.n);
        }
      }
      if (op.model >= 0) {
        RefModel& r = rm[static_cast<size_t>(op.model)];
        probe.Interval(r.Cum(static_cast<int>(op.symbol)), r.Cum(static_cast<int>(op.symbol) + 1), r.Cum(0));
        r.Update(static_cast<int>(op.symbol));
      } else {
        probe.Interval(op.n - op.symbol, op.n - op.symbol - 1, op.n);
      }
      s.ops.push_back(op);
    }
    probe.Flush();
    const int z = probe.TrailingZeros();
    if (z >= 8) {
      // The decoder expects a stuffing bit 22 - z bits into the field: put a 1 exactly there
      // (it must not be taken as stuffing after the rewind), or a 0 (a false "violation").
      ++*long_tails;
      s.field_bits = 32;
      const int ones_at = 22 - z;  // zeros first, then ones
      s.field = (rng() & 1) ? (0xFFFFFFFFu >> ones_at) : 0u;
    } else {
      s.field_bits = static_cast<int>(rng() % 33);
      const uint32_t mask = s.field_bits == 32 ? 0xFFFFFFFFu : ((1u << s.field_bits) - 1u);
      const int kind = static_cast<int>(rng() % 3);
      s.field = (kind == 0 ? 0u : kind == 1 ? 0xFFFFFFFFu : static_cast<uint32_t>(rng())) & mask;
    }
    probe.Fixed(s.field, s.field_bits);
    p.segments.push_back(s);
  }
  return p;
}

TEST(ArithCoderTest, SegmentsSeparatedByFixedFieldsRewindExactly) {
  int long_tails = 0;
  const Plan p = ManySegments(2024, 400, &long_tails);
  const Encoded e = Encode(p);
  ExpectRoundTrip(p, e);
  // the steering really produced segments ending in long zero runs, up to the §21.6 case
  const int max_tail = *std::max_element(e.trailing_zeros.begin(), e.trailing_zeros.end());
  std::printf("segments ending in >= 8 zeros: %d, longest: %d\n", long_tails, max_tail);
  EXPECT_GE(long_tails, 40);
  EXPECT_GE(max_tail, 18);
  // inside every segment, never more than 22 zeros in a row
  size_t start = 0;
  for (size_t k = 0; k < p.segments.size(); ++k) {
    EXPECT_LE(MaxZeroRun(e.ref.bits, start, e.segment_end[k]), 22) << "segment " << k;
    start = e.segment_end[k] + static_cast<size_t>(p.segments[k].field_bits);
  }
}

TEST(ArithCoderTest, SegmentEndingAtTheEndOfTheBuffer) {
  std::mt19937_64 rng(5);
  for (int trial = 0; trial < 200; ++trial) {
    Plan p;
    p.model_sizes = {3721};
    Segment s;
    const int len = static_cast<int>(rng() % 40);
    for (int i = 0; i < len; ++i) s.ops.push_back({0, 0, static_cast<uint32_t>(rng() % 3721)});
    p.segments.push_back(s);  // no field after the flush
    const Encoded e = Encode(p);
    ExpectRoundTrip(p, e);
    // also when the buffer is cut right after the last whole byte that holds coded bits
    ASSERT_EQ(e.bytes.size(), (e.bit_count + 7) / 8);
  }
  // a segment whose flush ends exactly on a byte boundary, then nothing
  for (int trial = 0; trial < 2000; ++trial) {
    Plan p;
    p.model_sizes = {2};
    Segment s;
    for (int i = 0; i < trial % 50; ++i) s.ops.push_back({0, 0, static_cast<uint32_t>((trial >> (i % 7)) & 1)});
    p.segments.push_back(s);
    const Encoded e = Encode(p);
    if (e.bit_count % 8 != 0) continue;
    ExpectRoundTrip(p, e);
  }
}

TEST(ArithDecoderTest, TruncatedStreamsAlwaysError) {
  int long_tails = 0;
  const Plan p = ManySegments(77, 60, &long_tails);
  const Encoded e = Encode(p);
  ExpectRoundTrip(p, e);
  for (size_t len = 0; len < e.bytes.size(); ++len) {
    const std::vector<uint8_t> cut(e.bytes.begin(), e.bytes.begin() + static_cast<std::ptrdiff_t>(len));
    const DecodeOutcome d = Decode(p, cut.data(), cut.size());
    EXPECT_FALSE(d.status.ok()) << "truncated to " << len << " of " << e.bytes.size() << " bytes";
  }
}

TEST(ArithDecoderTest, BitFlipsGiveErrorsOrWrongSymbolsNeverACrash) {
  int long_tails = 0;
  const Plan p = ManySegments(31337, 16, &long_tails);
  const Encoded e = Encode(p);
  ExpectRoundTrip(p, e);
  int errors = 0, wrong = 0, silent = 0;
  for (uint64_t bit = 0; bit < e.bit_count; ++bit) {
    std::vector<uint8_t> bad = e.bytes;
    bad[bit / 8] ^= static_cast<uint8_t>(0x80u >> (bit % 8));
    const DecodeOutcome d = Decode(p, bad.data(), bad.size());
    if (!d.status.ok()) {
      ++errors;
    } else if (d.wrong > 0) {
      ++wrong;
    } else {
      ++silent;
    }
  }
  // Most flips must show; a few flush bits have slack (any value in the final interval).
  EXPECT_GT(errors + wrong, static_cast<int>(e.bit_count * 9 / 10)) << errors << " " << wrong << " " << silent;
  // random garbage never crashes either
  std::mt19937_64 rng(8);
  for (int t = 0; t < 300; ++t) {
    std::vector<uint8_t> junk(1 + rng() % 64);
    for (uint8_t& b : junk) b = static_cast<uint8_t>(rng());
    if (t % 3 == 0) std::fill(junk.begin(), junk.end(), 0);  // endless zeros: stuffing errors
    (void)Decode(p, junk.data(), junk.size());
  }
}

TEST(ArithDecoderTest, MissingStuffingBitIsAnError) {
  // 23 coded zeros can only come from a corrupt stream: all-zero data decodes the bottom
  // symbol of a 16383-symbol alphabet (14 zero bits each) again and again, and the segment
  // must be rejected.
  Plan p;
  p.model_sizes = {2};
  Segment s;
  for (int i = 0; i < 200; ++i) s.ops.push_back({-1, 16383, 16382});
  s.field_bits = 8;
  p.segments.push_back(s);
  const std::vector<uint8_t> zeros(64, 0);
  const DecodeOutcome d = Decode(p, zeros.data(), zeros.size());
  EXPECT_FALSE(d.status.ok());
}

TEST(ArithDecoderTest, UniformAlphabetSizeIsChecked) {
  const uint8_t data[8] = {0x55, 0xAA, 0x55, 0xAA, 0, 0, 0, 0};
  BitReader r(data, sizeof(data));
  ArithDecoder d(&r);
  ASSERT_TRUE(d.StartSegment().ok());
  EXPECT_FALSE(d.DecodeUniform(0).ok());
  EXPECT_FALSE(d.DecodeUniform(16384).ok());
  EXPECT_TRUE(d.DecodeUniform(16383).ok());
}

}  // namespace
}  // namespace bonestream::codec

namespace bonestream::codec {
namespace {

// SPEC.md §3: "rescale if C[0] >= 16383". Below 16383 symbols the total reaches exactly 16383
// and the rescale happens on the next update (the FBA rule "C[0] = 16383"); at 16383 symbols
// every update rescales and the total stays 16384.
TEST(FrequencyModelTest, UpdateReportsEveryRescale) {
  FrequencyModel fba(3721);
  for (int t = 0; t < 16383 - 3721; ++t) ASSERT_FALSE(fba.Update(t % 3721)) << t;
  EXPECT_EQ(fba.total(), 16383u);
  EXPECT_TRUE(fba.Update(0));
  EXPECT_LE(fba.total(), 16383u);
  FrequencyModel widest(kArithMaxSymbols);
  for (int t = 0; t < 50; ++t) {
    ASSERT_TRUE(widest.Update((t * 7919) % kArithMaxSymbols)) << t;
    ASSERT_EQ(widest.total(), 16384u);
  }
}

// 10 uniform symbols at the bottom of 16383 values emit 14 coded zeros each: 140 zeros, so a
// stuffing bit before zeros 23, 45, 67, 89, 111 and 133 (6), then the flush "0 1".
TEST(ArithDecoderTest, CountsTheStuffingBitsItRemoves) {
  BitWriter w;
  ArithEncoder e(&w);
  for (int i = 0; i < 10; ++i) e.EncodeUniform(16382, 16383);
  e.Flush();
  w.WriteBits(0xFFFF, 16);  // fixed-length data after the segment: no zero run in the look-ahead
  const auto bytes = w.TakeBytes();
  BitReader r(bytes.data(), bytes.size());
  ArithDecoder d(&r);
  ASSERT_TRUE(d.StartSegment().ok());
  for (int i = 0; i < 10; ++i) {
    auto v = d.DecodeUniform(16383);
    ASSERT_TRUE(v.ok());
    ASSERT_EQ(*v, 16382u);
  }
  ASSERT_TRUE(d.EndSegment().ok());
  EXPECT_EQ(d.events().stuffing_bits, 6u);
  EXPECT_EQ(d.events().lookahead_zero_runs, 0u);
  EXPECT_EQ(r.position(), 140u + 6u + 2u);  // the segment's raw bits: zeros, stuffing, flush
  auto field = r.ReadBits(16);
  ASSERT_TRUE(field.ok());
  EXPECT_EQ(*field, 0xFFFFu);
}

}  // namespace
}  // namespace bonestream::codec
