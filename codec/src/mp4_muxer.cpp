// MP4 writer: progressive and fragmented files, DASH init and media segments (SPEC.md
// §"MP4 files and DASH segments").
#include "bonestream/codec/mp4_muxer.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "bonestream/codec/iso_box.hpp"

namespace bonestream::codec {
namespace {

constexpr uint32_t kTrackId = 1;
constexpr uint32_t kSyncFlags = 0x02000000;     // sample_depends_on = 2 (an intra unit)
constexpr uint32_t kNonSyncFlags = 0x01010000;  // sample_depends_on = 1, sample_is_non_sync_sample

void Matrix(BoxWriter& w) {
  const uint32_t m[9] = {0x00010000, 0, 0, 0, 0x00010000, 0, 0, 0, 0x40000000};
  for (uint32_t v : m) w.U32(v);
}

// 14496-1 expandable size (minimal form).
void DescriptorHeader(std::vector<uint8_t>* out, uint8_t tag, size_t size) {
  out->push_back(tag);
  uint8_t groups[4];
  int n = 0;
  do {
    groups[n++] = static_cast<uint8_t>(size & 0x7F);
    size >>= 7;
  } while (size > 0 && n < 4);
  for (int i = n - 1; i >= 0; --i) out->push_back(static_cast<uint8_t>(groups[i] | (i > 0 ? 0x80 : 0)));
}

struct Rates {
  uint32_t buffer = 0, max = 0, avg = 0;
};

std::vector<uint8_t> EsDescriptor(const Mp4TrackInfo& t, const Rates& r) {
  std::vector<uint8_t> dsi;
  DescriptorHeader(&dsi, 0x05, t.decoder_specific_info.size());
  dsi.insert(dsi.end(), t.decoder_specific_info.begin(), t.decoder_specific_info.end());
  std::vector<uint8_t> dcd_body;
  BoxWriter d(&dcd_body);
  const bool fba = t.kind == Mp4StreamKind::kFba;
  d.U8(fba ? kMp4ObjectTypeVisual : kMp4ObjectTypeAfx);
  d.U8(((fba ? kMp4StreamTypeVisual : kMp4StreamTypeScene) << 2) | 0x01);  // upStream 0, reserved 1
  d.U24(r.buffer);
  d.U32(r.max);
  d.U32(r.avg);
  d.Bytes(dsi);
  std::vector<uint8_t> sl = {0x06, 0x01, 0x02};  // SLConfigDescriptor, predefined 2 (MP4 files)
  std::vector<uint8_t> es_body = {0x00, 0x00, 0x00};  // ES_ID 0 (14496-14: the track ID rules), flags 0
  DescriptorHeader(&es_body, 0x04, dcd_body.size());
  es_body.insert(es_body.end(), dcd_body.begin(), dcd_body.end());
  es_body.insert(es_body.end(), sl.begin(), sl.end());
  std::vector<uint8_t> es;
  DescriptorHeader(&es, 0x03, es_body.size());
  es.insert(es.end(), es_body.begin(), es_body.end());
  return es;
}

Rates RatesOf(const std::vector<Mp4Sample>& s, double fps) {
  Rates r;
  uint64_t total = 0, frames = 0, window = 0;
  size_t lo = 0;
  uint64_t best = 0;
  for (size_t i = 0; i < s.size(); ++i) {
    r.buffer = std::max<uint32_t>(r.buffer, static_cast<uint32_t>(s[i].bytes.size()));
    total += s[i].bytes.size();
    frames += s[i].duration_frames;
    window += s[i].bytes.size();
    while (static_cast<double>(s[i].frame_number - s[lo].frame_number) >= fps) window -= s[lo++].bytes.size();
    best = std::max(best, window);
  }
  const double seconds = static_cast<double>(frames) / fps;
  r.avg = seconds > 0 ? static_cast<uint32_t>(std::min(4e9, std::round(static_cast<double>(total) * 8.0 / seconds))) : 0;
  r.max = static_cast<uint32_t>(std::min<uint64_t>(best * 8, 0xFFFFFFFFu));
  return r;
}

Status CheckSamples(const std::vector<Mp4Sample>& samples, bool have_last, uint32_t next_frame) {
  if (samples.empty()) return MakeError(ErrorCode::kInvalidArgument, "MP4: no samples to write");
  if (!samples.front().sync) return MakeError(ErrorCode::kInvalidArgument, "MP4: the first sample (frame " + std::to_string(samples.front().frame_number) + ") is not a sync (intra) unit");
  for (size_t i = 0; i < samples.size(); ++i) {
    const Mp4Sample& s = samples[i];
    if (s.duration_frames == 0) return MakeError(ErrorCode::kInvalidArgument, "MP4: sample " + std::to_string(i) + " (frame " + std::to_string(s.frame_number) + ") has no duration");
    const uint32_t expect = i > 0 ? samples[i - 1].frame_number + samples[i - 1].duration_frames : next_frame;
    if ((i > 0 || have_last) && s.frame_number != expect) {
      return MakeError(ErrorCode::kInvalidArgument, "MP4: sample " + std::to_string(i) + " has frame " + std::to_string(s.frame_number) +
                                                        ", the previous one ends at frame " + std::to_string(expect));
    }
  }
  return Status::Ok();
}

void Ftyp(BoxWriter& w, uint32_t type, uint32_t major, std::initializer_list<uint32_t> brands) {
  w.Begin(type);
  w.U32(major);
  w.U32(0);
  for (uint32_t b : brands) w.U32(b);
  (void)w.End();
}

// The model as the track's primary meta item (14496-12 §8.11): hdlr 'bsmo', pitm, iloc
// (construction_method 1: in idat), iinf/infe (item_type 'mime'), idat.
Status ModelMeta(BoxWriter& w, const Mp4TrackInfo& t) {
  if (t.model_type == BbaModelType::kNone) return Status::Ok();
  w.BeginFull(FourCC("meta"), 0, 0);
  w.BeginFull(FourCC("hdlr"), 0, 0);
  w.U32(0);
  w.U32(FourCC("bsmo"));
  w.Zeros(12);
  w.CString("bonestream model");
  BS_RETURN_IF_ERROR(w.End());
  w.BeginFull(FourCC("pitm"), 0, 0);
  w.U16(1);
  BS_RETURN_IF_ERROR(w.End());
  w.BeginFull(FourCC("iloc"), 1, 0);
  w.U8(0x44);  // offset_size 4, length_size 4
  w.U8(0x00);  // base_offset_size 0, index_size 0
  w.U16(1);    // item_count
  w.U16(1);    // item_ID
  w.U16(1);    // construction_method 1 (idat)
  w.U16(0);    // data_reference_index
  w.U16(1);    // extent_count
  w.U32(0);
  w.U32(static_cast<uint32_t>(t.model.size()));
  BS_RETURN_IF_ERROR(w.End());
  w.BeginFull(FourCC("iinf"), 0, 0);
  w.U16(1);
  w.BeginFull(FourCC("infe"), 2, 0);
  w.U16(1);  // item_ID
  w.U16(0);  // item_protection_index
  w.U32(FourCC("mime"));
  w.CString("model");
  w.CString(Mp4ModelContentType(t.model_type));
  w.CString("");  // content_encoding: none (optional in 14496-12; written, since readers such as mp4box.js expect it)
  BS_RETURN_IF_ERROR(w.End());
  BS_RETURN_IF_ERROR(w.End());
  w.Begin(FourCC("idat"));
  w.Bytes(t.model);
  BS_RETURN_IF_ERROR(w.End());
  return w.End();
}

struct MoovPlan {
  const Mp4TrackInfo* track;
  Mp4Timing timing;
  const std::vector<Mp4Sample>* samples;  // nullptr: fragmented (empty tables + mvex)
  uint32_t chunk_offset = 0;
  size_t* chunk_offset_at = nullptr;  // where the stco entry was written
  Rates rates;
};

Status Moov(BoxWriter& w, const MoovPlan& p) {
  const Mp4TrackInfo& t = *p.track;
  const uint64_t frames = p.samples ? (p.samples->back().frame_number + p.samples->back().duration_frames - p.samples->front().frame_number) : 0;
  const uint64_t media_duration = frames * p.timing.frame_duration;
  const uint64_t empty = static_cast<uint64_t>(t.first_frame) * p.timing.frame_duration;
  const uint64_t movie_duration = p.samples ? media_duration + empty : 0;
  if (movie_duration > 0xFFFFFFFFull) return MakeError(ErrorCode::kLimit, "MP4: the track lasts over 2^32 time units");
  w.Begin(FourCC("moov"));
  w.BeginFull(FourCC("mvhd"), 0, 0);
  w.U32(0);
  w.U32(0);
  w.U32(p.timing.timescale);
  w.U32(static_cast<uint32_t>(movie_duration));
  w.U32(0x00010000);  // rate 1.0
  w.U16(0x0100);      // volume 1.0
  w.Zeros(10);
  Matrix(w);
  w.Zeros(24);
  w.U32(kTrackId + 1);
  BS_RETURN_IF_ERROR(w.End());

  w.Begin(FourCC("trak"));
  w.BeginFull(FourCC("tkhd"), 0, 0x000003);  // enabled, in movie
  w.U32(0);
  w.U32(0);
  w.U32(kTrackId);
  w.U32(0);
  w.U32(static_cast<uint32_t>(movie_duration));
  w.Zeros(8);
  w.U16(0);  // layer
  w.U16(0);  // alternate_group
  w.U16(0);  // volume
  w.U16(0);
  Matrix(w);
  w.U32(0);  // width
  w.U32(0);  // height
  BS_RETURN_IF_ERROR(w.End());
  if (t.first_frame > 0) {  // the first unit is not frame 0: an empty edit before the media
    w.Begin(FourCC("edts"));
    w.BeginFull(FourCC("elst"), 0, 0);
    w.U32(2);
    w.U32(static_cast<uint32_t>(empty));
    w.U32(0xFFFFFFFFu);  // media_time -1: empty
    w.U32(0x00010000);
    w.U32(static_cast<uint32_t>(media_duration));
    w.U32(0);
    w.U32(0x00010000);
    BS_RETURN_IF_ERROR(w.End());
    BS_RETURN_IF_ERROR(w.End());
  }
  w.Begin(FourCC("mdia"));
  w.BeginFull(FourCC("mdhd"), 0, 0);
  w.U32(0);
  w.U32(0);
  w.U32(p.timing.timescale);
  w.U32(static_cast<uint32_t>(media_duration));
  w.U16(0x55C4);  // 'und'
  w.U16(0);
  BS_RETURN_IF_ERROR(w.End());
  const bool fba = t.kind == Mp4StreamKind::kFba;
  w.BeginFull(FourCC("hdlr"), 0, 0);
  w.U32(0);
  w.U32(fba ? FourCC("vide") : FourCC("sdsm"));  // FBA: a visual stream (SPEC-FBA §10)
  w.Zeros(12);
  w.CString(fba ? "bonestream FBA (MPEG-4 face and body animation)" : "bonestream BBA (AFX bone-based animation)");
  BS_RETURN_IF_ERROR(w.End());
  w.Begin(FourCC("minf"));
  if (fba) {
    w.BeginFull(FourCC("vmhd"), 0, 1);  // graphicsmode 0 (copy), opcolor 0
    w.Zeros(8);
  } else {
    w.BeginFull(FourCC("nmhd"), 0, 0);
  }
  BS_RETURN_IF_ERROR(w.End());
  w.Begin(FourCC("dinf"));
  w.BeginFull(FourCC("dref"), 0, 0);
  w.U32(1);
  w.BeginFull(FourCC("url "), 0, 1);  // self-contained
  BS_RETURN_IF_ERROR(w.End());
  BS_RETURN_IF_ERROR(w.End());
  BS_RETURN_IF_ERROR(w.End());
  w.Begin(FourCC("stbl"));
  w.BeginFull(FourCC("stsd"), 0, 0);
  w.U32(1);
  w.Begin(fba ? FourCC("mp4v") : FourCC("mp4s"));
  w.Zeros(6);
  w.U16(1);  // data_reference_index
  if (fba) {  // VisualSampleEntry fields (14496-12 §12.1.3): no picture, so 0 x 0
    w.Zeros(16);
    w.U16(0);           // width
    w.U16(0);           // height
    w.U32(0x00480000);  // 72 dpi
    w.U32(0x00480000);
    w.U32(0);
    w.U16(1);           // frame_count
    w.Zeros(32);        // compressorname
    w.U16(0x0018);      // depth
    w.U16(0xFFFF);      // pre_defined -1
  }
  w.BeginFull(FourCC("esds"), 0, 0);
  w.Bytes(EsDescriptor(t, p.rates));
  BS_RETURN_IF_ERROR(w.End());
  BS_RETURN_IF_ERROR(w.End());
  BS_RETURN_IF_ERROR(w.End());
  const std::vector<Mp4Sample> none;
  const std::vector<Mp4Sample>& s = p.samples ? *p.samples : none;
  // stts: runs of equal durations
  std::vector<std::pair<uint32_t, uint32_t>> runs;
  for (const Mp4Sample& x : s) {
    const uint32_t d = x.duration_frames * p.timing.frame_duration;
    if (!runs.empty() && runs.back().second == d) {
      ++runs.back().first;
    } else {
      runs.push_back({1, d});
    }
  }
  w.BeginFull(FourCC("stts"), 0, 0);
  w.U32(static_cast<uint32_t>(runs.size()));
  for (const auto& r : runs) {
    w.U32(r.first);
    w.U32(r.second);
  }
  BS_RETURN_IF_ERROR(w.End());
  if (p.samples) {
    w.BeginFull(FourCC("stss"), 0, 0);
    uint32_t n = 0;
    for (const Mp4Sample& x : s) n += x.sync ? 1 : 0;
    w.U32(n);
    for (size_t i = 0; i < s.size(); ++i)
      if (s[i].sync) w.U32(static_cast<uint32_t>(i + 1));
    BS_RETURN_IF_ERROR(w.End());
  }
  w.BeginFull(FourCC("stsc"), 0, 0);  // one chunk holds every sample
  w.U32(s.empty() ? 0 : 1);
  if (!s.empty()) {
    w.U32(1);
    w.U32(static_cast<uint32_t>(s.size()));
    w.U32(1);
  }
  BS_RETURN_IF_ERROR(w.End());
  w.BeginFull(FourCC("stsz"), 0, 0);
  w.U32(0);
  w.U32(static_cast<uint32_t>(s.size()));
  for (const Mp4Sample& x : s) w.U32(static_cast<uint32_t>(x.bytes.size()));
  BS_RETURN_IF_ERROR(w.End());
  w.BeginFull(FourCC("stco"), 0, 0);
  w.U32(s.empty() ? 0 : 1);
  if (!s.empty()) {
    if (p.chunk_offset_at) *p.chunk_offset_at = w.position();
    w.U32(p.chunk_offset);
  }
  BS_RETURN_IF_ERROR(w.End());
  BS_RETURN_IF_ERROR(w.End());  // stbl
  BS_RETURN_IF_ERROR(w.End());  // minf
  BS_RETURN_IF_ERROR(w.End());  // mdia
  BS_RETURN_IF_ERROR(ModelMeta(w, t));
  BS_RETURN_IF_ERROR(w.End());  // trak
  if (!p.samples) {
    w.Begin(FourCC("mvex"));
    w.BeginFull(FourCC("trex"), 0, 0);
    w.U32(kTrackId);
    w.U32(1);
    w.U32(p.timing.frame_duration);
    w.U32(0);
    w.U32(kNonSyncFlags);
    BS_RETURN_IF_ERROR(w.End());
    BS_RETURN_IF_ERROR(w.End());
  }
  return w.End();  // moov
}

}  // namespace

std::vector<std::vector<Mp4Sample>> GroupSamples(const std::vector<Mp4Sample>& samples, double frame_rate, double seconds) {
  std::vector<std::vector<Mp4Sample>> groups;
  uint32_t group_start = 0;
  for (const Mp4Sample& s : samples) {
    const bool cut = groups.empty() ||
                     (s.sync && static_cast<double>(s.frame_number - group_start) >= std::max(seconds, 0.0) * frame_rate - 0.5);
    if (cut) {
      groups.emplace_back();
      group_start = s.frame_number;
    }
    groups.back().push_back(s);
  }
  return groups;
}

Result<std::vector<uint8_t>> WriteMp4(const Mp4TrackInfo& track, const std::vector<Mp4Sample>& samples, const Mp4WriteOptions& options) {
  BS_ASSIGN_OR_RETURN(const Mp4Timing timing, Mp4TimingFor(track.frame_rate));
  BS_RETURN_IF_ERROR(CheckSamples(samples, false, 0));
  if (samples.front().frame_number != track.first_frame) {
    return MakeError(ErrorCode::kInvalidArgument, "MP4: the first sample has frame " + std::to_string(samples.front().frame_number) +
                                                      ", the track says it starts at frame " + std::to_string(track.first_frame));
  }
  std::vector<uint8_t> out;
  BoxWriter w(&out);
  if (options.fragment_seconds > 0) {
    Mp4FragmentWriter fw;
    BS_RETURN_IF_ERROR(fw.Start(track, &out));
    for (const auto& group : GroupSamples(samples, track.frame_rate, options.fragment_seconds)) {
      BS_RETURN_IF_ERROR(fw.WriteFragment(group, false, &out));
    }
    return out;
  }
  Ftyp(w, FourCC("ftyp"), FourCC("isom"), {FourCC("isom"), FourCC("iso2"), FourCC("mp41")});
  uint64_t payload = 0;
  for (const Mp4Sample& s : samples) payload += s.bytes.size();
  if (payload + 8 > 0xFFFFFFFFull) return MakeError(ErrorCode::kLimit, "MP4: over 4 GiB of samples");
  MoovPlan plan{&track, timing, &samples, 0, nullptr, RatesOf(samples, track.frame_rate)};
  size_t at = 0;
  plan.chunk_offset_at = &at;
  auto write_mdat = [&]() -> Status {
    w.Begin(FourCC("mdat"));
    for (const Mp4Sample& s : samples) w.Bytes(s.bytes);
    return w.End();
  };
  if (options.faststart) {
    BS_RETURN_IF_ERROR(Moov(w, plan));
    w.PatchU32(at, static_cast<uint32_t>(out.size() + 8));
    BS_RETURN_IF_ERROR(write_mdat());
  } else {
    plan.chunk_offset = static_cast<uint32_t>(out.size() + 8);
    BS_RETURN_IF_ERROR(write_mdat());
    if (out.size() > 0xFFFFFFFFull) return MakeError(ErrorCode::kLimit, "MP4: over 4 GiB");
    BS_RETURN_IF_ERROR(Moov(w, plan));
  }
  return out;
}

Status Mp4FragmentWriter::Start(const Mp4TrackInfo& track, std::vector<uint8_t>* out, bool dash) {
  BS_ASSIGN_OR_RETURN(timing_, Mp4TimingFor(track.frame_rate));
  track_ = track;
  BoxWriter w(out);
  if (dash) {
    Ftyp(w, FourCC("ftyp"), FourCC("iso6"), {FourCC("iso6"), FourCC("isom"), FourCC("mp41"), FourCC("dash")});
  } else {
    Ftyp(w, FourCC("ftyp"), FourCC("iso6"), {FourCC("iso6"), FourCC("isom"), FourCC("mp41")});
  }
  MoovPlan plan{&track_, timing_, nullptr, 0, nullptr, Rates{}};
  BS_RETURN_IF_ERROR(Moov(w, plan));
  started_ = true;
  sequence_ = 0;
  have_last_ = false;
  next_frame_ = track.first_frame;
  return Status::Ok();
}

Status Mp4FragmentWriter::WriteFragment(const std::vector<Mp4Sample>& samples, bool segment, std::vector<uint8_t>* out) {
  if (!started_) return MakeError(ErrorCode::kInvalidArgument, "MP4: WriteFragment before Start");
  BS_RETURN_IF_ERROR(CheckSamples(samples, have_last_, next_frame_));
  if (samples.front().frame_number < track_.first_frame) {
    return MakeError(ErrorCode::kInvalidArgument, "MP4: a fragment starts at frame " + std::to_string(samples.front().frame_number) +
                                                      ", before the track's first frame " + std::to_string(track_.first_frame));
  }
  BoxWriter w(out);
  if (segment) Ftyp(w, FourCC("styp"), FourCC("msdh"), {FourCC("msdh"), FourCC("msix")});
  const size_t moof_at = out->size();
  w.Begin(FourCC("moof"));
  w.BeginFull(FourCC("mfhd"), 0, 0);
  w.U32(++sequence_);
  BS_RETURN_IF_ERROR(w.End());
  w.Begin(FourCC("traf"));
  w.BeginFull(FourCC("tfhd"), 0, 0x020000);  // default-base-is-moof
  w.U32(1);
  BS_RETURN_IF_ERROR(w.End());
  w.BeginFull(FourCC("tfdt"), 1, 0);
  w.U64(static_cast<uint64_t>(samples.front().frame_number - track_.first_frame) * timing_.frame_duration);
  BS_RETURN_IF_ERROR(w.End());
  w.BeginFull(FourCC("trun"), 0, 0x000701);  // data offset; per-sample duration, size, flags
  w.U32(static_cast<uint32_t>(samples.size()));
  const size_t data_offset_at = w.position();
  w.U32(0);
  for (const Mp4Sample& s : samples) {
    w.U32(s.duration_frames * timing_.frame_duration);
    w.U32(static_cast<uint32_t>(s.bytes.size()));
    w.U32(s.sync ? kSyncFlags : kNonSyncFlags);
  }
  BS_RETURN_IF_ERROR(w.End());
  BS_RETURN_IF_ERROR(w.End());  // traf
  BS_RETURN_IF_ERROR(w.End());  // moof
  w.PatchU32(data_offset_at, static_cast<uint32_t>(out->size() - moof_at + 8));
  w.Begin(FourCC("mdat"));
  for (const Mp4Sample& s : samples) w.Bytes(s.bytes);
  BS_RETURN_IF_ERROR(w.End());
  have_last_ = true;
  next_frame_ = samples.back().frame_number + samples.back().duration_frames;
  return Status::Ok();
}

}  // namespace bonestream::codec
