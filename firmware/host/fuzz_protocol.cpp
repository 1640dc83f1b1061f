// libFuzzer target: arbitrary bytes, split into lines, into a fresh Controller.
// Invariants: every reply is OK… or ERR…; the active shaper changes only with an "OK UE" reply;
// no crash, no undefined behaviour (built with ASan + UBSan by fuzz.sh).
#include <stdlib.h>
#include <string.h>

#include <new>

#include "fb_core.h"
#include "file_flash.h"
#include "sim_stepper.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static fb::RamFlash flash;
  static fb::SimStepper stepper;
  alignas(fb::Controller) static unsigned char mem[sizeof(fb::Controller)];
  fb::Controller* ctl = new (mem) fb::Controller(&stepper, &flash);
  ctl->boot();
  char out[512];
  size_t start = 0;
  for (size_t i = 0; i <= size; ++i) {
    if (i == size || data[i] == '\n') {
      const uint32_t before = ctl->store().crc();
      ctl->handle_line(reinterpret_cast<const char*>(data + start), i - start, out, sizeof out);
      if (strncmp(out, "OK", 2) != 0 && strncmp(out, "ERR", 3) != 0) abort();
      if (ctl->store().crc() != before && strncmp(out, "OK UE", 5) != 0) abort();
      ctl->tick(0.01f);
      start = i + 1;
    }
  }
  ctl->~Controller();
  return 0;
}
