// The ESP32 sketch's own setup()/loop() on the host, its UART a fake serial port (ctest).
// The truths checked come from outside the sketch: the protocol document's replies, the
// stage's geometry (10 000 steps per turn, the magnet where the stage was built), the clock.
#include "flyingbelt.ino"
#include "sketch_harness.h"
#include "default_strategy.h"

using harness::ask;
using harness::with_checksum;

static void test_boot() {
  harness::power_on();
  CHECK(host_board::output_level(kPinEnable) == LOW);  // the driver is on
  const std::string hello = ask("HELLO 1", false);
  CHECK(hello.rfind("OK HELLO 1 flyingbelt ", 0) == 0);
  CHECK(harness::valid_reply(hello));
  CHECK(hello.find('\n') == hello.size() - 1);  // exactly one line
  auto st = harness::status_fields();
  CHECK(st["state"] == "STOPPED");
  CHECK(st["store"] == "default");  // RAM flash, nothing stored
  CHECK(st["errors"] == "0");
  CHECK(st["dropped"] == "0");
  CHECK(ask("T 0 10").rfind("ERR 10 BUSY T ", 0) == 0);  // not homed
}

static void test_framing() {
  harness::power_on();
  const std::string long_line = ask(std::string(300, 'A'), false);  // over 200 bytes
  CHECK(long_line.rfind("ERR 2 TOO_LONG", 0) == 0);
  CHECK(harness::valid_reply(long_line));  // the sketch's ERR 2 has its checksum now
  CHECK(ask("\r", false).empty());        // an empty line: no reply
  const std::string bad = ask("T 1 5*00", false);
  CHECK(bad.rfind("ERR 1 CHECKSUM", 0) == 0 && harness::valid_reply(bad));
  // a line split over many loop() passes and bytes arriving one at a time
  harness::take_output();
  for (char c : std::string("HELLO 1\n")) {
    harness::put(std::string(1, c));
    harness::run_for_us(100, 100);
  }
  CHECK(harness::take_output().rfind("OK HELLO 1", 0) == 0);
}

static void test_home_and_move() {
  harness::power_on();
  CHECK(ask("HOME") == with_checksum("OK HOME") + "\n");
  for (int ms = 0; ms < 60000 && harness::status_fields()["state"] == "HOMING"; ms += 100)
    harness::run_for_us(100000);
  auto st = harness::status_fields();
  CHECK(st["state"] == "IDLE");
  CHECK(st["pos"] == "0");
  CHECK(harness::stage().hall());  // homed where the magnet is
  // 90° = 2500 steps (10 000 steps per turn); two frames, then the stage gets there
  CHECK(ask("T 0 90") == with_checksum("OK T 0") + "\n");
  harness::run_for_us(10000);
  CHECK(ask("T 1 90") == with_checksum("OK T 1") + "\n");
  // the built-in strategy's longest class, and two seconds for the stage to arrive
  uint32_t longest = 0;
  for (uint32_t n : default_strategy_n) longest = n > longest ? n : longest;
  harness::run_for_us(uint64_t(longest) * 10000u + 2000000u);
  st = harness::status_fields();
  CHECK(st["frames"] == "2");
  CHECK(st["gaps"] == "0");
  CHECK(st["target"] == "2500");
  CHECK(st["pos"] == "2500");
  CHECK(motor.currentPosition() == 2500);
}

// A host that stops reading: whole replies are queued until the transmit ring is full, the rest
// are dropped and counted, and the tick keeps running (the stage still moves).
static void test_host_not_reading() {
  harness::power_on();
  ask("HOME");
  harness::run_for_us(60000000, 10000);
  harness::take_output();
  const std::string status = with_checksum("STATUS") + "\n";
  int sent = 0;
  for (; sent < 40; ++sent) harness::put(status);  // nobody reads
  harness::put(with_checksum("T 0 -45") + "\n");   // -45° = -1250 steps
  uint32_t longest = 0;  // the class that -45° is routed to may be the longest one
  for (uint32_t n : default_strategy_n) longest = n > longest ? n : longest;
  harness::run_for_us(uint64_t(longest) * 10000u + 1000000u);  // still nobody reads
  CHECK(motor.currentPosition() == -1250);
  CHECK(host_board::serial_tx_pending() <= kTxRing + 128);
  const std::string got = harness::take_output();
  int whole = 0;
  size_t bytes_whole = 0, shortest = SIZE_MAX;
  for (size_t a = 0, b; (b = got.find('\n', a)) != std::string::npos; a = b + 1) {
    const std::string line = got.substr(a, b - a + 1);
    CHECK(harness::valid_reply(line));  // every line that got out is whole
    if (line.rfind("OK STATUS", 0) == 0) ++whole, shortest = std::min(shortest, line.size());
    bytes_whole += line.size();
  }
  CHECK(bytes_whole == got.size());
  CHECK(whole > 0 && whole < sent);
  auto st = harness::status_fields();
  const long dropped = atol(st["dropped"].c_str());
  // each dropped STATUS reply is at least as long as the shortest one that got out
  CHECK(whole > 0 && dropped >= long(sent - whole) * long(shortest));
  CHECK(st["frames"] == "1");
}

// micros() is 32 bits on the ESP32 and wraps every 71.6 minutes: the tick must not stall.
static void test_clock_wrap() {
  harness::power_on();
  host_board::set_time_us((uint64_t(1) << 32) - 55000);
  harness::power_on();
  int ticks = 0;
  for (int ms = 0; ms < 100; ++ms) {
    const uint32_t before = last_tick_us;
    harness::run_for_us(1000);
    ticks += last_tick_us != before;
  }
  CHECK(ticks == 10);
}

int main() {
  test_boot();
  test_framing();
  test_home_and_move();
  test_host_not_reading();
  test_clock_wrap();
  return harness::finish("sketch");
}
