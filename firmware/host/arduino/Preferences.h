// Host stand-in for the ESP32 Arduino core's Preferences (NVS), the part the sketch uses,
// declared as libraries/Preferences/src/Preferences.h (arduino-esp32 3.x) declares it.
// On the host each key is a file written the careful way (host_board.h, durable_file.h).
#pragma once
#include "Arduino.h"

class Preferences {
 protected:
  uint32_t _handle;
  bool _started;
  bool _readOnly;

 public:
  Preferences();
  ~Preferences();

  bool begin(const char* name, bool readOnly = false, const char* partition_label = NULL);
  void end();

  bool clear();
  bool remove(const char* key);
  size_t putBytes(const char* key, const void* value, size_t len);
  bool isKey(const char* key);
  size_t getBytesLength(const char* key);
  size_t getBytes(const char* key, void* buf, size_t maxLen);
};
