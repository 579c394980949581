// The incremental .bba version-3 reader (SPEC.md §2.2, §2.4).
#include "bonestream/codec/bba_demuxer.hpp"

#include <algorithm>
#include <cstring>

#include "bba_records.hpp"

namespace bonestream::codec {

struct BbaDemuxer::Record {
  size_t size = 0;  // whole record
  uint8_t tag = 0;
  uint8_t form = 0;
  BbaRecordKind kind = BbaRecordKind::kReserved;
  uint64_t frame_value = 0;  // intra: the frame number; predicted: the frame delta
  const uint8_t* payload = nullptr;
  size_t payload_size = 0;
};

namespace {

bool IsLead(uint8_t b) { return (b & 0xF0) == kBbaLeadNibble; }

const char* KindName(uint8_t form) {
  if (form < kBbaFormIntra) return "predicted UNIT";
  if (form == kBbaFormIntra) return "intra UNIT";
  if (form < kBbaFormControl) return "reserved";
  switch (form & 31) {
    case 0: return "HEADER";
    case 1: return "MODEL";
    case 2: return "INDEX";
    case 3: return "END";
    default: return "control";
  }
}

void LostEvent(BbaDemuxEvent* event, bool have_last_frame, uint32_t last_frame) {
  *event = BbaDemuxEvent{};
  event->type = BbaDemuxEventType::kUnitsLost;
  event->have_last_frame = have_last_frame;
  event->last_frame = last_frame;
}

}  // namespace

void BbaDemuxer::Push(const uint8_t* data, size_t size) {
  if (size == 0) return;
  if (pos_ > 0 && (pos_ >= buf_.size() || pos_ > 65536)) {
    buf_.erase(buf_.begin(), buf_.begin() + static_cast<std::ptrdiff_t>(pos_));
    base_ += pos_;
    pos_ = 0;
  }
  buf_.insert(buf_.end(), data, data + size);
}

void BbaDemuxer::PushEnd() { ended_ = true; }

void BbaDemuxer::Reset(uint64_t offset) {
  buf_.clear();
  pos_ = 0;
  base_ = offset;
  ended_ = finished_ = saw_end_ = end_reported_ = false;
  preamble_done_ = offset != 0 || !options_.expect_preamble;
  silent_skip_ = preamble_done_;
  in_damage_ = damage_since_unit_ = lost_ = have_unit_ = pending_unit_ = false;
}

BbaDemuxer::Parse BbaDemuxer::TryRecord(size_t at, Record* rec, ErrorCode* error, std::string* why) const {
  const uint8_t* p = buf_.data() + at;
  const size_t n = buf_.size() - at;
  auto where = [&] { return "byte " + std::to_string(base_ + at) + ": "; };  // only on errors
  if (n < 2) return Parse::kNeedMore;
  rec->tag = p[0] & 15;
  rec->form = p[1];
  const uint8_t form = p[1];
  size_t pos = 2;
  uint64_t length = 0;
  if (form < kBbaFormPredicted) {  // short predicted unit: delta 1, the form is the length
    rec->kind = BbaRecordKind::kPredictedUnit;
    rec->frame_value = 1;
    length = form;
  } else {
    if (form < kBbaFormIntra) {
      rec->kind = BbaRecordKind::kPredictedUnit;
      rec->frame_value = (form & 63u) + 1;
    } else if (form == kBbaFormIntra) {
      rec->kind = BbaRecordKind::kIntraUnit;
    } else {
      rec->kind = form < kBbaFormControl ? BbaRecordKind::kReserved : BbaRecordKind::kControl;
    }
    if (rec->kind == BbaRecordKind::kIntraUnit || (rec->kind == BbaRecordKind::kPredictedUnit && (form & 63u) == 63)) {
      uint64_t v = 0;
      const int used = records::GetVarint(p + pos, n - pos, 5, &v);
      if (used == 0) return Parse::kNeedMore;
      if (rec->kind == BbaRecordKind::kPredictedUnit) v += 64;
      if (used < 0 || v > 0xffffffffu) {
        *error = ErrorCode::kCorrupt;
        *why = where() + "a " + KindName(form) + " record with a frame number beyond 2^32 - 1";
        return Parse::kBad;
      }
      rec->frame_value = v;
      pos += static_cast<size_t>(used);
    }
    const int used = records::GetVarint(p + pos, n - pos, 4, &length);
    if (used == 0) return Parse::kNeedMore;
    if (used < 0 || length > kBbaMaxRecordPayload) {
      *error = ErrorCode::kCorrupt;
      *why = where() + "a " + KindName(form) + " record longer than 16 MiB";
      return Parse::kBad;
    }
    pos += static_cast<size_t>(used);
  }
  const bool crc8 = pos + length <= kBbaCrc8MaxCovered;
  const size_t crc_size = crc8 ? 1 : 2;
  if (n - pos < length + crc_size) {
    *error = ErrorCode::kTruncated;
    *why = where() + "the stream ends inside a " + KindName(form) + " record (" + std::to_string(length + crc_size) + " more bytes expected, " +
           std::to_string(n - pos) + " left)";
    return Parse::kNeedMore;
  }
  const size_t covered = pos + static_cast<size_t>(length);
  if (crc8 ? Crc8(p, covered) != p[covered] : Crc16(p, covered) != static_cast<uint16_t>((p[covered] << 8) | p[covered + 1])) {
    *error = ErrorCode::kCorrupt;
    *why = where() + "a " + std::string(KindName(form)) + " record fails its " + (crc8 ? "CRC-8" : "CRC-16") + " check";
    return Parse::kBad;
  }
  rec->payload = p + pos;
  rec->payload_size = static_cast<size_t>(length);
  rec->size = covered + crc_size;
  return Parse::kRecord;
}

void BbaDemuxer::StartDamage(ErrorCode error, const std::string& why) {
  if (in_damage_ || silent_skip_) return;
  in_damage_ = true;
  damage_start_ = base_ + pos_;
  damage_error_ = error;
  damage_message_ = why;
}

bool BbaDemuxer::TakeDamage(BbaDemuxEvent* event) {
  if (!in_damage_) return false;
  in_damage_ = false;
  damage_since_unit_ = true;
  *event = BbaDemuxEvent{};
  event->type = BbaDemuxEventType::kDamage;
  event->offset = damage_start_;
  event->size = base_ + pos_ - damage_start_;
  event->error = damage_error_;
  event->message = damage_message_ + " (" + std::to_string(event->size) + " bytes skipped)";
  damaged_bytes_ += event->size;
  return true;
}

BbaDemuxStatus BbaDemuxer::Next(BbaDemuxEvent* event) {
  for (;;) {
    if (pending_unit_) {
      pending_unit_ = false;
      *event = pending_;
      return BbaDemuxStatus::kEvent;
    }
    if (finished_) return BbaDemuxStatus::kEnd;
    const size_t avail = buf_.size() - pos_;
    if (!preamble_done_) {
      if (avail < kBbaPreambleSize && !ended_) return BbaDemuxStatus::kAgain;
      const uint8_t* p = buf_.data() + pos_;
      *event = BbaDemuxEvent{};
      event->type = BbaDemuxEventType::kDamage;
      event->offset = base_ + pos_;
      event->size = avail;
      if (avail < kBbaPreambleSize || std::memcmp(p, kBbaMagic, 8) != 0) {
        event->error = avail < kBbaPreambleSize ? ErrorCode::kTruncated : ErrorCode::kCorrupt;
        event->message = "byte 0: not a .bba stream (" + std::string(avail < kBbaPreambleSize ? "shorter than the preamble" : "bad magic") + ")";
      } else if (p[8] != kBbaFileVersion) {
        event->error = ErrorCode::kUnsupported;
        event->message = "byte 8: .bba version " + std::to_string(p[8]) +
                         (p[8] == kBbaFileVersionLegacy ? " is read whole (ParseBbaFile), not streamed"
                          : p[8] == 2 ? " (a development format, no longer read: re-encode the source)"
                                      : " (this reader streams version 3)");
      } else if (p[9] != 0 || p[10] != 0 || p[11] != 0) {
        event->error = ErrorCode::kCorrupt;
        event->message = "bytes 9..11: the reserved bytes of the preamble must be 0";
      } else {
        version_ = p[8];
        pos_ += kBbaPreambleSize;
        preamble_done_ = true;
        continue;
      }
      version_ = avail >= 9 ? p[8] : 0;
      finished_ = true;  // nothing after a bad preamble can be trusted
      damaged_bytes_ += avail;
      return BbaDemuxStatus::kEvent;
    }
    if (avail == 0) {
      if (!ended_) return BbaDemuxStatus::kAgain;
      if (TakeDamage(event)) return BbaDemuxStatus::kEvent;
      if (!end_reported_) {
        end_reported_ = true;
        if (have_header_ && !saw_end_ && !lost_ && (have_unit_ || damage_since_unit_)) {  // lost_: already reported
          LostEvent(event, have_unit_, last_frame_);
          event->offset = base_ + pos_;
          return BbaDemuxStatus::kEvent;
        }
      }
      finished_ = true;
      return BbaDemuxStatus::kEnd;
    }
    if (!IsLead(buf_[pos_])) {
      StartDamage(ErrorCode::kCorrupt, "byte " + std::to_string(base_ + pos_) + ": no record starts here (sync byte expected)");
      while (pos_ < buf_.size() && !IsLead(buf_[pos_])) ++pos_;
      continue;
    }
    Record rec;
    ErrorCode error = ErrorCode::kCorrupt;
    std::string why;
    Parse parse = TryRecord(pos_, &rec, &error, &why);
    if (parse == Parse::kNeedMore && !ended_) {
      // While resynchronizing, a false sync byte may claim a long record: when a complete
      // valid record starts later in the buffer, this candidate is not a record.
      bool later = false;
      if (in_damage_ || silent_skip_) {
        for (size_t at = pos_ + 1; !later && at < buf_.size(); ++at) {
          if (!IsLead(buf_[at])) continue;
          Record other;
          ErrorCode e2;
          std::string w2;
          later = TryRecord(at, &other, &e2, &w2) == Parse::kRecord;
        }
      }
      if (!later) return BbaDemuxStatus::kAgain;
      parse = Parse::kBad;
    }
    if (parse != Parse::kRecord) {
      if (why.empty()) {
        error = ErrorCode::kTruncated;
        why = "byte " + std::to_string(base_ + pos_) + ": the stream ends inside a record header";
      }
      if (!in_damage_ && !silent_skip_ && rec.form <= kBbaFormIntra) damage_since_unit_ = true;
      StartDamage(error, why);
      ++pos_;
      continue;
    }
    // a valid record: first close a damaged region before it
    if (TakeDamage(event)) return BbaDemuxStatus::kEvent;
    silent_skip_ = false;
    const size_t at = pos_;
    pos_ += rec.size;
    if (HandleRecord(rec, event)) {
      event->offset = base_ + at;
      event->size = rec.size;
      if (pending_unit_) {
        pending_.offset = event->offset;
        pending_.size = event->size;
      }
      return BbaDemuxStatus::kEvent;
    }
  }
}

bool BbaDemuxer::HandleRecord(const Record& rec, BbaDemuxEvent* event) {
  auto where = [&] { return "byte " + std::to_string(base_ + pos_ - rec.size) + ": "; };  // only on errors
  auto damage = [&](ErrorCode code, const std::string& message) {
    *event = BbaDemuxEvent{};
    event->type = BbaDemuxEventType::kDamage;
    event->error = code;
    event->message = where() + message;
    damaged_bytes_ += rec.size;
    damage_since_unit_ = true;
    return true;
  };
  if (rec.kind == BbaRecordKind::kReserved) return false;  // later versions: skipped
  if (rec.kind == BbaRecordKind::kControl) {
    const auto type = static_cast<BbaControlType>(rec.form & 31);
    if (type == BbaControlType::kHeader) {
      if (have_header_) {
        if (header_payload_.size() == rec.payload_size && std::equal(header_payload_.begin(), header_payload_.end(), rec.payload)) return false;
        return damage(ErrorCode::kUnsupported, "a repeated HEADER record differs from the first (a new stream needs a new demuxer)");
      }
      auto h = ParseBbaHeader(rec.payload, rec.payload_size);
      if (!h.ok()) return damage(h.error().code, "HEADER record: " + h.error().message);
      header_ = std::move(*h);
      header_payload_.assign(rec.payload, rec.payload + rec.payload_size);
      have_header_ = true;
      *event = BbaDemuxEvent{};
      event->type = BbaDemuxEventType::kHeader;
      return true;
    }
    if (!have_header_) return false;  // before the header: nothing to interpret it with
    switch (type) {
      case BbaControlType::kModel:
        if (rec.payload_size < 1 || rec.payload[0] > static_cast<uint8_t>(BbaModelType::kSbm)) {
          return damage(ErrorCode::kUnsupported, "MODEL record of unknown model type " + std::to_string(rec.payload_size ? rec.payload[0] : 0));
        }
        *event = BbaDemuxEvent{};
        event->type = BbaDemuxEventType::kModel;
        event->model_type = static_cast<BbaModelType>(rec.payload[0]);
        event->data = rec.payload + 1;
        event->data_size = rec.payload_size - 1;
        return true;
      case BbaControlType::kIndex: {
        auto index = BbaIndex::Parse(rec.payload, rec.payload_size);
        if (!index.ok()) return damage(index.error().code, index.error().message);
        index_ = std::move(*index);
        *event = BbaDemuxEvent{};
        event->type = BbaDemuxEventType::kIndex;
        return true;
      }
      case BbaControlType::kEnd: {
        if (rec.payload_size != kBbaEndPayloadSize) {
          return damage(ErrorCode::kCorrupt, "an END record of " + std::to_string(rec.payload_size) + " bytes (13 expected)");
        }
        saw_end_ = true;
        *event = BbaDemuxEvent{};
        event->type = BbaDemuxEventType::kEnd;
        // the END record carries the last unit record's frame number: a mismatch means the
        // last units were lost
        const bool had_units = rec.payload[8] != 0;
        const uint32_t last = records::GetU32(rec.payload + 9);
        if (!lost_ && ((have_unit_ && (!had_units || last != last_frame_)) || (!have_unit_ && damage_since_unit_))) {  // lost_: already reported
          // report the loss before the END event
          pending_ = *event;
          pending_unit_ = true;
          LostEvent(event, have_unit_, last_frame_);
          lost_ = damage_since_unit_ = false;
        }
        end_reported_ = true;
        finished_ = true;
        return true;
      }
      default:
        return false;  // unknown control records: skipped
    }
  }
  // a unit
  if (!have_header_) return false;
  const bool intra = rec.kind == BbaRecordKind::kIntraUnit;
  // the tag is the continuity counter: the unit records before this one, mod 16
  const bool continuous = have_unit_ && rec.tag == next_continuity_;
  uint64_t frame = rec.frame_value;
  if (!intra) {
    if (!have_unit_) return false;  // nothing to predict from (joining, after Reset): no frame number either
    // after a loss: the lost units (at least tag - expected mod 16 of them) each took at least
    // one frame, so this is a lower bound of the frame number (exact when they were fewer than
    // 16 units of one frame each)
    const uint64_t lost_units = continuous ? 0 : ((rec.tag - next_continuity_) & 15u);
    frame = last_frame_ + lost_units + rec.frame_value;
    if (frame > 0xffffffffu) return damage(ErrorCode::kCorrupt, "a UNIT record whose frame number is beyond 2^32 - 1");
  } else if (have_unit_ && !lost_ && continuous && frame <= last_frame_) {
    return damage(ErrorCode::kCorrupt, "a UNIT record whose frame number does not increase");
  }
  BbaDemuxEvent unit;
  unit.type = BbaDemuxEventType::kUnit;
  unit.unit = {static_cast<uint32_t>(frame), intra, rec.payload, rec.payload_size};
  // a loss: the tag does not match, or (first unit) damage came before it
  const bool loss = have_unit_ ? !continuous : (intra && damage_since_unit_);
  const bool had_unit = have_unit_;
  const uint32_t last = last_frame_;
  unit.unit.after_loss = !intra && (loss || lost_);
  lost_ = intra ? false : (lost_ || loss);
  damage_since_unit_ = false;
  have_unit_ = true;
  next_continuity_ = static_cast<uint8_t>((rec.tag + 1) & 15u);
  last_frame_ = static_cast<uint32_t>(frame);
  if (loss) {
    pending_ = unit;
    pending_unit_ = true;
    LostEvent(event, had_unit, last);
    return true;
  }
  *event = unit;
  return true;
}

}  // namespace bonestream::codec
