// SHA-256 (FIPS 180-4), streamed: update() with the bytes as they arrive, finish() once.
//
// On the ESP32 this is mbedtls (ESP-IDF's, hardware-accelerated): sha256_mbedtls.cpp. On the
// host there is no mbedtls (it is not a system package we want CI to need for one hash), so
// sha256_portable.cpp gives the virtual board and the host tests the same interface; the host
// tests check it against the NIST examples and against Python's hashlib (tests/), so it cannot
// disagree with the digests the uploader announces. It is never compiled for the ESP32.
#pragma once
#include <stddef.h>
#include <stdint.h>

#if defined(ESP_PLATFORM)
#include "mbedtls/sha256.h"
#endif

namespace fb {

constexpr size_t kSha256Bytes = 32;

class Sha256 {
 public:
  Sha256();
  ~Sha256();
  Sha256(const Sha256&) = delete;
  Sha256& operator=(const Sha256&) = delete;
  void reset();                                // start a new digest (before the first update)
  void update(const uint8_t* data, size_t n);  // the next n bytes
  void finish(uint8_t out[kSha256Bytes]);      // the digest; reset() before the next one

 private:
#if defined(ESP_PLATFORM)
  mbedtls_sha256_context ctx_;
#else
  void block(const uint8_t* p);
  uint32_t h_[8];
  uint64_t bytes_ = 0;
  uint8_t buf_[64];
  size_t fill_ = 0;
#endif
};

// The digest as 64 lower-case hex digits and a NUL (out: 65 bytes).
void sha256_hex(const uint8_t digest[kSha256Bytes], char* out);

}  // namespace fb
