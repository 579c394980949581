/* bonestream C API: the embeddable decoder of MPEG-4 character animation streams.
 *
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
 * target_link_libraries(app bonestream::decoder). Behaviour: conformance/SPEC-FBA.md §8. */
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

/* Frame flags (bs_fba_frame.flags). */
#define BS_FRAME_INTRA 0x1u       /* an intra plane: decodable without what came before */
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
/* Back to a new stream, same options. */
bs_status bs_fba_decoder_reset(bs_fba_decoder* decoder);

double bs_fba_decoder_frame_rate(const bs_fba_decoder* decoder); /* of the last intra plane (30 before) */
uint64_t bs_fba_decoder_frames(const bs_fba_decoder* decoder);   /* planes decoded */
/* The message of the handle's last error ("" when none). Valid until the next call on it. */
const char* bs_fba_decoder_last_error(const bs_fba_decoder* decoder);

#ifdef __cplusplus
}
#endif

#endif /* BONESTREAM_BONESTREAM_H */
