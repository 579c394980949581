// The C API of the .bba side: bs_demuxer over codec::BbaDemuxer, bs_bba_decoder over
// codec::BbaDecoder, bs_bba_frame over codec::BbaDecodedFrame (caller-owned, reused).
#include <memory>
#include <vector>

#include "bonestream/codec/bba_decoder.hpp"
#include "bonestream/codec/bba_demuxer.hpp"
#include "bonestream/codec/fba_mp4_track.hpp"
#include "bonestream/codec/mp4_demuxer.hpp"
#include "c_api_handle.hpp"

using namespace bonestream::capi;
namespace codec = bonestream::codec;

// A .bba demuxer, or (first box ftyp/styp/moov/moof, or BS_DEMUX_MP4) an MP4 one whose
// track and samples are given as the same HEADER / MODEL / UNIT events.
struct bs_demuxer : HandleBase {
  explicit bs_demuxer(codec::BbaDemuxerOptions o, int mode) : demux(o), detect(mode == 0), mp4(mode == BS_DEMUX_MP4) {}
  codec::BbaDemuxer demux;
  codec::BbaDemuxEvent event;  // the last event (its pointers and message live here)
  bool detect = false;          // still deciding between .bba and MP4 (the first 8 bytes)
  bool mp4 = false;
  std::vector<uint8_t> head;    // bytes held while deciding
  codec::Mp4Demuxer mp4demux;
  bool mp4_header = false;      // the track was read: header is valid
  bool mp4_model_pending = false;
  bool mp4_fba = false;         // the track is an FBA track (HEADER data = DSI, END data = end code)
  bool mp4_end_sent = false;
  codec::BbaHeader header;

  bool have_header() const { return mp4 ? mp4_header && !mp4_fba : demux.have_header(); }
  const codec::BbaHeader& stream_header() const { return mp4 ? header : demux.header(); }
  void Feed(const uint8_t* data, size_t size) {
    if (mp4) {
      mp4demux.Push(data, size);
    } else {
      demux.Push(data, size);
    }
  }
  void Decide(bool force) {  // with 8 bytes (or at the end of the input)
    if (!detect || (head.size() < 8 && !force)) return;
    detect = false;
    mp4 = codec::LooksLikeMp4(head.data(), head.size());
    Feed(head.data(), head.size());
    head.clear();
  }
};

struct bs_bba_decoder : HandleBase {
  bs_bba_decoder() = default;
  bs_bba_decoder(const bs_bba_decoder& other) : HandleBase(), dec(other.dec) {}
  codec::BbaDecoder dec;
};

struct bs_bba_frame {
  codec::BbaDecodedFrame frame;
};

namespace {

// The MP4 demuxer's events as .bba events: the track gives HEADER (and MODEL), each sample a
// UNIT (offset = the sample's file offset). An MP4 error is final and returned as a status.
bs_status NextMp4(bs_demuxer& h, bs_event* event) {
  *event = bs_event{};
  event->message = "";
  event->error = BS_OK;
  const codec::Mp4TrackInfo& t = h.mp4demux.track();
  if (h.mp4_model_pending) {
    h.mp4_model_pending = false;
    event->type = BS_EVENT_MODEL;
    event->model_type = static_cast<int>(t.model_type);
    event->data = t.model.data();
    event->data_size = t.model.size();
    return BS_OK;
  }
  codec::Mp4DemuxEvent ev;
  auto r = h.mp4demux.Next(&ev);
  if (!r.ok()) return h.Fail(r.error());
  if (*r == codec::Mp4DemuxStatus::kAgain) return BS_AGAIN;
  if (*r == codec::Mp4DemuxStatus::kEnd) {
    if (!h.mp4_fba || h.mp4_end_sent) return BS_END;
    h.mp4_end_sent = true;  // FBA: the end code closes the fba_object
    event->type = BS_EVENT_END;
    event->data = codec::kFbaEndCodeBytes;
    event->data_size = sizeof codec::kFbaEndCodeBytes;
    return BS_OK;
  }
  if (ev.type == codec::Mp4DemuxEventType::kTrack && t.kind == codec::Mp4StreamKind::kFba) {
    h.mp4_header = true;
    h.mp4_fba = true;
    event->type = BS_EVENT_HEADER;
    event->data = t.decoder_specific_info.data();
    event->data_size = t.decoder_specific_info.size();
    return BS_OK;
  }
  if (ev.type == codec::Mp4DemuxEventType::kTrack) {
    auto header = codec::ParseBbaHeader(t.decoder_specific_info.data() + 1, t.decoder_specific_info.size() - 1);
    if (!header.ok()) return h.Fail(header.error());
    h.header = std::move(*header);
    h.mp4_header = true;
    h.mp4_model_pending = t.model_type != codec::BbaModelType::kNone;
    event->type = BS_EVENT_HEADER;
    return BS_OK;
  }
  event->type = BS_EVENT_UNIT;
  event->offset = ev.sample.offset;
  event->size = ev.sample.size;
  event->frame_number = ev.sample.frame_number;
  event->intra = ev.sample.sync ? 1 : 0;
  event->data = ev.sample.data;
  event->data_size = ev.sample.size;
  return BS_OK;
}

}  // namespace

extern "C" {

// ---- demuxer ----

bs_status bs_demuxer_create(int join_mid_stream, bs_demuxer** out) {
  if (join_mid_stream < 0 || join_mid_stream > BS_DEMUX_MP4) return BS_ERR_INVALID_ARGUMENT;
  codec::BbaDemuxerOptions o;
  o.expect_preamble = join_mid_stream == 0;
  return Create(out, o, join_mid_stream);
}

void bs_demuxer_destroy(bs_demuxer* demuxer) { delete demuxer; }

bs_status bs_demuxer_push(bs_demuxer* demuxer, const uint8_t* data, size_t size) {
  return Call(demuxer, [&](bs_demuxer& h) {
    if (data == nullptr && size > 0) return h.Fail(BS_ERR_INVALID_ARGUMENT, "bs_demuxer_push: null data");
    if (h.detect) {
      h.head.insert(h.head.end(), data, data + size);
      h.Decide(false);
    } else {
      h.Feed(data, size);
    }
    return BS_OK;
  });
}

bs_status bs_demuxer_push_end(bs_demuxer* demuxer) {
  return Call(demuxer, [&](bs_demuxer& h) {
    h.Decide(true);
    if (h.mp4) {
      h.mp4demux.PushEnd();
    } else {
      h.demux.PushEnd();
    }
    return BS_OK;
  });
}

bs_status bs_demuxer_next(bs_demuxer* demuxer, bs_event* event) {
  return Call(demuxer, [&](bs_demuxer& h) {
    if (event == nullptr) return h.Fail(BS_ERR_INVALID_ARGUMENT, "bs_demuxer_next: null event");
    if (h.detect) return BS_AGAIN;
    if (h.mp4) return NextMp4(h, event);
    const codec::BbaDemuxStatus s = h.demux.Next(&h.event);
    if (s == codec::BbaDemuxStatus::kAgain) return BS_AGAIN;
    if (s == codec::BbaDemuxStatus::kEnd) return BS_END;
    const codec::BbaDemuxEvent& e = h.event;
    *event = bs_event{};
    event->type = static_cast<bs_event_type>(e.type);
    event->offset = e.offset;
    event->size = e.size;
    event->message = "";
    event->error = BS_OK;
    switch (e.type) {
      case codec::BbaDemuxEventType::kUnit:
        event->frame_number = e.unit.frame_number;
        event->intra = e.unit.intra ? 1 : 0;
        event->after_loss = e.unit.after_loss ? 1 : 0;
        event->data = e.unit.data;
        event->data_size = e.unit.size;
        break;
      case codec::BbaDemuxEventType::kModel:
        event->model_type = static_cast<int>(e.model_type);
        event->data = e.data;
        event->data_size = e.data_size;
        break;
      case codec::BbaDemuxEventType::kDamage:
        event->error = StatusOf(e.error);
        event->message = e.message.c_str();
        break;
      case codec::BbaDemuxEventType::kUnitsLost:
        event->have_last_frame = e.have_last_frame ? 1 : 0;
        event->last_frame = e.last_frame;
        break;
      default:
        break;
    }
    return BS_OK;
  });
}

bs_status bs_demuxer_reset(bs_demuxer* demuxer, uint64_t offset) {
  return Call(demuxer, [&](bs_demuxer& h) {
    if (h.mp4 || h.detect) return h.Fail(BS_ERR_UNSUPPORTED, "bs_demuxer_reset: an MP4 input cannot be reset (push the init segment and the media segment to start at into a new demuxer)");
    h.demux.Reset(offset);
    return BS_OK;
  });
}

bs_status bs_demuxer_seek_offset(const bs_demuxer* demuxer, uint32_t frame, uint64_t* offset, uint32_t* unit_frame) {
  if (demuxer == nullptr || offset == nullptr) return BS_ERR_INVALID_ARGUMENT;
  std::lock_guard<std::mutex> lock(demuxer->mu);
  const codec::BbaIndexEntry* e = demuxer->demux.index().Lookup(frame);
  if (e == nullptr) return BS_ERR_UNSUPPORTED;
  *offset = e->byte_offset;
  if (unit_frame) *unit_frame = e->frame_number;
  return BS_OK;
}

int bs_demuxer_has_header(const bs_demuxer* demuxer) {
  return Get(demuxer, [](const bs_demuxer& h) { return h.have_header() || h.mp4_fba ? 1 : 0; });
}

int bs_demuxer_track_kind(const bs_demuxer* demuxer) {
  return Get(demuxer, [](const bs_demuxer& h) {
    if (h.mp4_fba) return BS_TRACK_FBA;
    return h.have_header() ? BS_TRACK_BBA : -1;
  });
}

int bs_demuxer_truncated(const bs_demuxer* demuxer) {
  return Get(demuxer, [](const bs_demuxer& h) { return h.demux.truncated() ? 1 : 0; });
}

uint64_t bs_demuxer_damaged_bytes(const bs_demuxer* demuxer) {
  return Get(demuxer, [](const bs_demuxer& h) { return h.demux.damaged_bytes(); });
}

const char* bs_demuxer_last_error(const bs_demuxer* demuxer) { return LastError(demuxer); }

// ---- decoder ----

bs_status bs_bba_decoder_create(const bs_demuxer* demuxer, const bs_bba_decoder_options* options, bs_bba_decoder** out) {
  if (demuxer == nullptr || out == nullptr) return BS_ERR_INVALID_ARGUMENT;
  *out = nullptr;
  std::lock_guard<std::mutex> lock(demuxer->mu);
  if (!demuxer->have_header()) return BS_ERR_INVALID_ARGUMENT;
  codec::BbaDecoderOptions o;
  if (options != nullptr) {
    o.concealment = options->concealment == BS_CONCEAL_EXTRAPOLATE ? codec::BbaConcealment::kExtrapolate
                                                                   : codec::BbaConcealment::kHold;
    if (options->max_extrapolation > 0) o.max_extrapolation = options->max_extrapolation;
    o.keep_sample_history = options->keep_sample_history != 0;
  }
  bs_bba_decoder* d = nullptr;
  const bs_status s = Create(&d);
  if (s != BS_OK) return s;
  const bs_status init = CallStatus(d, [&](bs_bba_decoder& h) { return h.dec.Init(demuxer->stream_header(), o); });
  if (init != BS_OK) {
    delete d;
    return init;
  }
  *out = d;
  return BS_OK;
}

bs_status bs_bba_decoder_clone(const bs_bba_decoder* decoder, bs_bba_decoder** out) { return Clone(decoder, out); }

void bs_bba_decoder_destroy(bs_bba_decoder* decoder) { delete decoder; }

bs_status bs_bba_decoder_send_unit(bs_bba_decoder* decoder, const bs_event* unit) {
  return Call(decoder, [&](bs_bba_decoder& h) {
    if (unit == nullptr || unit->type != BS_EVENT_UNIT) {
      return h.Fail(BS_ERR_INVALID_ARGUMENT, "bs_bba_decoder_send_unit: not a BS_EVENT_UNIT event");
    }
    codec::BbaUnitView v;
    v.frame_number = unit->frame_number;
    v.intra = unit->intra != 0;
    v.data = unit->data;
    v.size = unit->data_size;
    v.after_loss = unit->after_loss != 0;
    const bonestream::Status st = h.dec.SendUnit(v);
    return st.ok() ? BS_OK : h.Fail(st.error());
  });
}

bs_status bs_bba_decoder_send_lost(bs_bba_decoder* decoder) {
  return CallVoid(decoder, [](bs_bba_decoder& h) { h.dec.SendLost(); });
}

bs_status bs_bba_decoder_flush(bs_bba_decoder* decoder) {
  return CallVoid(decoder, [](bs_bba_decoder& h) { h.dec.Flush(); });
}

bs_status bs_bba_decoder_receive(bs_bba_decoder* decoder, bs_bba_frame* frame) {
  return Call(decoder, [&](bs_bba_decoder& h) {
    if (frame == nullptr) return h.Fail(BS_ERR_INVALID_ARGUMENT, "bs_bba_decoder_receive: null frame");
    switch (h.dec.ReceiveFrame(&frame->frame)) {
      case codec::BbaReceiveStatus::kFrame: return BS_OK;
      case codec::BbaReceiveStatus::kAgain: return BS_AGAIN;
      case codec::BbaReceiveStatus::kEof: return BS_END;
    }
    return h.Fail(BS_ERR_INTERNAL, "unknown receive status");
  });
}

bs_status bs_bba_decoder_seek(bs_bba_decoder* decoder, uint32_t frame) {
  return CallVoid(decoder, [&](bs_bba_decoder& h) { h.dec.Seek(frame); });
}

bs_status bs_bba_decoder_reset(bs_bba_decoder* decoder) {
  return CallVoid(decoder, [](bs_bba_decoder& h) { h.dec.Reset(); });
}

bs_status bs_bba_decoder_sample(const bs_bba_decoder* decoder, double frame_time, bs_bba_frame* frame) {
  // const handle: the call changes nothing in it but its error message
  return Call(const_cast<bs_bba_decoder*>(decoder), [&](bs_bba_decoder& h) {
    if (frame == nullptr) return h.Fail(BS_ERR_INVALID_ARGUMENT, "bs_bba_decoder_sample: null frame");
    const bonestream::Status st = h.dec.Sample(frame_time, &frame->frame);
    return st.ok() ? BS_OK : h.Fail(st.error());
  });
}

double bs_bba_decoder_frame_rate(const bs_bba_decoder* decoder) {
  return Get(decoder, [](const bs_bba_decoder& h) { return h.dec.header().frame_rate; });
}

size_t bs_bba_decoder_bone_count(const bs_bba_decoder* decoder) {
  return Get(decoder, [](const bs_bba_decoder& h) { return h.dec.header().bones.size(); });
}

int bs_bba_decoder_bone_id(const bs_bba_decoder* decoder, size_t bone) {
  if (decoder == nullptr) return -1;
  return Get(decoder, [&](const bs_bba_decoder& h) {
    return bone < h.dec.header().bones.size() ? static_cast<int>(h.dec.header().bones[bone].id) : -1;
  });
}

int bs_bba_decoder_rotation_order(const bs_bba_decoder* decoder, size_t bone) {
  if (decoder == nullptr) return -1;
  return Get(decoder, [&](const bs_bba_decoder& h) {
    return bone < h.dec.header().bones.size() ? static_cast<int>(h.dec.header().bones[bone].rotation_order) : -1;
  });
}

size_t bs_bba_decoder_muscle_count(const bs_bba_decoder* decoder) {
  return Get(decoder, [](const bs_bba_decoder& h) { return h.dec.header().muscles.size(); });
}

int bs_bba_decoder_muscle_id(const bs_bba_decoder* decoder, size_t muscle) {
  if (decoder == nullptr) return -1;
  return Get(decoder, [&](const bs_bba_decoder& h) {
    return muscle < h.dec.header().muscles.size() ? static_cast<int>(h.dec.header().muscles[muscle].id) : -1;
  });
}

int bs_bba_decoder_coding_mode(const bs_bba_decoder* decoder) {
  if (decoder == nullptr) return -1;
  return Get(decoder, [](const bs_bba_decoder& h) { return static_cast<int>(h.dec.header().mode); });
}

uint64_t bs_bba_decoder_concealed_frames(const bs_bba_decoder* decoder) {
  return Get(decoder, [](const bs_bba_decoder& h) { return h.dec.concealed_frames(); });
}

const char* bs_bba_decoder_last_error(const bs_bba_decoder* decoder) { return LastError(decoder); }

// ---- frames ----

bs_status bs_bba_frame_create(bs_bba_frame** out) { return Create(out); }

void bs_bba_frame_destroy(bs_bba_frame* frame) { delete frame; }

uint32_t bs_bba_frame_number(const bs_bba_frame* frame) { return frame ? frame->frame.frame_number : 0; }

uint32_t bs_bba_frame_flags(const bs_bba_frame* frame) {
  if (frame == nullptr) return 0;
  return (frame->frame.interpolated ? BS_FRAME_INTERPOLATED : 0u) | (frame->frame.concealed ? BS_FRAME_CONCEALED : 0u);
}

size_t bs_bba_frame_bone_count(const bs_bba_frame* frame) { return frame ? frame->frame.bones.size() : 0; }

const double* bs_bba_frame_bone(const bs_bba_frame* frame, size_t bone) {
  if (frame == nullptr || bone >= frame->frame.bones.size()) return nullptr;
  return frame->frame.bones[bone].data();
}

size_t bs_bba_frame_muscle_count(const bs_bba_frame* frame) { return frame ? frame->frame.muscles.size() : 0; }

const double* bs_bba_frame_muscle_values(const bs_bba_frame* frame, size_t muscle, int which, size_t* count) {
  if (count) *count = 0;
  if (frame == nullptr || muscle >= frame->frame.muscles.size() || which < 0 || which > 2) return nullptr;
  const codec::MuscleValues& m = frame->frame.muscles[muscle];
  const std::vector<double>& v = which == 0 ? m.control_points : which == 1 ? m.weights : m.knots;
  if (count) *count = v.size();
  return v.empty() ? nullptr : v.data();
}

}  // extern "C"
