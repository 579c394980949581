// libFuzzer target "mp4": see fuzz/fuzz_targets.hpp and scripts/fuzz.sh.
#include "fuzz_targets.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  bonestream::fuzz::FuzzMp4(data, size);
  return 0;
}
