// The shortest-path limiter (§III): a target angle, which wraps every 360°, becomes an absolute
// step target, the shortest way round, clamped to the stage's range.
//
//        raw = deg·rev/360        s = raw + k·rev,  k = floor((q − raw)/rev + 1/2)
//   ──────●──────────────●──────────────────●────── steps        |s − q| ≤ rev/2
//        raw            s−rev        q      s
//
// q is the previous target, so that a visitor circling the belt is followed however far the
// shaped stage lags behind (the shaper delays the reference by ~2.3 s: half a turn at 77°/s).
// But a target that would then be more than one turn from the stage's whole-step position p is
// taken the shortest way from p instead: random ±180° targets cannot wind the count up by more
// than a turn. Then the range clamp: out of [min, max] → the other way round if that fits, else
// the nearest end. The default range is unlimited (±1e12 steps): the controller then re-bases
// whole turns away (controller.h), so every step value stays within ±2 revolutions.
#pragma once
#include "units.h"

namespace fb {

struct Limiter {
  static constexpr double kUnlimited = 1e12;  // [steps]
  double min_steps = -kUnlimited, max_steps = kUnlimited;
  bool unlimited() const { return min_steps <= -kUnlimited && max_steps >= kUnlimited; }
  // the step target for target_deg: the shortest way from previous_steps (the last target),
  // unless that is more than a turn from position_steps (the stage), then from the stage
  double apply(double target_deg, double previous_steps, double position_steps,
               const Units& u) const;
};

}  // namespace fb
