// The shortest-path limiter (see limiter.h).
#include "limiter.h"

#include <math.h>

namespace fb {

static double nearest(double raw, double to, double rev) {
  return raw + floor((to - raw) / rev + 0.5) * rev;  // |s − to| ≤ rev/2: the shortest way round
}

double Limiter::apply(double target_deg, double previous_steps, double position_steps,
                      const Units& u) const {
  const double rev = u.steps_per_rev();
  const double raw = u.deg_to_steps(target_deg);
  double s = nearest(raw, previous_steps, rev);
  if (fabs(s - position_steps) > rev) s = nearest(raw, position_steps, rev);
  if (s > max_steps) s -= rev * ceil((s - max_steps) / rev);  // the other way round fits
  if (s < min_steps) s += rev * ceil((min_steps - s) / rev);
  if (s > max_steps) s = max_steps;                           // range narrower than a turn
  if (s < min_steps) s = min_steps;
  return s;
}

}  // namespace fb
