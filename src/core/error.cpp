#include "core/error.h"

namespace aobox {

const char* to_string(ErrorCode code) {
  switch (code) {
    case ErrorCode::usage: return "usage";
    case ErrorCode::io: return "io";
    case ErrorCode::invalid_input: return "invalid input";
    case ErrorCode::internal: return "internal";
  }
  return "unknown";
}

Error file_error(ErrorCode code, const std::string& path, const std::string& problem) {
  return Error(code, path + ": " + problem);
}

}  // namespace aobox
