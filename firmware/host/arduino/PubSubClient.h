// Host stand-in for PubSubClient 2.8 (knolleary/pubsubclient, src/PubSubClient.h): the calls
// the WiFi transport makes, to their signatures (the ESP32 variant: a std::function callback).
// Behind it (wifi_host.cpp) a fake broker connection a test drives (fake_mqtt.h): it records
// what is published and subscribed and delivers messages to the callback.
#pragma once
#include <functional>

#include "Client.h"

#define MQTT_CALLBACK_SIGNATURE std::function<void(char*, uint8_t*, unsigned int)> callback

class PubSubClient : public Print {
 public:
  PubSubClient();
  PubSubClient(Client& client);
  PubSubClient& setServer(const char* domain, uint16_t port);
  PubSubClient& setCallback(MQTT_CALLBACK_SIGNATURE);
  PubSubClient& setKeepAlive(uint16_t keepAlive);
  PubSubClient& setSocketTimeout(uint16_t timeout);
  boolean setBufferSize(uint16_t size);
  boolean connect(const char* id, const char* user, const char* pass, const char* willTopic,
                  uint8_t willQos, boolean willRetain, const char* willMessage);
  void disconnect();
  boolean publish(const char* topic, const char* payload);
  boolean publish(const char* topic, const char* payload, boolean retained);
  boolean subscribe(const char* topic, uint8_t qos);
  boolean loop();
  boolean connected();
  int state();
  size_t write(uint8_t) override;
};
