// The shortest-path limiter (§III): a target angle, which wraps every 360°, becomes the absolute
// step target nearest to where the stage is, clamped to the stage's range.
//
//        raw = deg·rev/360            k = floor((p − raw)/rev + 1/2)         s = raw + k·rev
//   ──────●──────────────●──────────────────●────── steps        |s − p| ≤ rev/2
//        raw            s−rev        p      s
//
// p is the stepper's whole-step position. Taking the way round from the stage (not from the last
// target) keeps the target within half a turn of the stage, so random ±180° targets do not wind
// the count up. Then the range clamp: out of [min, max] → the other way round if that fits, else
// the nearest end. The default range is unlimited (±1e12 steps): the controller then re-bases
// whole turns away (controller.h), so every step value stays within ±2 revolutions.
#pragma once
#include "units.h"

namespace fb {

struct Limiter {
  static constexpr double kUnlimited = 1e12;  // [steps]
  double min_steps = -kUnlimited, max_steps = kUnlimited;
  bool unlimited() const { return min_steps <= -kUnlimited && max_steps >= kUnlimited; }
  // the step target for target_deg, the shortest way from position_steps (the stage)
  double apply(double target_deg, double position_steps, const Units& u) const;
};

}  // namespace fb
