#include "bonestream/codec/arith_coder.hpp"

#include <cassert>

namespace bonestream::codec {
namespace {
constexpr uint32_t kTop = 65535;
constexpr uint32_t kQ1 = 16384;
constexpr uint32_t kQ2 = 32768;
constexpr uint32_t kQ3 = 49152;
constexpr int kMaxZeroRun = 22;
constexpr int kLookAhead = 16;
constexpr int kRewind = 14;
}  // namespace

// ---- FrequencyModel ----------------------------------------------------------------------

void FrequencyModel::Reset(int n) {
  assert(n >= 1 && n <= kArithMaxSymbols);
  freq_.assign(static_cast<size_t>(n), 1u);
  cum_.resize(static_cast<size_t>(n) + 1);
  for (int j = 0; j <= n; ++j) cum_[static_cast<size_t>(j)] = static_cast<uint32_t>(n - j);
}

bool FrequencyModel::Update(int s) {
  const int n = size();
  assert(s >= 0 && s < n);
  // ">=" rather than "==": identical for n < kArithMaxSymbols (the total then never passes
  // 16383), and for n = kArithMaxSymbols, where halving all-1 counts cannot lower the total,
  // it keeps the total at 16384 instead of letting it grow past the coder's range.
  const bool rescale = cum_[0] >= static_cast<uint32_t>(kArithMaxFrequency);
  if (rescale) {
    uint32_t running = 0;
    for (int j = n - 1; j >= 0; --j) {
      freq_[static_cast<size_t>(j)] = (freq_[static_cast<size_t>(j)] + 1) / 2;
      running += freq_[static_cast<size_t>(j)];
      cum_[static_cast<size_t>(j)] = running;
    }
    cum_[static_cast<size_t>(n)] = 0;
  }
  ++freq_[static_cast<size_t>(s)];
  for (int j = 0; j <= s; ++j) ++cum_[static_cast<size_t>(j)];
  return rescale;
}

// ---- ArithEncoder ------------------------------------------------------------------------

void ArithEncoder::EmitBit(int bit) {
  if (zero_run_ == kMaxZeroRun) {
    out_->WriteBit(true);  // stuffing
    zero_run_ = 0;
  }
  out_->WriteBit(bit != 0);
  zero_run_ = bit ? 0 : zero_run_ + 1;
}

void ArithEncoder::EmitWithPending(int bit) {
  EmitBit(bit);
  for (; pending_ > 0; --pending_) EmitBit(!bit);
}

void ArithEncoder::EncodeInterval(uint32_t cum_hi, uint32_t cum_lo, uint32_t total) {
  const uint32_t range = high_ - low_ + 1;
  high_ = low_ - 1 + (range * cum_hi) / total;
  low_ = low_ + (range * cum_lo) / total;
  for (;;) {
    if (high_ < kQ2) {
      EmitWithPending(0);
    } else if (low_ >= kQ2) {
      EmitWithPending(1);
      low_ -= kQ2;
      high_ -= kQ2;
    } else if (low_ >= kQ1 && high_ < kQ3) {
      ++pending_;
      low_ -= kQ1;
      high_ -= kQ1;
    } else {
      break;
    }
    low_ = 2 * low_;
    high_ = 2 * high_ + 1;
  }
}

void ArithEncoder::EncodeSymbol(int symbol, const FrequencyModel& model) {
  assert(symbol >= 0 && symbol < model.size());
  EncodeInterval(model.cum(symbol), model.cum(symbol + 1), model.total());
}

void ArithEncoder::EncodeUniform(uint32_t symbol, uint32_t n) {
  assert(n >= 1 && n <= static_cast<uint32_t>(kArithMaxSymbols) && symbol < n);
  EncodeInterval(n - symbol, n - symbol - 1, n);
}

void ArithEncoder::Flush() {
  ++pending_;
  EmitWithPending(low_ < kQ1 ? 0 : 1);
  low_ = 0;
  high_ = kTop;
  zero_run_ = 0;
}

// ---- ArithDecoder ------------------------------------------------------------------------

[[gnu::always_inline]] inline int ArithDecoder::NextBit() {
  const uint64_t start = in_->position() + virtual_bits_;
  starts_[coded_bits_ % kLookAhead] = start;
  ++coded_bits_;
  if (zero_run_ < kMaxZeroRun && virtual_bits_ == 0) {  // the common case
    const int b = in_->ReadBitOrEnd();
    if (b >= 0) {
      zero_run_ = b ? 0 : zero_run_ + 1;
      return b;
    }
    ++virtual_bits_;
    ++zero_run_;
    return 0;
  }
  auto raw = [this]() -> int {
    const int b = in_->ReadBitOrEnd();
    if (b < 0) {
      ++virtual_bits_;
      return 0;
    }
    return b;
  };
  int bit = raw();
  if (zero_run_ == kMaxZeroRun) {
    last_check_ = coded_bits_ - 1;
    last_check_dropped_ = bit == 1;
    if (bit == 1) {
      zero_run_ = 0;
      ++segment_drops_;
      bit = raw();  // the stuffing bit is dropped
    } else if (virtual_bits_ == 0) {
      // A 0 where the encoder must have stuffed a 1. Inside the 14 look-ahead bits this can
      // be the fixed-length data that follows the segment, so only a violation that turns
      // out to lie inside the segment is an error (checked in EndSegment).
      if (first_violation_ == kNoViolation) first_violation_ = coded_bits_ - 1;
    }
  }
  zero_run_ = bit ? 0 : zero_run_ + 1;
  return bit;
}

Status ArithDecoder::StartSegment() {
  low_ = 0;
  high_ = kTop;
  code_ = 0;
  zero_run_ = 0;
  virtual_bits_ = 0;
  coded_bits_ = 0;
  first_violation_ = kNoViolation;
  segment_drops_ = 0;
  last_check_ = kNoViolation;
  last_check_dropped_ = false;
  for (int i = 0; i < kLookAhead; ++i) code_ = (code_ << 1) | static_cast<uint32_t>(NextBit());
  return Status::Ok();
}

uint32_t ArithDecoder::Target(uint32_t total) const {
  const uint32_t range = high_ - low_ + 1;
  return ((code_ - low_ + 1) * total - 1) / range;
}

void ArithDecoder::Narrow(uint32_t cum_hi, uint32_t cum_lo, uint32_t total) {
  const uint32_t range = high_ - low_ + 1;
  high_ = low_ - 1 + (range * cum_hi) / total;
  low_ = low_ + (range * cum_lo) / total;
  for (;;) {
    if (high_ < kQ2) {
      // nothing to subtract
    } else if (low_ >= kQ2) {
      code_ -= kQ2;
      low_ -= kQ2;
      high_ -= kQ2;
    } else if (low_ >= kQ1 && high_ < kQ3) {
      code_ -= kQ1;
      low_ -= kQ1;
      high_ -= kQ1;
    } else {
      break;
    }
    low_ = 2 * low_;
    high_ = 2 * high_ + 1;
    code_ = 2 * code_ + static_cast<uint32_t>(NextBit());
  }
}

Result<int> ArithDecoder::DecodeSymbol(const FrequencyModel& model) {
  if (code_ < low_ || code_ > high_) {
    return MakeError(ErrorCode::kCorrupt, in_->Where() + "arithmetic decoder lost its interval");
  }
  const uint32_t target = Target(model.total());
  if (target >= model.total()) {
    return MakeError(ErrorCode::kCorrupt, in_->Where() + "arithmetic code value outside the model");
  }
  // first k >= 1 with C[k] <= target (C descending): binary search
  int lo = 1, hi = model.size();
  while (lo < hi) {
    const int mid = (lo + hi) / 2;
    if (model.cum(mid) <= target) hi = mid; else lo = mid + 1;
  }
  const int k = lo;
  Narrow(model.cum(k - 1), model.cum(k), model.total());
  return k - 1;
}

Result<uint32_t> ArithDecoder::DecodeUniform(uint32_t n) {
  if (n < 1 || n > static_cast<uint32_t>(kArithMaxSymbols)) {
    return MakeError(ErrorCode::kInvalidArgument, in_->Where() + "uniform alphabet size out of range");
  }
  if (code_ < low_ || code_ > high_) {
    return MakeError(ErrorCode::kCorrupt, in_->Where() + "arithmetic decoder lost its interval");
  }
  const uint32_t target = Target(n);
  if (target >= n) return MakeError(ErrorCode::kCorrupt, in_->Where() + "arithmetic code value outside the model");
  // C[k] = n - k <= target  ->  k >= n - target
  const uint32_t k = n - target;
  Narrow(n - (k - 1), n - k, n);
  return k - 1;
}

Status ArithDecoder::EndSegment() {
  // The decoder has read kRewind coded bits more than the encoder wrote for the segment.
  const uint64_t target = starts_[(coded_bits_ - kRewind) % kLookAhead];
  if (first_violation_ != kNoViolation && first_violation_ < coded_bits_ - kRewind) {
    return MakeError(ErrorCode::kCorrupt, in_->Where() + "zero-run stuffing error in an arithmetic-coded segment");
  }
  if (target > in_->size_bits()) {
    return MakeError(ErrorCode::kTruncated, in_->Where() + "the data ends inside an arithmetic-coded segment");
  }
  const bool in_lookahead = last_check_ != kNoViolation && last_check_ >= coded_bits_ - kRewind;
  events_.stuffing_bits += segment_drops_ - (in_lookahead && last_check_dropped_ ? 1 : 0);
  if (in_lookahead) ++events_.lookahead_zero_runs;
  return in_->Rewind(in_->position() - target);
}

}  // namespace bonestream::codec
