// Following the shaped reference: one speed per tick.
//
//   tracking  v = (r_k − x_k)/dt        reach this tick's shaped sample r_k by the next tick
//   fallback  v ← v + clamp(v* − v, ±a·dt),  v* = sign(e)·min(v_max, v_b(|e|)),  e = r_k − x_k
//   braking   v_b(d): the largest speed that stops within d losing a·dt per tick
//             v_b²/(2a) + v_b·dt/2 = d
//
// Tracking makes the stage the shaped reference delayed one tick and linearly interpolated — a
// linear operation that keeps the shaper's zeros (AccelStepper's moveTo instead lags a moving
// target by about v²/(2a), a distortion that re-excites the belt). A tick tracks only if
// |v| ≤ v_max, |v − v_prev| ≤ a·dt and the stage could still stop on `rest` (where the motion
// ends); otherwise it falls back to the trapezoid step and counts in `limited`.
// The follower holds only a speed: it does not care where zero is (re-basing is invisible to it).
#pragma once
#include <stdint.h>

namespace fb {

struct Follower {
  float v = 0.0f;         // this tick's speed [steps/s]
  uint32_t limited = 0;   // ticks that fell back to the trapezoid (saturates)
  float next(double target, double position, double rest, float dt, float v_max, float accel);
  float brake(float dt, float accel);  // one tick of braking towards standstill
  static double braking_speed(double distance, float dt, float accel);
};

}  // namespace fb
