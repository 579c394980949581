/* bonestream C API: the embeddable decoder of MPEG-4 character animation streams.
 *
 *   BBA streams (.bba):        bs_demuxer       push bytes, get header / model / units / damage
 *                              bs_bba_decoder   send units (or "lost"), receive frames, seek, sample
 *   FBA / BAP streams (.fba):  bs_fba_decoder   push bytes, receive BAP frames
 *
 * Shape (FFmpeg's send/receive): send input as it arrives, in chunks of any size, then
 * receive output until BS_AGAIN ("send more"); at the end of the input flush, then receive
 * until BS_END. Output goes into structures the caller owns and reuses.
 *
 * Rules of the whole API:
 *   - C99; every function returns a bs_status (or a plain value) and never lets a C++
 *     exception out (an out-of-memory condition is BS_ERR_NO_MEMORY).
 *   - No global state. Handles are independent: distinct handles may be used from distinct
 *     threads at the same time; calls on one handle are serialized by a lock in the handle
 *     (a handle may be shared between threads, but the pointer from *_last_error and the
 *     contents of received frames are only stable until that handle's next call).
 *   - No I/O: the library never opens files or prints; the caller reads its file, pipe or
 *     socket and hands the bytes over.
 *   - Errors: a negative bs_status; the handle's *_last_error() gives the message, which
 *     names the stream position ("bit 1234: frame 17: ...").
 *
 * Link: pkg-config --cflags --libs bonestream, or find_package(bonestream) and
 * target_link_libraries(app bonestream::decoder). Behaviour: conformance/SPEC.md §2 and §6
 * (container, demuxer, decoder, concealment), SPEC-FBA.md §8 (FBA). Example: examples/c_player.c. */
#ifndef BONESTREAM_BONESTREAM_H
#define BONESTREAM_BONESTREAM_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define BS_VERSION_MAJOR 0
#define BS_VERSION_MINOR 1
#define BS_VERSION_PATCH 0

/* "0.1.0": the library's version (may differ from the header's BS_VERSION_*). */
const char* bs_version(void);

typedef enum bs_status {
  BS_OK = 0,
  BS_AGAIN = 1, /* no output now: send more input (or flush) */
  BS_END = 2,   /* the end of the stream: no more output */
  BS_ERR_INVALID_ARGUMENT = -1, /* a null pointer, a call out of order, bad options */
  BS_ERR_PARSE = -2,
  BS_ERR_TRUNCATED = -3,        /* the stream ends inside a syntax element */
  BS_ERR_CORRUPT = -4,          /* damaged data */
  BS_ERR_OUT_OF_RANGE = -5,
  BS_ERR_UNSUPPORTED = -6,      /* valid, but not decoded by this version */
  BS_ERR_LIMIT = -7,            /* a resource cap (frame count, size) was hit */
  BS_ERR_IO = -8,
  BS_ERR_NO_MEMORY = -9,
  BS_ERR_INTERNAL = -10         /* a bug: please report it */
} bs_status;

/* A static name for a status: "ok", "again", "end", "corrupt", ... (never NULL). */
const char* bs_status_name(bs_status status);

/* Frame flags (bs_fba_frame.flags; bs_bba_frame_flags). */
#define BS_FRAME_INTRA 0x1u        /* FBA: an intra plane: decodable without what came before */
#define BS_FRAME_INTERPOLATED 0x2u /* BBA: made between key frames (or by sampling) */
#define BS_FRAME_CONCEALED 0x4u    /* BBA: not decoded: made up for lost units (SPEC.md §6.8) */
#define BS_FRAME_START_CODE 0x8u  /* FBA: a plane start code preceded it */
#define BS_FRAME_DCT_SEGMENT 0x10u /* FBA DCT mode: the plane carries a segment's data */

/* ---- FBA (BAP) decoder ------------------------------------------------------------- */

#define BS_FBA_NUM_BAPS 296

typedef struct bs_fba_decoder bs_fba_decoder;

typedef struct bs_fba_decoder_options {
  int standard_bqp;    /* 0: the active BQP table (the default); 1: the standard one */
  uint64_t max_frames; /* BS_ERR_LIMIT beyond this many planes; 0: 1 000 000 */
} bs_fba_decoder_options;

/* One decoded plane. mask[b-1] != 0 when the frame sets BAP b; value[b-1] is then its
 * value (1e-5 rad for rotations, 1e-3 model units for BAPs 181..183), else 0. */
typedef struct bs_fba_frame {
  int32_t number;  /* frame number (numbered by the stream's skip fields) */
  uint32_t flags;  /* BS_FRAME_* */
  int32_t skip;    /* frames the stream skips after this one */
  int32_t baps;    /* BAPs set */
  uint64_t bits;   /* bits of the plane */
  uint8_t mask[BS_FBA_NUM_BAPS];
  int32_t value[BS_FBA_NUM_BAPS];
} bs_fba_frame;

/* options may be NULL (defaults). *out is NULL on failure. */
bs_status bs_fba_decoder_create(const bs_fba_decoder_options* options, bs_fba_decoder** out);
/* An independent copy (same position, same state). */
bs_status bs_fba_decoder_clone(const bs_fba_decoder* decoder, bs_fba_decoder** out);
void bs_fba_decoder_destroy(bs_fba_decoder* decoder); /* NULL is allowed */

/* Appends bytes (any size, 0 allowed). BS_ERR_INVALID_ARGUMENT after bs_fba_decoder_flush. */
bs_status bs_fba_decoder_send(bs_fba_decoder* decoder, const uint8_t* data, size_t size);
/* No more input: the rest is decoded against the end of the data. */
bs_status bs_fba_decoder_flush(bs_fba_decoder* decoder);
/* BS_OK: *frame holds the next plane. BS_AGAIN: send more. BS_END: the end code was read
 * (or the input was flushed after it). Negative: the stream is damaged from here on; the
 * error is final (later calls return it again). */
bs_status bs_fba_decoder_receive(bs_fba_decoder* decoder, bs_fba_frame* frame);
/* The FAP part of a plane (face animation, SPEC-FBA.md §9). mask[f-1] != 0 when the plane
 * sets FAP f; value[f-1] is then the value of FAP f for f = 3..68; FAP 1 (viseme: select1,
 * select2, blend, def) and FAP 2 (expression: select1, intensity1, select2, intensity2,
 * init_face, def) are in viseme / expression. All zero for a plane without FAPs. */
#define BS_FBA_NUM_FAPS 68
typedef struct bs_fap_frame {
  uint8_t mask[BS_FBA_NUM_FAPS];
  int32_t value[BS_FBA_NUM_FAPS];
  int32_t viseme[4];
  int32_t expression[6];
} bs_fap_frame;
/* bs_fba_decoder_receive that also fills *face (NULL: the same as bs_fba_decoder_receive). */
bs_status bs_fba_decoder_receive_face(bs_fba_decoder* decoder, bs_fba_frame* frame, bs_fap_frame* face);
/* Back to a new stream, same options. */
bs_status bs_fba_decoder_reset(bs_fba_decoder* decoder);

double bs_fba_decoder_frame_rate(const bs_fba_decoder* decoder); /* of the last intra plane (30 before) */
uint64_t bs_fba_decoder_frames(const bs_fba_decoder* decoder);   /* planes decoded */
/* The message of the handle's last error ("" when none). Valid until the next call on it. */
const char* bs_fba_decoder_last_error(const bs_fba_decoder* decoder);

/* ---- BBA (.bba, bone-based animation): demuxer ------------------------------------- */

typedef struct bs_demuxer bs_demuxer;

typedef enum bs_event_type {
  BS_EVENT_HEADER = 0,     /* the stream header: a BBA decoder can be created now */
  BS_EVENT_MODEL = 1,      /* data/data_size: the model (model_type 1 skeleton record, 2 .sbm) */
  BS_EVENT_UNIT = 2,       /* one access unit: frame_number, intra, data/data_size */
  BS_EVENT_INDEX = 3,      /* the seek index (bs_demuxer_seek_offset) */
  BS_EVENT_END = 4,        /* the END record */
  BS_EVENT_DAMAGE = 5,     /* bytes skipped: offset, size, error, message */
  BS_EVENT_UNITS_LOST = 6  /* units lost before the next unit: tell the decoder (send_lost) */
} bs_event_type;

/* One demuxer event. Pointers (data, message) stay valid until the demuxer's next call. */
typedef struct bs_event {
  bs_event_type type;
  uint64_t offset;       /* stream byte offset of the record (DAMAGE: first skipped byte) */
  uint64_t size;         /* record bytes (DAMAGE: bytes skipped) */
  uint32_t frame_number; /* UNIT */
  int intra;             /* UNIT: a random-access point */
  const uint8_t* data;   /* UNIT: payload; MODEL: model bytes */
  size_t data_size;
  int model_type;        /* MODEL */
  bs_status error;       /* DAMAGE: why */
  const char* message;   /* DAMAGE: "byte 1234: ..." ("" otherwise) */
  int have_last_frame;   /* UNITS_LOST: last_frame is the last frame delivered before the loss */
  uint32_t last_frame;
  int after_loss;        /* UNIT: a predicted unit after a loss: not decodable, its frame number
                            a lower bound; send it anyway: the decoder conceals up to it at once */
} bs_event;

/* join_mid_stream: 0 for a stream read from its start: a .bba stream, or an MP4 file (moov
 * first: the samples come out as their bytes arrive) or a DASH init segment followed by media
 * segments from any segment on, told apart by the first box (ftyp, styp, moov, moof); 1 for
 * a receiver joining a live .bba stream (bytes are skipped up to the first header record);
 * BS_DEMUX_MP4 (2): MP4 / DASH segments only. From MP4 the demuxer gives HEADER, MODEL (when
 * the track has a model item) and one UNIT per sample, then BS_END (no END record); an MP4
 * error (byte offset and box named in bs_demuxer_last_error) is a negative status and final;
 * bs_demuxer_reset and bs_demuxer_seek_offset are BS_ERR_UNSUPPORTED there.
 * An MP4 file whose track is an FBA track (SPEC-FBA.md §10; bs_demuxer_track_kind =
 * BS_TRACK_FBA): HEADER carries data/data_size = the decoder-specific info, each UNIT one
 * fba_object_plane, and a last END event data/data_size = the end code: send the data of
 * HEADER, of every UNIT and of END, in order, to a bs_fba_decoder (then flush it). */
#define BS_DEMUX_MP4 2
#define BS_TRACK_BBA 0
#define BS_TRACK_FBA 1
bs_status bs_demuxer_create(int join_mid_stream, bs_demuxer** out);
void bs_demuxer_destroy(bs_demuxer* demuxer);
bs_status bs_demuxer_push(bs_demuxer* demuxer, const uint8_t* data, size_t size);
bs_status bs_demuxer_push_end(bs_demuxer* demuxer); /* no more input */
/* BS_OK: *event holds the next event. BS_AGAIN: push more. BS_END: pushed to the end and
 * everything is consumed. Damage is an event, not an error. */
bs_status bs_demuxer_next(bs_demuxer* demuxer, bs_event* event);
/* Restart at stream byte `offset` (the caller seeked its byte source there). */
bs_status bs_demuxer_reset(bs_demuxer* demuxer, uint64_t offset);
/* The byte offset of the intra unit to start at to reach `frame`, from the index record
 * (BS_ERR_UNSUPPORTED when the stream has no index, or it was not read yet). */
bs_status bs_demuxer_seek_offset(const bs_demuxer* demuxer, uint32_t frame, uint64_t* offset, uint32_t* unit_frame);
int bs_demuxer_has_header(const bs_demuxer* demuxer);
/* After HEADER: BS_TRACK_BBA or BS_TRACK_FBA (an MP4 FBA track); -1 before. */
int bs_demuxer_track_kind(const bs_demuxer* demuxer);
int bs_demuxer_truncated(const bs_demuxer* demuxer); /* after BS_END: no END record was seen */
uint64_t bs_demuxer_damaged_bytes(const bs_demuxer* demuxer);
const char* bs_demuxer_last_error(const bs_demuxer* demuxer);

/* ---- BBA decoder --------------------------------------------------------------------- */

typedef struct bs_bba_decoder bs_bba_decoder;

/* A decoded BBA frame, owned by the caller and reused: create once, receive into it again
 * and again (no allocation per frame once it has the stream's shape). */
typedef struct bs_bba_frame bs_bba_frame;

#define BS_BBA_BONE_COMPONENTS 16 /* tx ty tz, 3 Euler angles, sx sy sz, scaleOrientation x y z angle, cx cy cz */

typedef enum bs_concealment { BS_CONCEAL_HOLD = 0, BS_CONCEAL_EXTRAPOLATE = 1 } bs_concealment;

typedef struct bs_bba_decoder_options {
  bs_concealment concealment; /* for the frames of lost units (SPEC.md §6.8) */
  uint32_t max_extrapolation; /* BS_CONCEAL_EXTRAPOLATE: frames extrapolated, then held; 0: 8 */
  int keep_sample_history;    /* 1: bs_bba_decoder_sample works (keeps the last two frames) */
} bs_bba_decoder_options;

/* From the header the demuxer has read (BS_ERR_INVALID_ARGUMENT before BS_EVENT_HEADER). */
bs_status bs_bba_decoder_create(const bs_demuxer* demuxer, const bs_bba_decoder_options* options, bs_bba_decoder** out);
bs_status bs_bba_decoder_clone(const bs_bba_decoder* decoder, bs_bba_decoder** out);
void bs_bba_decoder_destroy(bs_bba_decoder* decoder);
/* A BS_EVENT_UNIT event. A negative status: the unit is damaged; it counts as lost (the
 * decoder conceals and continues at the next intra unit). */
bs_status bs_bba_decoder_send_unit(bs_bba_decoder* decoder, const bs_event* unit);
bs_status bs_bba_decoder_send_lost(bs_bba_decoder* decoder); /* for BS_EVENT_UNITS_LOST */
bs_status bs_bba_decoder_flush(bs_bba_decoder* decoder);
/* BS_OK: *frame holds the next frame. BS_AGAIN: send more units. BS_END: flushed, drained. */
bs_status bs_bba_decoder_receive(bs_bba_decoder* decoder, bs_bba_frame* frame);
/* Reset, and drop output before `frame`: then send units from the intra unit at or before
 * it (bs_demuxer_seek_offset + bs_demuxer_reset). */
bs_status bs_bba_decoder_seek(bs_bba_decoder* decoder, uint32_t frame);
bs_status bs_bba_decoder_reset(bs_bba_decoder* decoder);
/* The pose at time `frame_time` (in frames: seconds * frame rate) from the last two frames
 * received (needs keep_sample_history): interpolated between them, the newest held after. */
bs_status bs_bba_decoder_sample(const bs_bba_decoder* decoder, double frame_time, bs_bba_frame* frame);
double bs_bba_decoder_frame_rate(const bs_bba_decoder* decoder);
size_t bs_bba_decoder_bone_count(const bs_bba_decoder* decoder);
int bs_bba_decoder_bone_id(const bs_bba_decoder* decoder, size_t bone);       /* -1 out of range */
int bs_bba_decoder_rotation_order(const bs_bba_decoder* decoder, size_t bone); /* 0..23, -1 */
size_t bs_bba_decoder_muscle_count(const bs_bba_decoder* decoder);
int bs_bba_decoder_muscle_id(const bs_bba_decoder* decoder, size_t muscle);
int bs_bba_decoder_coding_mode(const bs_bba_decoder* decoder); /* 0 predictive, 1 DCT */
uint64_t bs_bba_decoder_concealed_frames(const bs_bba_decoder* decoder);
const char* bs_bba_decoder_last_error(const bs_bba_decoder* decoder);

bs_status bs_bba_frame_create(bs_bba_frame** out);
void bs_bba_frame_destroy(bs_bba_frame* frame);
uint32_t bs_bba_frame_number(const bs_bba_frame* frame);
uint32_t bs_bba_frame_flags(const bs_bba_frame* frame); /* BS_FRAME_INTERPOLATED, BS_FRAME_CONCEALED */
size_t bs_bba_frame_bone_count(const bs_bba_frame* frame);
/* The 16 values of bone i (in the header's bone order), NULL out of range. */
const double* bs_bba_frame_bone(const bs_bba_frame* frame, size_t bone);
size_t bs_bba_frame_muscle_count(const bs_bba_frame* frame);
/* Muscle i's values: which = 0 control points (x y z each), 1 weights, 2 knots; *count
 * gets their number. NULL (and *count 0) when empty or out of range. */
const double* bs_bba_frame_muscle_values(const bs_bba_frame* frame, size_t muscle, int which, size_t* count);

#ifdef __cplusplus
}
#endif

#endif /* BONESTREAM_BONESTREAM_H */
