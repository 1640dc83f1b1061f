// Over-the-air update, the board's side (firmware/MQTT.md "Over-the-air firmware update"): the
// OTA lines OB, OC, OE, OA, OR, OV, OS, an image into the inactive slot of an OtaSlots.
//
//   OB <size> <sha256> <version>  erase the inactive slot (refused during a trial boot)
//   OC <offset> <hex>             ≤ 64 bytes at offset = bytes received (the last one repeated
//                                 is answered again, unchanged: a duplicate delivery)
//   OE                            every byte in: SHA-256 of what was written == the announced
//                                 one, BEFORE anything may boot it; else the slot is dropped
//   OR                            boot the verified slot next, on trial; the board restarts
//                                 (the Controller refuses it while the stage moves)
//   OV                            the trial answers: make it permanent
//   OA                            drop the update in progress
//   OS                            slot, version, valid|trial|rolled_back, bytes received
//
// The digest is streamed over the chunks as they are written (bounded work per line, no
// read-back of a 2 MB slot); the ESP32's esp_ota_end then verifies the image itself (its own
// appended SHA-256), and its boot loader again at every boot. Nothing here touches the running
// slot; a refused line changes nothing (an open update stays open, except where it says it is
// void: a write that failed, a digest that differs). No heap, no clock.
#pragma once
#include <stddef.h>
#include <stdint.h>

#include "errors.h"
#include "ota_slots.h"
#include "protocol.h"
#include "sha256.h"

namespace fb {

constexpr size_t kOtaChunkBytes = 64;   // per OC line: 128 hex digits, the line stays < 200
constexpr size_t kOtaVersionChars = 16;

class OtaSession {
 public:
  void attach(OtaSlots* slots) { slots_ = slots; }
  bool available() const { return slots_ != nullptr; }
  // One OTA line (argv[0] is OB, OC, OE, OA, OR, OV or OS): the OK reply into out, or why not.
  Outcome handle(Fields& f, char* out, size_t cap);
  void cancel();  // a new session on the link (HELLO): an update in progress is void
  // OR was answered: the board layer restarts once the reply is out (esp_restart()).
  bool restart_requested() const { return restart_; }
  size_t received() const { return received_; }

 private:
  enum class Phase : int { kIdle, kReceiving, kVerified };
  Outcome begin(Fields& f, char* out, size_t cap);
  Outcome chunk(Fields& f, char* out, size_t cap);
  Outcome end(char* out, size_t cap);
  Outcome drop(char* out, size_t cap);
  Outcome reboot(char* out, size_t cap);
  Outcome validate(char* out, size_t cap);
  Outcome status(char* out, size_t cap);
  Outcome failed(const char* what, const char* detail);  // ERR 9 FLASH, naming both
  int inactive() { return 1 - slots_->running(); }

  OtaSlots* slots_ = nullptr;
  Phase phase_ = Phase::kIdle;
  size_t size_ = 0, received_ = 0;
  uint8_t expected_[kSha256Bytes] = {};
  char version_[kOtaVersionChars + 1] = {};
  uint8_t last_[kOtaChunkBytes] = {};  // the last chunk, to recognise its repetition
  size_t last_n_ = 0;
  Sha256 sha_;
  bool restart_ = false;
  char why_[128] = {};
};

}  // namespace fb
