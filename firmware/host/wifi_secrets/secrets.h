// The host build's secrets.h for the WiFi transport (FB_WIFI=1): a fake network, fake names.
#pragma once
#define FB_WIFI_SSID "test-net"
#define FB_WIFI_PASSWORD "test-pass"
#define FB_MQTT_HOST "127.0.0.1"
#define FB_MQTT_PORT 1883
#define FB_MQTT_USER "belt-3"
#define FB_MQTT_PASSWORD "test"
#define FB_MQTT_ROOT "flyingbelt"
#define FB_BELT_ID "3"
