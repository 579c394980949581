// Incremental MP4 reader (mp4_demuxer.hpp; SPEC.md §"MP4 files and DASH segments").
#include "bonestream/codec/mp4_demuxer.hpp"

#include <algorithm>
#include <array>
#include <cstring>

#include "bonestream/codec/fba_mp4_track.hpp"
#include "bonestream/codec/iso_box.hpp"

namespace bonestream::codec {
namespace {

constexpr uint64_t kMaxMetaBox = 64ull << 20;  // moov / moof held whole: 64 MiB at most
// Samples of one track (a progressive table, or those of fragments waiting for their bytes):
// 4 Mi = 9.7 hours at 120 frames/s. A table with no per-sample fields (a fixed stsz size, a
// trun without sizes) could otherwise claim 2^32 samples in a few bytes.
constexpr uint64_t kMaxSamples = 1ull << 22;

// 14496-1 expandable descriptor size.
Status DescriptorSize(BoxCursor& c, uint32_t* size) {
  *size = 0;
  for (int i = 0; i < 4; ++i) {
    uint8_t b = 0;
    BS_RETURN_IF_ERROR(c.U8(&b));
    *size = (*size << 7) | (b & 0x7F);
    if (!(b & 0x80)) return Status::Ok();
  }
  return c.Fail(ErrorCode::kCorrupt, "a descriptor size runs over 4 bytes");
}

struct Esds {
  bool have = false;
  uint8_t object_type = 0, stream_type = 0;
  std::vector<uint8_t> dsi;
};

Status ParseEsds(BoxCursor c, Esds* out) {
  uint8_t version = 0;
  uint32_t flags = 0;
  BS_RETURN_IF_ERROR(c.FullBoxHeader(&version, &flags));
  uint8_t tag = 0;
  uint32_t size = 0;
  BS_RETURN_IF_ERROR(c.U8(&tag));
  if (tag != 0x03) return c.Fail(ErrorCode::kCorrupt, "expected an ES_Descriptor (tag 3), found tag " + std::to_string(tag));
  BS_RETURN_IF_ERROR(DescriptorSize(c, &size));
  if (size > c.remaining()) return c.Fail(ErrorCode::kTruncated, "the ES_Descriptor runs past the box");
  uint16_t es_id = 0;
  uint8_t es_flags = 0;
  BS_RETURN_IF_ERROR(c.U16(&es_id));
  BS_RETURN_IF_ERROR(c.U8(&es_flags));
  if (es_flags & 0x80) BS_RETURN_IF_ERROR(c.Skip(2));
  if (es_flags & 0x40) {
    uint8_t n = 0;
    BS_RETURN_IF_ERROR(c.U8(&n));
    BS_RETURN_IF_ERROR(c.Skip(n));
  }
  if (es_flags & 0x20) BS_RETURN_IF_ERROR(c.Skip(2));
  while (c.remaining() > 0) {
    BS_RETURN_IF_ERROR(c.U8(&tag));
    BS_RETURN_IF_ERROR(DescriptorSize(c, &size));
    if (size > c.remaining()) return c.Fail(ErrorCode::kTruncated, "descriptor tag " + std::to_string(tag) + " runs past the box");
    if (tag != 0x04) {
      BS_RETURN_IF_ERROR(c.Skip(size));
      continue;
    }
    const size_t end = c.position() + size;
    uint8_t st = 0;
    BS_RETURN_IF_ERROR(c.U8(&out->object_type));
    BS_RETURN_IF_ERROR(c.U8(&st));
    out->stream_type = st >> 2;
    BS_RETURN_IF_ERROR(c.Skip(11));
    while (c.position() < end) {
      BS_RETURN_IF_ERROR(c.U8(&tag));
      BS_RETURN_IF_ERROR(DescriptorSize(c, &size));
      if (c.position() + size > end) return c.Fail(ErrorCode::kTruncated, "descriptor tag " + std::to_string(tag) + " runs past its DecoderConfigDescriptor");
      if (tag == 0x05) {
        BS_RETURN_IF_ERROR(c.Bytes(size, &out->dsi));
      } else {
        BS_RETURN_IF_ERROR(c.Skip(size));
      }
    }
    out->have = true;
  }
  return Status::Ok();
}

// Reads an unsigned field of n bytes (0, 4 or 8) of an iloc entry.
Status ReadN(BoxCursor& c, int n, uint64_t* v) {
  *v = 0;
  if (n == 0) return Status::Ok();
  if (n == 4) {
    uint32_t x = 0;
    BS_RETURN_IF_ERROR(c.U32(&x));
    *v = x;
    return Status::Ok();
  }
  if (n == 8) return c.U64(v);
  return c.Fail(ErrorCode::kUnsupported, "iloc field size " + std::to_string(n) + " (only 0, 4 and 8 are read)");
}

Status ParseModelMeta(BoxCursor c, Mp4TrackInfo* t) {
  uint8_t version = 0;
  uint32_t flags = 0;
  BS_RETURN_IF_ERROR(c.FullBoxHeader(&version, &flags));
  uint32_t handler = 0, primary = 0;
  std::string content_type;
  uint64_t extent_offset = 0, extent_length = 0;
  bool have_extent = false;
  std::vector<uint8_t> idat;
  BoxCursor iloc_at(nullptr, 0, 0, "");
  BS_RETURN_IF_ERROR(c.ForEachChild([&](uint32_t type, BoxCursor& b) -> Status {
    if (type == FourCC("hdlr")) {
      BS_RETURN_IF_ERROR(b.Skip(8));
      BS_RETURN_IF_ERROR(b.U32(&handler));
    } else if (type == FourCC("pitm")) {
      BS_RETURN_IF_ERROR(b.FullBoxHeader(&version, &flags));
      if (version == 0) {
        uint16_t id = 0;
        BS_RETURN_IF_ERROR(b.U16(&id));
        primary = id;
      } else {
        BS_RETURN_IF_ERROR(b.U32(&primary));
      }
    } else if (type == FourCC("iinf")) {
      BS_RETURN_IF_ERROR(b.FullBoxHeader(&version, &flags));
      BS_RETURN_IF_ERROR(b.Skip(version == 0 ? 2 : 4));
      BS_RETURN_IF_ERROR(b.ForEachChild([&](uint32_t etype, BoxCursor& e) -> Status {
        if (etype != FourCC("infe")) return Status::Ok();
        uint8_t ev = 0;
        uint32_t ef = 0;
        BS_RETURN_IF_ERROR(e.FullBoxHeader(&ev, &ef));
        if (ev < 2) return Status::Ok();
        uint32_t id = 0, item_type = 0;
        if (ev == 2) {
          uint16_t id16 = 0;
          BS_RETURN_IF_ERROR(e.U16(&id16));
          id = id16;
        } else {
          BS_RETURN_IF_ERROR(e.U32(&id));
        }
        BS_RETURN_IF_ERROR(e.Skip(2));
        BS_RETURN_IF_ERROR(e.U32(&item_type));
        std::string name, ct;
        BS_RETURN_IF_ERROR(e.CString(&name));
        BS_RETURN_IF_ERROR(e.CString(&ct));
        if (item_type == FourCC("mime") && (primary == 0 || id == primary)) content_type = ct;
        return Status::Ok();
      }));
    } else if (type == FourCC("iloc")) {
      iloc_at = b;
    } else if (type == FourCC("idat")) {
      BS_RETURN_IF_ERROR(b.Bytes(b.remaining(), &idat));
    }
    return Status::Ok();
  }));
  if (handler != FourCC("bsmo")) return Status::Ok();  // someone else's metadata
  BoxCursor b = iloc_at;
  if (b.path().empty()) return c.Fail(ErrorCode::kCorrupt, "the model meta box has no iloc box");
  BS_RETURN_IF_ERROR(b.FullBoxHeader(&version, &flags));
  uint8_t s1 = 0, s2 = 0;
  BS_RETURN_IF_ERROR(b.U8(&s1));
  BS_RETURN_IF_ERROR(b.U8(&s2));
  const int offset_size = s1 >> 4, length_size = s1 & 15, base_size = s2 >> 4, index_size = (version == 1 || version == 2) ? (s2 & 15) : 0;
  uint32_t count = 0;
  if (version < 2) {
    uint16_t c16 = 0;
    BS_RETURN_IF_ERROR(b.U16(&c16));
    count = c16;
  } else {
    BS_RETURN_IF_ERROR(b.U32(&count));
  }
  for (uint32_t i = 0; i < count && !have_extent; ++i) {
    uint32_t id = 0;
    if (version < 2) {
      uint16_t id16 = 0;
      BS_RETURN_IF_ERROR(b.U16(&id16));
      id = id16;
    } else {
      BS_RETURN_IF_ERROR(b.U32(&id));
    }
    uint16_t method = 0, dref = 0, extents = 0;
    if (version >= 1) BS_RETURN_IF_ERROR(b.U16(&method));
    method &= 15;
    BS_RETURN_IF_ERROR(b.U16(&dref));
    uint64_t base = 0;
    BS_RETURN_IF_ERROR(ReadN(b, base_size, &base));
    BS_RETURN_IF_ERROR(b.U16(&extents));
    for (uint16_t k = 0; k < extents; ++k) {
      uint64_t index = 0, off = 0, len = 0;
      BS_RETURN_IF_ERROR(ReadN(b, index_size, &index));
      BS_RETURN_IF_ERROR(ReadN(b, offset_size, &off));
      BS_RETURN_IF_ERROR(ReadN(b, length_size, &len));
      if ((primary == 0 || id == primary) && k == 0) {
        if (method != 1 || extents != 1) return b.Fail(ErrorCode::kUnsupported, "the model item must be one extent in idat (construction_method 1)");
        extent_offset = base + off;
        extent_length = len;
        have_extent = true;
      }
    }
  }
  if (!have_extent) return b.Fail(ErrorCode::kCorrupt, "no location for the model item");
  if (extent_length == 0) extent_length = idat.size() - std::min<uint64_t>(extent_offset, idat.size());
  if (extent_offset > idat.size() || extent_length > idat.size() - extent_offset) return b.Fail(ErrorCode::kCorrupt, "the model item runs past its idat box");
  if (content_type == Mp4ModelContentType(BbaModelType::kSkeleton)) {
    t->model_type = BbaModelType::kSkeleton;
  } else if (content_type == Mp4ModelContentType(BbaModelType::kSbm)) {
    t->model_type = BbaModelType::kSbm;
  } else {
    return b.Fail(ErrorCode::kUnsupported, "model item of content type '" + content_type + "'");
  }
  t->model.assign(idat.begin() + static_cast<std::ptrdiff_t>(extent_offset), idat.begin() + static_cast<std::ptrdiff_t>(extent_offset + extent_length));
  return Status::Ok();
}

struct TrakInfo {
  uint32_t id = 0;
  uint32_t handler = 0;
  uint32_t entry = 0;
  uint32_t media_timescale = 0;
  uint64_t media_duration = 0;
  Esds esds;
  uint64_t empty_edit = 0;  // in movie time units
  std::vector<std::pair<uint32_t, uint32_t>> stts;
  std::vector<uint32_t> stss;
  bool have_stss = false;
  std::vector<std::array<uint32_t, 3>> stsc;
  std::vector<uint32_t> sizes;
  std::vector<uint64_t> chunks;
  Mp4TrackInfo model;  // model fields only
};

// An entry count (the error names the count field's offset).
Status ReadCount(BoxCursor& b, uint32_t* n, size_t entry_bytes) {
  const uint64_t at = b.file_offset();
  BS_RETURN_IF_ERROR(b.U32(n));
  if (static_cast<uint64_t>(*n) * entry_bytes > b.remaining()) {
    return MakeError(ErrorCode::kTruncated, "byte " + std::to_string(at) + ": box " + b.path() + ": " + std::to_string(*n) + " entries of " +
                                                std::to_string(entry_bytes) + " bytes do not fit the box");
  }
  return Status::Ok();
}

Status ParseStbl(BoxCursor c, TrakInfo* t) {
  return c.ForEachChild([&](uint32_t type, BoxCursor& b) -> Status {
    uint8_t version = 0;
    uint32_t flags = 0, n = 0;
    if (type == FourCC("stsd")) {
      BS_RETURN_IF_ERROR(b.FullBoxHeader(&version, &flags));
      BS_RETURN_IF_ERROR(b.U32(&n));
      if (n == 0) return b.Fail(ErrorCode::kCorrupt, "no sample entry");
      BoxCursor e(nullptr, 0, 0, "");
      BS_RETURN_IF_ERROR(b.Child(&t->entry, &e));
      if (t->entry == FourCC("mp4s") || t->entry == FourCC("mp4v")) {
        // SampleEntry (8 bytes), and for mp4v the VisualSampleEntry fields (70 bytes)
        BS_RETURN_IF_ERROR(e.Skip(t->entry == FourCC("mp4v") ? 78 : 8));
        BS_RETURN_IF_ERROR(e.ForEachChild([&](uint32_t et, BoxCursor& eb) { return et == FourCC("esds") ? ParseEsds(eb, &t->esds) : Status::Ok(); }));
      }
    } else if (type == FourCC("stts")) {
      BS_RETURN_IF_ERROR(b.FullBoxHeader(&version, &flags));
      BS_RETURN_IF_ERROR(ReadCount(b, &n, 8));
      t->stts.resize(n);
      for (auto& e : t->stts) {
        BS_RETURN_IF_ERROR(b.U32(&e.first));
        BS_RETURN_IF_ERROR(b.U32(&e.second));
      }
    } else if (type == FourCC("stss")) {
      BS_RETURN_IF_ERROR(b.FullBoxHeader(&version, &flags));
      BS_RETURN_IF_ERROR(ReadCount(b, &n, 4));
      t->have_stss = true;
      t->stss.resize(n);
      for (auto& e : t->stss) BS_RETURN_IF_ERROR(b.U32(&e));
    } else if (type == FourCC("stsc")) {
      BS_RETURN_IF_ERROR(b.FullBoxHeader(&version, &flags));
      BS_RETURN_IF_ERROR(ReadCount(b, &n, 12));
      t->stsc.resize(n);
      for (auto& e : t->stsc)
        for (auto& x : e) BS_RETURN_IF_ERROR(b.U32(&x));
    } else if (type == FourCC("stsz")) {
      BS_RETURN_IF_ERROR(b.FullBoxHeader(&version, &flags));
      uint32_t fixed = 0;
      BS_RETURN_IF_ERROR(b.U32(&fixed));
      BS_RETURN_IF_ERROR(ReadCount(b, &n, fixed ? 0 : 4));
      if (n > kMaxSamples) return b.Fail(ErrorCode::kLimit, std::to_string(n) + " samples (this reader takes at most " + std::to_string(kMaxSamples) + ")");
      t->sizes.assign(n, fixed);
      if (!fixed)
        for (auto& e : t->sizes) BS_RETURN_IF_ERROR(b.U32(&e));
    } else if (type == FourCC("stco") || type == FourCC("co64")) {
      BS_RETURN_IF_ERROR(b.FullBoxHeader(&version, &flags));
      const bool wide = type == FourCC("co64");
      BS_RETURN_IF_ERROR(ReadCount(b, &n, wide ? 8 : 4));
      t->chunks.resize(n);
      for (auto& e : t->chunks) {
        if (wide) {
          BS_RETURN_IF_ERROR(b.U64(&e));
        } else {
          uint32_t x = 0;
          BS_RETURN_IF_ERROR(b.U32(&x));
          e = x;
        }
      }
    }
    return Status::Ok();
  });
}

Status ParseTrak(BoxCursor c, TrakInfo* t) {
  return c.ForEachChild([&](uint32_t type, BoxCursor& b) -> Status {
    uint8_t version = 0;
    uint32_t flags = 0;
    if (type == FourCC("tkhd")) {
      BS_RETURN_IF_ERROR(b.FullBoxHeader(&version, &flags));
      BS_RETURN_IF_ERROR(b.Skip(version == 1 ? 16 : 8));
      BS_RETURN_IF_ERROR(b.U32(&t->id));
    } else if (type == FourCC("edts")) {
      BS_RETURN_IF_ERROR(b.ForEachChild([&](uint32_t et, BoxCursor& e) -> Status {
        if (et != FourCC("elst")) return Status::Ok();
        BS_RETURN_IF_ERROR(e.FullBoxHeader(&version, &flags));
        uint32_t n = 0;
        BS_RETURN_IF_ERROR(e.U32(&n));
        if (n == 0) return Status::Ok();
        uint64_t dur = 0, media_time = 0;
        if (version == 1) {
          BS_RETURN_IF_ERROR(e.U64(&dur));
          BS_RETURN_IF_ERROR(e.U64(&media_time));
        } else {
          uint32_t d32 = 0, m32 = 0;
          BS_RETURN_IF_ERROR(e.U32(&d32));
          BS_RETURN_IF_ERROR(e.U32(&m32));
          dur = d32;
          media_time = m32 == 0xFFFFFFFFu ? ~0ull : m32;
        }
        if (media_time == ~0ull) t->empty_edit = dur;
        return Status::Ok();
      }));
    } else if (type == FourCC("mdia")) {
      BS_RETURN_IF_ERROR(b.ForEachChild([&](uint32_t mt, BoxCursor& m) -> Status {
        if (mt == FourCC("mdhd")) {
          BS_RETURN_IF_ERROR(m.FullBoxHeader(&version, &flags));
          BS_RETURN_IF_ERROR(m.Skip(version == 1 ? 16 : 8));
          BS_RETURN_IF_ERROR(m.U32(&t->media_timescale));
          if (version == 1) {
            BS_RETURN_IF_ERROR(m.U64(&t->media_duration));
          } else {
            uint32_t d = 0;
            BS_RETURN_IF_ERROR(m.U32(&d));
            t->media_duration = d;
          }
        } else if (mt == FourCC("hdlr")) {
          BS_RETURN_IF_ERROR(m.Skip(8));
          BS_RETURN_IF_ERROR(m.U32(&t->handler));
        } else if (mt == FourCC("minf")) {
          BS_RETURN_IF_ERROR(m.ForEachChild([&](uint32_t it, BoxCursor& i) { return it == FourCC("stbl") ? ParseStbl(i, t) : Status::Ok(); }));
        }
        return Status::Ok();
      }));
    } else if (type == FourCC("meta")) {
      BS_RETURN_IF_ERROR(ParseModelMeta(b, &t->model));
    }
    return Status::Ok();
  });
}

bool IsBbaTrack(const TrakInfo& t) {
  return t.entry == FourCC("mp4s") && t.esds.have && t.esds.stream_type == kMp4StreamTypeScene && t.esds.object_type == kMp4ObjectTypeAfx &&
         !t.esds.dsi.empty() && t.esds.dsi[0] == kAfxObjectCodeBba;
}

// An MPEG-4 Visual track whose DSI starts with the fba_object start code (SPEC-FBA §10);
// MPEG-4 Part 2 video has a visual_object_sequence start code (0x000001B0) there instead.
bool IsFbaTrack(const TrakInfo& t) {
  return t.entry == FourCC("mp4v") && t.esds.have && t.esds.stream_type == kMp4StreamTypeVisual && t.esds.object_type == kMp4ObjectTypeVisual &&
         IsFbaDecoderSpecificInfo(t.esds.dsi);
}

}  // namespace

bool LooksLikeMp4(const uint8_t* data, size_t size) {
  if (size < 8) return false;
  const uint32_t type = (uint32_t{data[4]} << 24) | (uint32_t{data[5]} << 16) | (uint32_t{data[6]} << 8) | data[7];
  for (uint32_t t : {FourCC("ftyp"), FourCC("styp"), FourCC("moov"), FourCC("moof"), FourCC("sidx"), FourCC("free"), FourCC("mdat")}) {
    if (type == t) return true;
  }
  return false;
}

void Mp4Demuxer::Push(const uint8_t* data, size_t size) {
  if (size == 0) return;
  Compact();
  buf_.insert(buf_.end(), data, data + size);
}

void Mp4Demuxer::PushEnd() { ended_ = true; }

Error Mp4Demuxer::Fail(uint64_t offset, const std::string& what) {
  return MakeError(ErrorCode::kCorrupt, "byte " + std::to_string(offset) + ": " + what);
}

void Mp4Demuxer::Compact() {
  uint64_t keep = std::min(pos_, hold_from_);
  if (!pending_.empty()) keep = std::min(keep, pending_.front().offset);
  keep = std::min(keep, base_ + buf_.size());
  if (keep <= base_) return;
  const size_t drop = static_cast<size_t>(keep - base_);
  if (drop < 65536 && drop < buf_.size() / 2) return;
  buf_.erase(buf_.begin(), buf_.begin() + static_cast<std::ptrdiff_t>(drop));
  base_ = keep;
}

Status Mp4Demuxer::ParseMoov(const uint8_t* payload, size_t size, uint64_t offset) {
  if (have_track_) return Fail(offset - 8, "box 'moov': a second moov box");
  BoxCursor c(payload, size, offset, "moov");
  uint32_t movie_timescale = 0;
  std::vector<TrakInfo> traks;
  bool mvex = false;
  std::vector<std::pair<uint32_t, Trex>> trexes;
  BS_RETURN_IF_ERROR(c.ForEachChild([&](uint32_t type, BoxCursor& b) -> Status {
    uint8_t version = 0;
    uint32_t flags = 0;
    if (type == FourCC("mvhd")) {
      BS_RETURN_IF_ERROR(b.FullBoxHeader(&version, &flags));
      BS_RETURN_IF_ERROR(b.Skip(version == 1 ? 16 : 8));
      BS_RETURN_IF_ERROR(b.U32(&movie_timescale));
    } else if (type == FourCC("trak")) {
      traks.emplace_back();
      BS_RETURN_IF_ERROR(ParseTrak(b, &traks.back()));
    } else if (type == FourCC("mvex")) {
      mvex = true;
      BS_RETURN_IF_ERROR(b.ForEachChild([&](uint32_t xt, BoxCursor& x) -> Status {
        if (xt != FourCC("trex")) return Status::Ok();
        BS_RETURN_IF_ERROR(x.FullBoxHeader(&version, &flags));
        uint32_t id = 0, sdi = 0;
        Trex t;
        BS_RETURN_IF_ERROR(x.U32(&id));
        BS_RETURN_IF_ERROR(x.U32(&sdi));
        BS_RETURN_IF_ERROR(x.U32(&t.duration));
        BS_RETURN_IF_ERROR(x.U32(&t.size));
        BS_RETURN_IF_ERROR(x.U32(&t.flags));
        trexes.push_back({id, t});
        return Status::Ok();
      }));
    }
    return Status::Ok();
  }));
  const TrakInfo* ours = nullptr;
  std::string names;
  for (const TrakInfo& t : traks) {
    if (!ours && (IsBbaTrack(t) || IsFbaTrack(t))) ours = &t;
    std::string desc = "track " + std::to_string(t.id) + " (handler '" + FourCCName(t.handler) + "', sample entry '" + FourCCName(t.entry) + "'";
    if (t.esds.have) desc += ", streamType " + std::to_string(t.esds.stream_type) + ", objectTypeIndication " + std::to_string(t.esds.object_type);
    names += (names.empty() ? "" : "; ") + desc + ")";
  }
  if (!ours) {
    return MakeError(ErrorCode::kUnsupported, "byte " + std::to_string(offset - 8) + ": box 'moov': no BBA track (mp4s, streamType 3, objectTypeIndication 5, AFX code 7) and no FBA "
                                                  "track (mp4v, streamType 4, objectTypeIndication 0x20, DSI an fba_object start code); the file has " +
                                                  (names.empty() ? std::string("no tracks") : names));
  }
  const TrakInfo& t = *ours;
  if (t.media_timescale == 0) return Fail(offset, "box moov/trak/mdia/mdhd: missing, or its timescale is 0");
  track_.decoder_specific_info = t.esds.dsi;
  track_.model_type = t.model.model_type;
  track_.model = t.model.model;
  track_.track_id = t.id;
  media_timescale_ = t.media_timescale;
  media_duration_ = t.media_duration;
  empty_edit_ = t.empty_edit;
  movie_timescale_ = movie_timescale;
  if (IsFbaTrack(t)) {
    // The frame rate is in the first (intra) plane: timing waits for the first sample.
    track_.kind = Mp4StreamKind::kFba;
    rate_pending_ = true;
  } else {
    auto header = ParseBbaHeader(t.esds.dsi.data() + 1, t.esds.dsi.size() - 1);
    if (!header.ok()) return Fail(offset, "box moov/trak/mdia/minf/stbl/stsd/mp4s/esds: the BBA header in the DecoderSpecificInfo: " + header.error().message);
    track_.kind = Mp4StreamKind::kBba;
    BS_RETURN_IF_ERROR(SetTiming(header->frame_rate, offset));
  }
  fragmented_ = mvex;
  for (const auto& [id, trex] : trexes)
    if (id == t.id) trex_ = trex;
  // the progressive sample table
  const size_t n = t.sizes.size();
  table_.clear();
  table_.resize(n);
  {
    size_t k = 0;
    uint64_t dts = 0;
    for (const auto& [count, delta] : t.stts) {
      for (uint32_t i = 0; i < count && k < n; ++i, ++k) {
        table_[k].dts = dts;
        table_[k].duration = delta;
        dts += delta;
      }
    }
    if (k < n) return Fail(offset, "box moov/trak/mdia/minf/stbl/stts: times for " + std::to_string(k) + " of " + std::to_string(n) + " samples");
  }
  {
    size_t k = 0;
    for (size_t e = 0; e < t.stsc.size() && k < n; ++e) {
      const uint32_t first = t.stsc[e][0], per = t.stsc[e][1];
      const uint32_t last = e + 1 < t.stsc.size() ? t.stsc[e + 1][0] : static_cast<uint32_t>(t.chunks.size() + 1);
      if (first == 0 || last < first) return Fail(offset, "box moov/trak/mdia/minf/stbl/stsc: chunk numbers do not increase");
      for (uint32_t chunk = first; chunk < last && k < n; ++chunk) {
        if (chunk > t.chunks.size()) return Fail(offset, "box moov/trak/mdia/minf/stbl/stsc: chunk " + std::to_string(chunk) + " has no stco entry");
        uint64_t at = t.chunks[chunk - 1];
        for (uint32_t i = 0; i < per && k < n; ++i, ++k) {
          table_[k].offset = at;
          table_[k].size = t.sizes[k];
          at += t.sizes[k];  // at most 2^62 + 2^32: no wrap
          if (at > kMaxMp4Offset) return Fail(offset, "box moov/trak/mdia/minf/stbl/stco: sample " + std::to_string(k + 1) + " ends past byte 2^62");
        }
      }
    }
    if (k < n) return Fail(offset, "box moov/trak/mdia/minf/stbl/stsc: chunks for " + std::to_string(k) + " of " + std::to_string(n) + " samples");
  }
  for (size_t k = 0; k < n; ++k) table_[k].sync = !t.have_stss;
  for (uint32_t s : t.stss) {
    if (s == 0 || s > n) return Fail(offset, "box moov/trak/mdia/minf/stbl/stss: sample number " + std::to_string(s) + " of " + std::to_string(n));
    table_[s - 1].sync = true;
  }
  for (size_t k = 1; k < n; ++k) {
    if (table_[k].offset < table_[k - 1].offset + table_[k - 1].size) {
      return MakeError(ErrorCode::kUnsupported, "byte " + std::to_string(offset) + ": box moov: samples are not stored in decode order (sample " + std::to_string(k + 1) + ")");
    }
  }
  pending_.insert(pending_.end(), table_.begin(), table_.end());
  table_.clear();
  hold_from_ = ~0ull;
  have_track_ = true;
  return Status::Ok();
}

// The frame duration in the track's timescale, recomputed from the frame rate (so that a
// re-packaged file with another timescale still maps times to frames).
Status Mp4Demuxer::SetTiming(double frame_rate, uint64_t offset) {
  track_.frame_rate = frame_rate;
  timing_.timescale = media_timescale_;
  const double d = static_cast<double>(media_timescale_) / frame_rate;
  if (d < 0.5) return Fail(offset, "box moov/trak/mdia/mdhd: timescale " + std::to_string(media_timescale_) + " is finer than one frame");
  if (!(d < 4294967295.0)) {
    return Fail(offset, "box moov/trak/mdia/mdhd: timescale " + std::to_string(media_timescale_) + " at " + std::to_string(frame_rate) +
                            " frames/s makes a frame over 2^32 time units");
  }
  BS_ASSIGN_OR_RETURN(const Mp4Timing own, Mp4TimingFor(frame_rate));
  timing_.frame_duration = own.timescale == media_timescale_ ? own.frame_duration : static_cast<uint32_t>(d + 0.5);
  const double movie_ts = movie_timescale_ ? movie_timescale_ : media_timescale_;
  const double first = static_cast<double>(empty_edit_) / movie_ts * frame_rate + 0.5;
  if (!(first < 4294967296.0)) return Fail(offset, "box moov/trak/edts/elst: an empty edit of " + std::to_string(empty_edit_) + " time units starts the track beyond frame 2^32");
  track_.first_frame = static_cast<uint32_t>(first);
  track_.duration_frames = (media_duration_ + timing_.frame_duration / 2) / timing_.frame_duration;
  return Status::Ok();
}

Status Mp4Demuxer::ParseMoof(const uint8_t* payload, size_t size, uint64_t offset, uint64_t moof_offset) {
  if (!have_track_) return Fail(moof_offset, "box 'moof' before the moov box (a fragment needs its init segment first)");
  BoxCursor c(payload, size, offset, "moof");
  return c.ForEachChild([&](uint32_t traf_type, BoxCursor& traf) -> Status {
    if (traf_type != FourCC("traf")) return Status::Ok();
    uint32_t track_id = 0, tf_flags = 0;
    uint64_t base = moof_offset;
    Trex def = trex_;
    bool have_tfdt = false, ours = false;
    uint64_t dts = next_dts_;
    uint64_t data_at = 0;
    bool first_trun = true;
    BS_RETURN_IF_ERROR(traf.ForEachChild([&](uint32_t type, BoxCursor& b) -> Status {
      uint8_t version = 0;
      uint32_t flags = 0;
      if (type == FourCC("tfhd")) {
        BS_RETURN_IF_ERROR(b.FullBoxHeader(&version, &tf_flags));
        BS_RETURN_IF_ERROR(b.U32(&track_id));
        ours = track_id == track_.track_id;
        if (tf_flags & 0x01) BS_RETURN_IF_ERROR(b.U64(&base));
        if (tf_flags & 0x02) BS_RETURN_IF_ERROR(b.Skip(4));
        if (tf_flags & 0x08) BS_RETURN_IF_ERROR(b.U32(&def.duration));
        if (tf_flags & 0x10) BS_RETURN_IF_ERROR(b.U32(&def.size));
        if (tf_flags & 0x20) BS_RETURN_IF_ERROR(b.U32(&def.flags));
      } else if (!ours) {
        return Status::Ok();
      } else if (type == FourCC("tfdt")) {
        BS_RETURN_IF_ERROR(b.FullBoxHeader(&version, &flags));
        if (version == 1) {
          BS_RETURN_IF_ERROR(b.U64(&dts));
        } else {
          uint32_t d32 = 0;
          BS_RETURN_IF_ERROR(b.U32(&d32));
          dts = d32;
        }
        have_tfdt = true;
      } else if (type == FourCC("trun")) {
        BS_RETURN_IF_ERROR(b.FullBoxHeader(&version, &flags));
        uint32_t count = 0, first_flags = 0;
        BS_RETURN_IF_ERROR(b.U32(&count));
        if (flags & 0x01) {
          uint32_t off = 0;
          BS_RETURN_IF_ERROR(b.U32(&off));
          const int64_t rel = static_cast<int32_t>(off);
          if (base > kMaxMp4Offset || (rel < 0 && static_cast<uint64_t>(-rel) > base)) {
            return b.Fail(ErrorCode::kCorrupt, "data offset " + std::to_string(rel) + " from byte " + std::to_string(base) + " lies outside the file");
          }
          data_at = base + static_cast<uint64_t>(rel);
        } else if (first_trun) {
          data_at = base;
        }
        if (data_at > kMaxMp4Offset) return b.Fail(ErrorCode::kCorrupt, "sample data at byte " + std::to_string(data_at) + " lies past byte 2^62");
        first_trun = false;
        if (flags & 0x04) BS_RETURN_IF_ERROR(b.U32(&first_flags));
        const size_t per = 4 * (((flags >> 8) & 1) + ((flags >> 9) & 1) + ((flags >> 10) & 1) + ((flags >> 11) & 1));
        if (static_cast<uint64_t>(count) * per > b.remaining()) return b.Fail(ErrorCode::kTruncated, std::to_string(count) + " samples do not fit the box");
        if (pending_.size() + count > kMaxSamples) {
          return b.Fail(ErrorCode::kLimit, std::to_string(count) + " samples, " + std::to_string(pending_.size()) + " waiting (this reader holds at most " +
                                               std::to_string(kMaxSamples) + ")");
        }
        for (uint32_t i = 0; i < count; ++i) {
          Pending p;
          p.duration = def.duration;
          p.size = def.size;
          uint32_t sflags = (i == 0 && (flags & 0x04)) ? first_flags : def.flags;
          if (flags & 0x100) BS_RETURN_IF_ERROR(b.U32(&p.duration));
          if (flags & 0x200) BS_RETURN_IF_ERROR(b.U32(&p.size));
          if (flags & 0x400) BS_RETURN_IF_ERROR(b.U32(&sflags));
          if (i == 0 && (flags & 0x04)) sflags = first_flags;
          if (flags & 0x800) BS_RETURN_IF_ERROR(b.Skip(4));
          p.sync = !(sflags & 0x00010000);
          p.offset = data_at;
          p.dts = dts;
          data_at += p.size;  // at most 2^62 + 2^32: no wrap
          if (data_at > kMaxMp4Offset) return b.Fail(ErrorCode::kCorrupt, "sample " + std::to_string(i + 1) + " ends past byte 2^62");
          dts += p.duration;
          if (!pending_.empty() && p.offset < pending_.back().offset + pending_.back().size) {
            return b.Fail(ErrorCode::kUnsupported, "sample data out of order");
          }
          pending_.push_back(p);
        }
      }
      return Status::Ok();
    }));
    (void)have_tfdt;
    if (ours) next_dts_ = dts;
    return Status::Ok();
  });
}

Status Mp4Demuxer::ParseTopBox(uint32_t type, const uint8_t* payload, size_t size, uint64_t payload_offset, uint64_t box_offset) {
  if (type == FourCC("moov")) return ParseMoov(payload, size, payload_offset);
  if (type == FourCC("moof")) return ParseMoof(payload, size, payload_offset, box_offset);
  return Status::Ok();  // ftyp, styp, sidx, free, skip, mfra, ...: nothing we need
}

Result<Mp4DemuxStatus> Mp4Demuxer::Next(Mp4DemuxEvent* event) {
  if (failed_) return failure_;
  auto fail = [&](Error e) -> Result<Mp4DemuxStatus> {
    failed_ = true;
    failure_ = e;
    return e;
  };
  while (true) {
    if (rate_pending_ && !pending_.empty() && pending_.front().offset + pending_.front().size <= base_ + buf_.size()) {
      const Pending& p = pending_.front();
      if (p.offset < base_) return fail(Fail(p.offset, "box 'mdat': the FBA track's first sample lies before the bytes still held (a data offset pointing backwards)"));
      auto fps = FbaSampleFrameRate(buf_.data() + (p.offset - base_), p.size);
      if (!fps.ok()) return fail(Fail(p.offset, "box 'mdat': the FBA track's first sample: " + fps.error().message));
      const Status st = SetTiming(*fps, p.offset);
      if (!st.ok()) return fail(st.error());
      rate_pending_ = false;
    }
    if (have_track_ && !rate_pending_ && !track_reported_) {
      track_reported_ = true;
      event->type = Mp4DemuxEventType::kTrack;
      return Mp4DemuxStatus::kEvent;
    }
    const uint64_t avail_end = base_ + buf_.size();
    if (have_track_ && !rate_pending_ && !pending_.empty() && pending_.front().offset + pending_.front().size <= avail_end) {
      const Pending p = pending_.front();
      pending_.pop_front();
      if (p.offset < base_) return fail(Fail(p.offset, "internal: sample bytes dropped"));
      event->type = Mp4DemuxEventType::kSample;
      const uint64_t d = timing_.frame_duration;
      event->sample.frame_number = track_.first_frame + static_cast<uint32_t>((p.dts + d / 2) / d);
      event->sample.duration_frames = static_cast<uint32_t>((p.duration + d / 2) / d);
      event->sample.sync = p.sync;
      event->sample.data = buf_.data() + (p.offset - base_);
      event->sample.size = p.size;
      event->sample.offset = p.offset;
      return Mp4DemuxStatus::kEvent;
    }
    // the next top-level box
    if (pos_ != ~0ull && pos_ < avail_end) {
      BoxHeader h;
      bool complete = false;
      const size_t at = static_cast<size_t>(pos_ - base_);
      const Status st = ParseBoxHeader(buf_.data() + at, buf_.size() - at, pos_, &h, &complete);
      if (!st.ok()) return fail(st.error());
      if (complete) {
        if (!any_box_) {
          any_box_ = true;
          if (!LooksLikeMp4(buf_.data() + at, buf_.size() - at)) {
            return fail(Fail(pos_, "not an MP4 file or segment: the first box is '" + FourCCName(h.type) + "' (expected ftyp, styp, moov or moof)"));
          }
        }
        if (h.type == FourCC("mdat")) {
          if (!have_track_) hold_from_ = std::min(hold_from_, pos_);
          pos_ = h.to_end ? ~0ull : pos_ + h.size;
          continue;
        }
        if (h.to_end) {
          if (!ended_) return Mp4DemuxStatus::kAgain;
          h.size = avail_end - pos_;
        }
        if ((h.type == FourCC("moov") || h.type == FourCC("moof")) && h.size > kMaxMetaBox) {
          return fail(MakeError(ErrorCode::kLimit, "byte " + std::to_string(pos_) + ": box '" + FourCCName(h.type) + "' of " + std::to_string(h.size) + " bytes (this reader holds at most 64 MiB)"));
        }
        if (pos_ + h.size <= avail_end) {
          const uint64_t box_at = pos_;
          pos_ += h.size;
          const Status ps = ParseTopBox(h.type, buf_.data() + at + h.header_size, static_cast<size_t>(h.size - h.header_size), box_at + h.header_size, box_at);
          if (!ps.ok()) return fail(ps.error());
          continue;
        }
      }
    }
    if (!ended_) return Mp4DemuxStatus::kAgain;
    // the end of the input
    if (pos_ != ~0ull && pos_ < avail_end) {
      BoxHeader h;
      bool complete = false;
      const size_t at = static_cast<size_t>(pos_ - base_);
      (void)ParseBoxHeader(buf_.data() + at, buf_.size() - at, pos_, &h, &complete);
      if (!complete) return fail(MakeError(ErrorCode::kTruncated, "byte " + std::to_string(pos_) + ": the input ends inside a box header"));
      return fail(MakeError(ErrorCode::kTruncated, "byte " + std::to_string(pos_) + ": box '" + FourCCName(h.type) + "' of " + std::to_string(h.size) +
                                                       " bytes: the input ends after " + std::to_string(avail_end - pos_)));
    }
    if (!have_track_) {
      if (base_ + buf_.size() == 0) return fail(MakeError(ErrorCode::kTruncated, "byte 0: empty input (no moov box)"));
      return fail(MakeError(ErrorCode::kCorrupt, "byte " + std::to_string(avail_end) + ": the input ends without a moov box (an MP4 file, or a DASH init segment, must have one)"));
    }
    if (rate_pending_ && pending_.empty()) {
      return fail(MakeError(ErrorCode::kCorrupt, "byte " + std::to_string(avail_end) + ": the FBA track has no samples (its frame rate is in the first one)"));
    }
    if (!pending_.empty()) {
      const Pending& p = pending_.front();
      return fail(MakeError(ErrorCode::kTruncated, "byte " + std::to_string(p.offset) + ": box 'mdat': the input ends at byte " + std::to_string(avail_end) +
                                                       " inside a sample of " + std::to_string(p.size) + " bytes (" + std::to_string(pending_.size()) + " sample(s) missing)"));
    }
    return Mp4DemuxStatus::kEnd;
  }
}

Result<Mp4TrackSamples> ReadMp4Track(const uint8_t* data, size_t size, const std::string& name) {
  Mp4Demuxer d;
  d.Push(data, size);
  d.PushEnd();
  Mp4TrackSamples out;
  Mp4DemuxEvent ev;
  while (true) {
    auto r = d.Next(&ev);
    if (!r.ok()) return MakeError(r.error().code, name + ": " + r.error().message);
    if (*r != Mp4DemuxStatus::kEvent) break;
    if (ev.type == Mp4DemuxEventType::kTrack) {
      out.track = d.track();
    } else {
      Mp4Sample s;
      s.frame_number = ev.sample.frame_number;
      s.duration_frames = ev.sample.duration_frames;
      s.sync = ev.sample.sync;
      s.bytes.assign(ev.sample.data, ev.sample.data + ev.sample.size);
      out.samples.push_back(std::move(s));
    }
  }
  out.fragmented = d.fragmented();
  return out;
}

Result<BbaFile> ReadBbaFromMp4(const uint8_t* data, size_t size, const std::string& name) {
  BS_ASSIGN_OR_RETURN(Mp4TrackSamples t, ReadMp4Track(data, size, name));
  if (t.track.kind != Mp4StreamKind::kBba) {
    return MakeError(ErrorCode::kUnsupported, name + ": track " + std::to_string(t.track.track_id) + " is an FBA track (mp4v, MPEG-4 Visual), not a BBA track");
  }
  BbaFile file;
  auto header = ParseBbaHeader(t.track.decoder_specific_info.data() + 1, t.track.decoder_specific_info.size() - 1);
  if (!header.ok()) return MakeError(header.error().code, name + ": " + header.error().message);
  file.header = std::move(*header);
  file.model.type = t.track.model_type;
  file.model.bytes = t.track.model;
  for (Mp4Sample& s : t.samples) {
    BbaAccessUnit u;
    u.frame_number = s.frame_number;
    u.intra = s.sync;
    u.bytes = std::move(s.bytes);
    file.units.push_back(std::move(u));
  }
  return file;
}

}  // namespace bonestream::codec
