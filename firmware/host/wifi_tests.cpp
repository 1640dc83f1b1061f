// The sketch built with its WiFi + MQTT transport (FB_WIFI=1) against stand-ins for WiFi.h
// and PubSubClient (arduino/, a fake network: fake_mqtt.h), ctest: it connects with its last
// will and subscriptions, answers on ack exactly what the serial link answers for the same
// lines, refuses what the agent refuses (same codes), drops replayed targets, and reconnects
// only while the stage stands still.
#include "flyingbelt.ino"
#include "wifi_harness.h"

using fake_mqtt::published;

static const std::string kRoot = "flyingbelt/belt/3/";


static std::string ack_for(const std::string& leaf, const std::string& payload) {
  published().clear();
  fake_mqtt::deliver(kRoot + leaf, payload);
  loop();
  for (const auto& m : published())
    if (m.topic == kRoot + "ack") return m.payload;
  return "";
}

static void test_connect() {
  fake_mqtt::set_wifi(false);
  host_board::set_flash("");
  harness::power_on();
  const int before = fake_mqtt::connects();
  harness::run_for_us(6000000, 10000);
  CHECK(fake_mqtt::connects() == before);  // no WiFi: no attempt
  fake_mqtt::subscriptions().clear();
  published().clear();
  fake_mqtt::set_wifi(true);
  harness::run_for_us(6000000, 10000);
  CHECK(fake_mqtt::connects() == before + 1);
  const auto& w = fake_mqtt::last_connect();
  CHECK(w.id == "board-3" && w.user == "belt-3" && w.topic == kRoot + "status");
  CHECK(w.qos == 1 && w.retain);
  CHECK(w.message == "{\"online\": false, \"belt\": \"3\", \"reason\": \"board lost\"}");
  const auto subs = fake_mqtt::subscriptions();
  CHECK(subs.size() == 3 && subs[0] == std::make_pair(kRoot + "target", 0) &&
        subs[1] == std::make_pair(kRoot + "cmd", 1) && subs[2] == std::make_pair(kRoot + "ota", 1));
  CHECK(!published().empty() && published()[0].topic == kRoot + "status" &&
        published()[0].retained &&
        published()[0].payload.find("\"online\": true") != std::string::npos);
}

// The same lines over serial and over MQTT, each on a fresh board: the same replies.
static void test_same_replies_as_serial() {
  const std::vector<std::string> lines = {
      "IDLE 12.5 3", "LIMITS -90 90 120 500", "UB 3 deadbeef", "UC 0 3f800000", "UE",
      "STOP", "STATUS", "IDLE 999 1", "UB 1 3f800000"};
  std::vector<std::string> serial, mqtt;
  harness::power_on_connected();
  for (const auto& l : lines) {
    std::string r = harness::ask(l);
    serial.push_back(r.substr(0, r.size() - 1));  // without the '\n'
  }
  harness::power_on_connected();
  int n = 0;
  for (const auto& l : lines) {
    const std::string req = "tools-1:" + std::to_string(++n);
    std::string a = ack_for("cmd", req + " " + harness::with_checksum(l));
    CHECK(a.rfind(req + " ", 0) == 0);
    mqtt.push_back(a.substr(req.size() + 1));
  }
  CHECK(serial == mqtt);
  CHECK(serial.size() == lines.size() && serial[2].rfind("OK UB", 0) == 0 &&
        serial[4].rfind("ERR 6 UPLOAD_STATE UE", 0) == 0);
  CHECK(ack_for("ota", "t:1 " + harness::with_checksum("OS")).rfind("t:1 OK OS 0 ", 0) == 0);
}

static void test_refusals() {
  harness::power_on_connected();
  const std::string home = harness::with_checksum("HOME");
  struct { std::string leaf, payload, want; } cases[] = {
      {"cmd", "r:1 HOME", "r:1 ERR 20 PAYLOAD"},                      // no checksum
      {"cmd", "r:2 HOME*00", "r:2 ERR 20 PAYLOAD"},                   // a wrong one
      {"cmd", "r:3 " + harness::with_checksum("HELLO 1"), "r:3 ERR 22 NOT_ALLOWED"},
      {"cmd", "r:4 " + harness::with_checksum("T 1 10"), "r:4 ERR 22 NOT_ALLOWED"},
      {"cmd", "r:5 " + harness::with_checksum("OS"), "r:5 ERR 22 NOT_ALLOWED"},
      {"ota", "r:6 " + home, "r:6 ERR 22 NOT_ALLOWED"},
      {"cmd", "r:7 " + harness::with_checksum("HOME  x"), "r:7 ERR 20 PAYLOAD"},
      {"cmd", "r:8 " + std::string(300, 'A'), "r:8 ERR 21 TOO_BIG"},
      {"cmd", "r:9 HOME\x01*00", "r:9 ERR 20 PAYLOAD"},  // not printable: named (req) anyway
      {"cmd", "r:10" + home, "r:10HOME"},               // not <req> <line>: nobody to tell
      {"cmd", "bad/req " + home, ""},
  };
  for (const auto& c : cases) {
    const std::string a = ack_for(c.leaf, c.payload);
    const bool ok = c.want.empty() || c.want == "r:10HOME" ? a.empty() : a.rfind(c.want, 0) == 0;
    if (!ok) fprintf(stderr, "refusal case %s: got %s\n", c.payload.substr(0, 30).c_str(), a.c_str());
    CHECK(ok);
    if (!a.empty()) CHECK(harness::valid_reply(a.substr(a.find(' ') + 1) + "\n"));
  }
  CHECK(controller.state() == fb::State::kStopped);  // nothing refused reached the core
}

static void test_targets_and_reconnect() {
  harness::power_on_connected();
  CHECK(ack_for("cmd", "c:1 " + harness::with_checksum("IDLE 0 2")).rfind("c:1 OK IDLE", 0) == 0);
  CHECK(ack_for("cmd", "c:2 " + harness::with_checksum("HOME")).rfind("c:2 OK HOME", 0) == 0);
  for (int k = 0; k < 2000 && controller.state() == fb::State::kHoming; ++k)
    harness::run_for_us(10000, 10000);
  CHECK(controller.state() == fb::State::kIdle);
  published().clear();
  auto target = [](uint64_t t_us, int seq, double deg) {
    char b[48];
    snprintf(b, sizeof b, "T %d %.1f", seq, deg);
    fake_mqtt::deliver(kRoot + "target", std::to_string(t_us) + " " + harness::with_checksum(b));
    harness::run_for_us(10000, 10000);
  };
  target(1000, 1, 20.0);
  target(1000, 2, 30.0);  // the same send time again: a replay, dropped
  target(900, 3, 40.0);   // older: dropped
  target(2000, 2, 50.0);
  CHECK(controller.frames() == 2 && controller.gaps() == 0);
  for (const auto& m : published()) CHECK(m.topic != kRoot + "ack");  // targets: no ack
  CHECK(controller.state() == fb::State::kRun);

  const int before = fake_mqtt::connects();
  fake_mqtt::drop_connection();
  harness::run_for_us(1000000, 10000);  // moving: no (blocking) connection attempt
  CHECK(fake_mqtt::connects() == before);
  for (int k = 0; k < 3000 && fake_mqtt::connects() == before; ++k)
    harness::run_for_us(10000, 10000);  // idles after 2 s, stands still, then reconnects
  CHECK(fake_mqtt::connects() == before + 1);
  CHECK(controller.state() == fb::State::kIdle && controller.follower().v == 0.0f);
  published().clear();
  target(1500, 3, 10.0);  // a new connection: the clock is judged afresh
  CHECK(controller.frames() == 3);
}

// An update over WiFi: the ack of OR and a retained "restarting" status go out, then the restart.
static void test_update_over_wifi() {
  harness::power_on_connected();
  const auto img = host_board::make_image("2.0.0", "flyingbelt", std::vector<uint8_t>(200, 7));
  fb::Sha256 h;
  h.update(img.data(), img.size());
  uint8_t d[fb::kSha256Bytes];
  h.finish(d);
  char sha[65];
  fb::sha256_hex(d, sha);
  std::vector<std::string> lines = {"OB " + std::to_string(img.size()) + " " + sha + " 2.0.0"};
  for (size_t off = 0; off < img.size(); off += 64) {
    std::string hex;
    char b[3];
    for (size_t i = off; i < off + 64 && i < img.size(); ++i) snprintf(b, 3, "%02x", img[i]), hex += b;
    lines.push_back("OC " + std::to_string(off) + " " + hex);
  }
  lines.push_back("OE");
  int n = 0;
  for (const auto& l : lines) {
    const std::string req = "u:" + std::to_string(++n);
    CHECK(ack_for("ota", req + " " + harness::with_checksum(l)).rfind(req + " OK " + l.substr(0, 2), 0) == 0);
  }
  published().clear();
  fake_mqtt::deliver(kRoot + "ota", "u:or " + harness::with_checksum("OR"));
  bool restarted = false;
  try {
    loop();
  } catch (const host_board::Restart&) {
    restarted = true;
  }
  CHECK(restarted);
  CHECK(published().size() >= 2 && published()[0].payload.rfind("u:or OK OR 1 2.0.0", 0) == 0);
  CHECK(published().back().topic == kRoot + "status" && published().back().retained &&
        published().back().payload.find("\"reason\": \"restarting\"") != std::string::npos);
  CHECK(!fake_mqtt::connected());
  CHECK(host_board::boot() == 1);  // the trial
}

int main() {
  test_connect();
  test_same_replies_as_serial();
  test_refusals();
  test_targets_and_reconnect();
  test_update_over_wifi();
  return harness::finish("wifi");
}
