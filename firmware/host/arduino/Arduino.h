// Host stand-in for the Arduino API of the ESP32 Arduino core 3.x, only what the flyingbelt
// sketch uses, declared as esp32-hal-gpio.h, esp32-hal-misc.c, Print.h, Stream.h and
// HardwareSerial.h declare it. Behind it, firmware/host/arduino/*.cpp simulate the board
// (clock, pins, UART) for the virtual board and the sketch tests (see host_board.h).
#pragma once
#include <math.h>
#include <stddef.h>
#include <stdint.h>
#include <string.h>

typedef bool boolean;
typedef uint8_t byte;

// esp32-hal-gpio.h
#define LOW 0x0
#define HIGH 0x1
#define INPUT 0x01
#define OUTPUT 0x03
#define PULLUP 0x04
#define INPUT_PULLUP 0x05
#define PULLDOWN 0x08
#define INPUT_PULLDOWN 0x09
void pinMode(uint8_t pin, uint8_t mode);
void digitalWrite(uint8_t pin, uint8_t val);
int digitalRead(uint8_t pin);

// esp32-hal.h / esp32-hal-misc.c (32-bit on the ESP32: micros() wraps every 71.6 minutes)
unsigned long micros();
unsigned long millis();
void delay(uint32_t ms);

// esp32-hal-uart.h
#define SERIAL_8N1 0x800001c

// Print.h / Stream.h (the part the sketch uses)
class Print {
 public:
  virtual ~Print() = default;
  virtual size_t write(uint8_t) = 0;
  virtual size_t write(const uint8_t* buffer, size_t size);
  size_t write(const char* str) { return str == NULL ? 0 : write((const uint8_t*)str, strlen(str)); }
  size_t print(const char[]);
  size_t print(char);
  size_t println(const char[]);
  size_t println(void);
};

class Stream : public Print {
 public:
  virtual int available() = 0;
  virtual int read() = 0;
  virtual int peek() = 0;
};

// HardwareSerial.h: a UART with a receive ring and a transmit ring (FIFO + setTxBufferSize)
class HardwareSerial : public Stream {
 public:
  HardwareSerial(int uart_nr);
  ~HardwareSerial();
  void begin(unsigned long baud, uint32_t config = SERIAL_8N1, int8_t rxPin = -1,
             int8_t txPin = -1, bool invert = false, unsigned long timeout_ms = 20000UL,
             uint8_t rxfifo_full_thrhd = 120);
  void end(bool fullyTerminate = true);
  int available(void) override;
  int availableForWrite(void);
  int peek(void) override;
  int read(void) override;
  size_t read(uint8_t* buffer, size_t size);
  void flush(void);
  size_t write(uint8_t) override;
  size_t write(const uint8_t* buffer, size_t size) override;
  inline size_t write(const char* buffer, size_t size) { return write((uint8_t*)buffer, size); }
  inline size_t write(const char* s) { return write((uint8_t*)s, strlen(s)); }
  size_t setRxBufferSize(size_t new_size);
  size_t setTxBufferSize(size_t new_size);
  operator bool() const;

 protected:
  int _uart_nr;
};

extern HardwareSerial Serial;
