#include "codec/status.h"

namespace famc {

const char* status_code_name(StatusCode code) {
  switch (code) {
    case StatusCode::kOk: return "ok";
    case StatusCode::kInvalidStream: return "invalid stream";
    case StatusCode::kTruncated: return "truncated stream";
    case StatusCode::kInvalidArgument: return "invalid argument";
    case StatusCode::kIoError: return "I/O error";
    case StatusCode::kUnsupported: return "unsupported";
  }
  return "unknown";
}

}  // namespace famc
