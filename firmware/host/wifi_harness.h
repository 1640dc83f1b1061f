// The sketch built with FB_WIFI=1 (flyingbelt.ino, included just before this header), powered
// on a blank board whose WiFi and broker are up, until its transport has connected: where the
// WiFi tests and the MQTT fuzz target start.
#pragma once

#include "fake_mqtt.h"
#include "ota_board.h"
#include "sketch_harness.h"

namespace harness {

inline void power_on_connected() {
  host_board::set_flash("");
  host_board::set_ota("");
  host_board::install_factory(fb::kFirmwareVersion);
  host_board::boot();
  fake_mqtt::set_wifi(true);
  fake_mqtt::set_broker(true);
  power_on();
  run_for_us(20000);  // loop(): the transport connects
}

}  // namespace harness
