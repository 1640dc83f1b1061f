// AccelStepper on the host: a simulated stage with fb::SimStepper's physics. The real library
// makes one step per runSpeed() call when the step interval has passed; called often enough,
// that is x <- x + v*dt, which is what the stage does here over the time since the last call.
#include "AccelStepper.h"
#include "host_board.h"

namespace {

struct Stage {
  fb::SimStepper sim;
  float max_speed = 1.0f, speed = 0.0f;
  uint32_t last_us = 0;
};

Stage& of(void* p) { return *static_cast<Stage*>(p); }

}  // namespace

AccelStepper::AccelStepper(uint8_t, uint8_t, uint8_t, uint8_t, uint8_t, bool)
    : _host(new Stage) {
  of(_host).last_us = uint32_t(micros());
}
AccelStepper::~AccelStepper() { delete static_cast<Stage*>(_host); }

void AccelStepper::setMaxSpeed(float speed) { of(_host).max_speed = fabsf(speed); }
float AccelStepper::maxSpeed() { return of(_host).max_speed; }

void AccelStepper::setSpeed(float speed) {
  Stage& s = of(_host);
  const float m = s.max_speed;
  s.speed = speed > m ? m : (speed < -m ? -m : speed);  // constrain(), as the library does
  s.sim.run_speed(s.speed);
}
float AccelStepper::speed() { return of(_host).speed; }

boolean AccelStepper::runSpeed() {
  Stage& s = of(_host);
  const uint32_t now = uint32_t(micros());
  const uint32_t elapsed = now - s.last_us;  // wraps as on the ESP32
  s.last_us = now;
  if (elapsed == 0 || s.speed == 0.0f) return false;
  const long before = s.sim.position();
  s.sim.run_for(float(elapsed) * 1e-6f);
  return s.sim.position() != before;
}

long AccelStepper::currentPosition() { return of(_host).sim.position(); }

void AccelStepper::setCurrentPosition(long position) {
  Stage& s = of(_host);
  s.sim.set_position(int32_t(position));  // and stop, as the library does
  s.speed = 0.0f;
}

namespace host_board {
fb::SimStepper& stage(AccelStepper& motor) {
  return of(motor._host).sim;
}
}  // namespace host_board
