#include "bonestream/codec/fba_stream.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <string>

#include "bonestream/codec/arith_coder.hpp"
#include "bonestream/codec/bit_reader.hpp"
#include "bonestream/codec/bit_writer.hpp"
#include "bonestream/codec/quantizer.hpp"
#include "bonestream/codec/fba_stream_encoder.hpp"
#include "fba_bap_planes.hpp"
#include "fba_syntax.hpp"

namespace bonestream::codec {
namespace {

using fba::Append;
using fba::BapLabel;
using fba::Bits;
using fba::Plane;
using fba::Put;
using fba::RangeField;
using fba::RangeLevels;
using fba::Reason;
using fba::BapRunCoder;
using fba::IsBoundaryCode;
using fba::Peek32;
using fba::RewindHazard;
using fba::Slot;
using fba::Stuff;
using fba::WriteHeader;

// The BAP part of a FAP+BAP stream (the BAP-only encoder is FbaStreamEncoder): every frame
// coded, run by run; `force` marks frames that must be intra.
Status RunBapPlanes(const FbaEncodeOptions& o, const std::vector<BapFrame>& frames, const std::vector<Reason>& force,
                    std::vector<Plane>* planes, std::vector<BapFrame>* recon) {
  planes->clear();
  recon->clear();
  BapRunCoder coder(o);
  Reason reason = Reason::kFirst;
  const size_t n = frames.size();
  size_t i = 0;
  while (i < n) {
    BS_RETURN_IF_ERROR(coder.Begin(frames[i], reason));
    size_t j = i + 1;
    Reason next = Reason::kNone;
    for (; j < n; ++j) {
      if (force[j] != Reason::kNone) {
        next = force[j];
        break;
      }
      next = coder.Extend(frames[j]);
      if (next != Reason::kNone) break;
    }
    coder.Code(planes);
    BS_RETURN_IF_ERROR(coder.Reconstruct([&](const BapFrame& f) {
      recon->push_back(f);
      return Status::Ok();
    }));
    reason = next;
    i = j;
  }
  return Status::Ok();
}

struct Assembly {
  Bits bits;
  std::vector<size_t> seg_begin, frame_end;
};

Assembly Assemble(const std::vector<Plane>& planes, uint32_t object_mask, const std::vector<bool>& psc, bool explicit_last,
                  uint32_t rate, uint32_t sixteenths) {
  Assembly a;
  Put(&a.bits, kFbaObjectStartCode, 32);
  for (size_t k = 0; k < planes.size(); ++k) {
    if (psc[k]) {
      Stuff(&a.bits);
      Put(&a.bits, kFbaPlaneStartCode, 32);
    }
    WriteHeader(&a.bits, planes[k], object_mask, explicit_last && k + 1 == planes.size(), rate, sixteenths);
    a.seg_begin.push_back(a.bits.size() + planes[k].seg_start);
    a.bits.insert(a.bits.end(), planes[k].data.begin(), planes[k].data.end());
    a.frame_end.push_back(a.bits.size());
  }
  Stuff(&a.bits);
  Put(&a.bits, kFbaEndCode, 32);
  return a;
}

}  // namespace

DctSteps FbaDctSteps(int bap, int quant, BqpTable table) {
  if (quant <= 0) return DctSteps{1, 1};
  const int64_t dc = std::max<int64_t>(1, int64_t{16} * BapStep(bap, table) * kBapPredScale[static_cast<size_t>(std::min(quant, kMaxQuant))]);
  return DctSteps{dc, std::max<int64_t>(1, (dc + 1) / 3)};
}

Result<FbaEncoded> FbaEncoder::Encode(const BapSequence& sequence) const { return EncodeAny(nullptr, &sequence); }
Result<FbaEncoded> FbaEncoder::Encode(const FapSequence& face) const { return EncodeAny(&face, nullptr); }
Result<FbaEncoded> FbaEncoder::Encode(const FapSequence& face, const BapSequence& body) const { return EncodeAny(&face, &body); }

// BAP-only: the frames pushed through the streaming encoder (one encoder for both).
Result<FbaEncoded> FbaEncoder::EncodeBody(const BapSequence& body) const {
  FbaStreamEncoder enc(options_);
  std::array<uint8_t, kNumBaps> all{};
  if (options_.union_mask) {
    for (const BapFrame& f : body.frames) {
      for (size_t k = 0; k < all.size(); ++k) all[k] = static_cast<uint8_t>(all[k] | f.mask[k]);
    }
  }
  BS_RETURN_IF_ERROR(enc.Start(body.fps, &all));
  FbaEncoded out;
  for (const BapFrame& f : body.frames) BS_RETURN_IF_ERROR(enc.PushFrame(f, &out.bytes, &out.recon));
  BS_RETURN_IF_ERROR(enc.Finish(&out.bytes, &out.recon));
  out.stats = enc.stats();
  return out;
}

Result<FbaEncoded> FbaEncoder::EncodeAny(const FapSequence* face, const BapSequence* body) const {
  const FbaEncodeOptions& o = options_;
  if (o.quant < 0 || o.quant > kMaxQuant) {
    return MakeError(ErrorCode::kInvalidArgument, "bap_quant " + std::to_string(o.quant) + " is outside 0..31");
  }
  if (o.fap_quant < 0 || o.fap_quant > kMaxQuant) {
    return MakeError(ErrorCode::kInvalidArgument, "fap_quant " + std::to_string(o.fap_quant) + " is outside 0..31");
  }
  if (o.intra_period < 0) return MakeError(ErrorCode::kInvalidArgument, "the intra period must be >= 0");
  if (face && o.dct) return MakeError(ErrorCode::kUnsupported, "FAP data cannot be coded in DCT mode (coding_type 1 is BAP-only here)");
  if ((!face || face->frames.empty()) && (!body || body->frames.empty())) {
    return MakeError(ErrorCode::kInvalidArgument, "no frames to encode");
  }
  const uint32_t object_mask = (face ? 1u : 0u) | (body ? 2u : 0u);
  const double fps = o.frame_rate > 0 ? o.frame_rate : face ? face->fps : body->fps;
  uint32_t rate = 0, sixteenths = 0;
  BS_RETURN_IF_ERROR(fba::FrameRateFields(fps, &rate, &sixteenths));
  if (body && !face) return EncodeBody(*body);
  // One plane per frame number of either sequence (SPEC-FBA §9.6).
  auto check_order = [](const auto& list) -> Status {
    for (size_t i = 0; i < list.size(); ++i) {
      if (list[i].number < 0) return MakeError(ErrorCode::kInvalidArgument, "negative frame number");
      if (i > 0 && list[i].number <= list[i - 1].number) {
        return MakeError(ErrorCode::kInvalidArgument, "frame numbers must increase: frame " + std::to_string(list[i].number) +
                                                          " follows frame " + std::to_string(list[i - 1].number));
      }
    }
    return Status::Ok();
  };
  std::vector<int> numbers;
  if (body) {
    BS_RETURN_IF_ERROR(check_order(body->frames));
    for (const BapFrame& f : body->frames) numbers.push_back(f.number);
  }
  if (face) {
    BS_RETURN_IF_ERROR(check_order(face->frames));
    for (const FapFrame& f : face->frames) numbers.push_back(f.number);
  }
  std::sort(numbers.begin(), numbers.end());
  numbers.erase(std::unique(numbers.begin(), numbers.end()), numbers.end());
  FbaEncodeStats stats;
  if (numbers.front() > 0) {
    numbers.insert(numbers.begin(), 0);  // SPEC-FBA §5.1: frame 0 with nothing set carries the gap
    stats.placeholder_frames = 1;
  }
  // The BAP frame of every plane.
  std::vector<BapFrame> slots(numbers.size());
  std::vector<FapFrame> faces(face ? numbers.size() : 0);
  for (size_t k = 0; k < slots.size(); ++k) slots[k].number = numbers[k];
  for (size_t k = 0; k < faces.size(); ++k) faces[k].number = numbers[k];
  auto slot = [&](int number) {
    return static_cast<size_t>(std::lower_bound(numbers.begin(), numbers.end(), number) - numbers.begin());
  };
  if (body) {
    for (const BapFrame& f : body->frames) slots[slot(f.number)] = f;
  }
  if (face) {
    for (const FapFrame& f : face->frames) faces[slot(f.number)] = f;
  }
  if (o.union_mask && body) {
    std::array<uint8_t, kNumBaps> all{};
    for (const BapFrame& f : slots) {
      for (size_t k = 0; k < all.size(); ++k) all[k] = static_cast<uint8_t>(all[k] | f.mask[k]);
    }
    std::array<int32_t, kNumBaps> held{};
    for (BapFrame& f : slots) {
      if (stats.placeholder_frames && &f == &slots.front()) continue;  // stays empty
      for (size_t k = 0; k < all.size(); ++k) {
        if (f.mask[k]) held[k] = f.value[k];
        f.value[k] = all[k] ? held[k] : 0;
      }
      f.mask = all;
    }
  }
  const std::vector<BapFrame>& frames = slots;
  const size_t n = frames.size();
  std::vector<Reason> force(n, Reason::kNone);
  std::vector<Plane> planes;
  FbaEncoded out;
  for (int round = 0;; ++round) {
    {
      // FAP+BAP: a plane is intra for both parts; the parts' own reasons are added to `force`
      // until both agree (each round only adds intra frames, so this ends).
      std::vector<Reason> both = force;
      std::vector<Plane> fap_planes;
      for (;;) {
        if (body) {
          BS_RETURN_IF_ERROR(RunBapPlanes(o, frames, both, &planes, &out.recon));
        }
        if (!face) break;
        std::vector<Reason> fap_force = both;
        for (size_t k = 0; k < n && body; ++k) {
          if (planes[k].intra && fap_force[k] == Reason::kNone) fap_force[k] = planes[k].reason == Reason::kNone ? Reason::kMask : planes[k].reason;
        }
        BS_RETURN_IF_ERROR(fba::EncodeFapPlanes(o, faces, fap_force, &fap_planes, &out.face_recon));
        bool grew = false;
        for (size_t k = 1; k < n && body; ++k) {
          if (fap_planes[k].intra && !planes[k].intra) {
            both[k] = fap_planes[k].reason;
            grew = true;
          }
        }
        if (!grew) break;
      }
      if (face && !body) {
        planes = std::move(fap_planes);
        out.recon.assign(n, BapFrame{});
        for (size_t k = 0; k < n; ++k) out.recon[k].number = numbers[k];
      } else if (face) {
        for (size_t k = 0; k < n; ++k) {
          Plane& p = planes[k];
          p.seg_start += fap_planes[k].data.size();
          p.data.insert(p.data.begin(), fap_planes[k].data.begin(), fap_planes[k].data.end());
        }
      }
    }
    for (size_t k = 0; k < n; ++k) planes[k].skip = k + 1 < n ? frames[k + 1].number - frames[k].number - 1 : 0;
    // start-code emulation and the lost last frame: fixed point over the assembled stream
    std::vector<bool> psc(n, false);
    bool explicit_last = false;
    Assembly a;
    for (int it = 0; it < 4 * static_cast<int>(n) + 8; ++it) {
      a = Assemble(planes, object_mask, psc, explicit_last, rate, sixteenths);
      bool changed = false;
      uint32_t v = 0;
      if (!psc[0] && Peek32(a.bits, Slot(32), &v) && (v == kFbaPlaneStartCode || v == kFbaPlaneStartCodeOld)) {
        psc[0] = changed = true;
      }
      for (size_t k = 0; k + 1 < n && !changed; ++k) {
        const size_t s = Slot(a.frame_end[k]);
        if (psc[k + 1] || !Peek32(a.bits, s, &v) || !IsBoundaryCode(v)) continue;
        if (k + 2 == n && v == kFbaEndCode && s == Slot(a.frame_end[k + 1]) && !explicit_last) {
          explicit_last = true;  // §21.4: the real end code, reached too early
        } else {
          psc[k + 1] = true;     // §21.5: emulation inside the next frame
        }
        changed = true;
      }
      if (!changed) break;
    }
    // the 14-bit rewind edge (§21.6): a zero run that crosses a segment end
    bool reencode = false;
    int hazards = 0;
    for (size_t k = 0; k < n; ++k) {
      if (!RewindHazard(a.bits, a.seg_begin[k], a.frame_end[k])) continue;
      if (k + 1 < n && !planes[k + 1].intra && round < 8) {
        force[k + 1] = Reason::kRewind;
        reencode = true;
      } else {
        ++hazards;
      }
    }
    if (reencode) continue;
    stats.planes = static_cast<int>(n);
    for (const Plane& p : planes) {
      if (!p.intra) continue;
      ++stats.intra_frames;
      switch (p.reason) {
        case Reason::kFirst: ++stats.intra_first; break;
        case Reason::kMask: ++stats.intra_mask_change; break;
        case Reason::kRange: ++stats.intra_forced_range; break;
        case Reason::kPeriod: ++stats.intra_period; break;
        case Reason::kRewind: ++stats.intra_rewind_guard; break;
        case Reason::kNone: break;
      }
    }
    for (bool b : psc) stats.plane_start_codes += b ? 1 : 0;
    stats.explicit_last_skip = explicit_last ? 1 : 0;
    stats.rewind_hazards_left = hazards;
    stats.bits = a.bits.size();
    out.bytes.assign(a.bits.size() / 8, 0);
    for (size_t i = 0; i < a.bits.size(); ++i) out.bytes[i / 8] = static_cast<uint8_t>(out.bytes[i / 8] | (a.bits[i] << (7 - i % 8)));
    out.stats = stats;
    return out;
  }
}

}  // namespace bonestream::codec
