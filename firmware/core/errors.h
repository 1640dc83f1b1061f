// Error codes of the protocol, and an Outcome: a code with the reason a user reads.
//
//   reply:  ERR <code> <NAME> <CMD> <why>      e.g.  ERR 5 RANGE UB ts_us must be 10000 (...)
//
// Every refusal names its own reason (never a generic "rejected"): `why` is a short ASCII text
// that says what was wrong and, where it helps, what to do.
#pragma once

namespace fb {

enum class Err : int {
  kOk = 0, kChecksum = 1, kTooLong = 2, kUnknown = 3, kArgs = 4, kRange = 5,
  kUploadState = 6, kCrc = 7, kSize = 8, kFlash = 9, kBusy = 10, kVersion = 11,
  kSha = 26, kOtaState = 27,  // the OTA lines (firmware/MQTT.md), the codes the fleet uses
};
const char* err_name(Err e);

struct Outcome {
  Err err;
  const char* why;  // for the user; "" when err == kOk
  bool ok() const { return err == Err::kOk; }
};
constexpr Outcome kDone{Err::kOk, ""};
constexpr Outcome refuse(Err e, const char* why) { return Outcome{e, why}; }

}  // namespace fb
