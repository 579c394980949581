// The .bba container version 3: index, muxer, whole-buffer parse (SPEC.md §2).
#include "bonestream/codec/bba_container.hpp"

#include <cstring>
#include <utility>
#include <optional>

#include "bba_records.hpp"
#include "bonestream/codec/bba_decoder.hpp"
#include "bonestream/codec/bba_demuxer.hpp"

namespace bonestream::codec {

using records::MakeControlRecord;
using records::PutVarint;

const BbaIndexEntry* BbaIndex::Lookup(uint32_t frame) const {
  if (entries.empty()) return nullptr;
  const BbaIndexEntry* best = &entries.front();
  for (const auto& e : entries) {
    if (e.frame_number <= frame) best = &e;
  }
  return best;
}

std::vector<uint8_t> BbaIndex::Serialize() const {
  std::vector<uint8_t> out;
  PutVarint(out, entries.size());
  uint32_t frame = 0;
  uint64_t offset = 0;
  for (const auto& e : entries) {
    PutVarint(out, e.frame_number - frame);
    PutVarint(out, e.byte_offset - offset);
    frame = e.frame_number;
    offset = e.byte_offset;
  }
  return out;
}

Result<BbaIndex> BbaIndex::Parse(const uint8_t* data, size_t size) {
  BbaIndex index;
  size_t pos = 0;
  auto next = [&](uint64_t* v) -> Status {
    const int n = records::GetVarint(data + pos, size - pos, 10, v);
    if (n <= 0) return MakeError(ErrorCode::kCorrupt, "INDEX record byte " + std::to_string(pos) + ": a malformed number");
    pos += static_cast<size_t>(n);
    return Status::Ok();
  };
  uint64_t count = 0;
  BS_RETURN_IF_ERROR(next(&count));
  if (count > size / 2) return MakeError(ErrorCode::kCorrupt, "INDEX record: " + std::to_string(count) + " entries cannot fit in it");
  uint64_t frame = 0, offset = 0;
  for (uint64_t i = 0; i < count; ++i) {
    uint64_t df = 0, dof = 0;
    BS_RETURN_IF_ERROR(next(&df));
    BS_RETURN_IF_ERROR(next(&dof));
    if (i > 0 && (df == 0 || dof == 0)) return MakeError(ErrorCode::kCorrupt, "INDEX record: entry " + std::to_string(i) + " does not increase");
    frame += df;
    offset += dof;
    if (frame > 0xffffffffu) return MakeError(ErrorCode::kCorrupt, "INDEX record: a frame number beyond 2^32 - 1");
    index.entries.push_back({static_cast<uint32_t>(frame), offset});
  }
  if (pos != size) return MakeError(ErrorCode::kCorrupt, "INDEX record: " + std::to_string(size - pos) + " bytes after the last entry");
  return index;
}

void BbaMuxer::Emit(std::vector<uint8_t>* out, const std::vector<uint8_t>& record) {
  out->insert(out->end(), record.begin(), record.end());
  offset_ += record.size();
}

Status BbaMuxer::Start(const BbaHeader& header, const BbaModelChunk& model, std::vector<uint8_t>* out) {
  if (started_) return MakeError(ErrorCode::kInvalidArgument, "BbaMuxer::Start called twice");
  BS_RETURN_IF_ERROR(header.Validate());
  const auto preamble = records::Preamble(kBbaFileVersion);
  Emit(out, preamble);
  const auto head = SerializeBbaHeader(header);
  header_record_ = MakeControlRecord(BbaControlType::kHeader, head.data(), head.size());
  Emit(out, header_record_);
  if (model.type != BbaModelType::kNone) {
    std::vector<uint8_t> payload{static_cast<uint8_t>(model.type)};
    payload.insert(payload.end(), model.bytes.begin(), model.bytes.end());
    if (payload.size() > kBbaMaxRecordPayload) return MakeError(ErrorCode::kLimit, "the model is larger than a record holds (16 MiB)");
    model_record_ = MakeControlRecord(BbaControlType::kModel, payload.data(), payload.size());
    Emit(out, model_record_);
  }
  started_ = true;
  return Status::Ok();
}

Status BbaMuxer::WriteUnit(const BbaAccessUnit& unit, std::vector<uint8_t>* out) {
  if (!started_ || finished_) return MakeError(ErrorCode::kInvalidArgument, "BbaMuxer::WriteUnit before Start or after Finish");
  if (!have_unit_ && !unit.intra) return MakeError(ErrorCode::kInvalidArgument, "the first access unit must be intra");
  if (have_unit_ && unit.frame_number <= last_frame_) {
    return MakeError(ErrorCode::kInvalidArgument, "access unit frame numbers must increase (frame " + std::to_string(unit.frame_number) + ")");
  }
  if (unit.bytes.size() > kBbaMaxRecordPayload) return MakeError(ErrorCode::kLimit, "an access unit larger than 16 MiB");
  if (unit.intra && have_unit_ && options_.repeat_model) {
    Emit(out, header_record_);
    if (!model_record_.empty()) Emit(out, model_record_);
  }
  // the tag: the unit records before this one, mod 16 (a receiver detects lost units with it)
  const auto record = records::MakeUnitRecord(continuity_, unit.intra, unit.intra ? unit.frame_number : unit.frame_number - last_frame_,
                                              unit.bytes.data(), unit.bytes.size());
  if (unit.intra) index_.entries.push_back({unit.frame_number, offset_});
  unit_overhead_ += record.size() - unit.bytes.size();
  Emit(out, record);
  continuity_ = static_cast<uint8_t>((continuity_ + 1) & 15);
  have_unit_ = true;
  last_frame_ = unit.frame_number;
  return Status::Ok();
}

Status BbaMuxer::Finish(std::vector<uint8_t>* out) {
  if (!started_ || finished_) return MakeError(ErrorCode::kInvalidArgument, "BbaMuxer::Finish before Start or twice");
  uint64_t index_offset = 0;
  if (options_.write_index) {
    index_offset = offset_;
    const auto payload = index_.Serialize();
    Emit(out, MakeControlRecord(BbaControlType::kIndex, payload.data(), payload.size()));
  }
  std::vector<uint8_t> end;
  records::PutU64(end, index_offset);
  end.push_back(have_unit_ ? 1 : 0);  // the last unit's frame number: lost last units show
  records::PutU32(end, have_unit_ ? last_frame_ : 0);
  Emit(out, MakeControlRecord(BbaControlType::kEnd, end.data(), end.size()));
  finished_ = true;
  return Status::Ok();
}

std::vector<BbaFile::IntraUnit> BbaFile::IntraUnits() const {
  std::vector<IntraUnit> index;
  for (size_t i = 0; i < units.size(); ++i) {
    if (units[i].intra) index.push_back({units[i].frame_number, static_cast<uint32_t>(i)});
  }
  return index;
}

uint32_t BbaFile::SeekUnit(uint32_t frame_number) const {
  uint32_t best = 0;
  for (const auto& e : IntraUnits()) {
    if (e.frame_number <= frame_number) best = e.unit;
  }
  return best;
}

namespace {
// The payload of a control record of `type` that fills data[0..size) exactly.
Result<std::pair<const uint8_t*, size_t>> ControlPayload(const uint8_t* data, size_t size, BbaControlType type, const char* what) {
  auto bad = [&](const std::string& why) { return MakeError(ErrorCode::kCorrupt, std::string(what) + " record: " + why); };
  if (size < 4 || (data[0] & 0xF0) != kBbaLeadNibble || data[1] != records::ControlForm(type)) return bad("not found where expected");
  uint64_t length = 0;
  const int used = records::GetVarint(data + 2, size - 2, 4, &length);
  if (used <= 0) return bad("its length does not match");
  const size_t pos = 2 + static_cast<size_t>(used);
  const size_t crc_size = pos + length <= kBbaCrc8MaxCovered ? 1 : 2;
  if (pos + length + crc_size != size) return bad("its length does not match");
  if (crc_size == 1 ? Crc8(data, pos + length) != data[pos + length]
                    : Crc16(data, pos + length) != static_cast<uint16_t>((data[pos + length] << 8) | data[pos + length + 1])) {
    return bad(crc_size == 1 ? "fails its CRC-8 check" : "fails its CRC-16 check");
  }
  return std::make_pair(data + pos, static_cast<size_t>(length));
}
}  // namespace

Result<uint64_t> ParseBbaEndRecord(const uint8_t* data, size_t size) {
  BS_ASSIGN_OR_RETURN(const auto payload, ControlPayload(data, size, BbaControlType::kEnd, "END"));
  if (payload.second != kBbaEndPayloadSize) {
    return MakeError(ErrorCode::kCorrupt, "END record: " + std::to_string(payload.second) + " bytes (13 expected)");
  }
  return records::GetU64(payload.first);
}

Result<BbaIndex> ParseBbaIndexRecord(const uint8_t* data, size_t size) {
  BS_ASSIGN_OR_RETURN(const auto payload, ControlPayload(data, size, BbaControlType::kIndex, "INDEX"));
  return BbaIndex::Parse(payload.first, payload.second);
}

std::vector<uint8_t> SerializeBbaFile(const BbaFile& file, const BbaMuxerOptions& options) {
  std::vector<uint8_t> out;
  BbaMuxer mux(options);
  // The callers hold validated headers and increasing units; errors here are programming
  // errors and leave a stream that the parser rejects.
  if (!mux.Start(file.header, file.model, &out).ok()) return out;
  for (const auto& u : file.units) {
    if (!mux.WriteUnit(u, &out).ok()) return out;
  }
  (void)mux.Finish(&out);
  return out;
}

Result<BbaFile> ParseBbaFile(const uint8_t* data, size_t size, const std::string& name) {
  if (size < kBbaPreambleSize || std::memcmp(data, kBbaMagic, 8) != 0) {
    return MakeError(ErrorCode::kCorrupt, name + ": not a .bba file (bad magic)");
  }
  if (data[8] == kBbaFileVersionLegacy) {
    BS_ASSIGN_OR_RETURN(BbaFile legacy, records::ParseBbaFileV1(data, size, name));
    legacy.container_version = kBbaFileVersionLegacy;
    return legacy;
  }
  BbaDemuxer demux;
  demux.Push(data, size);
  demux.PushEnd();
  BbaFile file;
  BbaDemuxEvent ev;
  std::vector<uint64_t> intra_offsets;
  bool have_index = false;
  std::optional<std::string> lost;
  while (demux.Next(&ev) == BbaDemuxStatus::kEvent) {
    switch (ev.type) {
      case BbaDemuxEventType::kHeader:
        file.header = demux.header();
        break;
      case BbaDemuxEventType::kModel:
        if (file.model.type == BbaModelType::kNone) file.model = {ev.model_type, std::vector<uint8_t>(ev.data, ev.data + ev.data_size)};
        break;
      case BbaDemuxEventType::kUnit:
        file.units.push_back({ev.unit.frame_number, ev.unit.intra, std::vector<uint8_t>(ev.unit.data, ev.unit.data + ev.unit.size)});
        if (ev.unit.intra) intra_offsets.push_back(ev.offset);
        break;
      case BbaDemuxEventType::kIndex:
        have_index = true;
        break;
      case BbaDemuxEventType::kEnd:
        break;
      case BbaDemuxEventType::kDamage:
        return MakeError(ev.error, name + ": " + ev.message);
      case BbaDemuxEventType::kUnitsLost:
        if (!lost) lost = "access units are missing after frame " + std::to_string(ev.last_frame);
        break;
    }
  }
  if (!demux.have_header()) return MakeError(ErrorCode::kCorrupt, name + ": no HEADER record");
  if (demux.truncated()) return MakeError(ErrorCode::kTruncated, name + ": the stream ends before its END record");
  if (lost) return MakeError(ErrorCode::kCorrupt, name + ": " + *lost);
  if (have_index) {
    const auto& entries = demux.index().entries;
    bool same = entries.size() == intra_offsets.size();
    for (size_t i = 0, j = 0; same && i < file.units.size(); ++i) {
      if (!file.units[i].intra) continue;
      same = entries[j].frame_number == file.units[i].frame_number && entries[j].byte_offset == intra_offsets[j];
      ++j;
    }
    if (!same) return MakeError(ErrorCode::kCorrupt, name + ": the INDEX record does not list the intra access units");
  }
  return file;
}

Result<std::vector<BbaDecodedFrame>> DecodeBbaUnits(const BbaFile& file, size_t first_unit) {
  BbaDecoder decoder;
  BS_RETURN_IF_ERROR(decoder.Init(file.header));
  std::vector<BbaDecodedFrame> frames;
  for (size_t i = first_unit; i < file.units.size(); ++i) BS_RETURN_IF_ERROR(DecodeUnitInto(decoder, file.units[i], &frames));
  return frames;
}

}  // namespace bonestream::codec
