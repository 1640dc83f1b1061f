// Copy to secrets.h (next to flyingbelt.ino; git ignores it) and fill in, for a build with the
// WiFi + MQTT transport (-DFB_WIFI=1). The MQTT user and password are the belt's, from the
// installation's secrets file (`flyingbelt fleet broker` writes it): user "belt-<id>".
#pragma once
#define FB_WIFI_SSID "venue-network"
#define FB_WIFI_PASSWORD "wifi-password"
#define FB_MQTT_HOST "192.168.1.10"  // the broker's host
#define FB_MQTT_PORT 1883            // 8883 with TLS (define FB_MQTT_CA_PEM)
#define FB_MQTT_USER "belt-3"
#define FB_MQTT_PASSWORD "from-the-installation-secrets-file"
#define FB_MQTT_ROOT "flyingbelt"    // the installation's [broker] root
#define FB_BELT_ID "3"
// TLS: the installation's CA certificate (ca.crt), PEM, as one string:
// #define FB_MQTT_CA_PEM "-----BEGIN CERTIFICATE-----\n...\n-----END CERTIFICATE-----\n"
