// Degrees at the edge, steps inside: the stage's gear train as the core counts it.
//
//   motor 200 full steps/rev × 10 microsteps × gear 1:5  =  10 000 steps per stage revolution
#pragma once
#include <stdint.h>

namespace fb {

struct Units {
  int32_t motor_steps = 200;  // full steps per motor revolution
  int32_t microsteps = 10;    // driver micro-stepping
  int32_t gear = 5;           // stage gear ratio 1:gear
  double steps_per_rev() const { return double(motor_steps) * microsteps * gear; }
  int32_t rev_steps() const { return motor_steps * microsteps * gear; }  // the same, whole
  double deg_to_steps(double deg) const { return deg * steps_per_rev() / 360.0; }
  double steps_to_deg(double steps) const { return steps * 360.0 / steps_per_rev(); }
};

}  // namespace fb
