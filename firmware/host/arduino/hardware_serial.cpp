// The simulated ESP32's UART behind Arduino.h's HardwareSerial (see host_board.h): a receive
// ring the wire fills, a transmit ring the wire drains, both bounded as on the ESP32.
#include <deque>

#include "Arduino.h"
#include "host_board.h"

namespace {

constexpr size_t kUartFifo = 128;  // the ESP32 UART's hardware FIFO [bytes]

struct Uart {
  std::deque<uint8_t> rx, tx;
  size_t rx_cap = 256 + kUartFifo;  // arduino-esp32's default receive ring + FIFO
  size_t tx_cap = kUartFifo;        // no transmit ring until setTxBufferSize
  bool begun = false;
};
Uart g_uart;

}  // namespace

// ---- Print ---------------------------------------------------------------------------------
size_t Print::write(const uint8_t* buffer, size_t size) {
  size_t n = 0;
  while (size-- && write(*buffer++) == 1) ++n;
  return n;
}
size_t Print::print(const char s[]) { return write(s); }
size_t Print::print(char c) { return write(uint8_t(c)); }
size_t Print::println(const char s[]) { return print(s) + println(); }
size_t Print::println(void) { return write((const uint8_t*)"\r\n", 2); }

// ---- HardwareSerial --------------------------------------------------------------------------
HardwareSerial Serial(0);

HardwareSerial::HardwareSerial(int uart_nr) : _uart_nr(uart_nr) {}
HardwareSerial::~HardwareSerial() = default;
void HardwareSerial::begin(unsigned long, uint32_t, int8_t, int8_t, bool, unsigned long,
                           uint8_t) {
  g_uart.begun = true;
}
void HardwareSerial::end(bool) { g_uart.begun = false; }
int HardwareSerial::available(void) { return int(g_uart.rx.size()); }
int HardwareSerial::availableForWrite(void) {
  return g_uart.begun ? int(g_uart.tx_cap - g_uart.tx.size()) : 0;
}
int HardwareSerial::peek(void) { return g_uart.rx.empty() ? -1 : g_uart.rx.front(); }
int HardwareSerial::read(void) {
  if (g_uart.rx.empty()) return -1;
  const int c = g_uart.rx.front();
  g_uart.rx.pop_front();
  return c;
}
size_t HardwareSerial::read(uint8_t* buffer, size_t size) {
  size_t n = 0;
  while (n < size && !g_uart.rx.empty()) buffer[n++] = uint8_t(read());
  return n;
}
void HardwareSerial::flush(void) {}  // the host drains the ring itself (host_board.h)
size_t HardwareSerial::write(uint8_t c) { return write(&c, 1); }
size_t HardwareSerial::write(const uint8_t* buffer, size_t size) {
  // The real one blocks until everything is queued; the sketch never lets it (it checks
  // availableForWrite first), and a host write never waits: what does not fit is not queued.
  size_t n = 0;
  while (g_uart.begun && n < size && g_uart.tx.size() < g_uart.tx_cap) g_uart.tx.push_back(buffer[n++]);
  return n;
}
size_t HardwareSerial::setRxBufferSize(size_t new_size) {
  if (g_uart.begun) return 0;  // as on the ESP32: only before begin()
  g_uart.rx_cap = new_size + kUartFifo;
  return new_size;
}
size_t HardwareSerial::setTxBufferSize(size_t new_size) {
  if (g_uart.begun) return 0;
  g_uart.tx_cap = (new_size > kUartFifo ? new_size : 0) + kUartFifo;
  return new_size;
}
HardwareSerial::operator bool() const { return g_uart.begun; }

// ---- host side ----------------------------------------------------------------------------
namespace host_board {

size_t serial_rx_room() { return g_uart.rx_cap - g_uart.rx.size(); }
size_t serial_receive(const uint8_t* data, size_t n) {
  size_t k = 0;
  while (k < n && g_uart.rx.size() < g_uart.rx_cap) g_uart.rx.push_back(data[k++]);
  return k;
}
size_t serial_rx_pending() { return g_uart.rx.size(); }
size_t serial_tx_pending() { return g_uart.tx.size(); }
size_t serial_tx_peek(uint8_t* out, size_t cap) {
  size_t n = 0;
  for (auto it = g_uart.tx.begin(); it != g_uart.tx.end() && n < cap; ++it) out[n++] = *it;
  return n;
}
void serial_tx_consume(size_t n) {
  while (n-- > 0 && !g_uart.tx.empty()) g_uart.tx.pop_front();
}
void serial_reset() {
  g_uart.rx.clear();
  g_uart.tx.clear();
}

}  // namespace host_board
