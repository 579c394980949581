#include "bonestream/codec/fba_stream_decoder.hpp"

#include <cstdio>
#include <string>
#include <utility>

#include "bonestream/codec/quantizer.hpp"
#include "fba_syntax.hpp"

namespace bonestream::codec {
namespace {

using fba::BapLabel;
using fba::RangeLevels;

// Bytes before the next plane are dropped once this many have been consumed (and they are
// at least half the buffer), so memory stays bounded by one plane plus one chunk.
constexpr size_t kCompactBytes = 4096;

// The byte-aligned look-ahead of fact sheet §3: the 32 bits at Slot(position), or false
// (then the reader notes that it needed bits past the end).
bool PeekAligned(const BitReader& r, uint32_t* v) {
  const uint64_t p = r.position();
  const uint64_t s = (p % 8 == 0) ? p + 8 : (p + 7) / 8 * 8;
  if (s + 32 > r.size_bits()) {
    r.NoteEnd();
    return false;
  }
  BitReader copy = r;
  if (!copy.Skip(s - p).ok()) return false;
  auto x = copy.ReadBits(32);
  if (!x.ok()) return false;
  *v = *x;
  return true;
}

std::string Hex(uint32_t v) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "0x%08X", v);
  return buf;
}

}  // namespace

FbaStreamDecoder::FbaStreamDecoder(FbaDecodeOptions options)
    : options_(options) {}

void FbaStreamDecoder::Reset() { *this = FbaStreamDecoder(options_); }

Status FbaStreamDecoder::Send(const uint8_t* data, size_t size) {
  if (flushed_) return MakeError(ErrorCode::kInvalidArgument, "FBA decoder: bytes sent after Flush()");
  if (size == 0) return Status::Ok();
  if (data == nullptr) return MakeError(ErrorCode::kInvalidArgument, "FBA decoder: null data");
  bytes_sent_ += size;
  if (state_.ended) {
    ignored_bytes_ += size;
    return Status::Ok();
  }
  buffer_.insert(buffer_.end(), data, data + size);
  return Status::Ok();
}

void FbaStreamDecoder::Flush() { flushed_ = true; }

void FbaStreamDecoder::Compact() {
  const size_t consumed = static_cast<size_t>(state_.pos_bits / 8);
  if (consumed < kCompactBytes || consumed * 2 < buffer_.size()) return;
  buffer_.erase(buffer_.begin(), buffer_.begin() + static_cast<std::ptrdiff_t>(consumed));
  origin_bytes_ += consumed;
  state_.pos_bits -= uint64_t{consumed} * 8;
}

Result<FbaReceive> FbaStreamDecoder::Receive(BapFrame* frame, FapFrame* face, FbaPlaneInfo* info) {
  if (error_) return *error_;
  if (frame == nullptr) return MakeError(ErrorCode::kInvalidArgument, "FBA decoder: null frame");
  for (;;) {
    if (state_.ended) return FbaReceive::kEndOfStream;
    if (!flushed_ && bytes_sent() == tried_at_) return FbaReceive::kAgain;  // nothing new since
    BitReader r(buffer_.data(), buffer_.size(), origin_bytes_ * 8);
    (void)r.Skip(state_.pos_bits);  // within the buffer by construction
    Result<Step> step = Step::kProgress;
    if (flushed_) {
      // Every byte is here: an attempt is final, no copy or journal needed.
      journal_ = false;
      step = DecodeStep(r, state_, frame, face, info);
    } else {
      scratch_ = state_;
      journal_ = true;
      step = DecodeStep(r, scratch_, frame, face, info);
      if (r.hit_end()) {
        models_.Rollback();
        dct_.Rollback();
        fap_models_.Rollback();
        tried_at_ = bytes_sent();
        return FbaReceive::kAgain;
      }
      models_.Commit();
      dct_.Commit();
      fap_models_.Commit();
      std::swap(state_, scratch_);
    }
    if (!step.ok()) {
      error_ = step.error();
      return *error_;
    }
    switch (*step) {
      case Step::kFrame:
        Compact();
        return FbaReceive::kFrame;
      case Step::kEnd:
        {
          state_.ended = true;
          const uint64_t p = state_.pos_bits;
          const uint64_t end_code_end = ((p % 8 == 0) ? p + 8 : (p + 7) / 8 * 8) + 32;
          ignored_bytes_ += buffer_.size() - static_cast<size_t>(end_code_end / 8);
        }
        buffer_.clear();
        buffer_.shrink_to_fit();
        return FbaReceive::kEndOfStream;
      case Step::kProgress:
        break;
    }
  }
}

// One syntax step at the reader's position: the object start code (kProgress), the end
// code (kEnd), or one plane (kFrame). It reads what the whole-buffer decoder of earlier
// versions read, in the same order, so that its result depends only on the bits read.
Result<FbaStreamDecoder::Step> FbaStreamDecoder::DecodeStep(BitReader& r, State& s, BapFrame* frame, FapFrame* face,
                                                            FbaPlaneInfo* info_out) {
  auto where = [&](const std::string& what) { return r.Where() + "frame " + std::to_string(s.planes) + ": " + what; };
  auto bits = [&](int n) -> Result<uint32_t> {
    auto v = r.ReadBits(n);
    if (!v.ok()) return MakeError(v.error().code, v.error().message + " (frame " + std::to_string(s.planes) + ")");
    return *v;
  };
  if (!s.started) {
    const std::string at = r.Where();
    BS_ASSIGN_OR_RETURN(uint32_t start, bits(32));
    if (start != kFbaObjectStartCode && start != kFbaObjectStartCodeOld) {
      return MakeError(ErrorCode::kCorrupt, at + "expected the fba_object start code 0x000001BA, found " + Hex(start));
    }
    s.started = true;
    s.pos_bits = r.position();
    return Step::kProgress;
  }
  uint32_t code = 0;
  if (s.planes > 0 && PeekAligned(r, &code) && code == kFbaEndCode) {
    if (s.dct_mode && s.seg_pos < s.seg_len) {
      return MakeError(ErrorCode::kCorrupt, r.Where() + "the stream ends inside a DCT segment (after frame " +
                                                std::to_string(s.seg_pos) + " of " + std::to_string(s.seg_len) + ")");
    }
    s.pos_bits = r.position();
    return Step::kEnd;
  }
  if (static_cast<size_t>(s.planes) >= options_.max_frames) {
    return MakeError(ErrorCode::kLimit, where("more than " + std::to_string(options_.max_frames) + " frames"));
  }
  FbaPlaneInfo info;
  const uint64_t plane_start = r.position();
  if (PeekAligned(r, &code) && (code == kFbaPlaneStartCode || code == kFbaPlaneStartCodeOld)) {
    info.start_code = true;
    if (r.byte_aligned()) {
      BS_RETURN_IF_ERROR(r.Skip(8));
    } else {
      r.AlignToByte();
    }
    BS_RETURN_IF_ERROR(r.Skip(32));
  }
  BS_ASSIGN_OR_RETURN(uint32_t is_intra, bits(1));
  BS_ASSIGN_OR_RETURN(uint32_t m, bits(2));
  if (m == 0) return MakeError(ErrorCode::kCorrupt, where("fba_object_mask 0 (neither FAPs nor BAPs)"));
  s.object_mask |= static_cast<int>(m);
  if (is_intra) {
    BS_ASSIGN_OR_RETURN(uint32_t is_rate, bits(1));
    if (is_rate) {
      BS_ASSIGN_OR_RETURN(uint32_t rate, bits(8));
      BS_ASSIGN_OR_RETURN(uint32_t sec, bits(4));
      BS_ASSIGN_OR_RETURN(uint32_t off, bits(1));
      double fps = rate + sec / 16.0;
      if (off) fps = fps * 1000.0 / 1001.0;
      if (fps > 0) s.fps = fps;
    }
    BS_ASSIGN_OR_RETURN(uint32_t is_tc, bits(1));
    if (is_tc) {
      BS_RETURN_IF_ERROR(bits(11).status());
      BS_ASSIGN_OR_RETURN(uint32_t marker, bits(1));
      if (!marker) return MakeError(ErrorCode::kCorrupt, where("time code marker bit is 0, expected 1"));
      BS_RETURN_IF_ERROR(bits(6).status());
    }
  }
  int64_t skip = 0;
  BS_ASSIGN_OR_RETURN(uint32_t has_skip, bits(1));
  if (has_skip) {
    for (;;) {
      BS_ASSIGN_OR_RETURN(uint32_t chunk, bits(4));
      skip += chunk;
      if (chunk < 15) break;
      if (skip > 100000000) return MakeError(ErrorCode::kLimit, where("number_of_frames_to_skip over 10^8"));
    }
  }
  ArithDecoder dec(&r);
  // DCT mode: dct_segment_length_minus1, then one dct_segment() per masked BAP (§7).
  auto read_dct_segments = [&](bool intra) -> Status {
    BS_ASSIGN_OR_RETURN(uint32_t lm1, bits(4));
    s.seg_len = lm1 + 1;
    s.seg_pos = 0;
    for (int g = 1; g <= kNumBapGroups; ++g) {
      for (int b : BapGroup(g)) {
        const size_t k = static_cast<size_t>(b - 1);
        if (!s.mask[k]) continue;
        DctTrack& t = dct_.Touch(k, journal_);
        auto d = t.decoder.Decode(&r, intra);
        if (!d.ok()) return MakeError(d.error().code, where("DCT segment of " + BapLabel(b) + ": " + d.error().message));
        t.samples = *d;
      }
    }
    ++s.dct_segments;
    info.dct_segment = true;
    return Status::Ok();
  };
  if (m & 1u) BS_RETURN_IF_ERROR(DecodeFapPart(r, s, is_intra != 0));
  const bool body = (m & 2u) != 0;
  if (body && is_intra) {
    if (s.dct_mode && s.seg_pos < s.seg_len) {
      return MakeError(ErrorCode::kCorrupt, where("an intra plane inside a DCT segment (frame " + std::to_string(s.seg_pos + 1) +
                                                  " of " + std::to_string(s.seg_len) + ")"));
    }
    BS_ASSIGN_OR_RETURN(uint32_t q, bits(5));
    s.quant = static_cast<int>(q);
    for (int g = 1; g <= kNumBapGroups; ++g) {
      BS_ASSIGN_OR_RETURN(uint32_t marker, bits(1));
      if (!marker) return MakeError(ErrorCode::kCorrupt, where("marker bit before the mask type of BAP group " + std::to_string(g) + " is 0, expected 1"));
      BS_ASSIGN_OR_RETURN(uint32_t type, bits(2));
      if (type == 2) return MakeError(ErrorCode::kCorrupt, where("BAP group " + std::to_string(g) + " has mask type 2, expected 0, 1 or 3"));
      for (int b : BapGroup(g)) {
        uint32_t bit = type == 3 ? 1 : 0;
        if (type == 1) {
          BS_ASSIGN_OR_RETURN(bit, bits(1));
        }
        s.mask[static_cast<size_t>(b - 1)] = static_cast<uint8_t>(bit);
      }
    }
    BS_RETURN_IF_ERROR(bits(1).status());  // suggested_gender
    BS_ASSIGN_OR_RETURN(uint32_t coding_type, bits(1));
    s.coding_type = static_cast<int>(coding_type);
    s.dct_mode = coding_type == 1;
    if (s.dct_mode) {
      for (int b = 1; b <= kNumBaps; ++b) {
        const size_t k = static_cast<size_t>(b - 1);
        if (s.mask[k]) dct_.Touch(k, journal_).decoder = DctTrackDecoder(FbaDctSteps(b, s.quant, options_.bqp));
      }
      BS_RETURN_IF_ERROR(read_dct_segments(true));
    } else {
      BS_ASSIGN_OR_RETURN(uint32_t flags, bits(4));
      const int scaler = RangeScaler(s.quant);
      std::array<int64_t, kNumBaps>* arrays[4] = {&s.imax, &s.imin, &s.pmax, &s.pmin};
      for (int a = 0; a < 4; ++a) {
        if (!(flags & (8u >> a))) continue;
        for (int g = 1; g <= kNumBapGroups; ++g) {
          auto grp = BapGroup(g);
          for (size_t j = 0; j < grp.size(); ++j) {
            if (j % 4 == 0) {
              BS_ASSIGN_OR_RETURN(uint32_t marker, bits(1));
              if (!marker) return MakeError(ErrorCode::kCorrupt, where("marker bit in a min/max array is 0, expected 1"));
            }
            const size_t k = static_cast<size_t>(grp[j] - 1);
            if (!s.mask[k]) continue;
            BS_ASSIGN_OR_RETURN(uint32_t v, bits(5));
            const int64_t levels = RangeLevels(static_cast<int>(v), scaler);
            (*arrays[a])[k] = (a % 2 == 0) ? levels : -levels;
          }
        }
      }
      for (int b = 1; b <= kNumBaps; ++b) {
        const size_t k = static_cast<size_t>(b - 1);
        s.step[k] = static_cast<int64_t>(BapStep(b, options_.bqp)) * kBapPredScale[static_cast<size_t>(s.quant)];
        if (s.mask[k]) models_.Touch(k, journal_).Reset(static_cast<int>(s.pmax[k] - s.pmin[k] + 1));
      }
      BS_RETURN_IF_ERROR(dec.StartSegment());
      for (int g = 1; g <= kNumBapGroups; ++g) {
        for (int b : BapGroup(g)) {
          const size_t k = static_cast<size_t>(b - 1);
          if (!s.mask[k]) continue;
          BS_ASSIGN_OR_RETURN(uint32_t sym, dec.DecodeUniform(static_cast<uint32_t>(s.imax[k] - s.imin[k] + 1)));
          s.prev[k] = FbaDequantize(static_cast<int64_t>(sym) + s.imin[k], s.step[k]);
        }
      }
      BS_RETURN_IF_ERROR(dec.EndSegment());
    }
    s.have_intra = true;
  } else if (body) {
    if (!s.have_intra) return MakeError(ErrorCode::kCorrupt, where("a predictive frame before the first intra frame"));
    if (s.dct_mode) {
      if (s.seg_pos >= s.seg_len) BS_RETURN_IF_ERROR(read_dct_segments(false));
    } else {
      BS_RETURN_IF_ERROR(dec.StartSegment());
      for (int g = 1; g <= kNumBapGroups; ++g) {
        for (int b : BapGroup(g)) {
          const size_t k = static_cast<size_t>(b - 1);
          if (!s.mask[k]) continue;
          FrequencyModel& model = models_.Touch(k, journal_);
          BS_ASSIGN_OR_RETURN(int sym, dec.DecodeSymbol(model));
          model.Update(sym);
          s.prev[k] += FbaDequantize(static_cast<int64_t>(sym) + s.pmin[k], s.step[k]);
          if (s.prev[k] > INT32_MAX || s.prev[k] < INT32_MIN) {
            return MakeError(ErrorCode::kCorrupt, where("BAP " + std::to_string(b) + " leaves the 32-bit range"));
          }
        }
      }
      BS_RETURN_IF_ERROR(dec.EndSegment());
    }
  }
  if (is_intra) ++s.intra_frames;
  if (body && s.dct_mode) {
    for (size_t k = 0; k < static_cast<size_t>(kNumBaps); ++k) {
      if (s.mask[k]) s.prev[k] = dct_.items[k].samples[s.seg_pos];
    }
    ++s.seg_pos;
  }
  frame->number = static_cast<int>(s.number);
  for (size_t k = 0; k < static_cast<size_t>(kNumBaps); ++k) {
    frame->mask[k] = body ? s.mask[k] : 0;
    frame->value[k] = frame->mask[k] ? static_cast<int32_t>(s.prev[k]) : 0;
  }
  int faps = 0;
  if (m & 1u) {
    for (uint8_t b : s.fap_mask) faps += b ? 1 : 0;
  }
  if (face) {
    *face = FapFrame{};
    face->number = frame->number;
    if (m & 1u) {
      face->mask = s.fap_mask;
      for (size_t k = 2; k < static_cast<size_t>(kNumFaps); ++k) face->value[k] = s.fap_mask[k] ? static_cast<int32_t>(s.fprev[k]) : 0;
      const auto& h = s.hprev;
      if (s.fap_mask[0]) face->viseme = {static_cast<int32_t>(h[0]), static_cast<int32_t>(h[1]), static_cast<int32_t>(h[2]), s.fap_flags[0]};
      if (s.fap_mask[1]) {
        face->expression = {static_cast<int32_t>(h[3]), static_cast<int32_t>(h[4]), static_cast<int32_t>(h[5]),
                            static_cast<int32_t>(h[6]), s.fap_flags[1], s.fap_flags[2]};
      }
    }
  }
  info.object_mask = static_cast<int>(m);
  info.faps = faps;
  info.number = frame->number;
  info.intra = is_intra != 0;
  info.skip = static_cast<int>(skip);
  info.baps = frame->CountSet();
  info.bits = r.position() - plane_start;
  if (info_out) *info_out = info;
  ++s.planes;
  s.number += 1 + skip;
  if (s.number > INT32_MAX) return MakeError(ErrorCode::kLimit, where("frame numbers beyond 2^31"));
  s.pos_bits = r.position();
  return Step::kFrame;
}

Result<FbaDecoded> FbaDecoder::Decode(const uint8_t* data, size_t size) const {
  FbaStreamDecoder d(options_);
  BS_RETURN_IF_ERROR(d.Send(data, size));
  d.Flush();
  FbaDecoded out;
  BapFrame frame;
  FapFrame face;
  FbaPlaneInfo info;
  for (;;) {
    BS_ASSIGN_OR_RETURN(FbaReceive got, d.Receive(&frame, &face, &info));
    if (got != FbaReceive::kFrame) break;  // kAgain cannot follow Flush()
    out.frames.push_back(frame);
    if ((info.object_mask & fba::kMaskFap) && out.face_frames.empty()) {  // the first plane with FAPs
      for (size_t k = 0; k + 1 < out.frames.size(); ++k) out.face_frames.emplace_back().number = out.frames[k].number;
    }
    if (!out.face_frames.empty() || (info.object_mask & fba::kMaskFap)) out.face_frames.push_back(face);
    out.plane_info.push_back(info);
  }
  out.fps = d.fps();
  out.planes = d.planes();
  out.intra_frames = d.intra_frames();
  out.quant = d.quant();
  out.coding_type = d.coding_type();
  out.dct_segments = d.dct_segments();
  out.object_mask = d.object_mask();
  out.fap_quant = d.fap_quant();
  return out;
}

}  // namespace bonestream::codec
