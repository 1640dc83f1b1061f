// Host stand-in for the Arduino API's Client.h (a network connection as a Stream), as the
// ESP32 Arduino core 3.x declares it, without the IPAddress overload (the sketch connects by
// host name). Only for compiling the WiFi transport on the host (FB_WIFI=1).
#pragma once
#include "Arduino.h"

class Client : public Stream {
 public:
  virtual int connect(const char* host, uint16_t port) = 0;
  virtual size_t write(uint8_t) = 0;
  virtual size_t write(const uint8_t* buf, size_t size) = 0;
  virtual int available() = 0;
  virtual int read() = 0;
  virtual int read(uint8_t* buf, size_t size) = 0;
  virtual int peek() = 0;
  virtual void flush() = 0;
  virtual void stop() = 0;
  virtual uint8_t connected() = 0;
  virtual operator bool() = 0;
};
