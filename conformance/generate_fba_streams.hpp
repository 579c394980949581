// More FBA cases of generate_streams (conformance/generate_fba_streams.cpp): streams made by
// the reference FBA encoder (conformance/reference_fba/), a DCT-mode stream, and negative FBA
// streams. See conformance/README.md "Streams made by a second encoder".
#pragma once

#include <vector>

#include "generate_cases.hpp"

namespace bonestream::conformance {

void AddFbaReferenceCases(std::vector<Case>& cases);
void AddFbaNegativeCases(std::vector<NegCase>& cases);

}  // namespace bonestream::conformance
