// libFuzzer target: arbitrary bytes onto the sketch's UART (flyingbelt.ino's own loop()), in
// chunks with time passing between them, the host reading its replies or not (first byte).
// Invariants: everything that comes out is whole, checksummed reply lines; no crash, no
// undefined behaviour (built with ASan + UBSan by fuzz.sh).
#include "flyingbelt.ino"
#include "ota_board.h"
#include "sketch_harness.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  host_board::set_flash("");  // RAM, empty: every input from the same start
  host_board::set_ota("");    // the slots too, with the factory image
  host_board::install_factory(fb::kFirmwareVersion);
  host_board::boot();
  harness::power_on();
  const bool host_reads = size > 0 && (data[0] & 1) != 0;
  std::string out;
  for (size_t i = 1; i < size; i += 32) {
    const size_t n = size - i < 32 ? size - i : 32;
    host_board::serial_receive(data + i, n);  // what does not fit in the ring is lost
    host_board::set_time_us(host_board::time_us() + 1000u * (1u + data[i] % 16));
    try {
      loop();
    } catch (const host_board::Restart&) {  // OR: the reply went out, then a reset
      host_board::boot();
      harness::power_on();
    }
    if (host_reads) out += harness::take_output();
  }
  try {
    for (int k = 0; k < 16 && host_board::serial_rx_pending() > 0; ++k) loop();
  } catch (const host_board::Restart&) {
  }
  out += harness::take_output();
  for (size_t a = 0, b; a < out.size(); a = b + 1) {
    b = out.find('\n', a);
    if (b == std::string::npos || !harness::valid_reply(out.substr(a, b - a + 1))) abort();
  }
  return 0;
}
