// Optional WiFi + MQTT transport (build with -DFB_WIFI=1; off by default): the board joins the
// venue's WiFi and the fleet's broker itself, with no agent, and carries the same lines and
// topics as an agent does (firmware/MQTT.md): cmd and ota in → Controller → ack out, target in,
// the retained status every second and after each command, the last will when it is lost. The
// serial link keeps working alongside. Credentials: secrets.h (copy secrets.example.h).
// Library: PubSubClient 2.8 (knolleary), which publishes at QoS 0: an ack is lost only with
// the connection, and the requester's timeout tells it to ask again.
//
// The stage first: connecting blocks (the TCP connect, up to its timeout), so the board only
// tries while the stage stands still (STOPPED or IDLE, the shaper settled — without targets it
// idles by itself after its silence delay), at most every kRetryMs; loop() otherwise never waits.
#pragma once
#include <PubSubClient.h>
#include <WiFi.h>

#include <initializer_list>
#if defined(FB_MQTT_CA_PEM)
#include <WiFiClientSecure.h>
#endif

#include "mqtt_bridge.h"
#include "secrets.h"

namespace fb_wifi {

constexpr uint32_t kRetryMs = 5000;   // between connection attempts
constexpr uint32_t kStatusMs = 1000;  // the retained status, at least this often
constexpr uint16_t kBufferBytes = 1200;  // a 256-byte payload, its topic, the status JSON

#if defined(FB_MQTT_CA_PEM)
WiFiClientSecure net;  // TLS, the production broker (mqtts, port 8883)
#else
WiFiClient net;
#endif
PubSubClient mqtt(net);

class Out : public MqttBridge::Publisher {
 public:
  bool publish(const char* topic, const char* payload, bool retained) override {
    return mqtt.publish(topic, payload, retained);
  }
};
Out out;
MqttBridge bridge(&controller, &out, FB_MQTT_ROOT, FB_BELT_ID);
uint32_t last_try_ms = 0, last_status_ms = 0;
bool status_due = false;

void publish_status() {
  char t[96], doc[600];
  bridge.topic("status", t, sizeof t);
  bridge.status_json(doc, sizeof doc, stepper.position());
  mqtt.publish(t, doc, true);
  last_status_ms = millis();
  status_due = false;
}

void on_message(char* topic, uint8_t* payload, unsigned int length) {
  bridge.on_message(topic, payload, length);
  status_due = strstr(topic, "/target") == nullptr;  // after each command
}

bool connect() {
  char will_topic[96], will[160], t[96];
  bridge.topic("status", will_topic, sizeof will_topic);
  bridge.will(will, sizeof will);
  char id[48];
  snprintf(id, sizeof id, "board-%s", FB_BELT_ID);
  if (!mqtt.connect(id, FB_MQTT_USER, FB_MQTT_PASSWORD, will_topic, 1, true, will)) return false;
  bridge.new_connection();
  for (const char* leaf : {"target", "cmd", "ota"}) {
    bridge.topic(leaf, t, sizeof t);
    mqtt.subscribe(t, strcmp(leaf, "target") == 0 ? 0 : 1);
  }
  publish_status();
  return true;
}

// OR was answered: the ack and a retained "restarting" status go out before the restart (a
// clean disconnect: the broker keeps the status instead of the last will).
void before_restart() {
  if (!mqtt.connected()) return;
  char t[96], doc[160];
  bridge.topic("status", t, sizeof t);
  snprintf(doc, sizeof doc, "{\"online\": false, \"belt\": \"%s\", \"reason\": \"restarting\"}",
           FB_BELT_ID);
  mqtt.publish(t, doc, true);
  mqtt.disconnect();
  net.flush();
  delay(100);  // lwIP sends what is queued
}

void setup() {
  WiFi.mode(WIFI_STA);
  WiFi.begin(FB_WIFI_SSID, FB_WIFI_PASSWORD);  // joins in the background
#if defined(FB_MQTT_CA_PEM)
  net.setCACert(FB_MQTT_CA_PEM);
#endif
  mqtt.setServer(FB_MQTT_HOST, FB_MQTT_PORT);
  mqtt.setCallback(on_message);
  mqtt.setBufferSize(kBufferBytes);
  mqtt.setKeepAlive(2);       // the broker publishes the last will within ~3 s
  mqtt.setSocketTimeout(1);
  last_try_ms = millis() - kRetryMs;
}

void loop() {
  const uint32_t now = millis();
  if (!mqtt.connected()) {
    if (WiFi.status() != WL_CONNECTED || !controller.at_rest() || now - last_try_ms < kRetryMs) return;
    last_try_ms = now;
    if (!connect()) return;
  }
  mqtt.loop();  // reads what arrived: on_message for each
  if (status_due || millis() - last_status_ms >= kStatusMs) publish_status();
}

}  // namespace fb_wifi
