// Following the shaped reference: one speed per tick.
//
//   tracking  v = (r_k − x_k)/dt        reach this tick's shaped sample r_k by the next tick
//   fallback  v ← v + clamp(v* − v, ±a·dt),  v* = sign(e)·min(v_max, v_b(|e|)),  e = r_k − x_k
//   braking   v_b(d): the largest speed that stops within d losing a·dt per tick
//             v_b²/(2a) + v_b·dt/2 = d
//
// Tracking makes the stage the shaped reference delayed one tick and linearly interpolated — a
// linear operation that keeps the shaper's zeros (AccelStepper's moveTo instead lags a moving
// target by about v²/(2a), a distortion that re-excites the belt). A tick tracks if
//   exact      |v| ≤ v_max, |v − v_prev| ≤ a·dt and the stage could still stop on `rest` (where
//              the motion ends), or
//   quantised  the last tick tracked (the stage is on its target), |v| ≤ v_max, the stage's
//              whole-step rate changes by at most a·dt² + 2 steps per tick, and the smooth
//              (unrounded) reference s keeps the limits itself: with σ_k = s_k − s_{k−1}
//              [steps per tick], |σ_k| ≤ v_max·dt, |σ_k − σ_{k−1}| ≤ a·dt² and
//              |σ_k|/dt ≤ v_b(|rest − s_k| + ½) + a·dt (rest is s's end rounded);
// otherwise it falls back to the trapezoid step and counts in `limited`.
// Why: the target r_k is s_k rounded to whole steps, so its second difference reaches a·dt² + 2
// steps even where s keeps a exactly (2 steps/tick² at 720°/s², 10 000 steps/rev, 10 ms): the
// exact rule alone falls back there, and then lags. The quantised rule takes the rounding as
// quantisation, as step generators do: while the stage tracks, its rate changes by at most
// a·dt plus two steps per tick (|r_k − s_k| ≤ ½ step) and it stays within half a step of s.
// `smooth` = s_k; NAN (the default: homing, tests) is unknown, and then only the exact rule.
// shift(d) moves the remembered positions by −d where the controller re-bases whole turns.
#pragma once
#include <math.h>
#include <stdint.h>

namespace fb {

struct Follower {
  float v = 0.0f;         // this tick's speed [steps/s]
  uint32_t limited = 0;   // ticks that fell back to the trapezoid (saturates)
  // s_{k−1}, σ_{k−1}, the last target if that tick tracked, the last position [steps]; NAN: none
  double last_smooth = NAN, last_step = NAN, last_target = NAN, last_position = NAN;
  float next(double target, double position, double rest, float dt, float v_max, float accel,
             double smooth = NAN);
  float brake(float dt, float accel);  // one tick of braking towards standstill
  void shift(double d) { last_smooth -= d; last_target -= d; last_position -= d; }
  static double braking_speed(double distance, float dt, float accel);
};

}  // namespace fb
