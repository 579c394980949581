// The BAP table of codec/ (bap_table.hpp) for the JS side: the player maps a BAP to its H-Anim
// joint and axis with the decoder's own table instead of a copy of it (player/src/hanim_body.js).
#include "bonestream/codec/bap_table.hpp"

extern "C" {
// "" for a number outside 1..296 or an extension BAP (no joint)
const char* bsw_bap_joint(int number) {
  if (number < 1 || number > bonestream::codec::kNumBaps) return "";
  return bonestream::codec::Bap(number).joint.data();
}
// the BapAxis code (±1..±3 rotation about ±X/±Y/±Z, 4..6 translation along X/Y/Z, 0 none)
int bsw_bap_axis(int number) {
  if (number < 1 || number > bonestream::codec::kNumBaps) return 0;
  return bonestream::codec::Bap(number).axis;
}
}
