// The simulated ESP32's clock and pins behind Arduino.h (see host_board.h).
#include <map>

#include "Arduino.h"
#include "host_board.h"

namespace {

uint64_t g_time_us = 0;
std::map<uint8_t, std::function<int()>> g_inputs;
std::map<uint8_t, int> g_outputs;

}  // namespace

// ---- clock ---------------------------------------------------------------------------------
unsigned long micros() { return (unsigned long)(uint32_t)g_time_us; }
unsigned long millis() { return (unsigned long)(uint32_t)(g_time_us / 1000u); }
void delay(uint32_t ms) { g_time_us += uint64_t(ms) * 1000u; }

// ---- pins ----------------------------------------------------------------------------------
void pinMode(uint8_t pin, uint8_t mode) {
  if (mode == OUTPUT) g_outputs[pin] = LOW;
}
void digitalWrite(uint8_t pin, uint8_t val) { g_outputs[pin] = val ? HIGH : LOW; }
int digitalRead(uint8_t pin) {
  const auto it = g_inputs.find(pin);
  return it != g_inputs.end() ? it->second() : HIGH;  // an open input with its pull-up
}

namespace host_board {

void set_time_us(uint64_t t) { g_time_us = t; }
uint64_t time_us() { return g_time_us; }

void wire_input(uint8_t pin, std::function<int()> level) { g_inputs[pin] = std::move(level); }
int output_level(uint8_t pin) {
  const auto it = g_outputs.find(pin);
  return it != g_outputs.end() ? it->second : -1;
}

}  // namespace host_board
