// The FIR input shaper (see fir.h).
#include "fir.h"

namespace fb {

float Fir::step(float x) {
  head_ = (head_ + 1) % n_;  // newest sample at head_
  ring_[head_] = x;
  float acc = 0.0f;          // y_k = Σ_{i=0}^{n−1} h_i · x_{k−i}, summed from i = 0 up
  size_t j = head_;
  for (size_t i = 0; i < n_; ++i) {
    const float p = taps_[i] * ring_[j];
    acc = acc + p;
    j = j > 0 ? j - 1 : n_ - 1;
  }
  return acc;
}

void Fir::reset(float value) {
  for (size_t i = 0; i < n_; ++i) ring_[i] = value;  // x_{k−i} = value for all i
  head_ = 0;
}

void Fir::set_taps(const float* taps, size_t n, float value) {
  n_ = n == 0 ? 1 : (n > kMaxTaps ? kMaxTaps : n);
  for (size_t i = 0; i < n_; ++i) taps_[i] = taps[i];
  reset(value);
}

void Fir::shift(float d) {
  for (size_t i = 0; i < n_; ++i) ring_[i] = ring_[i] - d;  // x ← x − d, float32
}

}  // namespace fb
