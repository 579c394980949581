// The C API of the FBA decoder: bs_fba_decoder over codec::FbaStreamDecoder.
#include <algorithm>

#include "bonestream/codec/fba_stream_decoder.hpp"
#include "c_api_handle.hpp"

using namespace bonestream::capi;

struct bs_fba_decoder : HandleBase {
  explicit bs_fba_decoder(bonestream::codec::FbaDecodeOptions o) : dec(o) {}
  bs_fba_decoder(const bs_fba_decoder& other) : HandleBase(), dec(other.dec) {}
  bonestream::codec::FbaStreamDecoder dec;
  bonestream::codec::BapFrame frame;  // decoded into, then copied into the caller's struct
};

extern "C" {

bs_status bs_fba_decoder_create(const bs_fba_decoder_options* options, bs_fba_decoder** out) {
  bonestream::codec::FbaDecodeOptions o;
  if (options != nullptr) {
    o.bqp = options->standard_bqp ? bonestream::codec::BqpTable::kStandard : bonestream::codec::BqpTable::kActive;
    if (options->max_frames > 0) o.max_frames = static_cast<size_t>(options->max_frames);
  }
  return Create(out, o);
}

bs_status bs_fba_decoder_clone(const bs_fba_decoder* decoder, bs_fba_decoder** out) { return Clone(decoder, out); }

void bs_fba_decoder_destroy(bs_fba_decoder* decoder) { delete decoder; }

bs_status bs_fba_decoder_send(bs_fba_decoder* decoder, const uint8_t* data, size_t size) {
  return CallStatus(decoder, [&](bs_fba_decoder& h) { return h.dec.Send(data, size); });
}

bs_status bs_fba_decoder_flush(bs_fba_decoder* decoder) {
  return CallVoid(decoder, [](bs_fba_decoder& h) { h.dec.Flush(); });
}

bs_status bs_fba_decoder_receive(bs_fba_decoder* decoder, bs_fba_frame* frame) {
  return bs_fba_decoder_receive_face(decoder, frame, nullptr);
}

bs_status bs_fba_decoder_receive_face(bs_fba_decoder* decoder, bs_fba_frame* frame, bs_fap_frame* face) {
  return Call(decoder, [&](bs_fba_decoder& h) {
    if (frame == nullptr) return h.Fail(BS_ERR_INVALID_ARGUMENT, "bs_fba_decoder_receive: null frame");
    bonestream::codec::FbaPlaneInfo info;
    bonestream::codec::FapFrame fap;
    auto r = h.dec.Receive(&h.frame, face != nullptr ? &fap : nullptr, &info);
    if (!r.ok()) return h.Fail(r.error());
    if (*r == bonestream::codec::FbaReceive::kAgain) return BS_AGAIN;
    if (*r == bonestream::codec::FbaReceive::kEndOfStream) return BS_END;
    frame->number = h.frame.number;
    frame->flags = (info.intra ? BS_FRAME_INTRA : 0u) | (info.start_code ? BS_FRAME_START_CODE : 0u) |
                   (info.dct_segment ? BS_FRAME_DCT_SEGMENT : 0u);
    frame->skip = info.skip;
    frame->baps = info.baps;
    frame->bits = info.bits;
    std::copy(h.frame.mask.begin(), h.frame.mask.end(), frame->mask);
    std::copy(h.frame.value.begin(), h.frame.value.end(), frame->value);
    if (face != nullptr) {
      static_assert(BS_FBA_NUM_FAPS == bonestream::codec::kNumFaps);
      std::copy(fap.mask.begin(), fap.mask.end(), face->mask);
      std::copy(fap.value.begin(), fap.value.end(), face->value);
      std::copy(fap.viseme.begin(), fap.viseme.end(), face->viseme);
      std::copy(fap.expression.begin(), fap.expression.end(), face->expression);
    }
    return BS_OK;
  });
}

bs_status bs_fba_decoder_reset(bs_fba_decoder* decoder) {
  return CallVoid(decoder, [](bs_fba_decoder& h) { h.dec.Reset(); });
}

double bs_fba_decoder_frame_rate(const bs_fba_decoder* decoder) {
  return Get(decoder, [](const bs_fba_decoder& h) { return h.dec.fps(); });
}

uint64_t bs_fba_decoder_frames(const bs_fba_decoder* decoder) {
  return Get(decoder, [](const bs_fba_decoder& h) { return static_cast<uint64_t>(h.dec.planes()); });
}

const char* bs_fba_decoder_last_error(const bs_fba_decoder* decoder) { return LastError(decoder); }

}  // extern "C"
