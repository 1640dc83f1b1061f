// The OTA lines (see ota_session.h and firmware/MQTT.md): parse, check, hand to the slots.
#include "ota_session.h"

#include <stdio.h>
#include <string.h>

namespace fb {

namespace {

bool parse_digest(const char* s, uint8_t out[kSha256Bytes]) {  // 64 lower-case hex digits
  if (strlen(s) != 2 * kSha256Bytes) return false;
  for (size_t i = 0; i < kSha256Bytes; ++i) {
    const int hi = hex_digit(s[2 * i]), lo = hex_digit(s[2 * i + 1]);
    if (hi < 0 || lo < 0 || (s[2 * i] >= 'A' && s[2 * i] <= 'F') ||
        (s[2 * i + 1] >= 'A' && s[2 * i + 1] <= 'F'))
      return false;
    out[i] = uint8_t(hi << 4 | lo);
  }
  return true;
}

// Hex digits into bytes; false if not hex or an odd count.
bool parse_bytes(const char* s, uint8_t* out, size_t cap, size_t* n) {
  const size_t len = strlen(s);
  if (len % 2 != 0) return false;
  for (size_t i = 0; i < len / 2; ++i) {
    const int hi = hex_digit(s[2 * i]), lo = hex_digit(s[2 * i + 1]);
    if (hi < 0 || lo < 0) return false;
    if (i < cap) out[i] = uint8_t(hi << 4 | lo);
  }
  *n = len / 2;
  return true;
}

const char* boot_name(OtaBoot b) {
  switch (b) {
    case OtaBoot::kTrial: return "trial";
    case OtaBoot::kRolledBack: return "rolled_back";
    default: return "valid";
  }
}

constexpr Outcome kTrialRunning =
    refuse(Err::kOtaState, "a trial boot is running: validate it (OV) first");

}  // namespace

Outcome OtaSession::handle(Fields& f, char* out, size_t cap) {
  const char* c = f.argv[0];
  const bool bare = f.argc == 1;
  if (strcmp(c, "OB") == 0) return begin(f, out, cap);
  if (strcmp(c, "OC") == 0) return chunk(f, out, cap);
  if (!bare) return refuse(Err::kArgs, "this OTA command takes no arguments");
  if (strcmp(c, "OE") == 0) return end(out, cap);
  if (strcmp(c, "OA") == 0) return drop(out, cap);
  if (strcmp(c, "OR") == 0) return reboot(out, cap);
  if (strcmp(c, "OV") == 0) return validate(out, cap);
  return status(out, cap);  // OS
}

void OtaSession::cancel() {
  if (phase_ == Phase::kReceiving) slots_->abort();
  phase_ = Phase::kIdle;
  size_ = received_ = last_n_ = 0;
}

Outcome OtaSession::failed(const char* what, const char* detail) {
  snprintf(why_, sizeof why_, "%s: %s", what, detail);
  return refuse(Err::kFlash, why_);
}

Outcome OtaSession::begin(Fields& f, char* out, size_t cap) {  // OB <size> <sha256> <version>
  uint32_t size = 0;
  uint8_t digest[kSha256Bytes];
  if (f.argc != 4 || parse_whole(f.argv[1], &size) == Parsed::kBad ||
      !parse_digest(f.argv[2], digest) || strlen(f.argv[3]) > kOtaVersionChars)
    return refuse(Err::kArgs, "usage: OB <size> <sha256, 64 lower-case hex digits> "
                              "<version, 1..16 characters>");
  if (slots_->boot_state() == OtaBoot::kTrial) return kTrialRunning;  // its fallback is there
  const size_t most = slots_->capacity();
  if (size == 0 || size > most) {
    snprintf(why_, sizeof why_, "size must be 1..%lu bytes", (unsigned long)most);
    return refuse(Err::kRange, why_);
  }
  cancel();
  if (const char* e = slots_->begin(size)) return failed("erasing the inactive slot failed", e);
  phase_ = Phase::kReceiving;
  size_ = size;
  memcpy(expected_, digest, sizeof expected_);
  snprintf(version_, sizeof version_, "%s", f.argv[3]);
  sha_.reset();
  reply_ok(out, cap, "OB %lu %d", (unsigned long)size, inactive());
  return kDone;
}

Outcome OtaSession::chunk(Fields& f, char* out, size_t cap) {  // OC <offset> <hex>
  if (phase_ != Phase::kReceiving) return refuse(Err::kOtaState, "no OB before this chunk");
  uint32_t offset = 0;
  if (f.argc != 3 || parse_whole(f.argv[1], &offset) == Parsed::kBad)
    return refuse(Err::kArgs, "usage: OC <offset> <hex>");
  uint8_t data[kOtaChunkBytes];
  size_t n = 0;
  if (!parse_bytes(f.argv[2], data, sizeof data, &n)) return refuse(Err::kArgs, "chunk is not hex");
  if (n == 0 || n > kOtaChunkBytes)
    return refuse(Err::kArgs, "a chunk is 1..64 bytes (2..128 hex digits)");
  if (last_n_ == n && offset + n == received_ && memcmp(data, last_, n) == 0) {
    reply_ok(out, cap, "OC %lu %lu", (unsigned long)offset, (unsigned long)received_);
    return kDone;  // the last chunk again (a repeated delivery): nothing written twice
  }
  if (offset != received_) {
    snprintf(why_, sizeof why_, "chunk out of order: expected offset %lu",
             (unsigned long)received_);
    return refuse(Err::kOtaState, why_);
  }
  if (offset + n > size_) {
    snprintf(why_, sizeof why_, "chunk beyond the announced size of %lu bytes",
             (unsigned long)size_);
    return refuse(Err::kOtaState, why_);
  }
  if (const char* e = slots_->write(data, n)) {
    cancel();
    return failed("writing the inactive slot failed; the update is void", e);
  }
  sha_.update(data, n);
  memcpy(last_, data, n);
  last_n_ = n;
  received_ += n;
  reply_ok(out, cap, "OC %lu %lu", (unsigned long)offset, (unsigned long)received_);
  return kDone;
}

Outcome OtaSession::end(char* out, size_t cap) {  // OE: the digest first, then the image
  if (phase_ != Phase::kReceiving || received_ != size_) {
    snprintf(why_, sizeof why_, "the image is not complete (%lu of %lu bytes)",
             (unsigned long)received_, (unsigned long)size_);
    return refuse(Err::kOtaState, why_);
  }
  uint8_t got[kSha256Bytes];
  sha_.finish(got);
  if (memcmp(got, expected_, sizeof got) != 0) {
    cancel();
    return refuse(Err::kSha, "SHA-256 of the image differs; slot erased, nothing changed");
  }
  phase_ = Phase::kIdle;
  if (const char* e = slots_->finish()) return failed("the image is not a firmware", e);
  char own[kOtaVersionChars + 1] = "";
  if (!slots_->version(inactive(), own, sizeof own) || strcmp(own, version_) != 0) {
    snprintf(why_, sizeof why_, "the image is version %s, OB announced %s", own, version_);
    return refuse(Err::kRange, why_);
  }
  phase_ = Phase::kVerified;
  char hex[2 * kSha256Bytes + 1];
  sha256_hex(got, hex);
  hex[16] = '\0';
  reply_ok(out, cap, "OE %d %s", inactive(), hex);
  return kDone;
}

Outcome OtaSession::drop(char* out, size_t cap) {  // OA
  if (slots_->boot_state() == OtaBoot::kTrial) return kTrialRunning;
  cancel();
  reply_ok(out, cap, "OA");
  return kDone;
}

Outcome OtaSession::reboot(char* out, size_t cap) {  // OR
  if (phase_ != Phase::kVerified)
    return refuse(Err::kOtaState, "no complete, verified image to boot");
  if (const char* e = slots_->set_boot()) return failed("selecting the new slot failed", e);
  phase_ = Phase::kIdle;
  restart_ = true;
  reply_ok(out, cap, "OR %d %s", inactive(), version_);
  return kDone;
}

Outcome OtaSession::validate(char* out, size_t cap) {  // OV
  if (slots_->boot_state() != OtaBoot::kTrial)
    return refuse(Err::kOtaState, "no trial boot to validate");
  if (const char* e = slots_->validate()) return failed("validating the running image failed", e);
  reply_ok(out, cap, "OV %d", slots_->running());
  return kDone;
}

Outcome OtaSession::status(char* out, size_t cap) {  // OS
  char v[kOtaVersionChars + 1] = "?";
  const int k = slots_->running();
  if (!slots_->version(k, v, sizeof v)) snprintf(v, sizeof v, "?");
  reply_ok(out, cap, "OS %d %s %s %lu", k, v, boot_name(slots_->boot_state()),
           (unsigned long)(phase_ == Phase::kReceiving ? received_ : 0));
  return kDone;
}

}  // namespace fb
