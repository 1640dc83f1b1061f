// A SHA-256 digest as lower-case hex (the form OB announces and OE reports).
#include "sha256.h"

namespace fb {

void sha256_hex(const uint8_t digest[kSha256Bytes], char* out) {
  static const char kHex[] = "0123456789abcdef";
  for (size_t i = 0; i < kSha256Bytes; ++i) {
    out[2 * i] = kHex[digest[i] >> 4];
    out[2 * i + 1] = kHex[digest[i] & 15];
  }
  out[2 * kSha256Bytes] = '\0';
}

}  // namespace fb
