// Negative conformance streams of the rANS entropy-coding profile (SPEC.md §10), included by
// generate_streams.cpp after its negative-case helpers (NegCase, Container, IntraPrefix,
// TxOnly, MakeHeader, ValidSource, Keep) and added by AddFastCoderNegativeCases.
#pragma once

// The two-bone stream of ValidUnits (ValidSource) under the rANS coder (version 2 container).
inline BbaFile FastCoderValidFile() {
  BbaHeader h = MakeHeader({10, 20});
  h.intra_period = 0;
  h.entropy_coder = BbaEntropyCoder::kRans;
  const std::vector<BbaSourceFrame> src = ValidSource(h);
  BbaFile file;
  file.units = *BbaEncoder(Keep()).Encode(&h, src);
  file.header = h;
  return file;
}

// A chained rANS stream (entropy_coder 2): the six-bone frames of rans_value_coding_2.bba,
// one intra period of 30 units, every predicted unit chained.
inline BbaFile FastCoderChainedFile() {
  BbaHeader h = MakeHeader(Ids(6), 1, 0);
  h.entropy_coder = BbaEntropyCoder::kRansChained;
  const std::vector<BbaSourceFrame> src = ClassContextFrames(h);
  BbaFile file;
  file.units = *BbaEncoder(Keep()).Encode(&h, src);
  file.header = h;
  return file;
}

// Clears carry_states in a predicted unit with a repeated mask (intra 0, KeyFrameIndex ue,
// mask_repeat 1, then carry_states); the unit is returned unchanged if it is not one.
inline void ClearCarryStates(std::vector<uint8_t>& unit) {
  BitReader r(unit.data(), unit.size());
  auto intra = r.ReadBit();
  auto kfi = r.ReadUe();
  auto repeat = r.ReadBit();
  if (!intra.ok() || *intra || !kfi.ok() || !repeat.ok() || !*repeat) return;
  const uint64_t at = r.position();
  unit[at / 8] = static_cast<uint8_t>(unit[at / 8] & ~(0x80u >> (at % 8)));
}

inline void AddFastCoderNegativeCases(std::vector<NegCase>& n) {
  n.push_back({"rans_value_coding_0.bba", "corrupt", "value_coding 0 is not defined for the rANS coder",
               "rANS stream, intra frame with value_coding 0 (an FBA-coder range model)", [] {
                 BbaFile file = FastCoderValidFile();
                 file.units = {{0, true, IntraPrefix({TxOnly(10), TxOnly(20)}, 2, 0)}};
                 return SerializeBbaFile(file);
               }});
  n.push_back({"rans_truncated_segment.bba", "truncated", "of the rANS segment: the data ends inside it",
               "rANS stream, last byte of a predicted unit's segment cut (record CRC valid)", [] {
                 BbaFile file = FastCoderValidFile();
                 file.units[1].bytes.pop_back();
                 return SerializeBbaFile(file);
               }});
  n.push_back({"rans_entropy_coder_3.bba", "unsupported", "entropy_coder 3 (0 FBA, 1 rANS, 2 rANS with chained states)",
               "header version 2, extension 4 (entropy_coder) with the value 3", [] {
                 RawHeader h;
                 h.version = 2;
                 h.extensions = {{4, 3, {3}}};
                 return Container(h.Bytes(), ValidUnits());
               }});
  n.push_back({"rans_chained_final_state.bba", "corrupt", "a final state is not 2^23",
               "entropy_coder 2: carry_states cleared in a chained unit (frame 10) whose states go on into the next unit", [] {
                 BbaFile file = FastCoderChainedFile();
                 ClearCarryStates(file.units[10].bytes);
                 return SerializeBbaFile(file);
               }});
  n.push_back({"rans_chained_truncated.bba", "truncated", "(chained states): byte",
               "entropy_coder 2: last byte of a chained unit (frame 12) cut (record CRC valid)", [] {
                 BbaFile file = FastCoderChainedFile();
                 file.units[12].bytes.pop_back();
                 return SerializeBbaFile(file);
               }});
  n.push_back({"rans_chained_trailing.bba", "corrupt", "bytes of unexpected data after it",
               "entropy_coder 2: a byte appended to a chained unit (frame 5) in the middle of its chain", [] {
                 BbaFile file = FastCoderChainedFile();
                 file.units[5].bytes.push_back(0x5a);
                 return SerializeBbaFile(file);
               }});
}
