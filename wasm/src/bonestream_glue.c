/* Glue between the JS wrapper (js/bonestream.mjs) and the C API (bonestream.h): the JS side
 * cannot read C structures field by field without knowing their layout, so every field it
 * needs has an accessor here, and 64-bit fields are returned as doubles (exact up to 2^53).
 * Nothing here decodes: it only allocates the caller-owned structures and reads them. */
#include <stdlib.h>
#include <string.h>

#include <bonestream/bonestream.h>

/* ---- bs_event ---- */
bs_event* bsw_event_new(void) { return (bs_event*)calloc(1, sizeof(bs_event)); }
void bsw_free(void* p) { free(p); }
void* bsw_malloc(size_t n) { return malloc(n ? n : 1); }
int bsw_event_type(const bs_event* e) { return (int)e->type; }
double bsw_event_offset(const bs_event* e) { return (double)e->offset; }
double bsw_event_size(const bs_event* e) { return (double)e->size; }
uint32_t bsw_event_frame_number(const bs_event* e) { return e->frame_number; }
int bsw_event_intra(const bs_event* e) { return e->intra; }
int bsw_event_after_loss(const bs_event* e) { return e->after_loss; }
const uint8_t* bsw_event_data(const bs_event* e) { return e->data; }
size_t bsw_event_data_size(const bs_event* e) { return e->data_size; }
int bsw_event_model_type(const bs_event* e) { return e->model_type; }
int bsw_event_error(const bs_event* e) { return (int)e->error; }
const char* bsw_event_message(const bs_event* e) { return e->message ? e->message : ""; }
int bsw_event_have_last_frame(const bs_event* e) { return e->have_last_frame; }
uint32_t bsw_event_last_frame(const bs_event* e) { return e->last_frame; }

/* ---- BBA decoder and frames ---- */
/* *out gets the decoder (NULL on failure); the status is returned. */
int bsw_bba_decoder_create(const bs_demuxer* demuxer, int concealment, uint32_t max_extrapolation, int keep_sample_history,
                           bs_bba_decoder** out) {
  bs_bba_decoder_options o;
  memset(&o, 0, sizeof o);
  o.concealment = concealment ? BS_CONCEAL_EXTRAPOLATE : BS_CONCEAL_HOLD;
  o.max_extrapolation = max_extrapolation;
  o.keep_sample_history = keep_sample_history;
  return (int)bs_bba_decoder_create(demuxer, &o, out);
}

/* Copies the frame's bone values (bone-major, 16 per bone) into out (room for `capacity`
 * doubles); returns the number of bones. */
size_t bsw_bba_frame_copy_bones(const bs_bba_frame* frame, double* out, size_t capacity) {
  size_t n = bs_bba_frame_bone_count(frame), b;
  for (b = 0; b < n && (b + 1) * BS_BBA_BONE_COMPONENTS <= capacity; ++b)
    memcpy(out + b * BS_BBA_BONE_COMPONENTS, bs_bba_frame_bone(frame, b), sizeof(double) * BS_BBA_BONE_COMPONENTS);
  return n;
}

/* The 64-bit demuxer / decoder counters as doubles. */
double bsw_demuxer_damaged_bytes(const bs_demuxer* d) { return (double)bs_demuxer_damaged_bytes(d); }
double bsw_bba_decoder_concealed_frames(const bs_bba_decoder* d) { return (double)bs_bba_decoder_concealed_frames(d); }
/* bs_demuxer_seek_offset with the offset as a double (*offset), the unit's frame in *unit_frame. */
int bsw_demuxer_seek_offset(const bs_demuxer* d, uint32_t frame, double* offset, uint32_t* unit_frame) {
  uint64_t o = 0;
  bs_status s = bs_demuxer_seek_offset(d, frame, &o, unit_frame);
  *offset = (double)o;
  return (int)s;
}
int bsw_demuxer_reset(bs_demuxer* d, double offset) { return (int)bs_demuxer_reset(d, (uint64_t)offset); }

/* ---- FBA decoder and frames ---- */
int bsw_fba_decoder_create(int standard_bqp, bs_fba_decoder** out) {
  bs_fba_decoder_options o;
  memset(&o, 0, sizeof o);
  o.standard_bqp = standard_bqp;
  return (int)bs_fba_decoder_create(&o, out);
}
bs_fba_frame* bsw_fba_frame_new(void) { return (bs_fba_frame*)calloc(1, sizeof(bs_fba_frame)); }
int32_t bsw_fba_frame_number(const bs_fba_frame* f) { return f->number; }
uint32_t bsw_fba_frame_flags(const bs_fba_frame* f) { return f->flags; }
int32_t bsw_fba_frame_skip(const bs_fba_frame* f) { return f->skip; }
int32_t bsw_fba_frame_baps(const bs_fba_frame* f) { return f->baps; }
double bsw_fba_frame_bits(const bs_fba_frame* f) { return (double)f->bits; }
const uint8_t* bsw_fba_frame_mask(const bs_fba_frame* f) { return f->mask; }
const int32_t* bsw_fba_frame_value(const bs_fba_frame* f) { return f->value; }
bs_fap_frame* bsw_fap_frame_new(void) { return (bs_fap_frame*)calloc(1, sizeof(bs_fap_frame)); }
const uint8_t* bsw_fap_frame_mask(const bs_fap_frame* f) { return f->mask; }
const int32_t* bsw_fap_frame_value(const bs_fap_frame* f) { return f->value; }
const int32_t* bsw_fap_frame_viseme(const bs_fap_frame* f) { return f->viseme; }
const int32_t* bsw_fap_frame_expression(const bs_fap_frame* f) { return f->expression; }

/* ---- live units (SPEC.md §11: an MQTT unit message carries a bare access unit) ---- */
/* Fills *e as the demuxer's BS_EVENT_UNIT for an access unit that arrived without a record
 * (data stays the caller's; e is only valid while it lives). The intra flag is the unit's
 * first bit (SPEC.md §11.1). */
void bsw_event_set_unit(bs_event* e, uint32_t frame_number, const uint8_t* data, size_t size) {
  memset(e, 0, sizeof *e);
  e->type = BS_EVENT_UNIT;
  e->frame_number = frame_number;
  e->intra = size > 0 && (data[0] & 0x80) != 0;
  e->data = data;
  e->data_size = size;
  e->message = "";
}
