// The shortest-path limiter (see limiter.h).
#include "limiter.h"

#include <math.h>

namespace fb {

double Limiter::apply(double target_deg, double position_steps, const Units& u) const {
  const double rev = u.steps_per_rev();
  const double raw = u.deg_to_steps(target_deg);
  // s = raw + k·rev, k = floor((p − raw)/rev + 0.5): |s − p| ≤ rev/2, the shortest way round
  const double k = floor((position_steps - raw) / rev + 0.5);
  double s = raw + k * rev;
  if (s > max_steps) s -= rev * ceil((s - max_steps) / rev);  // the other way round fits
  if (s < min_steps) s += rev * ceil((min_steps - s) / rev);
  if (s > max_steps) s = max_steps;                           // range narrower than a turn
  if (s < min_steps) s = min_steps;
  return s;
}

}  // namespace fb
