// What the OTA session needs from the board: two firmware slots with app roll-back, as the
// ESP32's ota_0/ota_1 partitions with ESP-IDF's esp_ota_* (the sketch's EspOtaSlots; on the
// host the same code over simulated partitions, firmware/host/arduino/esp_ota_ops.h).
//
//   running slot (never written) │ inactive slot: begin → write… → finish (image verifies)
//                                │   → set_boot (next boot: this slot, on trial)
//   boot: trial ──validate──► valid;  trial ──reboot without validate──► rolled back
//
// Calls that can fail return nullptr on success, else a short text naming what failed (static
// or owned by the implementation, valid until its next call).
#pragma once
#include <stddef.h>
#include <stdint.h>

namespace fb {

enum class OtaBoot : int { kValid = 0, kTrial = 1, kRolledBack = 2 };

struct OtaSlots {
  virtual ~OtaSlots() = default;
  virtual int running() = 0;          // the slot this firmware runs from (0 or 1)
  virtual OtaBoot boot_state() = 0;   // trial: not validated yet; rolled back: the last update
                                      // into the inactive slot was refused at boot
  virtual bool version(int slot, char* out, size_t cap) = 0;  // its image's version; false: none
  virtual size_t capacity() = 0;      // the largest image [bytes]
  virtual const char* begin(size_t size) = 0;                  // erase the inactive slot
  virtual const char* write(const uint8_t* data, size_t n) = 0;  // the next n bytes, in order
  virtual const char* finish() = 0;   // all bytes written: close; the image must verify
  virtual void abort() = 0;           // drop a write in progress (nothing boots the slot)
  virtual const char* set_boot() = 0;  // boot the inactive slot next, on trial
  virtual const char* validate() = 0;  // the running trial becomes permanent
};

}  // namespace fb
