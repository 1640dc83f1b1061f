// SHA-256 on the ESP32: ESP-IDF's mbedtls (see sha256.h). mbedtls 3.x (ESP-IDF 5, the Arduino
// core 3.x): the functions return an error code only for a hardware fault, which a digest
// compared against the announced one reports anyway (it cannot match).
#if defined(ESP_PLATFORM)
#include "sha256.h"

namespace fb {

// The constructor only clears the context (it runs among the global constructors, before the
// scheduler); reset() frees it first, so that a digest left unfinished (an update abandoned
// after OB) never keeps the SHA hardware engine.
Sha256::Sha256() { mbedtls_sha256_init(&ctx_); }
Sha256::~Sha256() { mbedtls_sha256_free(&ctx_); }
void Sha256::reset() {
  mbedtls_sha256_free(&ctx_);
  mbedtls_sha256_init(&ctx_);
  mbedtls_sha256_starts(&ctx_, 0);  // 0: SHA-256, not SHA-224
}
void Sha256::update(const uint8_t* data, size_t n) { mbedtls_sha256_update(&ctx_, data, n); }
void Sha256::finish(uint8_t out[kSha256Bytes]) { mbedtls_sha256_finish(&ctx_, out); }

}  // namespace fb
#endif
