// The reference FBA encoder's adaptive arithmetic coder, written from the fact sheet §10 only:
// 16-bit registers, descending cumulative frequencies, the halving at 16383, zero-run stuffing
// and the flush. One segment at a time: Symbol() ... Flush().
#pragma once

#include <vector>

#include "ref_bit_writer.hpp"

namespace bonestream::conformance::reference_fba {

// A frequency model over n symbols (sheet §10.2): cum[0] = total, cum[n] = 0, symbol s
// occupies [cum[s+1], cum[s]).
struct RefModel {
  std::vector<int> freq;
  std::vector<int> cum;

  RefModel() = default;
  explicit RefModel(int n);      // uniform: every frequency 1
  void Update(int s);            // sheet §10.3 (P models only)
};

class RefArithEncoder {
 public:
  explicit RefArithEncoder(RefBits* out) : out_(out) {}
  void Symbol(int s, const RefModel& m);  // sheet §10.4
  void Flush();                           // sheet §10.5: pending + 1, one bit, the pending bits

 private:
  void Emit(bool bit);                    // with zero-run stuffing (sheet §10.6)
  void EmitWithPending(bool bit);
  RefBits* out_;
  long low_ = 0;
  long high_ = 65535;
  int pending_ = 0;
  int zeros_ = 0;
};

}  // namespace bonestream::conformance::reference_fba
