// Host stand-in for AccelStepper 1.64 (Mike McCauley), the part the sketch uses, declared as
// src/AccelStepper.h declares it. On the host the motor is a simulated stage (host_board.h):
// it moves at the speed set by setSpeed whenever runSpeed() is called, as a real motor does
// when runSpeed() is called often enough, with fb::SimStepper's physics.
#pragma once
#include <stdlib.h>

#include "Arduino.h"

namespace fb { class SimStepper; }
class AccelStepper;
namespace host_board { fb::SimStepper& stage(AccelStepper& motor); }

class AccelStepper {
 public:
  typedef enum {
    FUNCTION = 0,
    DRIVER = 1,
    FULL2WIRE = 2,
    FULL3WIRE = 3,
    FULL4WIRE = 4,
    HALF3WIRE = 6,
    HALF4WIRE = 8
  } MotorInterfaceType;

  AccelStepper(uint8_t interface = AccelStepper::FULL4WIRE, uint8_t pin1 = 2, uint8_t pin2 = 3,
               uint8_t pin3 = 4, uint8_t pin4 = 5, bool enable = true);
  ~AccelStepper();
  void setMaxSpeed(float speed);
  float maxSpeed();
  void setSpeed(float speed);
  float speed();
  boolean runSpeed();
  long currentPosition();
  void setCurrentPosition(long position);

 private:
  void* _host;  // the simulated stage (host only)
  friend fb::SimStepper& host_board::stage(AccelStepper& motor);
};
