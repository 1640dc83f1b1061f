// The WiFi.h and PubSubClient.h stand-ins over a fake network (fake_mqtt.h).
#include <deque>

#include "PubSubClient.h"
#include "WiFi.h"
#include "fake_mqtt.h"

namespace {

struct Net {
  bool wifi = false, accepts = true, connected = false;
  int connects = 0;
  fake_mqtt::Will will;
  std::vector<fake_mqtt::Message> published;
  std::vector<std::pair<std::string, int>> subscriptions;
  std::deque<std::pair<std::string, std::string>> inbox;
  std::function<void(char*, uint8_t*, unsigned int)> callback;
};
Net g;

}  // namespace

namespace fake_mqtt {
void set_wifi(bool connected) { g.wifi = connected; }
void set_broker(bool accepts) { g.accepts = accepts; }
void drop_connection() { g.connected = false; }
bool connected() { return g.connected; }
void deliver(const std::string& topic, const std::string& payload) {
  g.inbox.emplace_back(topic, payload);
}
std::vector<Message>& published() { return g.published; }
std::vector<std::pair<std::string, int>>& subscriptions() { return g.subscriptions; }
const Will& last_connect() { return g.will; }
int connects() { return g.connects; }
}  // namespace fake_mqtt

WiFiClass WiFi;
bool WiFiClass::mode(wifi_mode_t) { return true; }
wl_status_t WiFiClass::begin(const char*, const char*, int32_t, const uint8_t*, bool) {
  return status();
}
wl_status_t WiFiClass::status() { return g.wifi ? WL_CONNECTED : WL_DISCONNECTED; }

int WiFiClient::connect(const char*, uint16_t) { return 0; }
size_t WiFiClient::write(uint8_t) { return 0; }
size_t WiFiClient::write(const uint8_t*, size_t) { return 0; }
int WiFiClient::available() { return 0; }
int WiFiClient::read() { return -1; }
int WiFiClient::read(uint8_t*, size_t) { return -1; }
int WiFiClient::peek() { return -1; }
void WiFiClient::flush() {}
void WiFiClient::stop() {}
uint8_t WiFiClient::connected() { return 0; }
WiFiClient::operator bool() { return false; }

PubSubClient::PubSubClient() = default;
PubSubClient::PubSubClient(Client&) {}
PubSubClient& PubSubClient::setServer(const char*, uint16_t) { return *this; }
PubSubClient& PubSubClient::setCallback(MQTT_CALLBACK_SIGNATURE) {
  g.callback = std::move(callback);
  return *this;
}
PubSubClient& PubSubClient::setKeepAlive(uint16_t) { return *this; }
PubSubClient& PubSubClient::setSocketTimeout(uint16_t) { return *this; }
boolean PubSubClient::setBufferSize(uint16_t) { return true; }
boolean PubSubClient::connect(const char* id, const char* user, const char*, const char* willTopic,
                              uint8_t willQos, boolean willRetain, const char* willMessage) {
  ++g.connects;
  g.will = {id, user, willTopic, willMessage, willQos, willRetain};
  g.connected = g.wifi && g.accepts;
  return g.connected;
}
void PubSubClient::disconnect() { g.connected = false; }
boolean PubSubClient::publish(const char* topic, const char* payload) {
  return publish(topic, payload, false);
}
boolean PubSubClient::publish(const char* topic, const char* payload, boolean retained) {
  if (!g.connected) return false;
  g.published.push_back({topic, payload, retained});
  return true;
}
boolean PubSubClient::subscribe(const char* topic, uint8_t qos) {
  if (!g.connected) return false;
  g.subscriptions.emplace_back(topic, qos);
  return true;
}
boolean PubSubClient::loop() {
  while (g.connected && !g.inbox.empty()) {
    auto m = g.inbox.front();
    g.inbox.pop_front();
    std::string topic = m.first;
    if (g.callback)
      g.callback(&topic[0], reinterpret_cast<uint8_t*>(&m.second[0]), unsigned(m.second.size()));
  }
  return g.connected;
}
boolean PubSubClient::connected() { return g.connected; }
int PubSubClient::state() { return g.connected ? 0 : -1; }
size_t PubSubClient::write(uint8_t) { return 0; }
