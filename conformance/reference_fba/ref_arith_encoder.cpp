#include "ref_arith_encoder.hpp"

namespace bonestream::conformance::reference_fba {

namespace {
constexpr long kQ1 = 16384, kQ2 = 32768, kQ3 = 49152;
constexpr int kMaxFrequency = 16383;
constexpr int kZeroRunLimit = 22;
}  // namespace

RefModel::RefModel(int n) : freq(static_cast<size_t>(n), 1), cum(static_cast<size_t>(n) + 1) {
  for (int j = 0; j <= n; ++j) cum[static_cast<size_t>(j)] = n - j;
}

void RefModel::Update(int s) {
  const int n = static_cast<int>(freq.size());
  if (cum[0] == kMaxFrequency) {
    for (int& f : freq) f = (f + 1) / 2;
    cum[static_cast<size_t>(n)] = 0;
    for (int j = n - 1; j >= 0; --j) cum[static_cast<size_t>(j)] = cum[static_cast<size_t>(j) + 1] + freq[static_cast<size_t>(j)];
  }
  freq[static_cast<size_t>(s)] += 1;
  for (int j = 0; j <= s; ++j) cum[static_cast<size_t>(j)] += 1;
}

void RefArithEncoder::Emit(bool bit) {
  if (zeros_ == kZeroRunLimit) {
    out_->Bit(true);
    zeros_ = 0;
  }
  out_->Bit(bit);
  zeros_ = bit ? 0 : zeros_ + 1;
}

void RefArithEncoder::EmitWithPending(bool bit) {
  Emit(bit);
  for (; pending_ > 0; --pending_) Emit(!bit);
}

void RefArithEncoder::Symbol(int s, const RefModel& m) {
  const long range = high_ - low_ + 1;
  const long total = m.cum[0];
  const long new_high = low_ - 1 + (range * m.cum[static_cast<size_t>(s)]) / total;
  const long new_low = low_ + (range * m.cum[static_cast<size_t>(s) + 1]) / total;
  high_ = new_high;
  low_ = new_low;
  for (;;) {
    if (high_ < kQ2) {
      EmitWithPending(false);
    } else if (low_ >= kQ2) {
      EmitWithPending(true);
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

void RefArithEncoder::Flush() {
  ++pending_;
  EmitWithPending(low_ >= kQ1);
  low_ = 0;
  high_ = 65535;
  zeros_ = 0;
}

}  // namespace bonestream::conformance::reference_fba
