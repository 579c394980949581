// Conformance streams of the rANS entropy-coding profile (SPEC.md §10), included by
// generate_streams.cpp after its helpers (MakeHeader, Frame, Smooth, EncodeFile, DecodeAll,
// CheckAgainstSource, Made, Case) and added to its positive cases by AddFastCoderCases.
// Every stream is also encoded with the FBA coder: both must decode to the same values.
#pragma once

// The same frames coded with the FBA coder decode to exactly the rANS stream's values.
inline Status SameAsFbaCoder(BbaHeader h, const std::vector<BbaSourceFrame>& frames, const std::vector<BbaDecodedFrame>& rans) {
  h.entropy_coder = BbaEntropyCoder::kFba;
  BS_ASSIGN_OR_RETURN(auto bytes, EncodeFile(h, frames, Keep()));
  BS_ASSIGN_OR_RETURN(auto fba, DecodeAll(bytes));
  if (fba.size() != rans.size()) return MakeError(ErrorCode::kCorrupt, "the FBA-coded stream has another frame count");
  for (size_t i = 0; i < fba.size(); ++i) {
    if (fba[i].bones != rans[i].bones) {
      return MakeError(ErrorCode::kCorrupt, "frame " + std::to_string(rans[i].frame_number) + " differs from the FBA coder's");
    }
  }
  return Status::Ok();
}

// entropy_coder 2 (chained states): the entropy_coder-1 stream of the same frames decodes
// to the same values and is larger (its predicted units carry 8 bytes of initial states
// where a chained unit carries none).
inline Status SameAsExplicitStates(BbaHeader h, const std::vector<BbaSourceFrame>& frames, const std::vector<BbaDecodedFrame>& chained,
                                   size_t chained_bytes) {
  h.entropy_coder = BbaEntropyCoder::kRans;
  BS_ASSIGN_OR_RETURN(auto bytes, EncodeFile(h, frames, Keep()));
  BS_ASSIGN_OR_RETURN(auto explicit_states, DecodeAll(bytes));
  if (explicit_states.size() != chained.size()) return MakeError(ErrorCode::kCorrupt, "the entropy_coder-1 stream has another frame count");
  for (size_t i = 0; i < chained.size(); ++i) {
    if (explicit_states[i].bones != chained[i].bones) {
      return MakeError(ErrorCode::kCorrupt, "frame " + std::to_string(chained[i].frame_number) + " differs from the entropy_coder-1 stream's");
    }
  }
  if (chained_bytes >= bytes.size()) return MakeError(ErrorCode::kCorrupt, "the chained stream is not smaller than the entropy_coder-1 stream");
  return Status::Ok();
}

inline Result<Made> FastCoderCase(BbaHeader h, const std::vector<BbaSourceFrame>& frames, std::vector<std::string> required,
                                  BbaEntropyCoder coder = BbaEntropyCoder::kRans, BbaEncoderOptions options = Keep()) {
  h.entropy_coder = coder;
  Made m;
  BS_ASSIGN_OR_RETURN(m.bytes, EncodeFile(h, frames, options));
  BS_ASSIGN_OR_RETURN(auto out, DecodeAll(m.bytes));
  BS_RETURN_IF_ERROR(CheckAgainstSource(h, frames, out));
  BS_RETURN_IF_ERROR(SameAsFbaCoder(h, frames, out));
  if (coder == BbaEntropyCoder::kRansChained) {
    BS_RETURN_IF_ERROR(SameAsExplicitStates(h, frames, out, m.bytes.size()));
    required.push_back("entropy_coder=rans-chained");
  } else {
    required.push_back("entropy_coder=rans");
  }
  m.required = std::move(required);
  return m;
}

// value_coding 2 (contexts per class and previous token): every value jumps at random by
// similar amounts, so the shared class models learn fastest; one jump of 2^20 levels at
// frame 25 takes the escape token.
inline std::vector<BbaSourceFrame> ClassContextFrames(const BbaHeader& h) {
  std::mt19937 rng(77);
  const double step = h.QStep(kClassTranslation);
  std::vector<BbaSourceFrame> frames;
  for (uint32_t n = 0; n < 30; ++n) {
    BbaSourceFrame f = Frame(h, n);
    for (int b = 0; b < 6; ++b) {
      for (int c = kTx; c <= kTz; ++c) {
        double v = step * (static_cast<double>(rng() % 4001) - 2000.0);
        if (b == 2 && c == kTy && n >= 25) v += step * 1048576.0;
        f.bones[static_cast<size_t>(b)][static_cast<size_t>(c)] = v;
      }
      f.mask.bones.push_back({static_cast<uint16_t>(b), 0x7});
    }
    frames.push_back(f);
  }
  return frames;
}

inline Result<Made> FastCoderClassContexts() {
  BbaHeader h = MakeHeader(Ids(6), 1, 0);
  return FastCoderCase(h, ClassContextFrames(h), {"value_coding=2"});
}

// value_coding 3 (one model per value): values of very different, steady statistics over a
// long period (zero, +-1, +-100 levels a frame, ...), which per-value models capture.
inline Result<Made> FastCoderValueContexts() {
  BbaHeader h = MakeHeader(Ids(3), 1, 0);
  std::mt19937 rng(78);
  const double step = h.QStep(kClassTranslation);
  std::vector<BbaSourceFrame> frames;
  std::array<double, 9> level{};
  for (uint32_t n = 0; n < 400; ++n) {
    BbaSourceFrame f = Frame(h, n);
    for (int b = 0; b < 3; ++b) {
      for (int c = kTx; c <= kTz; ++c) {
        const int v = b * 3 + c;
        const int scale = 1 << (2 * v);  // 1, 4, 16, ... 65536 levels
        level[static_cast<size_t>(v)] += static_cast<double>(static_cast<int>(rng() % static_cast<uint32_t>(2 * scale + 1)) - scale);
        f.bones[static_cast<size_t>(b)][static_cast<size_t>(c)] = step * level[static_cast<size_t>(v)];
      }
      f.mask.bones.push_back({static_cast<uint16_t>(b), 0x7});
    }
    frames.push_back(f);
  }
  return FastCoderCase(h, frames, {"value_coding=3"});
}

// Prediction order 2, intra refresh every 8 frames, dropped frames (KeyFrameIndex), a mask
// change and the mask-repeat flag, rotations and translations.
inline std::vector<BbaSourceFrame> Order2KeyframeFrames(const BbaHeader& h) {
  std::vector<BbaSourceFrame> frames;
  for (uint32_t n = 0; n < 40; ++n) {
    if (n % 7 == 3 || n % 7 == 4) continue;  // gaps of 2 frames
    BbaSourceFrame f = Frame(h, n);
    for (int b = 0; b < 3; ++b) {
      for (int c : {kTx, kTy, kTz, kRa, kRb, kRc}) f.bones[static_cast<size_t>(b)][static_cast<size_t>(c)] = Smooth(b, c, n);
      const BoneMask mask = (n >= 20 && n < 28 && b == 1) ? BoneMask{0x38} : BoneMask{0x3f};
      f.mask.bones.push_back({static_cast<uint16_t>(b), mask});
    }
    frames.push_back(f);
  }
  return frames;
}

inline Result<Made> FastCoderOrder2Keyframes() {
  BbaHeader h = MakeHeader(Ids(3, 40), 4, 8, 2);
  return FastCoderCase(h, Order2KeyframeFrames(h), {"order=2", "key_frame_index", "mask_repeat", "p_mask_explicit"});
}

// entropy_coder 2 (SPEC.md §10.2): the frames of rans_order2_keyframes.bba, each intra
// period one chain of states (intra unit explicit, every predicted unit chained, the last
// unit of a period ending at 2^23), over 5 intra periods.
inline Result<Made> FastCoderChained() {
  BbaHeader h = MakeHeader(Ids(3, 40), 4, 8, 2);
  return FastCoderCase(h, Order2KeyframeFrames(h), {"order=2", "key_frame_index", "mask_repeat", "p_mask_explicit"},
                       BbaEntropyCoder::kRansChained);
}

// entropy_coder 2, chains cut every 4 units (the encoder option rans_chain_units): predicted
// units with explicit states (carry_states of the unit before them 0) inside an intra period
// of 30 frames, value_coding 2 with its escape token.
inline Result<Made> FastCoderChainedCut() {
  BbaHeader h = MakeHeader(Ids(6), 1, 0);
  BbaEncoderOptions o = Keep();
  o.rans_chain_units = 4;
  return FastCoderCase(h, ClassContextFrames(h), {"value_coding=2"}, BbaEntropyCoder::kRansChained, o);
}

inline void AddFastCoderCases(std::vector<Case>& cases) {
  cases.push_back({"rans_value_coding_2.bba", "rANS profile (entropy_coder 1): value_coding 2 (class x previous-token contexts), escape token",
                   FastCoderClassContexts});
  cases.push_back({"rans_value_coding_3.bba", "rANS profile: value_coding 3 (one model per value), long period", FastCoderValueContexts});
  cases.push_back({"rans_order2_keyframes.bba", "rANS profile: prediction order 2, intra refresh, KeyFrameIndex gaps, mask change / repeat",
                   FastCoderOrder2Keyframes});
  cases.push_back({"rans_chained.bba", "rANS profile, chained states (entropy_coder 2): chains through 5 intra periods, order 2, gaps",
                   FastCoderChained});
  cases.push_back({"rans_chained_cut.bba", "rANS profile, chained states: chains of 4 units, explicit predicted units, escape token",
                   FastCoderChainedCut});
}
