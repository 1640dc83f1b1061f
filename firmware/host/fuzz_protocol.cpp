// libFuzzer target: arbitrary bytes into a fresh Controller through Controller::feed, one byte
// at a time as a board receives them (a tick after every reply).
// Invariants: every reply is OK… or ERR…, ends in '\n' and fits kMaxReply; the active shaper
// changes only with an "OK UE" reply; no crash, no undefined behaviour (ASan + UBSan, fuzz.sh).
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
  char out[fb::kMaxReply];
  for (size_t i = 0; i <= size; ++i) {
    const uint32_t before = ctl->store().crc();
    const size_t n = ctl->feed(i < size ? char(data[i]) : '\n', out, sizeof out);
    if (n == 0) continue;
    if (strncmp(out, "OK", 2) != 0 && strncmp(out, "ERR", 3) != 0) abort();
    if (out[n - 1] != '\n' || n >= sizeof out || strlen(out) != n) abort();
    if (ctl->store().crc() != before && strncmp(out, "OK UE", 5) != 0) abort();
    ctl->tick(0.01f);
  }
  ctl->~Controller();
  return 0;
}
