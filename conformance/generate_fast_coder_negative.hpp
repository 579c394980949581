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
  n.push_back({"rans_entropy_coder_2.bba", "unsupported", "entropy_coder 2 (0 FBA, 1 rANS)",
               "header version 2, extension 4 (entropy_coder) with the value 2", [] {
                 RawHeader h;
                 h.version = 2;
                 h.extensions = {{4, 3, {2}}};
                 return Container(h.Bytes(), ValidUnits());
               }});
}
