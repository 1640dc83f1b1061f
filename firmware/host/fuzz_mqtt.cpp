// libFuzzer target: arbitrary MQTT messages into the sketch's WiFi transport (FB_WIFI=1, the
// fake network of arduino/fake_mqtt.h): the first byte picks the topic (cmd, ota, target or
// another), the rest is the payload, split into messages at 0xff. Invariants: every ack is
// "<req> " and a whole, checksummed reply line; no crash, no undefined behaviour (ASan, UBSan).
#include "flyingbelt.ino"
#include "wifi_harness.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const char* leaves[] = {"cmd", "ota", "target", "status"};
  harness::power_on_connected();
  fake_mqtt::published().clear();
  const std::string topic = std::string("flyingbelt/belt/3/") + leaves[size > 0 ? data[0] % 4 : 0];
  size_t start = 1;
  for (size_t i = 1; i <= size; ++i) {
    if (i < size && data[i] != 0xff) continue;
    fake_mqtt::deliver(topic, std::string(reinterpret_cast<const char*>(data) + start, i - start));
    start = i + 1;
  }
  try {
    loop();
  } catch (const host_board::Restart&) {
  }
  for (const auto& m : fake_mqtt::published()) {
    if (m.topic != "flyingbelt/belt/3/ack") continue;
    const size_t sp = m.payload.find(' ');
    if (sp == std::string::npos || !harness::valid_reply(m.payload.substr(sp + 1) + "\n")) abort();
  }
  return 0;
}
