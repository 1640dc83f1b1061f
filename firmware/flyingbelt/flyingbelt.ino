// flyingbelt ESP32 sketch: the board layer around the portable core (../core).
// The only file that includes Arduino headers. Libraries: AccelStepper 1.64 (Mike McCauley),
// Preferences (ESP32 Arduino core). See the README section "Firmware" to build and flash.
#include <AccelStepper.h>
#include <Arduino.h>
#include <Preferences.h>

#include "src/fb_core.h"

// ---- pins (EasyDriver / A3967) ------------------------------------------------------------
constexpr int kPinStep = 26;
constexpr int kPinDir = 25;
constexpr int kPinEnable = 27;
constexpr int kPinHall = 33;  // active low, internal pull-up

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

class NvsFlash : public fb::Flash {
 public:
  size_t read(uint8_t* buf, size_t cap) override {
    return prefs.getBytes("shaper", buf, cap);
  }
  bool write(const uint8_t* buf, size_t n) override {
    return prefs.putBytes("shaper", buf, n) == n;  // NVS commits the entry whole
  }
};

BoardStepper stepper;
NvsFlash flash;
fb::Controller controller(&stepper, &flash);
char line[fb::kMaxLine + 1];
size_t len = 0;
bool overflow = false;
char reply[512];
uint32_t last_tick_us = 0;

void setup() {
  pinMode(kPinHall, INPUT_PULLUP);
  pinMode(kPinEnable, OUTPUT);
  digitalWrite(kPinEnable, LOW);
  motor.setMaxSpeed(100000.0f);  // setSpeed clamps to this; the core's limits are lower
  Serial.begin(115200);
  prefs.begin("flyingbelt", false);
  controller.boot();
  last_tick_us = micros();
}

void loop() {
  while (Serial.available() > 0) {
    const char c = char(Serial.read());
    if (c == '\n') {
      if (overflow) {
        Serial.println("ERR 2 TOO_LONG - line longer than the limit");
      } else {
        controller.handle_line(line, len, reply, sizeof reply);
        Serial.println(reply);
      }
      len = 0;
      overflow = false;
    } else if (len < fb::kMaxLine) {
      line[len++] = c;
    } else {
      overflow = true;
    }
  }
  const uint32_t now = micros();
  if (now - last_tick_us >= 10000u) {  // the 100 Hz update, time passed in
    controller.tick(float(now - last_tick_us) * 1e-6f);
    last_tick_us = now;
  }
  motor.runSpeed();
}
