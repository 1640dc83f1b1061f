// Drives the sketch (flyingbelt.ino, included just before this header) from outside, as the
// board's hardware would: power it on, put bytes on its UART, let time pass, read its replies.
#pragma once
#include <stdio.h>
#include <stdlib.h>

#include <map>
#include <new>
#include <sstream>
#include <string>

#include "host_board.h"

namespace harness {

static int failed = 0, checks = 0;
#define CHECK(cond)                                                              \
  do {                                                                           \
    ++harness::checks;                                                           \
    if (!(cond)) {                                                               \
      ++harness::failed;                                                         \
      fprintf(stderr, "%s:%d: CHECK failed: %s\n", __FILE__, __LINE__, #cond); \
    }                                                                            \
  } while (0)

inline fb::SimStepper& stage() { return host_board::stage(motor); }

// Power cycle: every part of the sketch starts afresh (the stage stays where it is).
inline void power_on() {
  controller.~Controller();
  new (&controller) fb::Controller(&stepper, &flash);
  Serial.end();
  prefs.end();
  host_board::serial_reset();
  host_board::wire_input(kPinHall, [] { return stage().hall() ? LOW : HIGH; });
  setup();
}

// What the sketch has queued on its UART (and take it off the wire)
inline std::string take_output() {
  std::string s(host_board::serial_tx_pending(), '\0');
  host_board::serial_tx_consume(host_board::serial_tx_peek(
      reinterpret_cast<uint8_t*>(&s[0]), s.size()));
  return s;
}

// Bytes onto the UART; loop() until they are all handled (no time passes)
inline void put(const std::string& bytes) {
  size_t off = 0;
  while (off < bytes.size()) {
    off += host_board::serial_receive(reinterpret_cast<const uint8_t*>(bytes.data()) + off,
                                      bytes.size() - off);
    while (host_board::serial_rx_pending() > 0) loop();
  }
}

inline std::string with_checksum(const std::string& s) {
  char b[8];
  snprintf(b, sizeof b, "*%02X", fb::xor_checksum(s.data(), s.size()));
  return s + b;
}

// A reply line is whole and its checksum right: "...*HH\n"
inline bool valid_reply(const std::string& line) {
  if (line.size() < 5 || line.back() != '\n') return false;
  const size_t star = line.size() - 4;
  if (line[star] != '*') return false;
  return strtoul(line.substr(star + 1, 2).c_str(), nullptr, 16) ==
         fb::xor_checksum(line.data(), star);
}

// One line to the board, its reply back (as sent on the wire)
inline std::string ask(const std::string& line, bool checksum = true) {
  take_output();
  put((checksum ? with_checksum(line) : line) + "\n");
  return take_output();
}

// Let time pass in steps of step_us, the loop running after each
inline void run_for_us(uint64_t us, uint64_t step_us = 1000) {
  for (uint64_t t = 0; t < us; t += step_us) {
    host_board::set_time_us(host_board::time_us() + step_us);
    loop();
  }
}

inline std::map<std::string, std::string> status_fields() {
  std::map<std::string, std::string> m;
  std::istringstream in(ask("STATUS", false));
  for (std::string tok; in >> tok;) {
    const size_t eq = tok.find('=');
    if (eq != std::string::npos) m[tok.substr(0, eq)] = tok.substr(eq + 1, tok.find('*') - eq - 1);
  }
  return m;
}

inline int finish(const char* name) {
  printf("%s: %d checks, %d failed\n", name, checks, failed);
  return failed == 0 ? 0 : 1;
}

}  // namespace harness
