// What the core needs from the board: a stepper and a flash. The board layer (the ESP32 sketch,
// the virtual board) implements both; the core never reads a clock, allocates or waits.
//
// NOTE for the board layer (fw-board): two additions to Flash, both optional and backward
// compatible; read()/write() are unchanged.
//  * present(), default false. Override it where the flash can tell "an empty blob is stored"
//    from "nothing was ever stored" (FileFlash: the file exists, even with 0 bytes; NvsFlash:
//    prefs.isKey("shaper")), so that a zero-length store boots as store=corrupt (errors + 1),
//    not as store=default.
//  * second(), default nullptr. Only for a flash whose write is NOT atomic: return a second,
//    independent blob (another file, NVS key or sector) and the store keeps two slots with a
//    generation counter (coefficient_store.h). Atomic flashes need not offer it.
#pragma once
#include <stddef.h>
#include <stdint.h>

namespace fb {

// The motor as the core sees it. The core decides one speed per tick; the board steps at it
// (AccelStepper's setSpeed + runSpeed on the ESP32, a simulated stage on the host).
struct Stepper {
  virtual ~Stepper() = default;
  virtual int32_t position() const = 0;          // whole steps
  virtual void set_position(int32_t steps) = 0;  // also stops (the core sets the speed again)
  virtual void run_speed(float steps_s) = 0;     // step at this speed until told otherwise
  virtual void run_for(float dt) = 0;            // advance the motion by dt seconds (host)
  virtual bool hall() const = 0;                 // the homing sensor
};

// The board's non-volatile storage of one blob (NVS / a file).
struct Flash {
  virtual ~Flash() = default;
  virtual size_t read(uint8_t* buf, size_t cap) = 0;     // bytes read, 0 if none
  virtual bool write(const uint8_t* buf, size_t n) = 0;  // atomic (else offer second())
  // Whether a blob is stored at all, even a zero-length one (only asked when read() gave 0).
  virtual bool present() { return false; }
  // A second, independent blob for a flash that does not write atomically, else nullptr.
  virtual Flash* second() { return nullptr; }
};

}  // namespace fb
