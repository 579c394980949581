// The C API (include/bonestream/bonestream.h) over the C++ codec: opaque handles that own
// one C++ object, a lock and the last error message. Every entry point catches everything:
// no exception crosses into C.
#include "bonestream/bonestream.h"

#include <algorithm>
#include <exception>
#include <mutex>
#include <new>
#include <string>
#include <utility>

#include "bonestream/codec/fba_stream_decoder.hpp"

namespace {

using bonestream::Error;
using bonestream::ErrorCode;

bs_status StatusOf(ErrorCode code) {
  switch (code) {
    case ErrorCode::kInvalidArgument: return BS_ERR_INVALID_ARGUMENT;
    case ErrorCode::kParse: return BS_ERR_PARSE;
    case ErrorCode::kTruncated: return BS_ERR_TRUNCATED;
    case ErrorCode::kCorrupt: return BS_ERR_CORRUPT;
    case ErrorCode::kOutOfRange: return BS_ERR_OUT_OF_RANGE;
    case ErrorCode::kUnsupported: return BS_ERR_UNSUPPORTED;
    case ErrorCode::kLimit: return BS_ERR_LIMIT;
    case ErrorCode::kIo: return BS_ERR_IO;
  }
  return BS_ERR_INTERNAL;
}

// What every handle has: a lock for its calls and the message of its last error.
struct HandleBase {
  mutable std::mutex mu;
  std::string error;
  bs_status Fail(const Error& e) {
    error = e.message;
    return StatusOf(e.code);
  }
  bs_status Fail(bs_status s, std::string message) {
    error = std::move(message);
    return s;
  }
};

// Runs fn() under the handle's lock with every exception turned into a status.
template <typename H, typename Fn>
bs_status Call(H* h, Fn&& fn) {
  if (h == nullptr) return BS_ERR_INVALID_ARGUMENT;
  std::lock_guard<std::mutex> lock(h->mu);
  try {
    h->error.clear();
    return fn(*h);
  } catch (const std::bad_alloc&) {
    h->error = "out of memory";
    return BS_ERR_NO_MEMORY;
  } catch (const std::exception& e) {
    h->error = std::string("internal error: ") + e.what();
    return BS_ERR_INTERNAL;
  } catch (...) {
    h->error = "internal error";
    return BS_ERR_INTERNAL;
  }
}

// A value read from a handle under its lock (0 / default for a null handle).
template <typename H, typename Fn>
auto Get(const H* h, Fn&& fn) -> decltype(fn(*h)) {
  if (h == nullptr) return {};
  std::lock_guard<std::mutex> lock(h->mu);
  return fn(*h);
}

// Creates a handle; exceptions (out of memory) become a status.
template <typename H, typename... Args>
bs_status Create(H** out, Args&&... args) {
  if (out == nullptr) return BS_ERR_INVALID_ARGUMENT;
  *out = nullptr;
  try {
    *out = new H(std::forward<Args>(args)...);
    return BS_OK;
  } catch (const std::bad_alloc&) {
    return BS_ERR_NO_MEMORY;
  } catch (...) {
    return BS_ERR_INTERNAL;
  }
}

}  // namespace

struct bs_fba_decoder : HandleBase {
  explicit bs_fba_decoder(bonestream::codec::FbaDecodeOptions o) : dec(o) {}
  bs_fba_decoder(const bs_fba_decoder& other) : HandleBase(), dec(other.dec) {}
  bonestream::codec::FbaStreamDecoder dec;
  bonestream::codec::BapFrame frame;  // decoded into, then copied into the caller's struct
};

extern "C" {

const char* bs_version(void) { return "0.1.0"; }

const char* bs_status_name(bs_status status) {
  switch (status) {
    case BS_OK: return "ok";
    case BS_AGAIN: return "again";
    case BS_END: return "end";
    case BS_ERR_INVALID_ARGUMENT: return "invalid argument";
    case BS_ERR_PARSE: return "parse error";
    case BS_ERR_TRUNCATED: return "truncated";
    case BS_ERR_CORRUPT: return "corrupt";
    case BS_ERR_OUT_OF_RANGE: return "out of range";
    case BS_ERR_UNSUPPORTED: return "unsupported";
    case BS_ERR_LIMIT: return "limit";
    case BS_ERR_IO: return "i/o error";
    case BS_ERR_NO_MEMORY: return "out of memory";
    case BS_ERR_INTERNAL: return "internal error";
  }
  return "unknown status";
}

// ---- FBA -------------------------------------------------------------------------------

bs_status bs_fba_decoder_create(const bs_fba_decoder_options* options, bs_fba_decoder** out) {
  bonestream::codec::FbaDecodeOptions o;
  if (options != nullptr) {
    o.bqp = options->standard_bqp ? bonestream::codec::BqpTable::kStandard : bonestream::codec::BqpTable::kActive;
    if (options->max_frames > 0) o.max_frames = static_cast<size_t>(options->max_frames);
  }
  return Create(out, o);
}

bs_status bs_fba_decoder_clone(const bs_fba_decoder* decoder, bs_fba_decoder** out) {
  if (decoder == nullptr) return BS_ERR_INVALID_ARGUMENT;
  std::lock_guard<std::mutex> lock(decoder->mu);
  return Create(out, *decoder);
}

void bs_fba_decoder_destroy(bs_fba_decoder* decoder) { delete decoder; }

bs_status bs_fba_decoder_send(bs_fba_decoder* decoder, const uint8_t* data, size_t size) {
  return Call(decoder, [&](bs_fba_decoder& h) {
    auto s = h.dec.Send(data, size);
    return s.ok() ? BS_OK : h.Fail(s.error());
  });
}

bs_status bs_fba_decoder_flush(bs_fba_decoder* decoder) {
  return Call(decoder, [&](bs_fba_decoder& h) {
    h.dec.Flush();
    return BS_OK;
  });
}

bs_status bs_fba_decoder_receive(bs_fba_decoder* decoder, bs_fba_frame* frame) {
  return Call(decoder, [&](bs_fba_decoder& h) {
    if (frame == nullptr) return h.Fail(BS_ERR_INVALID_ARGUMENT, "bs_fba_decoder_receive: null frame");
    bonestream::codec::FbaPlaneInfo info;
    auto r = h.dec.Receive(&h.frame, &info);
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
    return BS_OK;
  });
}

bs_status bs_fba_decoder_reset(bs_fba_decoder* decoder) {
  return Call(decoder, [&](bs_fba_decoder& h) {
    h.dec.Reset();
    return BS_OK;
  });
}

double bs_fba_decoder_frame_rate(const bs_fba_decoder* decoder) {
  return Get(decoder, [](const bs_fba_decoder& h) { return h.dec.fps(); });
}

uint64_t bs_fba_decoder_frames(const bs_fba_decoder* decoder) {
  return Get(decoder, [](const bs_fba_decoder& h) { return static_cast<uint64_t>(h.dec.planes()); });
}

const char* bs_fba_decoder_last_error(const bs_fba_decoder* decoder) {
  if (decoder == nullptr) return "null decoder";
  std::lock_guard<std::mutex> lock(decoder->mu);
  return decoder->error.c_str();
}

}  // extern "C"
