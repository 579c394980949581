// The C API (include/bonestream/bonestream.h): version and status names. The handles are in
// c_api_fba.cpp and c_api_bba.cpp.
#include "bonestream/bonestream.h"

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

}  // extern "C"
