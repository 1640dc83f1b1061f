// flyingbelt ESP32 sketch: the board layer around the portable core (src/ is ../core).
// This file and its headers (esp_ota_slots.h: the OTA slots through ESP-IDF; wifi_transport.h
// with mqtt_bridge.h: the optional WiFi + MQTT transport, -DFB_WIFI=1) are the only ones that
// include Arduino and ESP-IDF headers. Libraries: AccelStepper 1.64 (Mike McCauley),
// Preferences (ESP32 Arduino core 3.x), PubSubClient 2.8 (knolleary, FB_WIFI only). See the
// README section "Firmware" to build and flash. The same file runs on the host as the virtual
// board (firmware/host: stand-ins for these libraries), so the code that ships is the code
// that is tested.
#include <AccelStepper.h>
#include <Arduino.h>
#include <Preferences.h>

#include "esp_ota_slots.h"  // over-the-air update: ESP-IDF's esp_ota_* (two slots, roll-back)
#include "src/fb_core.h"

// ---- pins (EasyDriver / A3967) ------------------------------------------------------------
constexpr int kPinStep = 26;
constexpr int kPinDir = 25;
constexpr int kPinEnable = 27;
constexpr int kPinHall = 33;  // active low, internal pull-up

constexpr uint32_t kTickUs = 10000;    // the 100 Hz update [µs]
constexpr size_t kTxRing = 1024;       // UART transmit ring [bytes]: replies queue, never wait
constexpr int kBytesPerLoop = 64;      // received bytes handled per loop() (the rest next time)
constexpr const char* kShaperKey = "shaper";

AccelStepper motor(AccelStepper::DRIVER, kPinStep, kPinDir);
Preferences prefs;

// The core sets one speed per 100 Hz tick (its follower keeps the speed and acceleration
// limits); AccelStepper only generates the steps: setSpeed + runSpeed, never its own ramp.
class BoardStepper : public fb::Stepper {
 public:
  int32_t position() const override { return int32_t(motor.currentPosition()); }
  void set_position(int32_t steps) override { motor.setCurrentPosition(steps); }
  void run_speed(float steps_s) override { motor.setSpeed(steps_s); }
  void run_for(float) override {}  // motor.runSpeed() is called continuously from loop()
  bool hall() const override { return digitalRead(kPinHall) == LOW; }
};

// NVS keeps the blob whole (its entries carry their own CRC). read() returns 0 only when
// nothing is stored: an entry that exists but cannot be read whole (empty, larger than the
// core's buffer) is handed on as one byte, which the core refuses and reports as corrupt.
class NvsFlash : public fb::Flash {
 public:
  size_t read(uint8_t* buf, size_t cap) override {
    if (!prefs.isKey(kShaperKey)) return 0;
    const size_t n = prefs.getBytesLength(kShaperKey);
    if (n > 0 && n <= cap && prefs.getBytes(kShaperKey, buf, cap) == n) return n;
    buf[0] = 0;
    return 1;
  }
  bool write(const uint8_t* buf, size_t n) override {
    return prefs.putBytes(kShaperKey, buf, n) == n;
  }
};

BoardStepper stepper;
NvsFlash flash;
fb::Controller controller(&stepper, &flash);
EspOtaSlots ota_slots;
char reply[512];           // the latest reply (the virtual board reads it in lockstep)
uint32_t replies = 0;      // replies made, sent or dropped
uint32_t last_tick_us = 0;

// A reply goes out whole or not at all: when the host does not read, the transmit ring fills
// up and the reply is dropped and counted (STATUS dropped=), never waited for.
static void send_reply(const char* s, size_t n) {
  ++replies;
  if (size_t(Serial.availableForWrite()) >= n) {
    Serial.write(reinterpret_cast<const uint8_t*>(s), n);
  } else {
    controller.note_dropped(n);
  }
}

// OR was answered: its reply goes out, then the restart into the new slot (on trial).
static void before_restart();  // the WiFi transport's goodbye (below), if it is built in

static void restart_if_asked() {
  if (!controller.restart_requested()) return;
  before_restart();
  Serial.flush();
  esp_restart();
}

#if defined(FB_WIFI) && FB_WIFI
#include "wifi_transport.h"  // the optional WiFi + MQTT transport (after what it uses)
static void before_restart() { fb_wifi::before_restart(); }
#else
static void before_restart() {}
#endif

void setup() {
  pinMode(kPinHall, INPUT_PULLUP);
  pinMode(kPinEnable, OUTPUT);
  digitalWrite(kPinEnable, LOW);  // driver on
  motor.setMaxSpeed(100000.0f);   // setSpeed clamps to this; the core's limits are lower
  Serial.setTxBufferSize(kTxRing);  // before begin(), as the ESP32 core requires
  Serial.begin(115200);
  prefs.begin("flyingbelt", false);
  controller.attach_ota(&ota_slots);
  controller.boot();
#if defined(FB_WIFI) && FB_WIFI
  fb_wifi::setup();
#endif
  last_tick_us = micros();
}

// A thin byte pump: bytes in → core → replies out; the tick runs on time whatever the link does.
void loop() {
  motor.runSpeed();
  for (int k = 0; k < kBytesPerLoop && Serial.available() > 0; ++k) {
    const size_t n = controller.feed(char(Serial.read()), reply, sizeof reply);
    if (n > 0) send_reply(reply, n);
    restart_if_asked();
  }
#if defined(FB_WIFI) && FB_WIFI
  fb_wifi::loop();
  restart_if_asked();
#endif
  const uint32_t now = micros();
  if (now - last_tick_us >= kTickUs) {  // the 100 Hz update, time passed in
    controller.tick(float(now - last_tick_us) * 1e-6f);
    last_tick_us = now;
  }
  motor.runSpeed();
}
