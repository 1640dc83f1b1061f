// Checksums of the link and the store.
//   crc32:        zlib's CRC-32 (IEEE 802.3, reflected polynomial 0xEDB88320), the number
//                 `flyingbelt design` writes into a shaper's XML and the store keeps per set.
//   xor_checksum: the NMEA-style XOR of a line's bytes before '*', sent as "*HH".
#pragma once
#include <stddef.h>
#include <stdint.h>

namespace fb {

uint32_t crc32(const uint8_t* data, size_t n, uint32_t crc = 0);
uint8_t xor_checksum(const char* s, size_t n);

}  // namespace fb
