// The fake network behind the WiFi.h and PubSubClient.h stand-ins (tests only): the WiFi
// station's state, the broker connection, what the sketch published and subscribed, and
// messages delivered to its callback (as PubSubClient::loop() would).
#pragma once
#include <stdint.h>

#include <string>
#include <vector>

namespace fake_mqtt {

struct Message {
  std::string topic, payload;
  bool retained;
};

void set_wifi(bool connected);
void set_broker(bool accepts);          // does the next connect() succeed?
void drop_connection();                  // the broker connection dies
bool connected();
void deliver(const std::string& topic, const std::string& payload);  // at the next loop()
std::vector<Message>& published();
std::vector<std::pair<std::string, int>>& subscriptions();
struct Will {
  std::string id, user, topic, message;
  int qos = -1;
  bool retain = false;
};
const Will& last_connect();
int connects();

}  // namespace fake_mqtt
