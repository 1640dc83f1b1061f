// The move-aware router (see router.h).
#include "router.h"

#include <math.h>

namespace fb {

void Router::set(const float* taps, const uint32_t* n, uint32_t k, const uint32_t* edges,
                 float value) {
  k_ = k == 0 ? 1 : (k > kMaxClasses ? kMaxClasses : k);
  size_t off = 0;
  for (size_t j = 0; j < k_; ++j) {
    size_t nj = n[j] == 0 ? 1 : n[j];
    if (off + nj > kMaxTaps) nj = kMaxTaps - off;  // the pool is full: cut (never overrun)
    if (nj == 0) {  // no room left at all: this class and the ones after it are dropped
      k_ = j;
      break;
    }
    c_[j].off = off, c_[j].n = nj;
    for (size_t i = 0; i < nj; ++i) taps_[off + i] = taps[off + i];
    off += nj;
    if (j > 0) edges_[j - 1] = float(edges[j - 1]);
  }
  if (k_ == 0) k_ = 1, c_[0].off = 0, c_[0].n = 1, taps_[0] = 1.0f;
  reset(value);
}

size_t Router::size() const {
  size_t s = 0;
  for (size_t j = 0; j < k_; ++j) s += c_[j].n;
  return s;
}

void Router::reset(float value) {
  for (size_t j = 0; j < k_; ++j) {
    Class& c = c_[j];
    c.u = j == 0 ? value : 0.0f;
    for (size_t i = 0; i < c.n; ++i) ring_[c.off + i] = c.u;
    c.head = 0, c.run = 0;
  }
  previous_ = value;
}

size_t Router::route(float d) const {  // edges[k−1] < |d| ≤ edges[k]; above the last: the last
  const float size = fabsf(d);
  size_t k = 0;
  while (k + 1 < k_ && size > edges_[k]) ++k;
  return k;
}

// One class: the FIR of fir.h on the class's slice of the pool (same operations, same order).
float Router::step_class(Class& c, float x) {
  if (c.run >= c.n && x == c.last) return c.y;  // a history of one value: the same sum
  c.head = (c.head + 1) % c.n;
  const float* h = taps_ + c.off;
  float* r = ring_ + c.off;
  r[c.head] = x;
  float acc = 0.0f;
  size_t j = c.head;
  for (size_t i = 0; i < c.n; ++i) {
    const float p = h[i] * r[j];
    acc = acc + p;
    j = j > 0 ? j - 1 : c.n - 1;
  }
  c.run = x == c.last && c.run > 0 ? c.run + 1 : 1;
  c.last = x, c.y = acc;
  return acc;
}

float Router::step(float x) {
  if (k_ == 1) {  // one class: the single FIR, fed the target itself
    c_[0].u = x, previous_ = x;
    return step_class(c_[0], x);
  }
  const float d = x - previous_;
  if (d != 0.0f) {
    Class& c = c_[route(d)];
    c.u = c.u + d;
    previous_ = x;
  }
  float y = step_class(c_[0], c_[0].u);
  for (size_t j = 1; j < k_; ++j) y = y + step_class(c_[j], c_[j].u);
  return y;
}

void Router::shift_class(Class& c, float d) {
  for (size_t i = 0; i < c.n; ++i) ring_[c.off + i] = ring_[c.off + i] - d;  // x ← x − d
  c.u = c.u - d;
  c.run = 0;  // recompute the next output
}

void Router::shift(float d) {
  shift_class(c_[0], d);
  previous_ = previous_ - d;
}

void Router::level(float rev) {
  for (size_t j = 1; j < k_; ++j) {
    if (!(fabsf(c_[j].u) >= rev)) continue;
    const float m = truncf(c_[j].u / rev) * rev;  // whole turns, toward zero
    shift_class(c_[j], m);
    shift_class(c_[0], -m);
  }
}

}  // namespace fb
