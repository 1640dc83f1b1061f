// The FIR input shaper: float32 taps and a float32 ring buffer of past inputs.
//
//   x_k ──►[ring: x_k, x_{k−1}, …, x_{k−n+1}]──► y_k = Σ_{i=0}^{n−1} h_i · x_{k−i}
//
// Products and sums in float32, newest sample times h[0] first, in that order and without
// fused multiply-add (build with -ffp-contract=off): bit-identical to flyingbelt's
// ShaperStream.step() (ctest checks the shared vectors in data/vectors/).
#pragma once
#include <stddef.h>

#include "constants.h"

namespace fb {

class Fir {
 public:
  float step(float x);
  void reset(float value);  // fill the history with value: a shaper at rest does not move
  void set_taps(const float* taps, size_t n, float value);
  // x_{k−i} ← x_{k−i} − d for every sample in the history (float32): re-basing whole turns
  // away; as Σh = 1, the next output moves by −d too (to float32 rounding)
  void shift(float d);
  size_t size() const { return n_; }
  const float* taps() const { return taps_; }

 private:
  float taps_[kMaxTaps] = {1.0f};
  float ring_[kMaxTaps] = {0.0f};
  size_t n_ = 1, head_ = 0;
};

}  // namespace fb
