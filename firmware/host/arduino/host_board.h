// The simulated ESP32 behind the Arduino stand-ins (Arduino.h, Preferences.h, AccelStepper.h):
// what the virtual board and the sketch tests use to drive the sketch from outside, as the
// board's hardware would. Not part of the Arduino API; the sketch never includes it.
#pragma once
#include <stddef.h>
#include <stdint.h>

#include <functional>
#include <string>

#include "AccelStepper.h"
#include "durable_file.h"
#include "sim_stepper.h"

namespace host_board {

// ---- clock: micros()/millis() read it (their low 32 bits, as on the ESP32) ----------------
void set_time_us(uint64_t t);
uint64_t time_us();

// ---- the UART (Serial): what arrives on the wire, what the sketch queued for it -----------
size_t serial_rx_room();                              // free bytes of the receive ring
size_t serial_receive(const uint8_t* data, size_t n);  // bytes arriving; returns how many fit
size_t serial_rx_pending();
size_t serial_tx_pending();
size_t serial_tx_peek(uint8_t* out, size_t cap);      // queued bytes, oldest first
void serial_tx_consume(size_t n);                     // n bytes went out on the wire
void serial_reset();                                  // both rings empty (a new connection)

// ---- pins ----------------------------------------------------------------------------------
void wire_input(uint8_t pin, std::function<int()> level);  // what digitalRead(pin) sees
int output_level(uint8_t pin);                             // what the sketch last wrote

// ---- the motor: the simulated stage behind an AccelStepper ---------------------------------
fb::SimStepper& stage(AccelStepper& motor);

// ---- flash: Preferences keys as files (path empty: RAM only, lost at exit) ----------------
// The key "shaper" is the file itself (byte for byte the blob the core writes); any other key
// is "<path>.<key>".
void set_flash(const std::string& path, fb::host::Files* files = &fb::host::posix_files());

}  // namespace host_board
