// Error names (see errors.h).
#include "errors.h"

namespace fb {

const char* err_name(Err e) {
  switch (e) {
    case Err::kOk: return "OK";
    case Err::kChecksum: return "CHECKSUM";
    case Err::kTooLong: return "TOO_LONG";
    case Err::kUnknown: return "UNKNOWN";
    case Err::kArgs: return "ARGS";
    case Err::kRange: return "RANGE";
    case Err::kUploadState: return "UPLOAD_STATE";
    case Err::kCrc: return "CRC";
    case Err::kSize: return "SIZE";
    case Err::kFlash: return "FLASH";
    case Err::kBusy: return "BUSY";
    case Err::kVersion: return "VERSION";
    case Err::kSha: return "SHA";
    case Err::kOtaState: return "OTA_STATE";
  }
  return "?";
}

}  // namespace fb
