// Following the shaped reference (see follower.h).
#include "follower.h"

#include <math.h>

namespace fb {

double Follower::braking_speed(double distance, float dt, float accel) {
  // v²/2a + v·dt/2 = d  →  v = −h + √(h² + 2a·d),  h = a·dt/2
  const double h = 0.5 * double(accel) * dt;
  return -h + sqrt(h * h + 2.0 * double(accel) * fabs(distance));
}

float Follower::next(double target, double position, double rest, float dt, float v_max,
                     float accel, double smooth) {
  if (!(dt > 0.0f)) return v;  // no time passed: keep the speed
  const double e = target - position;
  const double v_track = e / dt;                 // v = e/dt reaches the target by the next tick
  const double dv_max = double(accel) * dt;      // |Δv| ≤ a·dt per tick
  const bool can_stop = fabs(v_track) <= braking_speed(rest - target, dt, accel) + dv_max;
  const bool within_speed = fabs(v_track) <= v_max;
  const bool within_accel = fabs(v_track - v) <= dv_max * (1 + 1e-6);
  const double step = smooth - last_smooth;      // σ_k [steps per tick]; NaN if unknown
  const double da = dv_max * dt * (1 + 1e-6);    // a·dt² [steps per tick²]
  const bool quantised =  // on the last target, the smooth reference keeps the limits (rest
                          // is rounded: the smooth one ends within ½ step of it)
      isfinite(step) && isfinite(last_step) && position == last_target && within_speed &&
      fabs(e - (position - last_position)) <= da + 2.0 && fabs(step) <= double(v_max) * dt &&
      fabs(step - last_step) <= da &&
      fabs(step) / dt <= braking_speed(fabs(rest - smooth) + 0.5, dt, accel) + dv_max;
  const bool track = (within_speed && within_accel && can_stop) || quantised;
  last_smooth = smooth;
  last_step = step;
  last_target = track ? target : NAN;  // where a tracking tick takes the stage
  last_position = position;
  if (track) {
    v = float(v_track);
    return v;
  }
  if (limited != UINT32_MAX) ++limited;
  double want = braking_speed(e, dt, accel);     // v* = sign(e)·min(v_max, v_b(|e|))
  want = want < v_max ? want : v_max;
  want = e >= 0 ? want : -want;
  const double dv = want - v;                    // v ← v + clamp(v* − v, ±a·dt)
  v = float(v + (dv > dv_max ? dv_max : (dv < -dv_max ? -dv_max : dv)));
  return v;
}

float Follower::brake(float dt, float accel) {
  last_smooth = last_step = last_target = last_position = NAN;  // not following
  const float dv = accel * dt;  // v ← v − sign(v)·min(|v|, a·dt)
  v = fabsf(v) <= dv ? 0.0f : (v > 0 ? v - dv : v + dv);
  return v;
}

}  // namespace fb
