// The case records of generate_streams (conformance/README.md), shared by the files that add
// cases to it (conformance/generate_*_streams.cpp).
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "bonestream/codec/status.hpp"

namespace bonestream::conformance {

// A positive stream: its bytes and the feature tokens the stream must show when read back.
struct Made {
  std::vector<uint8_t> bytes;
  std::vector<std::string> required;  // feature tokens the stream must show
};

// A positive case: the file name, the syntax elements it is there for (README table), its maker.
struct Case {
  std::string file;
  std::string elements;  // the syntax elements it is there for (README table)
  std::function<Result<Made>()> make;
};

// A negative case: the file, the error class and message substring it must fail with.
struct NegCase {
  std::string file;
  std::string code;
  std::string substring;
  std::string what;
  std::function<std::vector<uint8_t>()> make;
};

}  // namespace bonestream::conformance
