// Checksums (see crc.h).
#include "crc.h"

namespace fb {

uint32_t crc32(const uint8_t* data, size_t n, uint32_t crc) {
  // bit-serial, reflected: c ← (c >> 1) ⊕ (0xEDB88320 if c's low bit is set), 8 times per byte
  crc = ~crc;
  for (size_t i = 0; i < n; ++i) {
    crc ^= data[i];
    for (int k = 0; k < 8; ++k) crc = (crc >> 1) ^ (0xEDB88320u & (0u - (crc & 1u)));
  }
  return ~crc;
}

uint8_t xor_checksum(const char* s, size_t n) {
  uint8_t x = 0;  // x ← x ⊕ byte, over every byte before '*'
  for (size_t i = 0; i < n; ++i) x ^= uint8_t(s[i]);
  return x;
}

}  // namespace fb
